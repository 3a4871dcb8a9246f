tstsim_add_test(tst_tests
  SOURCES
    time_text_test.cpp
    stn_test.cpp
    stn_oracle_test.cpp
    tst_test.cpp
    tst_json_test.cpp
    tst_network_test.cpp
    execution_record_test.cpp
  LIBS tstsim::tst)
