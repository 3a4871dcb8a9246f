tstsim_add_test(carrier_tests
  SOURCES
    custody_test.cpp
    carrier_test.cpp
  LIBS tstsim::carrier
)
