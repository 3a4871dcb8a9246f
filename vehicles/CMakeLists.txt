# vehicles/: platform models and cost estimates (cost side); helicopter physics (flight side).
add_library(tstsim_vehicles STATIC
  # cost side
  platform_model.cpp
  cost_model.cpp
  action_models.cpp
  physics_cost_model.cpp
  table_cost_model.cpp
  # flight side
  physics_world.cpp
  helicopter.cpp
  flight_controller.cpp
)
add_library(tstsim::vehicles ALIAS tstsim_vehicles)
target_include_directories(tstsim_vehicles PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_vehicles
  PUBLIC tstsim::common tstsim::world nlohmann_json::nlohmann_json Eigen3::Eigen PkgConfig::ODE
  PRIVATE tstsim_warnings Threads::Threads
)
