# How the GoogleTest programs under tests/ compile (docs/build.md, "Test programs").
#
# A test file spends more than half of its compile in optimization (-ftime-report), yet its own
# code (fixtures, assertions, test-side bookkeeping) is a small part of a test's run time: the
# code under test lives in the libraries, which keep the build type's flags (-O3 in Release).
# So the test programs' own files build at TSTSIM_TEST_OPTIMIZE in the optimized build types,
# and each test program's files are compiled as unity sources (TSTSIM_TEST_UNITY), which parse
# the shared headers (gtest, nlohmann/json, the project's) and load the precompiled header once
# per batch instead of once per file. The Debug build (make sanitize: -O1 -g1) keeps its own
# flags; it gets the unity sources too.

option(TSTSIM_TEST_UNITY "Compile each test program's files as unity sources" ON)
set(TSTSIM_TEST_OPTIMIZE -O1 CACHE STRING
    "Optimization of the test programs' own files in Release and RelWithDebInfo ('' = theirs)")

# Applies the test compile options to `target` (a test program, or the donor of a precompiled
# header that only test programs use: a PCH must be built with the optimization level of the
# files that load it).
function(tstsim_test_compile_options target)
  if(NOT TSTSIM_TEST_OPTIMIZE STREQUAL "")
    target_compile_options(${target} PRIVATE
      "$<$<CONFIG:Release,RelWithDebInfo>:${TSTSIM_TEST_OPTIMIZE}>")
  endif()
endfunction()

# Makes `target` (a test program) build its `sources` as one unity source, and `apart` (files
# that clash with the others: two anonymous-namespace helpers of the same name) as a second one.
function(tstsim_test_unity target sources apart)
  if(NOT TSTSIM_TEST_UNITY)
    return()
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(${sources} PROPERTIES UNITY_GROUP a)
  if(apart)
    set_source_files_properties(${apart} PROPERTIES UNITY_GROUP b)
  endif()
endfunction()
