# Fuzz targets of the input parsers: the scenario loader, the TST reader, the time/duration text
# parser, the mission-log readers, the protocol message decoder and the heightmap decoder
# (tests/fuzz/README.md). Each target's seed corpus is tests/fuzz/corpus/<target>/.
set(TSTSIM_FUZZ_TARGETS scenario tst duration mission_log wire heightmap)
set(TSTSIM_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

if(TSTSIM_FUZZ)
  # libFuzzer binaries (-DTSTSIM_FUZZ=ON, clang): each compiles only what it fuzzes, so the fuzz
  # build stays small (`make fuzz` builds these targets alone).
  set(_src ${PROJECT_SOURCE_DIR})
  # The scenario loader reads the bid rule and improve budget (delegation) and the log level
  # (report): those libraries, not the whole scenarios library (no physics in the fuzz build).
  set(fuzz_scenario_sources ${_src}/scenarios/scenario.cpp ${_src}/scenarios/scenario_rules.cpp
      ${_src}/scenarios/world_limits.cpp ${_src}/scenarios/fault_kind.cpp)
  set(fuzz_scenario_libs tstsim::tst tstsim::world tstsim::vehicles_cost tstsim::des
      tstsim::delegation tstsim::report)
  set(fuzz_tst_libs tstsim::tst)
  set(fuzz_duration_libs tstsim::tst)
  set(fuzz_mission_log_sources ${_src}/render/mission_log.cpp
      ${_src}/scenarios/report/mission_text.cpp)
  set(fuzz_mission_log_libs tstsim::common Eigen3::Eigen)
  set(fuzz_wire_sources ${_src}/delegation/protocol.cpp)
  set(fuzz_wire_libs tstsim::common)
  set(fuzz_heightmap_sources ${_src}/world/heightmap.cpp)
  set(fuzz_heightmap_libs tstsim::common PNG::PNG)
  foreach(t ${TSTSIM_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_${t}.cpp ${fuzz_${t}_sources})
    target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(fuzz_${t} PRIVATE tstsim_warnings nlohmann_json::nlohmann_json
                          ${fuzz_${t}_libs})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_custom_target(fuzz_targets)
  foreach(t ${TSTSIM_FUZZ_TARGETS})
    add_dependencies(fuzz_targets fuzz_${t})
  endforeach()
else()
  # Ordinary builds: the same targets as corpus replayers (replay_main.cpp) linked with the
  # project's libraries; every corpus input, crash regressions included, runs in CTest (and so
  # under ASan + UBSan in `make sanitize`).
  set(fuzz_scenario_libs tstsim::scenarios)
  set(fuzz_tst_libs tstsim::tst)
  set(fuzz_duration_libs tstsim::tst)
  set(fuzz_mission_log_libs tstsim::render tstsim::report)
  set(fuzz_wire_libs tstsim::delegation)
  set(fuzz_heightmap_libs tstsim::world)
  foreach(t ${TSTSIM_FUZZ_TARGETS})
    add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_include_directories(fuzz_replay_${t} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(fuzz_replay_${t} PRIVATE tstsim_warnings nlohmann_json::nlohmann_json
                          ${fuzz_${t}_libs})
    add_test(NAME fuzz_corpus_${t} COMMAND fuzz_replay_${t} ${TSTSIM_FUZZ_CORPUS}/${t})
  endforeach()
endif()
