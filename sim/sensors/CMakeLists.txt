# trail::sensors: each sensor a component of its own over the renderer: the
# perspective camera and its effects, the fisheye pair, the Kinects, the
# lidars (Embree ray casting into the renderer's meshes), and the snapshot of
# all of them at one place.
add_library(trail_sensors src/camera.cpp src/camera_effects.cpp src/fisheye.cpp src/kinect.cpp src/lidar.cpp
            src/ray_scene.cpp src/snapshot.cpp)
add_library(trail::sensors ALIAS trail_sensors)
trail_target_defaults(trail_sensors)
target_include_directories(trail_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_sensors PUBLIC trail::render trail::specs trail::tracker trail::common opencv_core
                      PRIVATE embree opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
