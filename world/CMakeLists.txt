# world/: terrain (OctoMap), places, line of sight, OMPL flight paths, leg-cost cache.
add_library(tstsim_world STATIC
  geometry.cpp
  heightmap.cpp
  terrain.cpp
  places.cpp
  path_planner.cpp
  terrain_generator.cpp
  case_study.cpp
  leg_cache.cpp
)
add_library(tstsim::world ALIAS tstsim_world)
target_include_directories(tstsim_world PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_world
  PUBLIC tstsim::common nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings tstsim::ext_octomap tstsim::ext_ompl PNG::PNG Threads::Threads
)

# Regenerates scenarios/data/case-study-terrain.png and case-study-places.json.
add_executable(tstsim_generate_case_study generate_case_study.cpp)
target_link_libraries(tstsim_generate_case_study PRIVATE tstsim_warnings tstsim::world)
