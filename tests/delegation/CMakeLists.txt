tstsim_add_test(delegation_tests
  SOURCES allocator_test.cpp property_test.cpp distributed_check_test.cpp constraint_store_test.cpp
          quick_trial_test.cpp
  UNITY_APART property_test.cpp
  LIBS tstsim::delegation tstsim::verify tstsim::tst tstsim::vehicles_cost tstsim::des)
tstsim_add_test(guarantee_tests
  SOURCES guarantee_test.cpp
  LIBS tstsim::delegation tstsim::tst tstsim::vehicles_cost tstsim::des)

# The protocol's soundness regressions and its behaviour under lossy, reordering links.
tstsim_add_test(delegation_protocol_tests
  SOURCES soundness_test.cpp protocol_loss_test.cpp
  UNITY_APART protocol_loss_test.cpp
  LIBS tstsim::delegation tstsim::verify tstsim::tst tstsim::vehicles_cost tstsim::des)

# The case study's repairs over lossy links, with its physics-backed cost model.
tstsim_add_test(delegation_case_study_loss_tests
  SOURCES case_study_loss_test.cpp
  LIBS tstsim::scenarios tstsim::delegation)

# A physics sample of the same (issue 18's failing runs): tstsim run on case-study-faults.json
# with heavier message loss ends on its own, without an invariant failure.
foreach(run "FACTOR=0.5;SEED=2" "FACTOR=0.7;SEED=3" "NETLOSS=0.5;SEED=5" "FACTOR=0.9;SEED=1"
            "NETLOSS=1.0;SEED=1;EXPECT=unreachable: P1 P2")
  string(REPLACE ";" "_" name "${run}")
  string(REGEX REPLACE "_EXPECT.*" "" name "${name}")
  string(REPLACE "=" "" name "${name}")
  set(defs "")
  foreach(d ${run})
    list(APPEND defs -D${d})
  endforeach()
  add_test(NAME delegation_faults_under_loss_${name}
    COMMAND ${CMAKE_COMMAND} -DTSTSIM=$<TARGET_FILE:tstsim>
            -DSOURCE=${PROJECT_SOURCE_DIR}/scenarios/data/case-study-faults.json
            -DOUT=${PROJECT_BINARY_DIR}/test-out/faults-under-loss-${name} ${defs}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_faults_under_loss.cmake)
endforeach()

# Bid rules, --improve and the lower bound against the brute-force optimum.
tstsim_add_test(delegation_optimality_tests
  SOURCES optimality_test.cpp network_bid_test.cpp ordered_bid_test.cpp
  LIBS tstsim::delegation tstsim::verify tstsim::tst tstsim::vehicles_cost tstsim::des)

# Look-ahead bids for sub-TSTs against the node-by-node auction and the brute force.
tstsim_add_test(delegation_lookahead_tests
  SOURCES lookahead_test.cpp
  LIBS tstsim::delegation tstsim::verify tstsim::tst tstsim::vehicles_cost tstsim::des)

# Coalition nodes: the covers, hand-built instances and the property test against brute force.
tstsim_add_test(delegation_coalition_tests
  SOURCES coalition_test.cpp
  LIBS tstsim::delegation tstsim::verify tstsim::mrta tstsim::tst tstsim::vehicles_cost
       tstsim::des)
# Backjumping with coalition nodes: hand-built culprits, against the brute force.
tstsim_add_test(delegation_coalition_search_tests
  SOURCES coalition_search_test.cpp
  LIBS tstsim::delegation tstsim::verify tstsim::tst tstsim::vehicles_cost tstsim::des)
