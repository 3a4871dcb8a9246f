#pragma once
// The executor's state and its steps (internal to scenarios/execution/; the public entry is
// execute.h). One Executor owns the mission's state: the physics world, the cargo system, one
// Agent per platform, what each knows, the schedule and the statuses. Its steps live in files
// of one concept each: executor.cpp (setup, the main loop, the result), dispatch.cpp (node
// order and start conditions), flight.cpp (action programs flown on the ODE bodies),
// knowledge.cpp (who knows what, the execution messages over the radio), monitor.cpp
// (lateness, deadline, custody and pose lines), faults.cpp (injection), repair.cpp (running a
// repair; what it decides is repair_plan.h's pure functions).

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "carrier/carrier.h"
#include "delegation/allocator.h"
#include "des/network.h"
#include "des/simulator.h"
#include "scenarios/execution/execute.h"
#include "scenarios/execution/time_text.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/scenario.h"
#include "vehicles/cost/planned_path_cost_model.h"
#include "vehicles/flight/helicopter.h"
#include "vehicles/flight/physics_world.h"
#include "world/path_planner.h"

namespace tstsim::scenarios::execution {

using Eigen::Vector3d;
using tst::NodeId;
using tst::NodeStatus;
using vehicles::Vec3;
// The action types by name (vehicles/cost/cost_model.h, tied to tst/action_types.h's table).
namespace action = vehicles::action;

inline constexpr std::int64_t kSecond = 1'000'000'000;
inline constexpr std::int64_t kForever = std::numeric_limits<std::int64_t>::max() / 4;
inline constexpr std::int64_t kRetransmitNs = 2 * kSecond;  // execution message re-send period
inline constexpr int kMaxRetransmits = 300;
inline constexpr std::int64_t kMonitorPeriodNs = kSecond;

inline Vector3d to_eigen(const Vec3& v) { return {v.x, v.y, v.z}; }

/// A node's text parameter `key` ("" when it has none or it is not text).
inline std::string text_param(const tst::Node& n, const char* key) {
  auto it = n.params.find(key);
  if (it == n.params.end() || it->second.kind != tst::Param::Kind::kText) return {};
  return it->second.text;
}

/// The start/end knowledge condition of a node: `x`'s time point `point` is known and now is at
/// least that time plus `lag_ns`.
struct Condition {
  NodeId x = tst::kNoNode;
  tst::TimePoint point = tst::TimePoint::kEnd;
  std::int64_t lag_ns = 0;
};

/// One step of an agent's program.
struct Step {
  enum class Kind { kWait, kFly, kOp };
  Kind kind = Kind::kWait;
  std::int64_t wait_ns = 0;
  // kFly: to a named place (cruise height) or a list of points (scan), with what load.
  std::string place;
  std::vector<Vec3> points;         // kFly without place: explicit hover points (already at height)
  double speed_override_mps = 0.0;  // scan speed
  std::string action;               // action type served ("" = travel)
  // kOp: returns "" on success, else the failure reason.
  std::function<std::string()> op;
};

enum class Phase { kIdle, kTravel, kReady, kAction, kDone, kDead };

enum class FlyStage { kNone, kSpool, kTakeoff, kPath, kSettle };

struct Agent {
  std::string name;
  const vehicles::PlatformModel* model = nullptr;
  std::unique_ptr<vehicles::Helicopter> heli;
  des::EndpointId endpoint = -1;
  std::deque<NodeId> queue;  // primitive nodes still to do, in timeline order
  Phase phase = Phase::kIdle;
  NodeId current = tst::kNoNode;  // node travelled to / waited for / executing
  std::vector<Step> program;
  std::size_t pc = 0;
  std::uint64_t program_id = 0;  // invalidates stale timers when a program is replaced
  FlyStage fly_stage = FlyStage::kNone;
  std::vector<Vector3d> fly_points;  // path being flown
  vehicles::SpeedProfile fly_profile;
  std::int64_t fly_start_ns = 0;
  std::int64_t ref_end_ns = 0;  // when the current path's reference reaches its goal
  LegRecord leg;
  bool in_leg = false;
  // The cost model's view of where the platform is.
  vehicles::PlatformState nominal;
  vehicles::PlatformState after_current;  // predicted state at the end of the running node
  vehicles::PlatformState nominal_next;   // nominal state once the current flight has settled
  double speed_factor = 1.0;
  std::map<NodeId, std::pair<std::optional<std::int64_t>, std::optional<std::int64_t>>> known;
  bool alive = true;
  double rotor = 0.0;
  bool logged_once = false;
  vehicles::FlightMode last_mode = vehicles::FlightMode::kLanded;
};

struct PendingSend {
  std::string to;  // agent name
  std::string text;
  int tries = 0;
  bool acked = false;
};

/// One execution of an allocated mission (see execute.h).
class Executor {
 public:
  Executor(const Scenario& s, const delegation::AllocationResult& a, des::Simulator& sim,
           des::Network& net, MissionLogWriter* log, const ExecutionOptions& o)
      : s_(s), alloc_(a), sim_(sim), net_(net), log_(log), opt_(o), tst_(s.tst) {}

  ExecutionResult run();

 private:
  // --- setup ---
  void setup();
  void setup_cargo();
  void setup_faults();
  void set_message_loss(const std::string& target, const des::LinkModel& model);
  // --- time and agenda ---
  [[nodiscard]] std::int64_t now() const { return world_->now_ns(); }
  [[nodiscard]] std::int64_t rel(std::int64_t abs) const { return abs - t0_; }
  void at(std::int64_t t, std::function<void()> f) {
    agenda_.push({std::max(t, now()), seq_++, std::move(f)});
  }
  void main_loop();
  void sample_poses();
  // --- agents ---
  Agent* agent(const std::string& name) {
    auto it = agents_.find(name);
    return it == agents_.end() ? nullptr : it->second.get();
  }
  void dispatch(Agent& ag);
  void try_start(Agent& ag);
  /// Starts the agent's current node. `lead`: the node's status, log line, announcement and
  /// deadline projection (false for the other members of a coalition node started with it);
  /// `run`: run its program now (false: the caller runs it once every member has started).
  void start_node(Agent& ag, bool lead = true, bool run = true);
  void end_node(Agent& ag, NodeStatus st, const std::string& why);
  /// The node's log line, status and reason at its end (once per node).
  void record_end(Agent& ag, NodeId n, NodeStatus st, const std::string& why);
  /// The agent lets go of its current node `n` (program dropped, queue popped, what it learns
  /// and tells); `tell`: announce a success to the team. Ends with the next dispatch.
  void release(Agent& ag, NodeId n, NodeStatus st, bool tell);
  // --- coalition nodes (coalition.cpp): one node in several members' timelines ---
  /// Members of coalition node `n` in team order (empty: not a coalition node).
  [[nodiscard]] const std::vector<std::string>& members(NodeId n) const;
  /// Starts coalition node `n` on every member once all are there and may start it.
  void try_start_coalition(Agent& ag, NodeId n);
  /// A member's part of coalition node `n` ended: holds it until every member is done, ends the
  /// node for all at once, or fails the node for all (the others stop where they are).
  void end_coalition_part(Agent& ag, NodeId n, NodeStatus st, const std::string& why);
  /// An escort (a member but the leader) of coalition node `n` flies the action's flights to a
  /// place at the leader's speed with the load it carries then, when slower than its own.
  void pace_escort(Agent& escort, const Agent& leader, NodeId n);
  /// A joint scan (coalition node `n`, every member started, none flying yet): each member flies
  /// its own pattern; all but the slowest are slowed so that every member's part ends when the
  /// slowest's does (same reference duration plus settle, to the nanosecond but for rounding).
  void pace_joint_scan(NodeId n);
  /// A joint scan under way (coalition node `n`) whose member's remaining pattern time changed
  /// (a `slowed` fault re-issued the rest of its path): every member still flying its pattern
  /// is re-paced from where it is, the fastest it can then go (its own scan speed, under its
  /// speed factor) setting no member's end before the slowest's, so that they all end together
  /// again. Members already done hold; one settling is left to end.
  void repace_joint_scan(NodeId n);
  /// One member's part of a joint scan, as the pacing reads it: the path the helicopter will fly
  /// from where it is, the settle after it, and the speed it would fly at unpaced.
  struct JointPart {
    Agent* ag = nullptr;
    std::vector<Eigen::Vector3d> path;
    std::int64_t settle_ns = 0;
    double own_mps = 0.0;
  };
  /// Each part's paced speed: a part lasts its reference path at a speed plus its settle; the
  /// slowest part at its own speed sets the common end, and every part gets the largest speed
  /// up to its own whose part ends no earlier.
  [[nodiscard]] std::vector<double> paced_speeds(const std::vector<JointPart>& parts) const;
  void run_program(Agent& ag);
  void step_done(Agent& ag);
  void start_fly(Agent& ag, const Step& st);
  void fly_stage_done(Agent& ag);
  void check_flights();
  void platform_failed(Agent& ag, const std::string& why);
  [[nodiscard]] std::vector<Step> action_program(Agent& ag, NodeId n);
  [[nodiscard]] vehicles::SpeedProfile profile_for(const Agent& ag,
                                                   const vehicles::PlatformState& st,
                                                   double speed_override) const;
  [[nodiscard]] std::string start_place(NodeId n) const;
  // --- knowledge and messages ---
  [[nodiscard]] bool conditions_met(Agent& ag, NodeId n, std::int64_t* wake) const;
  void learn(Agent& ag, NodeId x, bool start, std::int64_t t);
  void announce(Agent& ag, NodeId n, bool start, std::int64_t t);
  void send_exec(const std::string& from, PendingSend* p);
  void on_exec_message(const std::string& to, const std::string& from, const std::string& text);
  /// (Re-)installs every agent's receiver of execution messages (a re-allocation resets the
  /// endpoints it used).
  void attach_receivers();
  // --- monitoring and repair ---
  void monitor();
  void repair(NodeId failed, const std::string& why);
  void apply_plan(const delegation::AllocationResult& r, bool initial);
  void log_custody();
  void log_event(const std::string& kind, const std::string& text);
  void note_error(NodeId n, const std::string& text);
  [[nodiscard]] bool all_terminal() const;
  [[nodiscard]] bool terminal(NodeId n) const;
  [[nodiscard]] NodeStatus status(NodeId n) const {
    auto it = status_.find(n);
    return it == status_.end() ? NodeStatus::kPending : it->second;
  }
  /// The node's status (ours) and its history (the record, which also notes repairs).
  void set_st(NodeId n, NodeStatus st, std::int64_t rel_t, const std::string& text = {}) {
    status_[n] = st;
    result_.record.set_status(n, st, rel_t, text);
  }
  [[nodiscard]] const world::FlightPath* plan_leg(const vehicles::PlatformModel& m,
                                                  const Vec3& from, const Vec3& to);
  void finish();

  const Scenario& s_;
  const delegation::AllocationResult& alloc_;
  des::Simulator& sim_;
  des::Network& net_;
  MissionLogWriter* log_;
  ExecutionOptions opt_;
  tst::Tst tst_;
  const vehicles::PlannedPathCostModel* pcm_ = nullptr;
  vehicles::GroundHeightFn ground_;
  std::unique_ptr<vehicles::PhysicsWorld> world_;
  std::unique_ptr<vehicles::WindField> wind_;
  std::unique_ptr<carrier::CargoSystem> cargo_;
  std::map<std::string, std::unique_ptr<Agent>> agents_;
  std::vector<std::string> team_;    // agents in team order
  std::vector<Agent*> team_agents_;  // the same, for the per-step observer
  std::map<NodeId, std::vector<Condition>> conditions_;
  std::map<NodeId, std::string> owner_;  // current platform of each primitive (coalition: leader)
  std::map<NodeId, std::vector<std::string>> members_;               // coalition nodes' members
  std::map<NodeId, std::map<std::string, std::int64_t>> part_end_;   // each member's part end
  std::map<NodeId, std::set<std::string>> coalition_done_;           // members whose part is done
  std::map<NodeId, std::pair<std::int64_t, std::int64_t>> planned_;  // absolute
  std::map<NodeId, std::int64_t> predicted_duration_;
  std::map<NodeId, std::string> reasons_;
  std::map<NodeId, NodeStatus> status_;
  std::set<NodeId> late_flagged_;
  std::map<std::string, std::vector<std::pair<int, std::string>>> carrier_slots_;
  std::vector<std::string> carriers_;
  std::map<std::string, bool> carrier_attached_;
  std::vector<std::string> boxes_;
  std::size_t custody_logged_ = 0;
  std::map<std::string, std::unique_ptr<world::PathPlanner>> planners_;
  std::deque<world::FlightPath> adhoc_paths_;
  std::vector<std::unique_ptr<PendingSend>> sends_;
  std::set<std::string> exec_loss_targets_;
  struct Item {
    std::int64_t t;
    std::uint64_t seq;
    std::function<void()> f;
    bool operator>(const Item& o) const { return t != o.t ? t > o.t : seq > o.seq; }
  };
  std::priority_queue<Item, std::vector<Item>, std::greater<>> agenda_;
  std::uint64_t seq_ = 0;
  std::int64_t t0_ = 0;
  std::int64_t next_sample_ = 0;
  std::int64_t sample_period_ = 100'000'000;
  std::int64_t deadline_abs_ = kForever;
  bool deadline_flagged_ = false;
  std::size_t custody_checked_version_ = static_cast<std::size_t>(-1);
  bool repairing_ = false;
  int repairs_ = 0;
  std::vector<NodeId> pending_repairs_;
  ExecutionResult result_;
};

}  // namespace tstsim::scenarios::execution
