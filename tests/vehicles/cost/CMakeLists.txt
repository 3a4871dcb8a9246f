# Tests of vehicles/cost/: platform models, action models, the planned-path and table cost models.
tstsim_add_test(vehicles_cost_tests
  SOURCES
    platform_model_test.cpp
    action_models_test.cpp
    planned_path_cost_model_test.cpp
    table_cost_model_test.cpp
  UNITY_APART table_cost_model_test.cpp
  LIBS tstsim::vehicles_cost tstsim::tst
)
