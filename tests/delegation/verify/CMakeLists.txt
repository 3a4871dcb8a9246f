tstsim_add_test(verify_tests
  SOURCES verifier_test.cpp brute_force_test.cpp explain_test.cpp coalition_oracle_test.cpp coalition_duration_test.cpp
  UNITY_APART explain_test.cpp
  LIBS tstsim::verify tstsim::tst tstsim::vehicles_cost tstsim::des)
