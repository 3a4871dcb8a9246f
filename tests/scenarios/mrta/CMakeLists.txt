tstsim_add_test(mrta_tests
  SOURCES mrta_instance_test.cpp mrta_scenario_test.cpp
  LIBS tstsim::mrta tstsim::scenarios tstsim::des)

# The command line: generate and import round trip, bad files (one InputError line, exit 2),
# and a reduced `bench quality` whose JSON keys and gaps (never below the optimum) are checked.
add_test(NAME mrta_cli_generate_import_round_trip
  COMMAND sh -c "mkdir -p \"$1\" && \"$0\" generate mrta --tasks 5 --robots 3 --skills 2 --multi-skill 0.5 --precedence 2 --seed 7 --as instance --out \"$1/inst.json\" && \"$0\" import mrta \"$1/inst.json\" --out \"$1/scen.json\" && \"$0\" validate \"$1/scen.json\""
          $<TARGET_FILE:tstsim> ${PROJECT_BINARY_DIR}/test-out/mrta)
set_tests_properties(mrta_cli_generate_import_round_trip PROPERTIES
  PASS_REGULAR_EXPRESSION "TST consistent \\(temporal network alone\\); every node priceable")
add_test(NAME mrta_cli_import_solution_gap
  COMMAND tstsim import mrta ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny.json
          --solution ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny-solution.json
          --out ${PROJECT_BINARY_DIR}/test-out/mrta/tiny.json)
set_tests_properties(mrta_cli_import_solution_gap PROPERTIES
  PASS_REGULAR_EXPRESSION "mapping: exact.*allocation \\(auction\\): makespan 33\\.0 s; benchmark makespan 33\\.0 s; gap \\+0\\.00%")
# Multi-skill tasks: coalition nodes by default (exact, no restriction printed), the split with
# --split (the restriction named: R1 holds both skills of task 2).
add_test(NAME mrta_cli_import_coalition_default
  COMMAND tstsim import mrta ${CMAKE_CURRENT_SOURCE_DIR}/data/two-skill-robot.json
          --out ${PROJECT_BINARY_DIR}/test-out/mrta/two-skill-robot.json)
set_tests_properties(mrta_cli_import_coalition_default PROPERTIES
  PASS_REGULAR_EXPRESSION "mapping: exact \\(multi-skill tasks are coalition nodes\\)"
  FAIL_REGULAR_EXPRESSION "restriction")
add_test(NAME mrta_cli_import_split_restriction
  COMMAND tstsim import mrta ${CMAKE_CURRENT_SOURCE_DIR}/data/two-skill-robot.json --split
          --out ${PROJECT_BINARY_DIR}/test-out/mrta/two-skill-robot-split.json)
set_tests_properties(mrta_cli_import_split_restriction PROPERTIES
  PASS_REGULAR_EXPRESSION "restriction: task 2 needs skills 0, 1; robot R1 holds 0, 1")
add_test(NAME mrta_cli_generate_bad_robot_skills
  COMMAND sh -c "\"$0\" generate mrta --tasks 3 --robots 2 --skills 5 --robot-skills 2 2>&1; [ $? -eq 2 ]"
          $<TARGET_FILE:tstsim>)
set_tests_properties(mrta_cli_generate_bad_robot_skills PROPERTIES
  PASS_REGULAR_EXPRESSION "error: --robot-skills: every skill needs a robot: N x MAX must be at least S, got 2 x 2 < 5")
foreach(bad IN ITEMS missing-q q-not-01 r-short te-negative tt-ragged prec-cycle prec-range
                     prec-end-first task-no-skill)
  add_test(NAME mrta_cli_import_bad_${bad}
    COMMAND sh -c "err=$(\"$0\" import mrta \"$1\" 2>&1 >/dev/null); rc=$?; echo \"$err\"; [ $rc -eq 2 ] && [ $(echo \"$err\" | wc -l) -eq 1 ]"
            $<TARGET_FILE:tstsim> ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-${bad}.json)
endforeach()
set_tests_properties(mrta_cli_import_bad_missing-q PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-missing-q.json#: missing key \"Q\"")
set_tests_properties(mrta_cli_import_bad_q-not-01 PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-q-not-01.json#/Q/1/0: expected 0 or 1, got 2")
set_tests_properties(mrta_cli_import_bad_r-short PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-r-short.json#/R/2: expected 2 entries")
set_tests_properties(mrta_cli_import_bad_te-negative PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-te-negative.json#/T_e/1: expected a time in \\[0, 1e9\\] s, got -3")
set_tests_properties(mrta_cli_import_bad_tt-ragged PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-tt-ragged.json#/T_t/3: expected 4 entries")
set_tests_properties(mrta_cli_import_bad_prec-cycle PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-prec-cycle.json#/precedence_constraints: the precedence pairs form a cycle")
set_tests_properties(mrta_cli_import_bad_prec-range PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-prec-range.json#/precedence_constraints/0: expected task indices in \\[0, 3\\]")
set_tests_properties(mrta_cli_import_bad_prec-end-first PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-prec-end-first.json#/precedence_constraints/0: the end depot cannot precede")
set_tests_properties(mrta_cli_import_bad_task-no-skill PROPERTIES
  PASS_REGULAR_EXPRESSION "error: [^\n]*bad-task-no-skill.json#/R/2: expected a task that needs at least one skill")
add_test(NAME mrta_cli_generate_bad_precedence
  COMMAND sh -c "\"$0\" generate mrta --tasks 3 --robots 1 --skills 1 --precedence 4 2>&1; [ $? -eq 2 ]"
          $<TARGET_FILE:tstsim>)
set_tests_properties(mrta_cli_generate_bad_precedence PROPERTIES
  PASS_REGULAR_EXPRESSION "error: --precedence: expected a number of precedence pairs \\(at most M \\(M - 1\\) / 2\\) in \\[0, 3\\], got 4")

find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME mrta_bench_quality_reduced
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_quality.py
            $<TARGET_FILE:tstsim>)
  set_tests_properties(mrta_bench_quality_reduced PROPERTIES
    PASS_REGULAR_EXPRESSION "bench quality: [0-9]+ keys checked, every gap >= 0" TIMEOUT 600)
endif()
