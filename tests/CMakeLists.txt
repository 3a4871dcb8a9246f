# GoogleTest suites mirroring the modules: tests/<module>/.
# tstsim_add_test(NAME SOURCES a.cpp b.cpp LIBS tstsim::x ...) builds one gtest binary per module,
# its files at the test optimization level and as one unity source (cmake/TestBuild.cmake);
# UNITY_APART a.cpp ... (also in SOURCES) go into a second unity source: files whose
# anonymous-namespace helpers clash with those of the others. Each test is its own CTest (its own
# process) except the suites listed in ONE_PROCESS Suite ...: each is one CTest `Suite` running
# all of its tests in one process, for suites whose tests share an expensive static fixture
# (built once per process: under ASan the MissionMcap fixture takes over a minute).
function(tstsim_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;UNITY_APART;ONE_PROCESS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  tstsim_test_compile_options(${name})
  tstsim_test_unity(${name} "${T_SOURCES}" "${T_UNITY_APART}")
  target_link_libraries(${name} PRIVATE tstsim_warnings GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    TSTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TSTSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(filter "")
  foreach(suite ${T_ONE_PROCESS})
    add_test(NAME ${suite} COMMAND ${name} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES TIMEOUT 600 FAIL_REGULAR_EXPRESSION "Running 0 tests")
    string(APPEND filter ":${suite}.*")
  endforeach()
  if(filter)
    string(SUBSTRING "${filter}" 1 -1 filter)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 TEST_FILTER "-${filter}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

# The TSTSIM_TEST_SCALE knob of the heavy property tests (tests/test_scale.h).
tstsim_add_test(test_scale_tests SOURCES test_scale_test.cpp LIBS tstsim::common)

add_subdirectory(fuzz)
foreach(module common des tst world vehicles carrier delegation delegation/verify render scenarios)
  add_subdirectory(${module})
endforeach()
add_subdirectory(architecture)
