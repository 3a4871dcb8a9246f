# The header-only helpers of common/: located JSON field reading (json_fields.h).
tstsim_add_test(common_tests SOURCES json_fields_test.cpp LIBS tstsim::common)
