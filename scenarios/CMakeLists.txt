# Scenario loading and the runner (library), the execution room (execution/), the output writers
# (report/), and the `tstsim` command-line program (cli/ and its benchmarks bench/) that wires
# every module.
# Sources listed explicitly.
add_subdirectory(report)
add_library(tstsim_scenarios STATIC
  scenario.cpp
  scenario_check.cpp
  runner.cpp
  optimality.cpp
  verification.cpp
  logistics.cpp
  table_instance.cpp
  fault_kind.cpp
  scenario_rules.cpp
  world_limits.cpp
)
add_library(tstsim::scenarios ALIAS tstsim_scenarios)
target_include_directories(tstsim_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_scenarios
  PUBLIC tstsim::common tstsim::des tstsim::tst tstsim::world tstsim::vehicles_cost
         tstsim::delegation tstsim::verify tstsim::report nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings)
add_subdirectory(execution)
add_subdirectory(study)
add_subdirectory(mrta)

# The command's sources: subcommands in cli/, benchmarks (`tstsim bench ...`) in bench/. The
# benchmarks are sources of the executable, not a library: each is one subcommand registered
# through cli/cli.h, used by nothing else, and links the same modules as the command.
add_executable(tstsim
  cli/main.cpp
  cli/cli_values.cpp
  cli/cmd_allocate.cpp
  cli/cmd_bench.cpp
  cli/cmd_export.cpp
  cli/cmd_generate.cpp
  cli/cmd_import.cpp
  cli/cmd_render.cpp
  cli/cmd_replay.cpp
  cli/cmd_run.cpp
  cli/cmd_study.cpp
  cli/cmd_table1.cpp
  cli/cmd_validate.cpp
  bench/bench_allocate.cpp
  bench/bench_des.cpp
  bench/bench_legs.cpp
  bench/bench_physics.cpp
  bench/bench_render.cpp
  bench/bench_stn.cpp
  bench/bench_quality.cpp
  bench/bench_study.cpp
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
  tstsim::execution
  tstsim::report
  tstsim::carrier
  tstsim::study
  tstsim::mrta
)
