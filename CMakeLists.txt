cmake_minimum_required(VERSION 3.22)
project(tstsim VERSION 0.1.0 LANGUAGES C CXX)

# Allocation and simulation of Task Specification Tree missions for teams of UAVs.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(TSTSIM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TSTSIM_FUZZ "Build the libFuzzer targets (clang; ASan + UBSan; tests/fuzz/)" OFF)
option(TSTSIM_BUILD_TESTS "Build the GoogleTest suites" ON)

include(cmake/Sanitizers.cmake)
include(cmake/Linker.cmake)
include(cmake/Dependencies.cmake)
include(cmake/PrecompiledHeaders.cmake)
include(cmake/UnityBuild.cmake)
include(cmake/TestBuild.cmake)

# Warnings for project code only (third-party headers are included as SYSTEM).
add_library(tstsim_warnings INTERFACE)
target_compile_options(tstsim_warnings INTERFACE -Wall -Wextra)
# GCC 12 at -O3 reports a false -Wrestrict inside libstdc++ for `"text" + std::string&&`
# (GCC bug 105651, fixed in GCC 13): 16 warnings pointing into <bits/char_traits.h>.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(tstsim_warnings INTERFACE -Wno-restrict)
endif()

# Modules, in dependency order (see ARCHITECTURE.md). A missing or broken module fails the build.
foreach(module common des tst world vehicles carrier delegation delegation/verify render scenarios)
  add_subdirectory(${module})
endforeach()

if(TSTSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Unity sources for every library and the command (cmake/UnityBuild.cmake), then precompiled
# nlohmann/json, gtest and CLI11 for the files of every target above that include them
# (cmake/PrecompiledHeaders.cmake; it reads the unity settings).
tstsim_apply_unity()
tstsim_apply_pch()
