# Runs three short scenarios — the triangle tracker's perspective camera, the
# arc tracker's fisheye pair, the Kinect tracker's RGB-D pair (with its
# shadow-map snaps and exposure control) — with 1 and with 3 llvmpipe
# threads; each pair of traces must be byte for byte the same.
#   cmake -DTRAILBED=... -DWORK_DIR=... -DSOURCE_DIR=... -P determinism_across_threads.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
file(WRITE "${WORK_DIR}/perspective.yaml" "name: perspective\nseed: 3\nrun:\n  max_time_s: 30\n  overlay_every_s: 0\n")
file(WRITE "${WORK_DIR}/fisheye.yaml"
     "include: ${SOURCE_DIR}/scenarios/omni_rig.yaml\nname: fisheye\nrun:\n  max_time_s: 25\n  overlay_every_s: 0\n")
file(WRITE "${WORK_DIR}/kinect.yaml"
     "include: ${SOURCE_DIR}/scenarios/kinect_dusk.yaml\nname: kinect\nrun:\n  max_time_s: 60\n  overlay_every_s: 0\n")
foreach(scenario perspective fisheye kinect)
  foreach(threads 1 3)
    execute_process(COMMAND ${CMAKE_COMMAND} -E env LP_NUM_THREADS=${threads}
                            ${TRAILBED} run "${WORK_DIR}/${scenario}.yaml" --out "${WORK_DIR}/${scenario}_t${threads}"
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${scenario} with LP_NUM_THREADS=${threads} failed (${rc}):\n${out}${err}")
    endif()
  endforeach()
  file(SHA256 "${WORK_DIR}/${scenario}_t1/trace.csv" a)
  file(SHA256 "${WORK_DIR}/${scenario}_t3/trace.csv" b)
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "${scenario}: trace.csv differs between LP_NUM_THREADS=1 and 3")
  endif()
  file(SIZE "${WORK_DIR}/${scenario}_t1/trace.csv" size)
  if(size LESS 10000)
    message(FATAL_ERROR "${scenario}: trace.csv is suspiciously short (${size} bytes)")
  endif()
  message(STATUS "${scenario}: identical traces (${size} bytes, sha256 ${a})")
endforeach()
