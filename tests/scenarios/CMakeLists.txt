tstsim_add_test(scenarios_tests
  SOURCES scenario_test.cpp gantt_test.cpp execution_test.cpp mission_log_test.cpp
          verification_test.cpp coalition_execution_test.cpp coalition_repair_test.cpp
  UNITY_APART execution_test.cpp
  LIBS tstsim::scenarios tstsim::execution)

# The scenario files under scenarios/data are examples that are also tests.
add_test(NAME scenarios_cli_validate_case_study
  COMMAND tstsim validate ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json)
set_tests_properties(scenarios_cli_validate_case_study PROPERTIES
  PASS_REGULAR_EXPRESSION "scenario 'case-study' with 4 platforms, 2 operators.*TST consistent \\(temporal network alone\\); every node priceable and doable by some platform; all 8 places reachable from the start of every capable platform \\(P1, P2, P3\\); allocation not attempted")
# As a new user would: S4 moved onto the ridge. The scenario is valid input (not exit 2) that
# cannot be allocated (exit 1), and validate names the place and why.
add_test(NAME scenarios_cli_validate_unreachable_place
  COMMAND sh -c "out=$(\"$0\" validate \"$1\"); rc=$?; echo \"$out\"; [ $rc -eq 1 ] && echo \"$out\" | grep -q 'valid input, cannot be allocated' && echo \"$out\" | grep -q \"place S4 is not reachable by any platform capable of a node there (P1, P2, P3: the ground at 'S4' (1500, 1300)\""
          $<TARGET_FILE:tstsim> ${CMAKE_CURRENT_SOURCE_DIR}/data/case-study-s4-on-ridge.json)
# The case study's story: the first proposal misses the 30-minute deadline; after the operator
# adds it, borrows P3 and rejects, the second proposal meets it and is approved.
add_test(NAME scenarios_cli_allocate_case_study
  COMMAND tstsim allocate ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json
          --out ${PROJECT_BINARY_DIR}/test-out/case-study)
set_tests_properties(scenarios_cli_allocate_case_study PROPERTIES
  PASS_REGULAR_EXPRESSION
  "proposal 0 found, makespan (3[1-9]|[4-9][0-9])\\.[0-9] min -> rejected[^\n]*\nproposal 1 found, makespan (1[0-9]|2[0-9])\\.[0-9] min -> approved.*N13 +action +deliver-box +P3 .*search +[0-9]+ consistency checks, [1-9][0-9]* backjumps")
# The same with look-ahead bids (docs/delegation.md, "Look-ahead bids"): the same story, the
# comparisons counted, the answer verified.
add_test(NAME scenarios_cli_allocate_case_study_lookahead
  COMMAND tstsim allocate ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json --lookahead)
set_tests_properties(scenarios_cli_allocate_case_study_lookahead PROPERTIES
  PASS_REGULAR_EXPRESSION
  "seed 1, lookahead\nstatus +allocated\nproposal 0 found[^\n]*-> rejected[^\n]*\nproposal 1 found, makespan (1[0-9]|2[0-9])\\.[0-9] min -> approved.*\nlookahead  [1-9][0-9]* sub-TSTs compared with node by node, group bid taken [0-9]+\n.*verified +yes")
# P1 and P2 alone cannot make 30 minutes (the borrowed P3 is needed): exhaustive optimum.
# The exhaustive strategy first optimizes for P1 and P2 (above 30 min), then for the team
# with P3 (within it).
add_test(NAME scenarios_cli_case_study_needs_p3
  COMMAND tstsim allocate ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json
          --strategy exhaustive --out ${PROJECT_BINARY_DIR}/test-out/case-study-exhaustive)
set_tests_properties(scenarios_cli_case_study_needs_p3 PROPERTIES
  PASS_REGULAR_EXPRESSION
  "no allocation with a smaller makespan\\)\nproposal [0-9]+ found, makespan (3[0-9]|[4-9][0-9])\\.[0-9] min -> rejected \\(rejected: mission deadline 30\\.0 min[^\n]*borrowed P3[^\n]*\n.*no allocation with a smaller makespan\\)\nproposal [0-9]+ found, makespan 2[0-9]\\.[0-9] min -> approved")
# The fault-injection example: lossy links, P1's radio lost, P2 crashed; the repair runs among
# the platforms in contact and every box still arrives.
add_test(NAME scenarios_cli_run_case_study_faults
  COMMAND tstsim run ${PROJECT_SOURCE_DIR}/scenarios/data/case-study-faults.json
          --out ${PROJECT_BINARY_DIR}/test-out/case-study-faults)
set_tests_properties(scenarios_cli_run_case_study_faults PROPERTIES
  PASS_REGULAR_EXPRESSION
  "REPAIR after N12 \\(allocated\\)[^\n]*P1 out of radio contact, keeps N7 N9 N10[^\n]*2 node\\(s\\) re-allocated.*execution: succeeded.*boxes delivered 5:.*custody checks [1-9][0-9]*, violation: none")
# Every answer is checked by the independent verifier: report.json says "verified": true, and
# so does every repair of the fault-injection example.
set_tests_properties(scenarios_cli_allocate_case_study PROPERTIES FIXTURES_SETUP case_study_out)
set_tests_properties(scenarios_cli_run_case_study_faults PROPERTIES FIXTURES_SETUP faults_out)
add_test(NAME scenarios_report_verified_case_study
  COMMAND ${CMAKE_COMMAND} -DREPORT=${PROJECT_BINARY_DIR}/test-out/case-study/report.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_report_verified.cmake)
set_tests_properties(scenarios_report_verified_case_study PROPERTIES
  FIXTURES_REQUIRED case_study_out)
add_test(NAME scenarios_report_verified_case_study_faults
  COMMAND ${CMAKE_COMMAND} -DREPORT=${PROJECT_BINARY_DIR}/test-out/case-study-faults/report.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_report_verified.cmake)
set_tests_properties(scenarios_report_verified_case_study_faults PROPERTIES
  FIXTURES_REQUIRED faults_out)
# A survivor no flight path reaches: "no allocation", and the reason names the node and leg.
add_test(NAME scenarios_cli_allocate_explains_unreachable_survivor
  COMMAND tstsim allocate ${CMAKE_CURRENT_SOURCE_DIR}/data/case-study-s4-unreachable.json)
set_tests_properties(scenarios_cli_allocate_explains_unreachable_survivor PROPERTIES
  PASS_REGULAR_EXPRESSION
  "status +no_allocation\nreason +N12 \\(unload-deliver\\) cannot be done on any of P1, P2, P3: no flight path on its leg carrier-dest→S4")
# execution.log_level from the command line (issue 15): `none` writes report.json and no
# mission.jsonl; an `events` log has no pose lines and replays to exactly what the run printed.
add_test(NAME scenarios_cli_run_log_levels
  COMMAND sh -c "set -e; out=\"$2\"; rm -rf \"$out\"; \"$0\" run \"$1\" --log-level none --out \"$out/none\" > /dev/null; test -f \"$out/none/report.json\"; test ! -e \"$out/none/mission.jsonl\"; \"$0\" run \"$1\" --log-level events --out \"$out/events\" > \"$out/events.txt\"; \"$0\" replay \"$out/events/mission.jsonl\" > \"$out/replay.txt\"; cmp \"$out/events.txt\" \"$out/replay.txt\"; grep -q 'execution: succeeded' \"$out/replay.txt\"; grep -q '\"type\":\"node_end\"' \"$out/events/mission.jsonl\"; ! grep -q '\"type\":\"pose\"' \"$out/events/mission.jsonl\"; echo log-levels-ok"
          $<TARGET_FILE:tstsim> ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json
          ${PROJECT_BINARY_DIR}/test-out/log-levels)
set_tests_properties(scenarios_cli_run_log_levels PROPERTIES PASS_REGULAR_EXPRESSION "log-levels-ok")
add_test(NAME scenarios_golden_trace_case_study
  COMMAND ${CMAKE_COMMAND} -DTSTSIM=$<TARGET_FILE:tstsim>
          -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json
          -DOUT=${PROJECT_BINARY_DIR}/test-out/case-study-golden
          -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/data/case-study-trace.log
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_golden_trace.cmake)
# Issue 18: the bad-input corpus (>= 100 broken files, expected exit code and message prefix
# each, nothing left in the output folder), schema/loader agreement over every shipped and
# corpus file, and near-linear loading of a 50 MB places list.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME scenarios_bad_inputs
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/run_bad_inputs.py
            $<TARGET_FILE:tstsim> ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs
            ${PROJECT_BINARY_DIR}/test-out/bad-inputs)
  set_tests_properties(scenarios_bad_inputs PROPERTIES
    PASS_REGULAR_EXPRESSION "bad inputs: [0-9]+ passed, 0 failed" TIMEOUT 1200)
  add_test(NAME scenarios_schema_agreement
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema_agreement.py
            $<TARGET_FILE:tstsim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(scenarios_schema_agreement PROPERTIES
    PASS_REGULAR_EXPRESSION "schema agreement: [0-9]+ passed, 0 failed" TIMEOUT 1200)
  add_test(NAME scenarios_big_places_near_linear
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/big_places.py
            $<TARGET_FILE:tstsim> ${PROJECT_SOURCE_DIR}/scenarios/data/case-study.json
            ${PROJECT_BINARY_DIR}/test-out/big-places)
  set_tests_properties(scenarios_big_places_near_linear PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # Issue 15: `bench allocate --quick` (growth up to 398 nodes) prints every key it promises.
  add_test(NAME scenarios_bench_allocate_quick
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_allocate.py
            $<TARGET_FILE:tstsim>)
  set_tests_properties(scenarios_bench_allocate_quick PROPERTIES
    PASS_REGULAR_EXPRESSION "bench allocate: [0-9]+ keys checked, 4 growth rows, 3 trial rows" TIMEOUT 600)
endif()

add_subdirectory(execution)
add_subdirectory(study)
add_subdirectory(mrta)
