# trail::loop: the closed loop (physics, sensors and the robot software in
# simulated time), the robot software factory, logs and their replay, and the
# offline evaluations (Table I, the Kinect cue sets, photographs, realism).
add_library(trail_loop src/calibration.cpp src/closed_loop.cpp src/eval.cpp src/images.cpp src/log.cpp src/dataset.cpp src/workers.cpp src/png_encoder.cpp src/photographs.cpp src/plugin.cpp src/realism.cpp src/replay.cpp src/stepped_loop.cpp
            src/robot_software_factory.cpp)
add_library(trail::loop ALIAS trail_loop)
trail_target_defaults(trail_loop)
target_include_directories(trail_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_loop PUBLIC trail::robot trail::report trail::sensors trail::physics trail::scenario
                      PRIVATE opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json PkgConfig::LIBDEFLATE ${CMAKE_DL_LIBS})
