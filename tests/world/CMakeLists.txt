tstsim_add_test(world_tests
  SOURCES
    heightmap_test.cpp
    terrain_test.cpp
    places_test.cpp
    path_planner_test.cpp
    leg_cache_test.cpp
    case_study_test.cpp
  LIBS tstsim::world tstsim::ext_octomap
)

# The stored case-study data regenerate from code: run the generator, compare the places file
# byte for byte (the heightmap is compared height by height in case_study_test.cpp, since PNG
# bytes depend on the zlib version).
add_test(NAME world_case_study_regenerates
  COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:tstsim_generate_case_study>
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/case-study -DREF=${PROJECT_SOURCE_DIR}/scenarios/data
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_case_study.cmake)
