# trail::common: the small pieces every layer shares (random streams,
# statistics, validation errors, atomic files, text, progress lines). It
# uses nothing else of ours.
add_library(trail_common src/crash_report.cpp src/files.cpp src/inference.cpp src/output.cpp src/progress.cpp src/statistics.cpp src/text.cpp src/validation.cpp)
add_library(trail::common ALIAS trail_common)
trail_target_defaults(trail_common)
target_include_directories(trail_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_common PUBLIC nlohmann_json::nlohmann_json)
