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
