tstsim_add_test(tst_tests
  SOURCES
    time_text_test.cpp
    stn_test.cpp
    stn_oracle_test.cpp
    tst_test.cpp
    tst_json_test.cpp
    tst_network_test.cpp
    execution_record_test.cpp
  UNITY_APART tst_test.cpp tst_network_test.cpp
  LIBS tstsim::tst)

# The command line: `tstsim validate` on a good and a bad TST file.
add_test(NAME tst_cli_validate_good
  COMMAND tstsim validate ${PROJECT_SOURCE_DIR}/docs/examples/fig1.tst.json)
set_tests_properties(tst_cli_validate_good PROPERTIES
  PASS_REGULAR_EXPRESSION "fig1.tst.json: TST with 5 nodes, [0-9]+ constraints, consistent")
add_test(NAME tst_cli_validate_bad
  COMMAND sh -c "out=$(\"$0\" validate \"$1\" 2>&1 >/dev/null); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q 'bad_kind.tst.json#/nodes/1/kind: unknown node kind'"
          $<TARGET_FILE:tstsim> ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_kind.tst.json)
