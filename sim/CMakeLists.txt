# The default scenario is embedded in the binary, so `trailbed run` works
# from any directory.
set(default_yaml "${PROJECT_SOURCE_DIR}/scenarios/default.yaml")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${default_yaml}")
file(READ "${default_yaml}" TRAIL_DEFAULT_YAML)
configure_file(src/default_scenario.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp" @ONLY)

add_library(trail_sim
  src/bed.cpp
  src/camera.cpp
  src/camera_effects.cpp
  src/eval.cpp
  src/fisheye.cpp
  src/gl_context.cpp
  src/kinect.cpp
  src/lidar.cpp
  src/light.cpp
  src/mesh_library.cpp
  src/mesh_layer.cpp
  src/proprioception.cpp
  src/ray_scene.cpp
  src/renderer.cpp
  src/replay.cpp
  src/robot.cpp
  src/run_report.cpp
  src/plot.cpp
  src/scenario.cpp
  src/suite.cpp
  src/sweep.cpp
  src/tune.cpp
  src/world_map.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp")
add_library(trail::sim ALIAS trail_sim)
trail_target_defaults(trail_sim)
target_include_directories(trail_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trail_sim SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(trail_sim
  PUBLIC trail::worlds trail::tracker opencv_core
  PRIVATE PkgConfig::OSMESA ${BULLET_LIBRARIES} opencv_imgproc opencv_imgcodecs opencv_videoio
          yaml-cpp nlohmann_json::nlohmann_json assimp::assimp embree NLopt::nlopt)
# Where the built-in meshes live (overridable at run time by TRAILBED_ASSETS).
target_compile_definitions(trail_sim PRIVATE TRAIL_BUILTIN_MESH_DIR="${PROJECT_SOURCE_DIR}/assets/meshes")

add_executable(trailbed app/main.cpp)
trail_target_defaults(trailbed)
target_link_libraries(trailbed PRIVATE trail::sim opencv_imgcodecs opencv_imgproc
                      nlohmann_json::nlohmann_json CLI11::CLI11)
