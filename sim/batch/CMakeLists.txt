# trail::batch: many runs, each a `trailbed run` process: suites, sweeps,
# tuning, merging shards. Never renders, simulates or steps a loop itself.
add_library(trail_batch src/check.cpp src/compare.cpp src/population.cpp src/suite.cpp src/sweep.cpp src/tune.cpp)
add_library(trail::batch ALIAS trail_batch)
trail_target_defaults(trail_batch)
target_include_directories(trail_batch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_batch PUBLIC trail::scenario trail::report trail::common nlohmann_json::nlohmann_json
                      PRIVATE NLopt::nlopt)
