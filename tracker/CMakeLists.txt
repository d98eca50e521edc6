# trail::tracker is the robot's own software: it reads images, calibration
# files and odometry, never anything of sim/ or worlds/ (checked at configure).
add_library(trail_tracker
  src/appearance.cpp
  src/arc_tracker.cpp
  src/calibration_file.cpp
  src/fisheye_model.cpp
  src/kinect_normals.cpp
  src/kinect_tracker.cpp
  src/kinect_window_normals.cpp
  src/lidar_obstacles.cpp
  src/pinhole_camera.cpp
  src/stereo_structure.cpp
  src/textons.cpp
  src/trail_state.cpp
  src/triangle.cpp
  src/triangle_planner.cpp
  src/triangle_tracker.cpp)
add_library(trail::tracker ALIAS trail_tracker)
trail_target_defaults(trail_tracker)
target_include_directories(trail_tracker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_tracker PUBLIC trail::common opencv_core opencv_imgproc opencv_calib3d Eigen3::Eigen)
# PCL (the Kinect paper's normals) only in src/kinect_normals.cpp; its OpenMP
# estimator needs OpenMP.
target_include_directories(trail_tracker SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(trail_tracker PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(trail_tracker PRIVATE ${PCL_LIBRARIES} OpenMP::OpenMP_CXX yaml-cpp nlohmann_json::nlohmann_json)
