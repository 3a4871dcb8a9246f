# Scenario loading, the runner and the output writers (library), and the `tstsim` command-line
# program that wires every module. Sources listed explicitly.
add_library(tstsim_scenarios STATIC
  scenario.cpp
  scenario_check.cpp
  runner.cpp
  verification.cpp
  gantt.cpp
  logistics.cpp
  table_instance.cpp
  execution.cpp
  mission_log.cpp
  mission_run.cpp
  mission_text.cpp
  output_files.cpp
  scenario_rules.cpp
  world_limits.cpp
)
add_library(tstsim::scenarios ALIAS tstsim_scenarios)
target_include_directories(tstsim_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_scenarios
  PUBLIC tstsim::common tstsim::des tstsim::tst tstsim::world tstsim::vehicles_cost
         tstsim::vehicles_flight tstsim::delegation tstsim::verify tstsim::carrier nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings)
add_subdirectory(study)
add_subdirectory(mrta)

add_executable(tstsim
  main.cpp
  cli_values.cpp
  cmd_bench.cpp
  bench_des.cpp
  bench_legs.cpp
  cmd_render.cpp
  bench_render.cpp
  cmd_validate.cpp
  bench_stn.cpp
  cmd_allocate.cpp
  cmd_generate.cpp
  cmd_import.cpp
  bench_quality.cpp
  cmd_table1.cpp
  bench_allocate.cpp
  bench_physics.cpp
  cmd_run.cpp
  cmd_replay.cpp
  cmd_export.cpp
  cmd_study.cpp
  bench_study.cpp
)
target_compile_definitions(tstsim PRIVATE TSTSIM_VERSION="${PROJECT_VERSION}"
  TSTSIM_DATA_DIR="${PROJECT_SOURCE_DIR}/scenarios/data"
  TSTSIM_STUDIES_DIR="${PROJECT_SOURCE_DIR}/scenarios/studies")
target_link_libraries(tstsim PRIVATE
  tstsim_warnings tstsim::common tstsim::ext_cli11 nlohmann_json::nlohmann_json
  tstsim::des
  tstsim::world tstsim::vehicles_cost tstsim::vehicles_flight
  tstsim::render
  tstsim::render_mcap
  tstsim::tst
  tstsim::scenarios
  tstsim::carrier
  tstsim::study
  tstsim::mrta
)
