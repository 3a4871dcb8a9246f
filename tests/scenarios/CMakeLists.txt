if(TARGET tstsim_scenarios)
  tstsim_add_test(scenarios_tests
    SOURCES scenario_test.cpp gantt_test.cpp execution_test.cpp mission_log_test.cpp
    LIBS tstsim::scenarios)
endif()

# The scenario files under scenarios/data are examples that are also tests.
if(TARGET tstsim)
  add_test(NAME scenarios_cli_validate_case_study
    COMMAND tstsim validate ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json)
  set_tests_properties(scenarios_cli_validate_case_study PROPERTIES
    PASS_REGULAR_EXPRESSION "scenario 'case-study' with 4 platforms, 2 operators")
  # The case study's story: the first proposal misses the 30-minute deadline; after the operator
  # adds it, borrows P3 and rejects, the second proposal meets it and is approved.
  add_test(NAME scenarios_cli_allocate_case_study
    COMMAND tstsim allocate ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json
            --out ${PROJECT_BINARY_DIR}/test-out/case-study)
  set_tests_properties(scenarios_cli_allocate_case_study PROPERTIES
    PASS_REGULAR_EXPRESSION
    "proposal 0 found, makespan (3[1-9]|[4-9][0-9])\\.[0-9] min -> rejected[^\n]*\nproposal 1 found, makespan (1[0-9]|2[0-9])\\.[0-9] min -> approved")
endif()
