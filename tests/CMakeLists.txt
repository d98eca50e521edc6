include(GoogleTest)

trail_add_test(test_tracker
  SOURCES tracker/test_appearance.cpp tracker/test_triangle_tracker.cpp tracker/test_arc_tracker.cpp
          tracker/test_pinhole_camera.cpp tracker/synthetic.cpp
  LIBS trail::tracker opencv_imgproc)

trail_add_test(test_worlds SOURCES worlds/test_world.cpp worlds/test_objects.cpp LIBS trail::worlds)

trail_add_test(test_sim
  SOURCES sim/test_renderer.cpp sim/test_physics.cpp sim/test_scenario.cpp sim/test_world_map.cpp
          sim/test_lidar.cpp sim/test_camera_effects.cpp sim/test_fisheye.cpp
          sim/test_kinect.cpp sim/test_light.cpp
  LIBS trail::sim opencv_calib3d opencv_imgcodecs nlohmann_json::nlohmann_json)

# The closed loop: long (tens of seconds), labelled so a short set can skip it.
trail_add_test(test_loop SOURCES integration/test_loop.cpp LIBS trail::sim
               LABELS "integration;scenario" TIMEOUT 900)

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
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/determinism
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/determinism_across_threads.cmake)
set_tests_properties(determinism_across_threads PROPERTIES LABELS "integration;scenario" TIMEOUT 600)

# The committed meshes load, and the generator still writes them exactly.
trail_add_test(test_assets SOURCES assets/test_meshes.cpp LIBS trail::sim)
add_test(NAME assets_generator_reproduces_committed_files
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:trailbed-assets>
                 -DMESH_DIR=${PROJECT_SOURCE_DIR}/assets/meshes -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/assets_out
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/assets/generator_reproduces.cmake)
set_tests_properties(assets_generator_reproduces_committed_files PROPERTIES LABELS "unit")
