# The MRTA benchmark room: the instance model, the benchmark JSON reader, the random instance
# generator and the mapping onto a tstsim scenario (docs/mrta.md).
add_library(tstsim_mrta STATIC
  mrta_instance.cpp
  mrta_scenario.cpp
)
add_library(tstsim::mrta ALIAS tstsim_mrta)
target_include_directories(tstsim_mrta PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_mrta
  PUBLIC tstsim::common tstsim::tst nlohmann_json::nlohmann_json
  PRIVATE tstsim::des tstsim_warnings)
