# Distributed allocation of TSTs (paper §5): agents, contract net, node auctions, distributed
# consistency (distributed Bellman-Ford), distributed backjumping. See docs/delegation.md.
add_library(tstsim_delegation STATIC
  protocol.cpp
  payload.cpp
  problem.cpp
  rpc_agent.cpp
  runtime.cpp
  platform_agent.cpp
  allocator_role.cpp
  backjump.cpp
  contractor_role.cpp
  timeline.cpp
  bid_rules.cpp
  network_bid.cpp
  lookahead.cpp
  trial_positions.cpp
  improve.cpp
  constraint_store.cpp
  distributed_check.cpp
  operator_agent.cpp
  allocator.cpp
  guarantee.cpp
  coalition_covers.cpp
  coalition.cpp
)
add_library(tstsim::delegation ALIAS tstsim_delegation)
target_include_directories(tstsim_delegation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_delegation
  PUBLIC tstsim::common tstsim::des tstsim::tst tstsim::vehicles_cost nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings)
