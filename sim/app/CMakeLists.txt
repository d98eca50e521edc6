# trailbed: the command line, one small file per subcommand; the logic is in
# the libraries.
add_executable(trailbed main.cpp common.cpp batch.cpp check.cpp dataset.cpp eval.cpp photographs.cpp replay.cpp run.cpp world.cpp)
trail_target_defaults(trailbed)
target_link_libraries(trailbed PRIVATE trail::loop trail::batch CLI11::CLI11 opencv_imgcodecs)
