#pragma once
// Distributed allocation of a Task Specification Tree to a team of platforms (paper §5): one
// agent per platform and per operator, talking only through des::Network messages; node
// auctions with marginal-cost bids; AllocateTST / TryAllocateTST over the contract net; a
// distributed consistency check (distributed Bellman-Ford with a hop bound and Dijkstra-Scholten
// termination) over the constraints each platform owns; distributed backjumping (Search Upwards /
// Search Downwards) or chronological backtracking; an operator that follows a script (approve,
// add constraints and reject, borrow or withdraw platforms). See docs/delegation.md.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "delegation/bid_rules.h"
#include "delegation/coalition.h"
#include "delegation/improve.h"
#include "des/network.h"
#include "des/reliable_transport.h"
#include "des/simulator.h"
#include "des/time.h"
#include "tst/stn.h"
#include "tst/tst.h"
#include "vehicles/cost/cost_model.h"
#include "vehicles/cost/platform_model.h"

namespace tstsim::delegation {

/// In which order an allocator tries the candidates of a node. kAuction: the paper's node
/// auctions (marginal-cost bids, lowest first); kRandom: a seeded shuffle (the paper's R rows);
/// kExhaustive: auction order, but the operator keeps rejecting with a tighter makespan bound
/// (branch and bound over the same sound and complete search) until no better allocation
/// exists: the optimum.
enum class Strategy { kAuction, kRandom, kExhaustive };
/// What a dead end does: kBackjump (Search Upwards / Search Downwards to the backjump point) or
/// kChronological (retry the previous decision).
enum class Backtracking { kBackjump, kChronological };

[[nodiscard]] std::string_view to_string(Strategy s);
[[nodiscard]] std::string_view to_string(Backtracking b);
/// "auction" | "random" | "exhaustive"; throws InputError(where, ...) otherwise.
[[nodiscard]] Strategy strategy_from_string(std::string_view text, const std::string& where);
/// "backjump" | "chronological"; throws InputError(where, ...) otherwise.
[[nodiscard]] Backtracking backtracking_from_string(std::string_view text,
                                                    const std::string& where);

/// One platform of the fleet as the allocation sees it.
struct TeamMember {
  vehicles::PlatformModel model;  ///< name, capabilities, speeds, optional home place
  vehicles::PlatformState start;  ///< where it is at mission time 0 (or `now` for reallocate)
  /// Operator that controls it at the start (defaults to model.operator_name when empty).
  std::string operator_name;
  /// False: busy with another mission; never allocated, cannot be borrowed.
  bool available = true;
};

/// One step of an operator's script, applied when the operator receives a proposal (in order;
/// each proposal consumes steps up to and including an approve or a reject; a proposal that
/// finds the script exhausted is approved).
struct OperatorScriptStep {
  enum class Kind {
    kApprove,        ///< accept-proposal: the mission is allocated
    kReject,         ///< reject-proposal: re-allocate under the current constraints and team
    kAddDeadline,    ///< the whole mission (every platform's completion) within deadline_ns
    kAddConstraint,  ///< an extra temporal constraint between node time points
    kBorrow,         ///< borrow `platform` from operator `from`: it joins the team
    kWithdraw,       ///< withdraw `platform` from the team
  };
  Kind kind = Kind::kApprove;
  std::int64_t deadline_ns = 0;        ///< kAddDeadline (ns since mission start)
  tst::TemporalConstraint constraint;  ///< kAddConstraint
  std::string text;                    ///< kAddConstraint: its text, for reasons and the trace
  std::string platform;                ///< kBorrow, kWithdraw
  std::string from;                    ///< kBorrow: the lending operator
};

/// An operator agent and its script.
struct OperatorSpec {
  std::string name;
  std::vector<OperatorScriptStep> script;
};

/// What one consistency check saw, for the test hook (instrumentation, not protocol): the
/// union of all agents' active constraints as an Stn, the distributed verdict, and the
/// distributed earliest times (index = Stn VarId; valid when consistent).
struct CheckObservation {
  const tst::Stn* network = nullptr;
  bool consistent = true;
  std::vector<std::int64_t> earliest;
  /// With AllocationConfig::audit_prerefusals: the check is of a timeline position that the
  /// precedence rule refuses without a check (it must be inconsistent).
  bool prerefused = false;
};

/// One bid of a node auction, for the test hook (instrumentation, not protocol): the bidder's
/// answer to the cfp under AllocationConfig::bid and, with BidRule::kNetwork, the price the
/// allocator got from the bidder's trial insertion (the mission makespan after it, ns; empty
/// when the trial found no consistent position or did not run).
struct BidObservation {
  tst::NodeId node = tst::kNoNode;
  std::string platform;
  std::int64_t bid_ns = 0;
  std::optional<std::int64_t> network_makespan_ns;
};

/// Settings of one allocation run.
struct AllocationConfig {
  Strategy strategy = Strategy::kAuction;
  Backtracking backtracking = Backtracking::kBackjump;
  /// The node auctions' bid rule (bid_rules.h): kOrdered by default (docs/delegation.md
  /// "Bids"); kMarginal is the paper's (Table 1), and far cheaper in messages at scale.
  BidRule bid = BidRule::kOrdered;
  /// After the first allocation: the branch and bound's budget (improve.h; kNone: stop there).
  ImproveBudget improve;
  /// Under BidRule::kOrdered with the auction strategy, in a mission with coalition nodes: the
  /// auction orders the search tries (coalition.h, CoalitionOrder; docs/delegation.md
  /// "Coalition nodes first"). kPortfolio (the default) allocates with coalitions first, then
  /// with the tree-constraint order alone, and keeps the better answer (both runs' messages
  /// count); the other two values run one of the two orders alone.
  CoalitionOrder coalition_order = CoalitionOrder::kPortfolio;
  /// Look-ahead bids for sub-TSTs (docs/delegation.md "Look-ahead bids"): a composite node's
  /// whole sub-TST is priced on every platform that can take all of it and compared with its
  /// node-by-node allocation; the auction and exhaustive strategies only.
  bool lookahead = false;
  std::uint64_t seed = 1;
  /// Link model of the team's network. On a link that loses, duplicates or reorders messages,
  /// the transport (des::ReliableTransport) numbers them, re-sends until acknowledged and
  /// delivers each once and in order (retransmissions, acks and probes count in the message
  /// statistics); it gives up on a peer after `transport_max_tries` transmissions of one
  /// message: that platform is then unreachable (AllocationResult::unreachable).
  des::LinkModel link;
  /// Transmissions of one message before the transport gives up on its peer.
  int transport_max_tries = 2000;
  /// A peer an agent waits for is probed this often when nothing else is outstanding to it.
  des::Time probe_period = des::Time::s(2);
  /// On links that can lose messages: how long (simulated) the mission operator waits for the
  /// team's answer to a request (a round or a repair) before it ends the run without one
  /// (status no allocation, AllocationResult::no_answer says so).
  des::Time patience = des::Time::s(24 * 3600);
  /// The operator that invokes AllocateTST (empty: the first operator given).
  std::string mission_operator;
  /// Stop after this many consistency checks (0: unlimited); the result then says
  /// search_limit_reached (for exhaustive: the best allocation found so far).
  std::uint64_t max_checks = 0;
  /// Tests only: positions the precedence rule refuses (docs/delegation.md, consistency
  /// check) are checked anyway, and on_check is told (CheckObservation::prerefused).
  bool audit_prerefusals = false;
  /// Tests only: false walks every refused or infeasible trial position in full (its estimates,
  /// the chain built and put back) instead of deciding it from the estimates in place
  /// (PlatformAgent::quick_trial); the answers, messages and counters are the same either way.
  bool quick_trials = true;
  /// Keep the protocol trace lines in the result.
  bool record_trace = true;
  /// Called after every distributed consistency check with the global network (tests re-check
  /// it with tst::oracle_check). Slow: builds an Stn per check. Empty: not called.
  std::function<void(const CheckObservation&)> on_check;
  /// Called for every bid an auction's allocator ranks (tests read the bid values). Empty: not
  /// called.
  std::function<void(const BidObservation&)> on_bid;
};

/// A node already done (or running) when re-allocating during execution: pinned to its platform
/// and times.
struct FixedNode {
  std::string platform;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  /// False: only the platform is pinned (a node a platform out of radio contact will do on its
  /// own); its times are free, not before `now`, and start_ns / end_ns are ignored.
  bool times = true;
  /// A coalition node: every member (`platform` among them). The node stays with exactly these
  /// members: pinned in time, it is reported with them (AllocationResult::members, the first in
  /// fleet order leading); pinned to its platforms only, it is one decision over their timeline
  /// positions, on every member's timeline. Empty: `platform` alone.
  std::vector<std::string> members;
};

/// One node of the instantiated schedule (earliest consistent times, ns since mission start).
struct ScheduledNode {
  tst::NodeId node = tst::kNoNode;
  std::string name;
  std::string platform;  ///< who was allocated the node (the one in charge for composites)
  bool primitive = false;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  /// A coalition node's members in fleet order (the leader, `platform`, first); empty for
  /// every other node.
  std::vector<std::string> members;
};

/// Counts of one message category.
struct CategoryStats {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
};

/// Every proposal the operator received.
struct ProposalRecord {
  int index = 0;                 ///< 0, 1, ... in arrival order
  bool found = false;            ///< false: the team reported that no allocation exists
  std::int64_t makespan_ns = 0;  ///< when found
  bool approved = false;
  std::string reason;  ///< why approved / rejected
  des::Time received;  ///< simulated time it reached the operator
};

/// How an allocation run ended.
enum class AllocationStatus {
  kAllocated,     ///< the operator approved a valid allocation
  kNoAllocation,  ///< no valid allocation exists for the last problem the operator posed
  kSearchLimit,   ///< max_checks reached before the search finished
};
[[nodiscard]] std::string_view to_string(AllocationStatus s);

/// The outcome of allocate_mission.
struct AllocationResult {
  AllocationStatus status = AllocationStatus::kNoAllocation;
  /// Node -> platform (all nodes when allocated; composite nodes: the platform in charge).
  std::map<tst::NodeId, std::string> allocation;
  /// Coalition node -> its members in fleet order (the leader, allocation[node], first); only
  /// coalition nodes are keys.
  std::map<tst::NodeId, std::vector<std::string>> members;
  /// Platform -> its primitive actions in execution order (a coalition node is in every
  /// member's timeline).
  std::map<std::string, std::vector<tst::NodeId>> timelines;
  /// Earliest consistent times of every node, in TST pre-order.
  std::vector<ScheduledNode> schedule;
  /// Platform -> its completion time (end of its last action, or arrival home) (ns).
  std::map<std::string, std::int64_t> platform_completion_ns;
  std::int64_t makespan_ns = 0;

  CategoryStats auction, delegation, constraint;  ///< A, D, C of Table 1
  /// The transport's own counters (retransmissions, acknowledgements, probes, stale frames of
  /// earlier runs ignored, give-ups); all zero on links that cannot lose messages.
  des::ReliableStats transport;
  std::uint64_t total_bytes = 0;
  std::uint64_t backtracks = 0;          ///< chronological retries of a previous decision
  std::uint64_t backjumps = 0;           ///< dead ends resolved by Search Upwards/Downwards
  std::uint64_t nodes_skipped = 0;       ///< allocated nodes discarded by backjumps
  std::uint64_t consistency_checks = 0;  ///< distributed checks run
  std::uint64_t full_checks = 0;         ///< of which from scratch (after removals)
  /// Of which undoing the previous check's labels (its insertion was removed again).
  std::uint64_t restored_checks = 0;
  /// Insertions into a non-empty timeline whose replaced timeline constraints the new path
  /// implies (the check went on from the labels) and those it does not (from scratch).
  std::uint64_t replaced_implied = 0, replaced_not_implied = 0;
  /// Timeline positions refused without a check: a TST predecessor of the node would come
  /// after it (docs/delegation.md, consistency check).
  std::uint64_t prerefused_positions = 0;
  /// Trial positions (refused by precedence, or an estimate failing) decided from the
  /// timeline's estimates in place, without walking the new timeline
  /// (AllocationConfig::quick_trials; not in the JSON report).
  std::uint64_t quick_trial_positions = 0;
  /// Checks a platform proved inconsistent by a raise coming back to an anchor of the new
  /// node, within a lap (docs/delegation.md, consistency check).
  std::uint64_t anchor_proofs = 0;
  des::Time protocol_time;  ///< when the operator received the final proposal
  double cpu_time_s = 0.0;  ///< thread cpu time of the whole run (not deterministic)
  std::uint64_t seed = 0;
  Strategy strategy = Strategy::kAuction;
  Backtracking backtracking = Backtracking::kBackjump;
  BidRule bid = BidRule::kOrdered;
  ImproveBudget improve;
  bool lookahead = false;
  /// With lookahead: sub-TSTs whose whole-group bids were compared with their node-by-node
  /// allocation, and of those where the group bid won (its platform went first).
  std::uint64_t lookahead_groups = 0, lookahead_taken = 0;
  /// The branch and bound (exhaustive strategy or --improve) finished within its limits: no
  /// allocation with a smaller makespan exists among those the search covers (optimal when the
  /// search is complete: delegation/guarantee.h).
  bool exhausted = false;
  std::vector<ProposalRecord> proposals;
  /// Protocol trace, SimGrid style, one line per message sent:
  /// "[   12.345678s] P1 -> P2 cfp delegation 213B N3".
  std::vector<std::string> trace;
  /// With the trace: the performative of every network message the protocol sent, by message
  /// id (re-sent copies included; "ack" for the transport's acknowledgements on lossy links).
  std::map<std::uint64_t, std::string> performative_of_message;
  /// Team at the end (after borrows / withdrawals), in join order.
  std::vector<std::string> team;
  /// The operator's deadline in force at the end, if any (ns).
  std::optional<std::int64_t> deadline_ns;
  /// Platforms found unreachable during the run (the transport gave up on them); the search
  /// went on without them, so a "no allocation" is then only for the reachable team.
  std::vector<std::string> unreachable;
  /// When the search proved that no allocation exists: the node it could not allocate, and the
  /// TST node at whose level the proof was made (the root when Search Upwards reached the top;
  /// for chronological backtracking, the decision whose exhaustion ended the search).
  tst::NodeId failed_node = tst::kNoNode;
  tst::NodeId failure_level = tst::kNoNode;
  /// Not empty when the mission operator ended the run without an answer from the team (its
  /// patience ran out, e.g. every platform it could hand the search to was unreachable).
  std::string no_answer;
};

/// report.json part: keys allocation, schedule, makespan_s, messages {auction, delegation,
/// constraint, bytes}, backjumps, protocol_time_s, cpu_time_s, seed, strategy, proposals (plus
/// status, backtracks, consistency_checks, timelines, backtracking, completion_s, unreachable,
/// failed_node, failure_level (node names or null), no_answer when not empty, and members
/// (coalition node -> members in fleet order) plus a members array on a coalition node's
/// schedule entry when the mission has coalition nodes).
[[nodiscard]] nlohmann::json to_json(const AllocationResult& r, const tst::Tst& tst);
/// Same without node names (node ids as names).
[[nodiscard]] nlohmann::json to_json(const AllocationResult& r);

/// Allocates `tst` (fully expanded) to the team: creates its own Simulator and Network, one
/// agent per member and per operator, runs the protocol and the operators' scripts to the end.
/// Throws InputError on bad input (unknown mission operator, unknown platform in a script,
/// goal nodes left). "No allocation" is a status, not an exception.
[[nodiscard]] AllocationResult allocate_mission(const tst::Tst& tst,
                                                const std::vector<TeamMember>& team,
                                                const std::vector<OperatorSpec>& operators,
                                                const vehicles::CostModel& cost,
                                                const AllocationConfig& config);

/// Same on a caller's simulator and network (endpoints named after the agents are created or
/// reused; their receivers are reset to empty afterwards). The run starts at sim.now().
[[nodiscard]] AllocationResult allocate_mission(des::Simulator& sim, des::Network& net,
                                                const tst::Tst& tst,
                                                const std::vector<TeamMember>& team,
                                                const std::vector<OperatorSpec>& operators,
                                                const vehicles::CostModel& cost,
                                                const AllocationConfig& config);

/// Re-allocation during execution: nodes in `fixed` keep their platform and times (done or
/// running); every other primitive node starts at or after `now`; `team` holds the platforms'
/// current states (their `start`). Operators' scripts are applied as in allocate_mission.
[[nodiscard]] AllocationResult reallocate(des::Simulator& sim, des::Network& net,
                                          const tst::Tst& tst,
                                          const std::map<tst::NodeId, FixedNode>& fixed,
                                          des::Time now, const std::vector<TeamMember>& team,
                                          const std::vector<OperatorSpec>& operators,
                                          const vehicles::CostModel& cost,
                                          const AllocationConfig& config);

/// The cost-model request of a primitive node from its parameters ("from", "to", "area",
/// "place", "box", "carrier", "speed", "altitude"; a point "to" gives to_position, a polygon
/// "area" the scan polygon) and its explicit `capabilities` (empty: the type's defaults).
[[nodiscard]] vehicles::ActionRequest action_request(const tst::Node& node);

}  // namespace tstsim::delegation
