# trail::specs: the configuration of a run as plain structs with their
# validation (Drake's config structs apart from the systems that use them):
# light, cameras, fisheye pair, Kinects, lidars, robot, proprioception, run,
# expectations, the metric registry and the Scenario that holds them all.
# No GL, no Bullet, no YAML.
add_library(trail_specs
  src/camera.cpp src/enums.cpp src/fisheye.cpp src/kinect.cpp src/lidar.cpp src/light.cpp src/metrics.cpp
  src/robot.cpp src/run.cpp src/scenario.cpp)
add_library(trail::specs ALIAS trail_specs)
trail_target_defaults(trail_specs)
target_include_directories(trail_specs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_specs PUBLIC trail::common trail::worlds trail::tracker Eigen3::Eigen)
