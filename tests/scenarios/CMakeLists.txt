if(TARGET tstsim_scenarios)
  tstsim_add_test(scenarios_tests
    SOURCES scenario_test.cpp gantt_test.cpp execution_test.cpp mission_log_test.cpp
    LIBS tstsim::scenarios)
endif()
