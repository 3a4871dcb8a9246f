tstsim_add_test(vehicles_tests
  SOURCES
    flight_controller_test.cpp
    helicopter_test.cpp
  LIBS tstsim::vehicles
)
