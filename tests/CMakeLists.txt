include(GoogleTest)

# One test executable per library, its tests beside the layer they test
# (tests/ mirrors the source tree); the closed loop and the command line in
# integration/.
trail_add_test(test_common SOURCES common/test_common.cpp common/test_inference.cpp common/test_output.cpp LIBS trail::common)

trail_add_test(test_tracker
  SOURCES tracker/test_appearance.cpp tracker/test_triangle_tracker.cpp tracker/test_arc_tracker.cpp
          tracker/test_pinhole_camera.cpp tracker/test_kinect_tracker.cpp tracker/synthetic.cpp
  LIBS trail::tracker opencv_imgproc)

trail_add_test(test_worlds SOURCES worlds/test_world.cpp worlds/test_objects.cpp LIBS trail::worlds)

trail_add_test(test_scenario SOURCES sim/scenario/test_scenario.cpp LIBS trail::scenario trail::report)
trail_add_test(test_render SOURCES sim/render/test_renderer.cpp sim/render/test_sky.cpp
               LIBS trail::sensors trail::scenario trail::report trail::loop opencv_imgcodecs)
trail_add_test(test_sensors
  SOURCES sim/sensors/test_camera_effects.cpp sim/sensors/test_fisheye.cpp sim/sensors/test_kinect.cpp
          sim/sensors/test_lidar.cpp
  LIBS trail::sensors trail::physics trail::scenario opencv_calib3d opencv_imgcodecs)
trail_add_test(test_physics SOURCES sim/physics/test_physics.cpp LIBS trail::physics)
trail_add_test(test_report SOURCES sim/report/test_world_map.cpp sim/report/test_run_result.cpp LIBS trail::report trail::scenario
               opencv_imgcodecs nlohmann_json::nlohmann_json)
trail_add_test(test_batch SOURCES sim/batch/test_tune.cpp sim/batch/test_population.cpp LIBS trail::batch)

trail_add_test(test_realism SOURCES sim/loop/test_realism.cpp LIBS trail::loop opencv_imgcodecs nlohmann_json::nlohmann_json)
trail_add_test(test_dataset SOURCES sim/loop/test_dataset.cpp LIBS trail::loop trail::scenario opencv_imgcodecs nlohmann_json::nlohmann_json)

# The closed loop: long (tens of seconds), labelled so a short set can skip it.
trail_add_test(test_loop SOURCES integration/test_loop.cpp LIBS trail::loop trail::scenario nlohmann_json::nlohmann_json
               LABELS "integration;scenario" TIMEOUT 900)

# A robot software plugin as a user builds one: the package installed, the
# example built out of tree against it and run on a population of worlds
# (twice: the same traces), and the loader's errors on faulty plugins.
foreach(fault abi symbols throws)
  add_library(test_plugin_${fault} MODULE robot/plugins/faulty.cpp)
  target_include_directories(test_plugin_${fault} PRIVATE ${PROJECT_SOURCE_DIR}/robot/include
                             ${PROJECT_SOURCE_DIR}/tracker/include)
  target_link_libraries(test_plugin_${fault} PRIVATE opencv_core Eigen3::Eigen)
  target_compile_features(test_plugin_${fault} PRIVATE cxx_std_20)
  set_target_properties(test_plugin_${fault} PROPERTIES CXX_VISIBILITY_PRESET hidden)
endforeach()
target_compile_definitions(test_plugin_abi PRIVATE TRAILBED_TEST_FAULT=1)
target_compile_definitions(test_plugin_symbols PRIVATE TRAILBED_TEST_FAULT=2)
target_compile_definitions(test_plugin_throws PRIVATE TRAILBED_TEST_FAULT=3)
add_test(NAME plugin_out_of_tree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/plugin/test_plugin.sh $<TARGET_FILE:trailbed>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plugin ${CMAKE_COMMAND}
                 $<TARGET_FILE:test_plugin_abi> $<TARGET_FILE:test_plugin_symbols> $<TARGET_FILE:test_plugin_throws>)
set_tests_properties(plugin_out_of_tree PROPERTIES LABELS "integration" TIMEOUT 1200)

# The Python client as a user meets it (pytest, the system python3).
if(TRAIL_PYTHON)
  add_test(NAME python_client COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                      ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_client PROPERTIES LABELS "integration" TIMEOUT 900
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  add_test(NAME python_tracker_in_the_loop COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                                   ${PROJECT_SOURCE_DIR}/examples/python_tracker)
  set_tests_properties(python_tracker_in_the_loop PROPERTIES LABELS "integration" TIMEOUT 1200
                       ENVIRONMENT "TRAILBED=$<TARGET_FILE:trailbed>")
endif()

# The command line as a user meets it: bad input, exit codes, no output left.
add_test(NAME cli_bad_input
         COMMAND ${CMAKE_COMMAND} -DTRAILBED=$<TARGET_FILE:trailbed>
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_bad_input.cmake)
set_tests_properties(cli_bad_input PROPERTIES LABELS "integration")

# Same scenario + same build = the same trace, whatever the renderer's thread
# count (llvmpipe's LP_NUM_THREADS) and however the tracker thread is timed.
add_test(NAME determinism_across_threads
         COMMAND ${CMAKE_COMMAND} -DTRAILBED=$<TARGET_FILE:trailbed>
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/determinism -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/determinism_across_threads.cmake)
set_tests_properties(determinism_across_threads PROPERTIES LABELS "integration;scenario" TIMEOUT 600)

# `trailbed dataset` and `trailbed merge` at the command line: -j, resume, shards.
add_test(NAME dataset_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dataset_cli.sh $<TARGET_FILE:trailbed> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/dataset_cli)
set_tests_properties(dataset_cli PROPERTIES LABELS "integration" TIMEOUT 300)

# `trailbed eval` over a population: -j, and a world as its own file.
add_test(NAME eval_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/eval_cli.sh $<TARGET_FILE:trailbed> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/eval_cli)
set_tests_properties(eval_cli PROPERTIES LABELS "integration" TIMEOUT 300)

# The committed meshes load, and the generator still writes them exactly.
trail_add_test(test_assets SOURCES assets/test_meshes.cpp LIBS trail::render trail::worlds)
add_test(NAME assets_generator_reproduces_committed_files
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:trailbed-assets>
                 -DMESH_DIR=${PROJECT_SOURCE_DIR}/assets/meshes -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/assets_out
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/assets/generator_reproduces.cmake)
set_tests_properties(assets_generator_reproduces_committed_files PROPERTIES LABELS "unit")

# The layers' dependency rules (docs/architecture.md) reject a forbidden
# include or link: a copy of the sources with one planted fails the check.
add_test(NAME layers_reject_a_forbidden_dependency
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_layers.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/layers ${CMAKE_COMMAND})
set_tests_properties(layers_reject_a_forbidden_dependency PROPERTIES LABELS "unit")

# The suite runner: a crash and a hang are errors, junit.xml validates, -j 1,
# -j 2 and merged shards agree, a killed suite resumes.
add_test(NAME suite_runner
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/suite/test_suite.sh $<TARGET_FILE:trailbed>
                 ${CMAKE_CURRENT_BINARY_DIR}/suite)
set_tests_properties(suite_runner PROPERTIES LABELS "integration" TIMEOUT 600)

# Populations of worlds: their figures, a baseline, `compare` calling an
# invisible change "same" and a planted regression "worse", merged shards.
add_test(NAME population_verdicts
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/suite/test_population.sh $<TARGET_FILE:trailbed>
                 ${CMAKE_CURRENT_BINARY_DIR}/population)
set_tests_properties(population_verdicts PROPERTIES LABELS "integration" TIMEOUT 1200)

# The bed never deletes or overwrites what it did not make, leaves a whole
# result or none (Ctrl-C, kill), and refuses crafted or silent-garbage input
# with exit 2 and the file and line.
add_test(NAME output_safety
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/output_safety.sh $<TARGET_FILE:trailbed>
                 ${CMAKE_CURRENT_BINARY_DIR}/output_safety)
set_tests_properties(output_safety PROPERTIES LABELS "integration" TIMEOUT 600)

# Every scenario file in scenarios/ validates.
file(GLOB_RECURSE scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
add_test(NAME scenarios_check COMMAND trailbed check ${scenario_files})
set_tests_properties(scenarios_check PROPERTIES LABELS "unit")

# docs/scenario-reference.md is what this build generates.
add_test(NAME scenario_reference_is_current
         COMMAND ${CMAKE_COMMAND} -DTRAILBED=$<TARGET_FILE:trailbed>
                 -DREFERENCE=${PROJECT_SOURCE_DIR}/docs/scenario-reference.md
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/reference
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/reference_is_current.cmake)
set_tests_properties(scenario_reference_is_current PROPERTIES LABELS "unit")

# Each regression scenario is a test of its own, passing when the run meets
# the scenario's expectations: `ctest -L regression` is the headless
# regression run (the same set as `trailbed suite scenarios/regression`).
file(GLOB regression_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/regression/*.yaml)
foreach(file ${regression_files})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME scenario.${name} COMMAND trailbed run ${file} --out ${CMAKE_CURRENT_BINARY_DIR}/scenarios/${name})
  set_tests_properties(scenario.${name} PROPERTIES LABELS "scenario;regression" TIMEOUT 1800)
endforeach()

# Closed loops over populations of worlds with a threshold (each file's
# population.pass_fraction of its worlds meet its expectations): too long for
# ./bed test, one command away: ./bed test -L population.
file(GLOB population_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/populations/*.yaml)
foreach(file ${population_files})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME population.${name}
           COMMAND trailbed suite ${file} -j 2 --out ${CMAKE_CURRENT_BINARY_DIR}/populations/${name})
  set_tests_properties(population.${name} PROPERTIES LABELS "population" TIMEOUT 3600)
endforeach()

# The regression suite over its population of worlds, compared with the
# committed baseline: fails (exit 4) only on a significant regression. 12
# worlds a scenario is the fewest at which a signed-rank test can call one
# scenario worse after correcting for its 55 tests (docs/batch-runs.md);
# re-based with the one command there.
set(TRAIL_REGRESSION_WORLDS 12)
add_test(NAME population.regression
         COMMAND trailbed suite ${PROJECT_SOURCE_DIR}/scenarios/regression --worlds ${TRAIL_REGRESSION_WORLDS} -j 2
                 --out ${CMAKE_CURRENT_BINARY_DIR}/populations/regression
                 --against ${PROJECT_SOURCE_DIR}/baselines/regression)
set_tests_properties(population.regression PROPERTIES LABELS "population" TIMEOUT 7200)

# Sweeps (local, and sharded through GNU parallel + merged) and tuning.
add_test(NAME sweep_and_tune
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/suite/test_sweep_tune.sh $<TARGET_FILE:trailbed>
                 ${CMAKE_CURRENT_BINARY_DIR}/sweep_tune)
set_tests_properties(sweep_and_tune PROPERTIES LABELS "integration" TIMEOUT 900)

# The HTML reports render in headless Chromium: every image, plot and video loads.
add_test(NAME reports_render_in_chromium
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/reports_render.sh $<TARGET_FILE:trailbed>
                 ${CMAKE_CURRENT_BINARY_DIR}/reports)
set_tests_properties(reports_render_in_chromium PROPERTIES LABELS "integration" TIMEOUT 600)

# A sweep as a Slurm job array on a single-node Slurm started for the test
# (where slurm-wlm and munge are installed: ./bed deps installs them).
find_program(TRAIL_SBATCH sbatch)
find_program(TRAIL_SLURMCTLD slurmctld PATHS /usr/sbin)
find_program(TRAIL_MUNGED munged PATHS /usr/sbin)
if(TRAIL_SBATCH AND TRAIL_SLURMCTLD AND TRAIL_MUNGED)
  add_test(NAME sweep_on_slurm
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/suite/test_slurm.sh $<TARGET_FILE:trailbed>
                   ${CMAKE_CURRENT_BINARY_DIR}/slurm ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_on_slurm PROPERTIES LABELS "integration" TIMEOUT 600)
else()
  message(STATUS "slurm-wlm or munge not installed: the test sweep_on_slurm is not registered")
endif()

# Under a sanitizer every test runs several times slower: each test's time
# limit stretches by the same factor as the tests' own wall-time bounds
# (TRAIL_TEST_TIME_SCALE, which ./bed sanitize sets to 6).
if(TRAIL_SANITIZE)
  get_property(all_tests DIRECTORY PROPERTY TESTS)
  foreach(t ${all_tests})
    get_test_property(${t} TIMEOUT limit)
    if(limit)
      math(EXPR limit "${limit} * 6")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${limit})
    endif()
  endforeach()
endif()
