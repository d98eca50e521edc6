# trail::report: what a run produced (RunResult, the metrics' values, the
# expectations checked) and what a person or program reads of it:
# report.json, report.html, the overhead map, plots, the overlay video.
add_library(trail_report src/plot.cpp src/run_json.cpp src/run_report.cpp src/run_result.cpp src/world_map.cpp)
add_library(trail::report ALIAS trail_report)
trail_target_defaults(trail_report)
target_include_directories(trail_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_report PUBLIC trail::specs trail::worlds trail::common opencv_core
                      PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
