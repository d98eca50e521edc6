# trail::physics: the Bullet RMP 400 and its proprioception. Never renders.
add_library(trail_physics src/robot.cpp src/proprioception.cpp)
add_library(trail::physics ALIAS trail_physics)
trail_target_defaults(trail_physics)
target_include_directories(trail_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trail_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(trail_physics PUBLIC trail::specs trail::worlds trail::common PRIVATE ${BULLET_LIBRARIES})
