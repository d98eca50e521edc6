# trail::robot: the robot's software as it runs on the robot: the
# RobotSoftware interface and its measurement types, the three trackers'
# rigs, their overlays. Like tracker/, it never uses sim/ or worlds/.
add_library(trail_robot src/overlays.cpp src/rigs.cpp)
add_library(trail::robot ALIAS trail_robot)
trail_target_defaults(trail_robot)
target_include_directories(trail_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_robot PUBLIC trail::tracker trail::common opencv_core PRIVATE opencv_imgproc)
