#pragma once
// What an execution did (scenarios/execution/): the executed nodes planned against actual, the
// flown legs against the cost model, the faults injected, the repairs, box custody, and the
// report.json section (`ExecutionResult::to_json`). Written by the executor
// (executor.cpp: Executor::finish), read by the mission (mission.h) and the command line.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "delegation/allocator.h"
#include "scenarios/fault_kind.h"
#include "scenarios/scenario.h"
#include "tst/execution_record.h"

namespace tstsim::scenarios {

/// One executed node, planned against actual (ns since the execution start).
struct NodeOutcome {
  tst::NodeId node = tst::kNoNode;
  std::string name, action, platform;  ///< platform: a coalition node's leader
  /// A coalition node's members in team order (the leader first); empty for other nodes.
  std::vector<std::string> members;
  /// A coalition node: when each member's part of its last attempt ended (ns since the
  /// execution start; the node ends with the last). Not in report.json.
  std::map<std::string, std::int64_t> part_end_ns;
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
  FaultKind kind = FaultKind::kCrash;
  std::string target, text;
};

/// How a repair ended: the re-allocation's status when one ran, otherwise why none ran.
enum class RepairStatus {
  kAllocated,                 ///< delegation::AllocationStatus::kAllocated
  kNoAllocation,              ///< the re-allocation found none
  kSearchLimit,               ///< the re-allocation hit its search limit
  kNothingLeft,               ///< no node left to allocate (or no TST left)
  kNoLivePlatform,            ///< every platform is lost
  kNoPlatformInRadioContact,  ///< live platforms, none in contact
};

/// The re-allocation's status as a repair status.
[[nodiscard]] RepairStatus repair_status(delegation::AllocationStatus s);

/// "allocated", "no_allocation", "search_limit" (the delegation status' names),
/// "nothing-left", "no-live-platform", "no-platform-in-radio-contact".
[[nodiscard]] std::string_view to_string(RepairStatus s);

/// What one repair did (the `repair` line of the mission log).
struct RepairOutcome {
  std::int64_t t_ns = 0;  ///< since the execution start
  std::string failed_node;
  RepairStatus status = RepairStatus::kNothingLeft;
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

/// Adds each repair's "verified" (true / false / null: no allocation to check or verification
/// off), the verifier's text when it failed ("verification") and "reason" (a repair that found
/// no allocation) to report["execution"]["repairs"].
void add_repair_verdicts(nlohmann::json& report, const ExecutionResult& e);

}  // namespace tstsim::scenarios
