# cmake -DGEN=generator -DOUT=dir -DREF=scenarios/data -P check_case_study.cmake
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${GEN} ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "generator failed: ${rc}")
endif()
foreach(f case-study-places.json case-study-terrain.png)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "generator did not write ${f}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/case-study-places.json
                        ${REF}/case-study-places.json RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "scenarios/data/case-study-places.json is stale: run "
                      "tstsim_generate_case_study scenarios/data")
endif()
