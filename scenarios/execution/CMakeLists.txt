# The execution room (library tstsim::execution): flying an allocated mission in the physics-backed
# DES (execute.h), its result (result.h), the pure repair decisions (repair_plan.h) and the whole
# `tstsim run` (mission.h). Uses the scenario format, the runner and the verifier bridge of
# scenarios/; nothing in scenarios/ uses it (the command and the tests do).
add_library(tstsim_execution STATIC
  coalition.cpp
  dispatch.cpp
  executor.cpp
  faults.cpp
  flight.cpp
  knowledge.cpp
  mission.cpp
  monitor.cpp
  repair.cpp
  repair_plan.cpp
  result.cpp
)
add_library(tstsim::execution ALIAS tstsim_execution)
target_include_directories(tstsim_execution PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_execution
  PUBLIC tstsim::scenarios tstsim::common tstsim::des tstsim::tst tstsim::delegation
         tstsim::verify tstsim::carrier tstsim::report tstsim::vehicles_cost
         tstsim::vehicles_flight tstsim::world nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings)
