#pragma once
// Execution of an allocated TST in the discrete-event simulation (paper §2.1: the executed TST is
// the mission history). One agent per platform dispatches its primitive nodes in timeline order:
// it repositions to the node's start place as soon as its previous action is done, then starts
// the node once (a) the scheduled start has come, (b) every structural and tree-constraint
// predecessor is known to be done (agents tell each other over des::Network "execution"
// messages, re-sent until acknowledged, so radio faults delay dispatch), and (c) it is there.
// An action ends when the physical task is done (arrived, box placed, carrier set down).
//
// Physics: one vehicles::PhysicsWorld stepped at the scenario's fixed step (2 ms) between DES
// events (the executor's loop advances the world up to the next DES event, stopping early when
// a helicopter reports an arrival or a failure). Helicopters fly the legs the physics cost model
// planned (same leg cache, same endpoints) with the speed profile the model assumed
// (vehicles::flight_speeds of the payload). Cargo operations are done from the hover point with
// a winch (CargoParams::max_hook_height_m raised accordingly) after the hover time the model
// charges (box_pickup_s, box_drop_s, carrier_attach_s, carrier_detach_s). Box custody lives in
// carrier::CargoSystem's ledger.
//
// Monitoring: every node's actual start and end against the schedule; a node running past its
// planned end by more than the tolerance, or a mission past its deadline, raises an execution
// error (noted in the record and the log; the node goes on). A failed action or a crashed
// platform fails the node and triggers a repair: the nodes not done are re-allocated among the
// live platforms with delegation::reallocate from the world as it now is; nodes that cannot be
// done any more (box lost with a crashed platform, no live platform with the capability, after
// such a node in a sequence) are aborted with the reason.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "carrier/custody.h"
#include "delegation/allocator.h"
#include "des/network.h"
#include "des/simulator.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/scenario.h"
#include "tst/execution_record.h"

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

/// One executed node, planned against actual (ns since the execution start).
struct NodeOutcome {
  tst::NodeId node = tst::kNoNode;
  std::string name, action, platform;
  tst::NodeStatus status = tst::NodeStatus::kPending;
  std::optional<std::int64_t> planned_ts_ns, planned_te_ns, actual_ts_ns, actual_te_ns;
  std::string reason;  ///< Why it failed or was aborted.
};

/// One flown leg: the cost model's prediction against the physics (for cost-model validation).
struct LegRecord {
  std::string platform, node, action;  ///< action type of the node it served ("" = travel)
  std::string load;                    ///< "empty", "box", "carrier"
  double predicted_s = 0.0;            ///< Cost model's flight time (take-off + path + settle).
  double predicted_motion_s = 0.0;     ///< The same without the settling hover (hover_settle_s).
  double flown_s = 0.0;                ///< From command to arrival in the physics (the flight).
  double settled_s = 0.0;              ///< Until the settling hover the model charges is over.
  double path_length_m = 0.0;
  double min_clearance_m = 1e9;  ///< Lowest skid height above the terrain while on the leg.
};

/// Per action type: actual against predicted duration of the whole action (ts..te); types
/// "leg:empty", "leg:box", "leg:carrier": flown against predicted flight (motion) time.
struct ActionTypeError {
  std::string action;
  int count = 0;
  double mean_error_pct = 0.0;  ///< mean of (actual - predicted) / predicted
  double max_abs_error_pct = 0.0;
};

/// A fault as it was injected (the `fault` line of the mission log).
struct InjectedFault {
  std::int64_t t_ns = 0;  ///< since the execution start
  std::string kind, target, text;
};

/// What one repair did (the `repair` line of the mission log).
struct RepairOutcome {
  std::int64_t t_ns = 0;  ///< since the execution start
  std::string failed_node;
  std::string status;  ///< allocated, no-allocation, ... (delegation status)
  std::vector<std::pair<std::string, std::string>> reallocated;  ///< (node, platform)
  std::vector<std::pair<std::string, std::string>> impossible;   ///< (node, reason)
  std::vector<std::string> lost_boxes;
  std::string text;
  /// The independent verifier's verdict on the repair's allocation (nullopt: no allocation to
  /// check, or verification off); `verification` names what failed.
  std::optional<bool> verified;
  std::string verification;
  /// Why the repair found no allocation (verify::to_json of the explanation), else null.
  nlohmann::json reason;
  /// The approach used (`execution.repair`), and whether in-place found nothing and the
  /// repair fell back to from-scratch.
  RepairMode mode = RepairMode::kFromScratch;
  bool fell_back = false;
  /// Makespan (s, mission time) of the repair's allocation, of the other approach on the same
  /// problem (computed aside on a loss-free network, never flown), and the optimum of the
  /// remaining problem (independent brute force, when at most `ExecutionOptions::
  /// regret_max_nodes` nodes are left and it finishes within its budget); regret = makespan -
  /// optimum. nullopt: not allocated / not computed.
  std::optional<double> makespan_s, other_makespan_s, optimum_s, regret_s;
};

/// What an execution did.
struct ExecutionResult {
  bool completed = false;        ///< every node reached a terminal status
  bool all_succeeded = false;    ///< and all of them succeeded
  std::int64_t start_ns = 0;     ///< DES time the execution started (mission time 0)
  std::int64_t makespan_ns = 0;  ///< last primitive node end, since the execution start
  std::int64_t planned_makespan_ns = 0;
  std::optional<std::int64_t> deadline_ns;
  /// Why the execution stopped before every node reached a terminal status ("" when it did not
  /// stop early): the simulation cap (ExecutionOptions::max_duration_ns) was reached.
  std::string stop_reason;
  /// The primitive nodes left undone when it stopped: "NAME (pending|running)", pre-order.
  std::vector<std::string> undone;
  std::vector<NodeOutcome> nodes;  ///< primitive nodes, TST pre-order
  std::vector<std::string> boxes_delivered, boxes_lost;
  std::map<std::string, std::string> box_final;  ///< box -> final custody ("place:S1", "lost")
  std::vector<InjectedFault> faults;
  std::vector<RepairOutcome> repairs;
  std::vector<std::string> execution_errors;  ///< monitor messages
  std::vector<LegRecord> legs;
  std::vector<ActionTypeError> action_errors;
  tst::ExecutionRecord record;
  /// Physics steps at which the custody invariant was verified (every step when enabled: a full
  /// ledger check whenever the ledger changed, the previous check's verdict otherwise).
  std::uint64_t custody_checks = 0;
  std::string custody_violation;  ///< first violation seen ("" = none)
  /// First repair allocation the independent verifier rejected, and why ("" = none).
  std::string verification_failure;
  std::int64_t physics_steps = 0;
  double physics_sim_s = 0.0;
  double physics_wall_s = 0.0;  ///< not deterministic: never in mission.jsonl
  std::uint64_t execution_messages = 0;

  /// Whether the mission met its deadline: only a mission whose every node succeeded can, by
  /// a makespan within the deadline. nullopt without a deadline; `why` says why not.
  [[nodiscard]] std::optional<bool> met_deadline(std::string* why = nullptr) const;

  /// report.json's `execution` section. `with_performance` adds the wall-clock figures
  /// (physics real-time factor) that vary between runs (left out of mission.jsonl).
  [[nodiscard]] nlohmann::ordered_json to_json(bool with_performance) const;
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

/// A whole `tstsim run`: allocation (with the operator scripts) and execution on one simulator,
/// the mission log in memory, and the outputs.
struct RunOutput {
  delegation::AllocationResult allocation;
  ExecutionResult execution;
  std::string mission_log;               ///< mission.jsonl text (empty at LogLevel::kNone)
  LogLevel log_level = LogLevel::kFull;  ///< the level the run kept
  nlohmann::json report;                 ///< report.json (allocation report + `execution`)
  std::string printed;  ///< what `tstsim run` prints (and `tstsim replay` reprints)
};

struct RunOptions {
  std::optional<std::uint64_t> seed;
  bool check_custody_every_step = true;          ///< see ExecutionOptions
  std::optional<std::vector<FaultSpec>> faults;  ///< default: the scenario's
  std::function<void(const carrier::CustodyLedger&, std::int64_t t_ns)> on_step;
  /// Where the heightmap path in the log's header is made relative to ("" = absolute path).
  std::string log_dir;
  bool verify = true;                ///< see ExecutionOptions
  std::optional<RepairMode> repair;  ///< see ExecutionOptions
  ReallocateFn reallocate;           ///< see ExecutionOptions
  /// How much of the mission log to keep (default: the scenario's `execution.log_level`).
  /// kEvents drops the pose samples; kNone leaves RunOutput::mission_log empty.
  std::optional<LogLevel> log_level;
};

/// Allocate and execute scenario `s`. Throws InputError on bad input; a failed allocation is
/// reported (execution skipped), not thrown.
[[nodiscard]] RunOutput run_mission(const Scenario& s, const RunOptions& options);

// mission_text (what `tstsim run` prints and `tstsim replay` reprints):
// scenarios/report/mission_text.h.

}  // namespace tstsim::scenarios
