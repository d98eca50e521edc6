# libFuzzer targets (TRAIL_FUZZ=ON, clang): each feeds one reader a user's
# file reaches. `./bed fuzz [SECONDS]` builds and runs them from the seed
# corpora in corpus/<target>/ (docs/reliability.md).
foreach(target scenario batch_files log calibration image mesh)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  trail_target_defaults(fuzz_${target})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_scenario PRIVATE trail::scenario)
target_link_libraries(fuzz_batch_files PRIVATE trail::batch)
target_link_libraries(fuzz_log PRIVATE trail::loop opencv_imgcodecs)
target_link_libraries(fuzz_calibration PRIVATE trail::tracker)
target_link_libraries(fuzz_image PRIVATE trail::loop)
target_link_libraries(fuzz_mesh PRIVATE trail::render)
add_custom_target(fuzz_all DEPENDS fuzz_scenario fuzz_batch_files fuzz_log fuzz_calibration fuzz_image fuzz_mesh)
