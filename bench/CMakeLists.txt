# Speed is measured here (Google Benchmark), never by timed tests.
function(trail_add_benchmark name)
  add_executable(${name} ${ARGN})
  trail_target_defaults(${name})
  target_link_libraries(${name} PRIVATE trail::loop benchmark::benchmark_main)
endfunction()

trail_add_benchmark(bench_renderer bench_renderer.cpp)
# The reference workload calls OpenGL itself.
target_link_libraries(bench_renderer PRIVATE PkgConfig::OSMESA)
trail_add_benchmark(bench_tracker bench_tracker.cpp)
trail_add_benchmark(bench_loop bench_loop.cpp)
# The triangle tracker as a plugin, for the loop's speed through the loader.
add_library(bench_triangle_plugin MODULE triangle_plugin.cpp)
trail_target_defaults(bench_triangle_plugin)
target_link_libraries(bench_triangle_plugin PRIVATE trail::robot nlohmann_json::nlohmann_json)
set_target_properties(bench_triangle_plugin PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_dependencies(bench_loop bench_triangle_plugin)
target_compile_definitions(bench_loop PRIVATE TRAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           TRAIL_TRIANGLE_PLUGIN="$<TARGET_FILE:bench_triangle_plugin>")
trail_add_benchmark(bench_worlds bench_worlds.cpp)
trail_add_benchmark(bench_physics bench_physics.cpp)
trail_add_benchmark(bench_lidar bench_lidar.cpp)

# The renderer's cost as instruction counts under callgrind (see the file):
# built where valgrind's client-request header is installed.
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h TRAIL_HAVE_CALLGRIND)
if(TRAIL_HAVE_CALLGRIND)
  add_executable(render_instructions render_instructions.cpp)
  trail_target_defaults(render_instructions)
  target_link_libraries(render_instructions PRIVATE trail::loop)
endif()
