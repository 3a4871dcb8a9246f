# Golden trace of the case study's protocol messages (SimGrid style: one time-stamped line per
# message sent). Any change of protocol behaviour shows up here, and in review as a diff of
# tests/scenarios/data/case-study-trace.log.
#   cmake -DTSTSIM=tstsim -DSCENARIO=case-study.json -DOUT=dir -DGOLDEN=file -P check_golden_trace.cmake
# Regenerate after an intended change: TSTSIM_UPDATE_GOLDEN=1 ctest -R golden_trace
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${TSTSIM} allocate ${SCENARIO} --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tstsim allocate failed (exit ${rc})")
endif()
if(DEFINED ENV{TSTSIM_UPDATE_GOLDEN})
  file(COPY_FILE ${OUT}/trace.log ${GOLDEN})
  message(STATUS "updated ${GOLDEN}")
  return()
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/trace.log ${GOLDEN}
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  find_program(DIFF diff)
  if(DIFF)
    execute_process(COMMAND ${DIFF} -u ${GOLDEN} ${OUT}/trace.log OUTPUT_VARIABLE d)
    string(SUBSTRING "${d}" 0 6000 d)
    message("${d}")
  endif()
  message(FATAL_ERROR "the case study's protocol trace differs from ${GOLDEN}; if the change "
                      "is intended, regenerate it with TSTSIM_UPDATE_GOLDEN=1 ctest -R golden_trace "
                      "and review the diff")
endif()
