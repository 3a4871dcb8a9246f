tstsim_add_test(vehicles_tests
  SOURCES
    # cost side
    platform_model_test.cpp
    action_models_test.cpp
    physics_cost_model_test.cpp
    table_cost_model_test.cpp
    # flight side
    flight_controller_test.cpp
    helicopter_test.cpp
  LIBS tstsim::vehicles
)
