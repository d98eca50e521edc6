# Runs a 30 s scenario with 1 and with 3 llvmpipe threads; the traces must be
# byte for byte the same.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
file(WRITE "${WORK_DIR}/short.yaml" "name: short\nseed: 3\nrun:\n  max_time_s: 30\n  overlay_every_s: 0\n")
foreach(threads 1 3)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env LP_NUM_THREADS=${threads}
                          ${TRAILBED} run "${WORK_DIR}/short.yaml" --out "${WORK_DIR}/t${threads}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run with LP_NUM_THREADS=${threads} failed (${rc}):\n${out}${err}")
  endif()
endforeach()
file(SHA256 "${WORK_DIR}/t1/trace.csv" a)
file(SHA256 "${WORK_DIR}/t3/trace.csv" b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "trace.csv differs between LP_NUM_THREADS=1 and 3")
endif()
file(SIZE "${WORK_DIR}/t1/trace.csv" size)
if(size LESS 10000)
  message(FATAL_ERROR "trace.csv is suspiciously short (${size} bytes)")
endif()
message(STATUS "identical traces (${size} bytes, sha256 ${a})")
