#pragma once
// Execution of an allocated TST in the discrete-event simulation (paper §2.1: the executed TST is
// the mission history). One agent per platform dispatches its primitive nodes in timeline order
// (dispatch.cpp): it repositions to the node's start place as soon as its previous action is
// done, then starts the node once (a) the scheduled start has come, (b) every structural and
// tree-constraint predecessor is known to be done (agents tell each other over des::Network
// "execution" messages, re-sent until acknowledged, so radio faults delay dispatch:
// knowledge.cpp), and (c) it is there. An action ends when the physical task is done (arrived,
// box placed, carrier set down).
//
// Physics (flight.cpp): one vehicles::PhysicsWorld stepped at the scenario's fixed step (2 ms)
// between DES events (the executor's loop advances the world up to the next DES event, stopping
// early when a helicopter reports an arrival or a failure). Helicopters fly the legs the physics
// cost model planned (same leg cache, same endpoints) with the speed profile the model assumed
// (vehicles::flight_speeds of the payload). Cargo operations are done from the hover point with
// a winch (CargoParams::max_hook_height_m raised accordingly) after the hover time the model
// charges (box_pickup_s, box_drop_s, carrier_attach_s, carrier_detach_s). Box custody lives in
// carrier::CargoSystem's ledger.
//
// Monitoring (monitor.cpp): every node's actual start and end against the schedule; a node
// running past its planned end by more than the tolerance, or a mission past its deadline,
// raises an execution error (noted in the record and the log; the node goes on). A failed
// action or a crashed platform fails the node and triggers a repair (repair.cpp): the nodes not
// done are re-allocated among the live platforms with delegation::reallocate from the world as
// it now is; nodes that cannot be done any more (box lost with a crashed platform, no live
// platform with the capability, after such a node in a sequence) are aborted with the reason
// (repair_plan.h: pure functions).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "carrier/custody.h"
#include "delegation/allocator.h"
#include "des/network.h"
#include "des/simulator.h"
#include "scenarios/execution/result.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/scenario.h"

namespace tstsim::scenarios {

/// The re-allocation used by repairs (defaults to delegation::reallocate).
using ReallocateFn = std::function<delegation::AllocationResult(
    des::Simulator& sim, des::Network& net, const tst::Tst& tst,
    const std::map<tst::NodeId, delegation::FixedNode>& fixed, des::Time now,
    const std::vector<delegation::TeamMember>& team,
    const std::vector<delegation::OperatorSpec>& operators, const vehicles::CostModel& cost,
    const delegation::AllocationConfig& config)>;

/// Settings of one execution.
struct ExecutionOptions {
  std::uint64_t seed = 1;
  /// Allocation settings reused by repairs (strategy, link, seed, mission operator).
  delegation::AllocationConfig config;
  /// Faults to inject (default: the scenario's).
  std::optional<std::vector<FaultSpec>> faults;
  /// Check the custody ledger's full invariant after every physics step (every box at a place,
  /// in a slot, on a platform or lost; never nowhere, never twice). Cheap: on by default.
  bool check_custody_every_step = true;
  /// Stop the mission after this much simulated time from the execution start (ns).
  std::int64_t max_duration_ns = 4LL * 3600 * 1'000'000'000;
  /// A node running this long past its planned end raises an execution error (ns), plus 10%
  /// of its planned duration.
  std::int64_t late_tolerance_ns = 60'000'000'000;
  /// Repairs allowed before the remaining nodes are abandoned.
  int max_repairs = 8;
  /// Re-allocation used by repairs; empty = delegation::reallocate.
  ReallocateFn reallocate;
  /// Check every repair's allocation with the independent verifier (delegation/verify/) and
  /// explain a repair that finds none.
  bool verify = true;
  /// The repair approach (default: the scenario's `execution.repair`).
  std::optional<RepairMode> repair;
  /// Repairs with at most this many nodes left to allocate also get the remaining problem's
  /// optimum (brute force) and the regret; 0 turns it off.
  int regret_max_nodes = 12;
  /// Bound on the brute force's appends for that optimum (none recorded when reached).
  std::uint64_t regret_max_steps = 2'000'000;
  /// Also compute the makespan the other repair approach would have given.
  bool repair_counterfactual = true;
  /// Network trace hook (mission log of messages), re-installed after every re-allocation.
  des::TraceFn trace;
  /// Called after every physics step (tests): the cargo ledger and the step's end time.
  std::function<void(const carrier::CustodyLedger&, std::int64_t t_ns)> on_step;
};

/// Executes `allocation` (approved, status kAllocated) of scenario `s` on a caller's simulator
/// and network (the allocation's agents' endpoints may already exist; execution endpoints are
/// named "exec:<platform>"), logging to `log` (may be null). The scenario must use the physics
/// cost model (InputError otherwise). Starts at sim.now().
[[nodiscard]] ExecutionResult execute_mission(const Scenario& s,
                                              const delegation::AllocationResult& allocation,
                                              des::Simulator& sim, des::Network& net,
                                              MissionLogWriter* log,
                                              const ExecutionOptions& options);

}  // namespace tstsim::scenarios
