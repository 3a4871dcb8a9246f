# The execution room's unit tests without physics: the repair decisions on hand-built TSTs, and
# the fault-kind table against the schema and the docs.
tstsim_add_test(execution_unit_tests
  SOURCES repair_plan_test.cpp fault_kind_test.cpp
  LIBS tstsim::execution)
