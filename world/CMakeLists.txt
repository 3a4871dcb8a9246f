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
  # OctoMap is public (Terrain::octree() hands out the tree); OMPL stays inside world/.
  PUBLIC tstsim::common tstsim::ext_octomap nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings tstsim::ext_ompl PNG::PNG Threads::Threads
)

# Regenerates scenarios/data/case-study-terrain.png and case-study-places.json.
add_executable(tstsim_generate_case_study generate_case_study.cpp)
target_link_libraries(tstsim_generate_case_study PRIVATE tstsim_warnings tstsim::world)
# `cmake --build BUILD --target regenerate_case_study` rewrites the stored data files.
add_custom_target(regenerate_case_study
  COMMAND tstsim_generate_case_study ${PROJECT_SOURCE_DIR}/scenarios/data
  COMMENT "Regenerating scenarios/data/case-study-terrain.png and case-study-places.json")
