# trail::scenario: scenario files as strict YAML (includes, overrides, the
# file and line of every bad key), the embedded default scenario and the
# generated reference of every key. No GL, no Bullet.
set(default_yaml "${PROJECT_SOURCE_DIR}/scenarios/default.yaml")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${default_yaml}")
file(READ "${default_yaml}" TRAIL_DEFAULT_YAML)
configure_file(src/default_scenario.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp" @ONLY)

add_library(trail_scenario src/load.cpp src/overrides.cpp src/reference.cpp src/yaml_document.cpp "${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp")
add_library(trail::scenario ALIAS trail_scenario)
trail_target_defaults(trail_scenario)
target_include_directories(trail_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_scenario PUBLIC trail::specs trail::common yaml-cpp PRIVATE nlohmann_json::nlohmann_json)
