# docs/scenario-reference.md must be what `trailbed scenario-reference`
# writes: regenerate it with
#   trailbed scenario-reference --out docs/scenario-reference.md
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
execute_process(COMMAND ${TRAILBED} scenario-reference --out "${WORK_DIR}/reference.md" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "trailbed scenario-reference failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK_DIR}/reference.md" "${REFERENCE}" RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "${REFERENCE} is out of date: regenerate it with "
                      "`trailbed scenario-reference --out docs/scenario-reference.md`")
endif()
