# The `tstsim` command-line program: wires every module. Sources listed explicitly.
add_executable(tstsim
  main.cpp
  cmd_bench.cpp
  bench_des.cpp
)
target_compile_definitions(tstsim PRIVATE TSTSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(tstsim PRIVATE
  tstsim_warnings tstsim::common tstsim::ext_cli11 nlohmann_json::nlohmann_json
  tstsim::des
)
