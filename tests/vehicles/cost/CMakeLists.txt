# Tests of vehicles/cost/: platform models, action models, the planned-path and table cost models
# (the table model's estimates by request index: table_platform_costs_test.cpp).
tstsim_add_test(vehicles_cost_tests
  SOURCES
    platform_model_test.cpp
    action_models_test.cpp
    planned_path_cost_model_test.cpp
    table_cost_model_test.cpp
    table_platform_costs_test.cpp
  UNITY_APART table_cost_model_test.cpp
  LIBS tstsim::vehicles_cost tstsim::tst
)
