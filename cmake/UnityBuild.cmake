# Unity sources for the libraries and the `tstsim` command (option TSTSIM_UNITY, default ON).
#
# Each library file parses nlohmann/json, Eigen or the project's headers again and, at -O3,
# compiles every inline and template function it uses again (json's above all). CMake's
# UNITY_BUILD #includes a target's files into a few unity sources (TSTSIM_UNITY_BATCH files
# each), so that work is done once per batch. tstsim_apply_unity(), called at the end of the
# top-level CMakeLists.txt before tstsim_apply_pch(), turns it on for every static library and
# the `tstsim` executable under the source tree; the test programs have their own grouping
# (cmake/TestBuild.cmake) and the fuzz targets and corpus replayers stay one file per object.
# A new library gets its unity sources without an edit here. docs/build.md has the measurements.
#
# The files of a batch share one translation unit, so two anonymous-namespace (or `static`)
# helpers of the same name in two files of a target clash ("redefinition of ..."). Such a file
# is compiled alone: list it, relative to the source root, in _tstsim_unity_apart below (or
# rename the helper). A target opts out with the target property TSTSIM_UNITY set to OFF.

option(TSTSIM_UNITY "Compile each library's files as unity sources" ON)
set(TSTSIM_UNITY_BATCH 8 CACHE STRING "Library files per unity source (TSTSIM_UNITY)")

# Files compiled alone, each for the reason given.
set(_tstsim_unity_apart
  # Includes <GL/osmesa.h> (so <GL/gl.h>) before gl_objects.h defines GL_GLEXT_PROTOTYPES:
  # the later files of its batch would see no GL 2+ prototypes.
  render/gl_context.cpp
  # A class of the file holds a type of its anonymous namespace: included from a unity source,
  # GCC reports -Wsubobject-linkage (meant for headers). path_planner.cpp is also the one file
  # that parses OMPL (Boost), the costliest library object: alone it builds beside the others.
  render/renderer.cpp
  world/path_planner.cpp
)

function(tstsim_apply_unity)
  if(NOT TSTSIM_UNITY)
    return()
  endif()
  _tstsim_pch_targets(${PROJECT_SOURCE_DIR} targets)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(NOT (type STREQUAL "STATIC_LIBRARY" OR t STREQUAL "tstsim"))
      continue()
    endif()
    get_target_property(already ${t} UNITY_BUILD)
    get_target_property(enabled ${t} TSTSIM_UNITY)
    if(already OR (NOT enabled STREQUAL "enabled-NOTFOUND" AND NOT enabled))
      continue()
    endif()
    set_target_properties(${t} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH
                                          UNITY_BUILD_BATCH_SIZE ${TSTSIM_UNITY_BATCH})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      # GCC 12's false positive on `"text" + std::string&&` at -O3 (bug 105651, the -Wrestrict
      # of the top-level CMakeLists.txt) shows in the bigger unity sources as -Wstringop-overflow
      # or -Warray-bounds on __builtin_memcpy in <bits/char_traits.h> (a bound above
      # PTRDIFF_MAX): 14 warnings at 12 call sites, none in a build with -DTSTSIM_UNITY=OFF,
      # which keeps both warnings on (docs/build.md).
      target_compile_options(${t} PRIVATE
        "$<$<COMPILE_LANGUAGE:CXX>:-Wno-stringop-overflow;-Wno-array-bounds>")
    endif()
    get_target_property(source_dir ${t} SOURCE_DIR)
    get_target_property(sources ${t} SOURCES)
    set(apart "")
    foreach(s ${sources})
      if(s MATCHES "^\\$<")
        continue()
      endif()
      if(IS_ABSOLUTE ${s})
        set(path ${s})
      else()
        set(path ${source_dir}/${s})
      endif()
      file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${path})
      if(rel IN_LIST _tstsim_unity_apart)
        list(APPEND apart ${path})
      endif()
    endforeach()
    if(apart)
      set_source_files_properties(${apart} TARGET_DIRECTORY ${t}
        PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
  endforeach()
endfunction()
