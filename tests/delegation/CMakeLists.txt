tstsim_add_test(delegation_tests
  SOURCES allocator_test.cpp
  LIBS tstsim::delegation tstsim::tst tstsim::vehicles tstsim::des)
