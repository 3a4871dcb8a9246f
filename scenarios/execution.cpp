#include "scenarios/execution.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <queue>
#include <set>
#include <sstream>

#include "carrier/carrier.h"
#include "common/error.h"
#include "delegation/verify/brute_force.h"
#include "des/random.h"
#include "scenarios/verification.h"
#include "vehicles/cost/action_models.h"
#include "vehicles/cost/planned_path_cost_model.h"
#include "vehicles/flight/helicopter.h"
#include "vehicles/flight/physics_world.h"
#include "world/path_planner.h"

namespace tstsim::scenarios {
namespace {

using Eigen::Vector3d;
using tst::NodeId;
using tst::NodeStatus;
using vehicles::Vec3;

constexpr std::int64_t kSecond = 1'000'000'000;
constexpr std::int64_t kForever = std::numeric_limits<std::int64_t>::max() / 4;
constexpr std::int64_t kRetransmitNs = 2 * kSecond;  // execution message re-send period
constexpr int kMaxRetransmits = 300;
constexpr std::int64_t kMonitorPeriodNs = kSecond;

Vector3d to_eigen(const Vec3& v) { return {v.x, v.y, v.z}; }
double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
nlohmann::ordered_json opt_seconds(const std::optional<double>& s) {
  return s ? nlohmann::ordered_json(*s) : nlohmann::ordered_json(nullptr);
}

std::string fmt_s(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1fs", seconds(ns));
  return b;
}

std::string text_param(const tst::Node& n, const char* key) {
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
  void start_node(Agent& ag);
  void end_node(Agent& ag, NodeStatus st, const std::string& why);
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
  std::map<NodeId, std::string> owner_;  // current platform of each primitive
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

// ---------------------------------------------------------------------------------------------
// Setup

void Executor::setup() {
  pcm_ = dynamic_cast<const vehicles::PlannedPathCostModel*>(s_.cost_model.get());
  if (pcm_ == nullptr || !s_.terrain) {
    throw InputError(s_.path + "#/cost_model",
                     "execution needs the physics cost model and a terrain (kind \"physics\")");
  }
  TSTSIM_DEMAND(alloc_.status == delegation::AllocationStatus::kAllocated);
  const world::Terrain* terrain = s_.terrain.get();
  ground_ = [terrain](double x, double y) { return terrain->ground_height(x, y); };
  const auto step_ns = static_cast<std::int64_t>(std::llround(s_.execution.physics_step_s * 1e9));
  world_ = std::make_unique<vehicles::PhysicsWorld>(
      step_ns > 0 ? step_ns : vehicles::PhysicsWorld::kDefaultStepNs);
  vehicles::WindParams wp;
  wp.mean_mps = Vector3d(s_.execution.wind_mps, 0, 0);
  wind_ = std::make_unique<vehicles::WindField>(
      wp, des::RandomStream::derive(opt_.seed, "wind").next_u64());

  t0_ = sim_.now().count_ns();
  result_.start_ns = t0_;
  result_.record = tst::ExecutionRecord(tst_);
  if (alloc_.deadline_ns) {
    result_.deadline_ns = alloc_.deadline_ns;
    deadline_abs_ = t0_ + *alloc_.deadline_ns;
  }
  sample_period_ =
      static_cast<std::int64_t>(std::llround(1e9 / std::max(0.01, s_.execution.pose_rate_hz)));

  // Helicopters of the team (after borrows).
  std::vector<std::string> team = alloc_.team;
  if (team.empty())
    for (const auto& f : s_.fleet)
      if (f.available) team.push_back(f.model.name);
  for (const auto& name : team) {
    const FleetEntry* f = s_.find_platform(name);
    if (f == nullptr) continue;
    auto ag = std::make_unique<Agent>();
    ag->name = name;
    ag->model = &f->model;
    const auto start = pcm_->initial_state(f->model);
    ag->nominal = start;
    vehicles::HelicopterParams hp;
    hp.name = name;
    hp.airframe.mass_kg = f->model.mass_kg;
    ag->heli = std::make_unique<vehicles::Helicopter>(
        *world_, hp, ground_, Eigen::Vector2d(start.position.x, start.position.y));
    ag->heli->set_wind(wind_.get());
    const std::string ep = "exec:" + name;
    ag->endpoint = net_.find_endpoint(ep) ? net_.endpoint(ep) : net_.add_endpoint(ep);
    team_.push_back(name);
    team_agents_.push_back(ag.get());
    TSTSIM_DEMAND(agents_.count(name) == 0);  // team_agents_ keeps pointers to the agents
    agents_[name] = std::move(ag);
  }
  for (const auto& name : team_) {
    net_.set_receiver(agents_[name]->endpoint, [this, name](const des::Delivery& d) {
      const std::string from = net_.endpoint_name(d.from).substr(5);
      std::string text(d.message.payload.begin(), d.message.payload.end());
      at(d.received.count_ns(), [this, name, from, text] { on_exec_message(name, from, text); });
    });
  }
  setup_cargo();

  // Dispatch conditions of every primitive node: structural predecessors (sequence order) and
  // tree constraints bounding its start (or an ancestor's start) from below.
  auto primitives_of = [&](NodeId x) {
    std::vector<NodeId> out;
    for (NodeId d : tst_.subtree(x))
      if (!tst_.node(d).is_composite()) out.push_back(d);
    return out;
  };
  for (NodeId n : tst_.preorder()) {
    if (tst_.node(n).is_composite()) continue;
    std::vector<Condition> conds;
    std::set<NodeId> chain;
    for (NodeId a = n; a != tst::kNoNode; a = tst_.node(a).parent) {
      chain.insert(a);
      const NodeId p = tst_.node(a).parent;
      if (p == tst::kNoNode || tst_.node(p).kind != tst::NodeKind::kSequence) continue;
      const auto& kids = tst_.node(p).children;
      auto it = std::find(kids.begin(), kids.end(), a);
      if (it != kids.begin())
        for (NodeId d : primitives_of(*(it - 1))) conds.push_back({d, tst::TimePoint::kEnd, 0});
    }
    for (const auto& [id, c0] : tst_.tree_constraints()) {
      const tst::TemporalConstraint c = tst::normalized(c0);
      auto add = [&](const tst::TimeRef& lower, const tst::TimeRef& bound, std::int64_t lag) {
        // lower >= bound + lag, lower is the start of n or of an ancestor of n.
        if (lower.is_origin() || lower.point != tst::TimePoint::kStart) return;
        if (chain.count(lower.node) == 0 || bound.is_origin()) return;
        for (NodeId d : primitives_of(bound.node))
          if (d != n) conds.push_back({d, bound.point, lag});
      };
      // plus - minus <= b  =>  minus >= plus - b
      add(c.minus, c.plus, -c.bound_ns);
      if (c.rel == tst::Relation::kEqual) add(c.plus, c.minus, c.bound_ns);
    }
    conditions_[n] = std::move(conds);
  }
  setup_faults();
}

void Executor::setup_cargo() {
  carrier::CargoParams cp;
  // A winch: cargo is handled from the hover point (the cost model charges hover time for it).
  double top = 0;
  for (const auto& name : team_) top = std::max(top, agents_[name]->model->cruise_agl_m);
  cp.max_hook_height_m = std::max(cp.max_hook_height_m, top + 200.0);
  cp.reach_m = 8.0;
  cargo_ = std::make_unique<carrier::CargoSystem>(*world_, ground_, cp);
  for (const auto& name : team_) cargo_->add_platform(*agents_[name]->heli);
  const vehicles::PlatformModel& m0 = *agents_[team_.front()]->model;
  // Boxes and carriers from the TST's parameters: a box starts where the first action that
  // picks it starts from; a carrier where it is loaded or flown from.
  std::map<std::string, std::string> box_at, carrier_at;
  std::map<std::string, int> loads;
  for (NodeId n : tst_.preorder()) {
    const auto& nd = tst_.node(n);
    if (nd.is_composite()) continue;
    const std::string box = text_param(nd, "box"), car = text_param(nd, "carrier");
    const std::string from = text_param(nd, "from"), to = text_param(nd, "to");
    if (!box.empty() && !box_at.count(box) && !from.empty()) {
      if (nd.action != "unload-deliver") box_at[box] = from;
    }
    if (!car.empty() && !carrier_at.count(car)) {
      if (nd.action == "load-box" && !to.empty()) carrier_at[car] = to;
      if (nd.action == "fly-carrier" && !from.empty()) carrier_at[car] = from;
      if (nd.action == "unload-deliver" && !from.empty()) carrier_at[car] = from;
    }
    if (nd.action == "load-box") ++loads[car];
  }
  for (const auto& [car, place] : carrier_at) {
    const world::Place* p = s_.places.find(place);
    if (p == nullptr) continue;
    carrier::CarrierParams params;
    params.empty_mass_kg = m0.carrier_mass_kg;
    params.slot_count = std::max(4, loads[car]);
    cargo_->add_carrier(car, params, place, Eigen::Vector2d(p->position.x, p->position.y));
    carriers_.push_back(car);
  }
  std::map<std::string, int> per_place;
  for (const auto& [box, place] : box_at) {
    const world::Place* p = s_.places.find(place);
    if (p == nullptr) continue;
    carrier::BoxParams bp;
    bp.mass_kg = m0.box_mass_kg;
    const int k = per_place[place]++;
    // A row of boxes 0.6 m apart, within the winch's reach of the hover point.
    cargo_->add_box(box, bp, place,
                    Eigen::Vector2d(p->position.x + 0.6 * (k % 5), p->position.y + 0.6 * (k / 5)));
    boxes_.push_back(box);
  }
}

void Executor::setup_faults() {
  const auto& faults = opt_.faults ? *opt_.faults : s_.faults;
  for (const FaultSpec& f : faults) {
    const std::int64_t t = t0_ + f.time_ns;
    const std::int64_t until = f.duration_ns > 0 ? t + f.duration_ns : kForever;
    const std::string where = s_.path + "#/faults";
    // Radio faults hit the execution messages, and decide who takes part in a repair (only the
    // platforms in contact at that moment: Executor::repair). The allocation protocol itself
    // assumes reliable links (delegation/allocator.h), so its endpoints are left up.
    auto endpoint_pair = [&](const std::string& name) {
      std::vector<des::EndpointId> eps;
      if (auto e = net_.find_endpoint("exec:" + name)) eps.push_back(*e);
      return eps;
    };
    std::string text;
    if (f.kind == "crash" || f.kind == "slowed") {
      if (!agent(f.target))
        throw InputError(where, "fault target '" + f.target + "' is not in the team");
    }
    if (f.kind == "gust") {
      wind_->add_gust(t, until, Vector3d(f.factor, 0, 0));
      text = "wind gust " + std::to_string(f.factor) + " m/s";
    } else if (f.kind == "radio-loss") {
      const auto eps = endpoint_pair(f.target);
      if (eps.empty()) throw InputError(where, "unknown radio-loss target '" + f.target + "'");
      for (auto e : eps) net_.set_endpoint_down(e, des::Time::ns(t), des::Time::ns(until));
      text = "radio loss of " + f.target;
    } else if (f.kind == "partition") {
      const auto dash = f.target.find('-');
      if (dash == std::string::npos) throw InputError(where, "partition target must be \"A-B\"");
      const auto a = endpoint_pair(f.target.substr(0, dash)),
                 b = endpoint_pair(f.target.substr(dash + 1));
      if (a.empty() || b.empty())
        throw InputError(where, "unknown partition target '" + f.target + "'");
      for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        net_.set_link_down(a[i], b[i], des::Time::ns(t), des::Time::ns(until));
      text = "partition between " + f.target.substr(0, dash) + " and " + f.target.substr(dash + 1);
    } else if (f.kind == "message-loss") {
      text = "messages lost with probability " + std::to_string(f.factor);
    } else if (f.kind == "crash") {
      text = f.target + " crashes";
    } else if (f.kind == "slowed") {
      text = f.target + " slowed to " + std::to_string(f.factor) + " of its speed";
    } else {
      throw InputError(where, "unknown fault kind '" + f.kind + "'");
    }
    at(t, [this, f, text, until] {
      result_.faults.push_back({rel(now()), f.kind, f.target, text});
      if (log_) {
        log_->line(now(), "fault", {{"kind", f.kind}, {"target", f.target}, {"text", text}});
        log_event("failure", "fault: " + text);
      }
      if (f.kind == "crash") {
        Agent* ag = agent(f.target);
        if (ag && ag->alive) ag->heli->inject_crash();
      } else if (f.kind == "slowed") {
        Agent* ag = agent(f.target);
        if (ag && ag->alive) {
          ag->speed_factor = std::clamp(f.factor, 0.05, 1.0);
          // Re-issue the rest of a path being flown at the reduced speed.
          if (ag->fly_stage == FlyStage::kPath &&
              ag->heli->status() == vehicles::FlightStatus::kInProgress) {
            const double done_m = ag->heli->controller().last_reference().arc_length_m;
            std::vector<Vector3d> rest;
            double acc = 0;
            for (std::size_t i = 1; i < ag->fly_points.size(); ++i) {
              acc += (ag->fly_points[i] - ag->fly_points[i - 1]).norm();
              if (acc > done_m) rest.push_back(ag->fly_points[i]);
            }
            if (rest.empty()) rest.push_back(ag->fly_points.back());
            ag->fly_profile.cruise_speed_mps *= ag->speed_factor;
            ag->fly_profile.climb_speed_mps *= ag->speed_factor;
            ag->fly_points = rest;
            if (ag->heli->fly_path(rest, ag->fly_profile) == vehicles::CommandResult::kAccepted)
              ag->ref_end_ns =
                  now() + vehicles::seconds_to_ns_ceil(ag->heli->controller().path().duration_s());
          }
        }
      } else if (f.kind == "message-loss") {
        des::LinkModel lossy = s_.link;
        lossy.loss = std::clamp(f.factor, 0.0, 1.0);
        set_message_loss(f.target, lossy);
        if (until < kForever) at(until, [this, f] { set_message_loss(f.target, s_.link); });
      }
    });
  }
}

void Executor::set_message_loss(const std::string& target, const des::LinkModel& model) {
  // Execution messages between platforms, and the protocol's links (platforms and operators)
  // that a repair would use; the protocol's transport re-sends what a lossy link loses.
  std::vector<std::pair<std::string, des::EndpointId>> exec, proto;
  for (const auto& name : team_) {
    exec.emplace_back(name, agents_[name]->endpoint);
    if (auto e = net_.find_endpoint(name)) proto.emplace_back(name, *e);
  }
  for (const auto& op : s_.operators)
    if (auto e = net_.find_endpoint(op.name)) proto.emplace_back(op.name, *e);
  for (const auto* group : {&exec, &proto})
    for (const auto& [a, ea] : *group)
      for (const auto& [b, eb] : *group)
        if (a != b && (target == "*" || target == a || target == b))
          net_.set_link(ea, eb, model, false);
}

// ---------------------------------------------------------------------------------------------
// Plans

std::string Executor::start_place(NodeId n) const {
  const auto& nd = tst_.node(n);
  if (nd.action == "fly-to") return {};
  if (nd.action == "scan-area") return {};
  return text_param(nd, "from");
}

void Executor::apply_plan(const delegation::AllocationResult& r, bool initial) {
  std::map<NodeId, const delegation::ScheduledNode*> sched;
  for (const auto& sn : r.schedule) sched[sn.node] = &sn;
  for (const auto& [n, platform] : r.allocation) {
    if (!tst_.contains(n) || tst_.node(n).is_composite()) continue;
    if (terminal(n) || status(n) == NodeStatus::kRunning) continue;
    owner_[n] = platform;
    result_.record.allocate(n, platform, now());
    if (auto it = sched.find(n); it != sched.end()) {
      planned_[n] = {t0_ + it->second->start_ns, t0_ + it->second->end_ns};
      result_.record.set_planned(n, it->second->start_ns, it->second->end_ns);
    }
  }
  for (auto& [name, ag] : agents_) {
    ag->queue.clear();
    auto it = r.timelines.find(name);
    if (it == r.timelines.end()) continue;
    for (NodeId n : it->second) {
      if (!tst_.contains(n) || terminal(n) || status(n) == NodeStatus::kRunning) continue;
      ag->queue.push_back(n);
    }
  }
  if (initial) return;
  // Agents not executing a node re-plan their way to their (new) next node.
  for (auto& [name, ag] : agents_) {
    if (!ag->alive || ag->phase == Phase::kAction) continue;
    if (ag->fly_stage == FlyStage::kSettle) {
      ag->nominal.position = ag->nominal_next.position;  // there already
      ag->nominal.place = ag->nominal_next.place;
      ag->nominal.airborne = true;
    } else if (ag->heli->mode() != vehicles::FlightMode::kLanded) {
      // Stop where it is; the next flight starts from here.
      (void)ag->heli->hover();
      const Vector3d p = ag->heli->position();
      ag->nominal.position = {std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100,
                              std::round(p.z() * 10) / 10};
      ag->nominal.place.reset();
      ag->nominal.airborne = true;
    }  // still landed (spooling up): nominal unchanged
    ag->in_leg = false;
    ag->fly_stage = FlyStage::kNone;
    ag->program.clear();
    ++ag->program_id;
    ag->phase = Phase::kIdle;
    ag->current = tst::kNoNode;
    at(now(), [this, a = ag.get()] { dispatch(*a); });
  }
}

vehicles::SpeedProfile Executor::profile_for(const Agent& ag, const vehicles::PlatformState& st,
                                             double speed_override) const {
  const auto& m = *ag.model;
  const auto v =
      vehicles::flight_speeds(m, st.payload_kg(m), st.carrier.has_value(), st.box.has_value());
  vehicles::SpeedProfile p;
  p.cruise_speed_mps = (speed_override > 0 ? speed_override : v.horizontal_mps) * ag.speed_factor;
  p.accel_mps2 = std::min(v.accel_mps2, v.decel_mps2);
  p.climb_speed_mps = v.climb_mps * ag.speed_factor;
  return p;
}

const world::FlightPath* Executor::plan_leg(const vehicles::PlatformModel& m, const Vec3& from,
                                            const Vec3& to) {
  auto& planner = planners_[m.type];
  if (!planner)
    planner = std::make_unique<world::PathPlanner>(*s_.terrain, pcm_->planner_options(m));
  adhoc_paths_.push_back(planner->plan(from, to));
  return &adhoc_paths_.back();
}

std::vector<Step> Executor::action_program(Agent& ag, NodeId n) {
  const auto& nd = tst_.node(n);
  const auto& m = *ag.model;
  const std::string P = ag.name;
  const std::string box = text_param(nd, "box"), car = text_param(nd, "carrier");
  const std::string from = text_param(nd, "from"), to = text_param(nd, "to");
  std::vector<Step> prog;
  auto wait = [&](double s) {
    Step st;
    st.kind = Step::Kind::kWait;
    st.wait_ns = vehicles::seconds_to_ns_ceil(s);
    prog.push_back(st);
  };
  auto fly = [&](const std::string& place) {
    Step st;
    st.kind = Step::Kind::kFly;
    st.place = place;
    st.action = nd.action;
    prog.push_back(st);
  };
  auto op = [&](std::function<std::string()> f) {
    Step st;
    st.kind = Step::Kind::kOp;
    st.op = std::move(f);
    prog.push_back(st);
  };
  auto check = [](const carrier::CargoResult& r, const std::string& what) -> std::string {
    if (r.ok()) return {};
    std::string why = what + ": " + carrier::to_string(r.status);
    if (r.status == carrier::CargoStatus::kRejected)
      why += std::string(" (") + carrier::to_string(r.custody) + ")";
    return why;
  };
  carrier::CargoSystem* cargo = cargo_.get();
  Agent* a = &ag;
  if (nd.action == "fly-to") {
    fly(to.empty() ? text_param(nd, "place") : to);
  } else if (nd.action == "load-box" || nd.action == "deliver-box" ||
             nd.action == "unload-deliver") {
    wait(m.box_pickup_s);
    if (nd.action == "unload-deliver") {
      op([=] {
        auto r = check(cargo->unload_box(box, P), "unload " + box);
        if (r.empty()) a->nominal.box = box;
        return r;
      });
    } else {
      op([=] {
        auto r = check(cargo->pick_box(box, P), "pick " + box);
        if (r.empty()) a->nominal.box = box;
        return r;
      });
    }
    fly(to);
    wait(m.box_drop_s);
    if (nd.action == "load-box") {
      op([=] {
        const carrier::Carrier* c = cargo->carrier(car);
        if (c == nullptr) return std::string("no carrier ") + car;
        for (int slot = 0; slot < c->slot_count(); ++slot) {
          if (cargo->ledger().box_in_slot(car, slot)) continue;
          auto r = check(cargo->load_box(box, car, slot, P), "load " + box);
          if (r.empty()) a->nominal.box.reset();
          return r;
        }
        return std::string("carrier ") + car + " is full";
      });
    } else {
      op([=] {
        auto r = check(cargo->deliver_box(box, P, to), "deliver " + box);
        if (r.empty()) a->nominal.box.reset();
        return r;
      });
    }
  } else if (nd.action == "fly-carrier") {
    wait(m.carrier_attach_s);
    op([=] {
      auto r = check(cargo->attach_carrier(car, P), "attach " + car);
      if (r.empty()) a->nominal.carrier = car;
      return r;
    });
    fly(to);
    wait(m.carrier_detach_s);
    op([=] {
      auto r = check(cargo->detach_carrier(car, to), "detach " + car);
      if (r.empty()) a->nominal.carrier.reset();
      return r;
    });
  } else if (nd.action == "scan-area") {
    const world::Place* area = s_.places.find(text_param(nd, "area"));
    if (area != nullptr && area->area.size() >= 3) {
      const auto cov = vehicles::lawnmower(area->area, m.sensor_footprint_m);
      Step st;
      st.kind = Step::Kind::kFly;
      st.action = nd.action;
      st.speed_override_mps = m.scan_speed_mps;
      for (std::size_t i = 0; i < cov.waypoints.size(); ++i) {
        const auto& w = cov.waypoints[i];
        // Dense samples so straight segments between hover points keep the height above ground.
        if (i > 0) {
          const auto& pw = cov.waypoints[i - 1];
          const double len = std::hypot(w.x - pw.x, w.y - pw.y);
          const int k = static_cast<int>(len / 40.0);
          for (int j = 1; j < k; ++j) {
            const double f = static_cast<double>(j) / k;
            const Vec3 g{pw.x + f * (w.x - pw.x), pw.y + f * (w.y - pw.y), 0};
            if (auto hp = pcm_->hover_point(m, {g.x, g.y, ground_(g.x, g.y)}, m.scan_agl_m))
              st.points.push_back(*hp);
          }
        }
        if (auto hp = pcm_->hover_point(m, {w.x, w.y, ground_(w.x, w.y)}, m.scan_agl_m))
          st.points.push_back(*hp);
      }
      if (!st.points.empty()) prog.push_back(st);
    }
  }
  return prog;
}

// ---------------------------------------------------------------------------------------------
// Agents

void Executor::dispatch(Agent& ag) {
  if (!ag.alive || ag.phase != Phase::kIdle) return;
  while (!ag.queue.empty() && terminal(ag.queue.front())) ag.queue.pop_front();
  if (ag.queue.empty()) {
    ag.phase = Phase::kDone;
    return;
  }
  const NodeId n = ag.queue.front();
  ag.current = n;
  ag.phase = Phase::kTravel;
  ag.program.clear();
  ++ag.program_id;
  ag.pc = 0;
  const auto& nd = tst_.node(n);
  // Reposition to the action's start (a place, or the first scan point).
  const std::string sp = start_place(n);
  if (!sp.empty() && !(ag.nominal.airborne && ag.nominal.place == sp)) {
    Step st;
    st.kind = Step::Kind::kFly;
    st.place = sp;
    ag.program.push_back(st);
  } else if (nd.action == "scan-area") {
    auto prog = action_program(ag, n);
    if (!prog.empty() && !prog.front().points.empty()) {
      Step st;
      st.kind = Step::Kind::kFly;
      st.points = {prog.front().points.front()};
      ag.program.push_back(st);
    }
  } else if (!ag.nominal.airborne && nd.action == "fly-to") {
    // fly-to flies from where it is, take-off included, as part of the action.
  }
  run_program(ag);
}

void Executor::run_program(Agent& ag) {
  while (ag.alive && ag.pc < ag.program.size()) {
    Step& st = ag.program[ag.pc];
    if (st.kind == Step::Kind::kWait) {
      const std::uint64_t id = ag.program_id;
      const std::size_t pc = ag.pc;
      at(now() + st.wait_ns, [this, a = &ag, id, pc] {
        if (a->program_id != id || a->pc != pc || !a->alive) return;
        step_done(*a);
      });
      return;
    }
    if (st.kind == Step::Kind::kFly) {
      start_fly(ag, st);
      return;
    }
    const std::string why = st.op();
    log_custody();
    if (!why.empty()) {
      if (ag.phase == Phase::kAction) {
        end_node(ag, NodeStatus::kFailed, why);
      } else {
        platform_failed(ag, why);
      }
      return;
    }
    ++ag.pc;
  }
  if (!ag.alive) return;
  // Program done.
  if (ag.phase == Phase::kTravel) {
    ag.phase = Phase::kReady;
    try_start(ag);
  } else if (ag.phase == Phase::kAction) {
    end_node(ag, NodeStatus::kSucceeded, {});
  }
}

void Executor::step_done(Agent& ag) {
  ++ag.pc;
  run_program(ag);
}

void Executor::start_fly(Agent& ag, const Step& st) {
  const auto& m = *ag.model;
  std::optional<Vec3> goal;
  std::vector<Vec3> path;
  if (!st.place.empty()) {
    const world::Place* p = s_.places.find(st.place);
    if (p != nullptr) goal = pcm_->hover_point(m, p->position, m.cruise_agl_m);
  } else if (!st.points.empty()) {
    goal = st.points.back();
  }
  auto fail = [&](const std::string& why) {
    if (ag.phase == Phase::kAction) {
      end_node(ag, NodeStatus::kFailed, why);
    } else {
      platform_failed(ag, why);
    }
  };
  if (!goal)
    return fail("no hover point at " + (st.place.empty() ? std::string("scan area") : st.place));
  // The cost model's prediction for this flight, from the nominal state.
  vehicles::TravelEstimate pred;
  if (!st.place.empty()) {
    pred = pcm_->travel(m, ag.nominal, st.place);
  } else {
    pred = pcm_->travel_to(m, ag.nominal, *goal);
  }
  // The air point the flight starts from (take-off point when landed).
  Vec3 start = ag.nominal.position;
  const bool landed = !ag.nominal.airborne;
  {
    // Take-off point when landed; when airborne, climb clear first if too low (as the model).
    const double g = ground_(start.x, start.y);
    const auto air = pcm_->hover_point(m, {start.x, start.y, g},
                                       landed ? m.cruise_agl_m : std::max(0.0, start.z - g));
    if (!air) return fail("no take-off point");
    start = *air;
  }
  if (st.points.size() > 1) {
    path = st.points;
  } else if (std::hypot(goal->x - start.x, goal->y - start.y) < 0.05) {
    path = {start, *goal};
  } else {
    const world::FlightPath* fp = nullptr;
    if (!st.place.empty() && ag.nominal.place && (landed || ag.nominal.airborne)) {
      const world::Place* from = s_.places.find(*ag.nominal.place);
      const auto hp = from ? pcm_->hover_point(m, from->position, m.cruise_agl_m) : std::nullopt;
      if (hp && world::distance(*hp, start) < 0.05) fp = &pcm_->leg(m, *ag.nominal.place, st.place);
    }
    if (fp == nullptr || fp->status != world::PathStatus::kFound) fp = plan_leg(m, start, *goal);
    if (fp->status != world::PathStatus::kFound)
      return fail("no flight path to " +
                  (st.place.empty() ? std::string("the scan area") : st.place));
    path = fp->waypoints;
  }
  ag.fly_points.clear();
  for (const auto& p : path) ag.fly_points.push_back(to_eigen(p));
  ag.fly_profile = profile_for(ag, ag.nominal, st.speed_override_mps);
  ag.leg = LegRecord{};
  ag.leg.platform = ag.name;
  ag.leg.node = tst_.node(ag.current).name;
  ag.leg.action = st.action;
  ag.leg.load = ag.nominal.carrier ? "carrier" : ag.nominal.box ? "box" : "empty";
  ag.leg.predicted_s = pred.status == vehicles::EstimateStatus::kOk ? seconds(pred.duration_ns) : 0;
  ag.leg.predicted_motion_s =
      std::max(0.0, ag.leg.predicted_s - (pred.duration_ns > 0 ? m.hover_settle_s : 0.0));
  for (std::size_t i = 1; i < path.size(); ++i)
    ag.leg.path_length_m += world::distance(path[i], path[i - 1]);
  ag.fly_start_ns = now();
  ag.in_leg = st.speed_override_mps <= 0;  // scans are validated per action, not as legs
  if (log_) {
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const auto& p : path) pts.push_back({p.x, p.y, p.z});
    log_->line(now(), "path",
               {{"platform", ag.name}, {"node", ag.leg.node}, {"kind", "planned"}, {"points", pts}},
               2);
  }
  // Nominal state once settled there.
  ag.nominal_next = ag.nominal;
  ag.nominal_next.position = *goal;
  ag.nominal_next.airborne = true;
  if (!st.place.empty()) {
    ag.nominal_next.place = st.place;
  } else {
    ag.nominal_next.place.reset();
  }
  if (landed && ag.heli->mode() == vehicles::FlightMode::kLanded) {
    ag.fly_stage = FlyStage::kSpool;
    const std::uint64_t id = ag.program_id;
    at(now() + vehicles::seconds_to_ns_ceil(m.takeoff_s), [this, a = &ag, id] {
      if (a->program_id != id || !a->alive || a->fly_stage != FlyStage::kSpool) return;
      fly_stage_done(*a);
    });
    return;
  }
  ag.fly_stage = FlyStage::kTakeoff;  // airborne: go straight to the path
  fly_stage_done(ag);
}

void Executor::fly_stage_done(Agent& ag) {
  auto& h = *ag.heli;
  if (ag.fly_stage == FlyStage::kSpool) {
    ag.fly_stage = FlyStage::kTakeoff;
    const Vector3d p = h.position();
    const double agl = ag.fly_points.front().z() - ground_(p.x(), p.y()) - h.params().skid_height_m;
    const auto r = h.takeoff(std::max(1.0, agl), ag.fly_profile);
    if (r != vehicles::CommandResult::kAccepted) {
      platform_failed(ag, std::string("take-off refused: ") + vehicles::to_string(r));
    }
    return;
  }
  if (ag.fly_stage == FlyStage::kTakeoff) {
    ag.fly_stage = FlyStage::kPath;
    const auto r = h.fly_path(ag.fly_points, ag.fly_profile);
    if (r != vehicles::CommandResult::kAccepted) {
      platform_failed(ag, std::string("path refused: ") + vehicles::to_string(r));
      return;
    }
    // When the reference reaches the goal (the controller switches to a hold on arrival).
    ag.ref_end_ns = now() + vehicles::seconds_to_ns_ceil(h.controller().path().duration_s());
    return;
  }
  if (ag.fly_stage == FlyStage::kPath) {
    // Arrived (the helicopter's criterion: close, slow, reference done). The model charges a
    // settling hover after every flight: hover out what is left of it.
    ag.fly_stage = FlyStage::kSettle;
    ag.leg.flown_s = seconds(now() - ag.fly_start_ns);
    const std::int64_t settle_end =
        ag.ref_end_ns + vehicles::seconds_to_ns_ceil(ag.model->hover_settle_s);
    const std::uint64_t id = ag.program_id;
    at(std::max(now(), settle_end), [this, a = &ag, id] {
      if (a->program_id != id || !a->alive || a->fly_stage != FlyStage::kSettle) return;
      fly_stage_done(*a);
    });
    return;
  }
  // Settled.
  ag.fly_stage = FlyStage::kNone;
  ag.nominal.position = ag.nominal_next.position;
  ag.nominal.airborne = true;
  ag.nominal.place = ag.nominal_next.place;
  if (ag.in_leg) {
    ag.leg.settled_s = seconds(now() - ag.fly_start_ns);
    result_.legs.push_back(ag.leg);
    ag.in_leg = false;
  }
  step_done(ag);
}

void Executor::check_flights() {
  for (const auto& name : team_) {
    Agent& ag = *agents_[name];
    if (!ag.alive) continue;
    auto& h = *ag.heli;
    if (h.failed()) {
      platform_failed(ag, std::string("flight failure: ") + vehicles::to_string(h.status()));
      continue;
    }
    if ((ag.fly_stage == FlyStage::kTakeoff || ag.fly_stage == FlyStage::kPath) &&
        h.status() == vehicles::FlightStatus::kSucceeded) {
      fly_stage_done(ag);
    }
  }
}

bool Executor::conditions_met(Agent& ag, NodeId n, std::int64_t* wake) const {
  *wake = kForever;
  auto pit = planned_.find(n);
  std::int64_t earliest = pit != planned_.end() ? pit->second.first : now();
  bool ok = true;
  auto cit = conditions_.find(n);
  if (cit != conditions_.end()) {
    for (const Condition& c : cit->second) {
      if (terminal(c.x) && status(c.x) != NodeStatus::kSucceeded) continue;  // aborted: dropped
      auto k = ag.known.find(c.x);
      std::optional<std::int64_t> t;
      if (k != ag.known.end())
        t = c.point == tst::TimePoint::kStart ? k->second.first : k->second.second;
      if (!t) {
        ok = false;
        continue;
      }
      earliest = std::max(earliest, *t + c.lag_ns);
    }
  }
  if (!ok) return false;
  if (earliest > now()) {
    *wake = earliest;
    return false;
  }
  return true;
}

void Executor::try_start(Agent& ag) {
  if (!ag.alive || ag.phase != Phase::kReady) return;
  std::int64_t wake = kForever;
  if (conditions_met(ag, ag.current, &wake)) {
    start_node(ag);
    return;
  }
  if (wake < kForever) {
    const std::uint64_t id = ag.program_id;
    at(wake, [this, a = &ag, id] {
      if (a->program_id == id) try_start(*a);
    });
  }
}

void Executor::start_node(Agent& ag) {
  const NodeId n = ag.current;
  ag.phase = Phase::kAction;
  ag.program = action_program(ag, n);
  ++ag.program_id;
  ag.pc = 0;
  // The model's prediction of the action itself (travel excluded), from where it is.
  const auto& nd = tst_.node(n);
  vehicles::ActionRequest req = delegation::action_request(nd);
  if (req.type == "fly-carrier" && cargo_->carrier(req.carrier)) {
    int k = 0;
    for (int i = 0; i < cargo_->carrier(req.carrier)->slot_count(); ++i)
      if (cargo_->ledger().box_in_slot(req.carrier, i)) ++k;
    req.boxes_in_carrier = k;
  }
  const auto est = pcm_->estimate(*ag.model, ag.nominal, req);
  predicted_duration_[n] = est.ok() ? est.duration_ns : 0;
  ag.after_current = est.ok() ? est.after : ag.nominal;
  set_st(n, NodeStatus::kRunning, rel(now()));
  learn(ag, n, true, now());
  if (log_) {
    nlohmann::ordered_json f = {{"node", nd.name}, {"platform", ag.name}, {"action", nd.action}};
    if (auto it = planned_.find(n); it != planned_.end()) {
      f["planned_ts_ns"] = it->second.first;
      f["planned_te_ns"] = it->second.second;
    }
    log_->line(now(), "node_start", f);
  }
  announce(ag, n, true, now());
  // Deadline projection: this node's delay carried to the planned makespan.
  if (auto it = planned_.find(n);
      it != planned_.end() && deadline_abs_ < kForever && !deadline_flagged_) {
    const std::int64_t delay = now() - it->second.first;
    const std::int64_t projected =
        t0_ + result_.planned_makespan_ns + std::max<std::int64_t>(0, delay);
    if (projected > deadline_abs_) {
      deadline_flagged_ = true;
      note_error(n, "deadline at risk: " + nd.name + " starts " + fmt_s(delay) +
                        " late, projected mission end " + fmt_s(rel(projected)) + " > deadline " +
                        fmt_s(rel(deadline_abs_)));
    }
  }
  run_program(ag);
}

void Executor::end_node(Agent& ag, NodeStatus st, const std::string& why) {
  const NodeId n = ag.current;
  if (n == tst::kNoNode) return;
  const auto& nd = tst_.node(n);
  set_st(n, st, rel(now()), why);
  if (!why.empty()) reasons_[n] = why;
  if (log_) {
    nlohmann::ordered_json f = {
        {"node", nd.name}, {"platform", ag.name}, {"status", std::string(tst::to_string(st))}};
    if (auto it = planned_.find(n); it != planned_.end()) {
      f["planned_ts_ns"] = it->second.first;
      f["planned_te_ns"] = it->second.second;
    }
    if (!why.empty()) f["text"] = why;
    log_->line(now(), "node_end", f);
    if (st != NodeStatus::kSucceeded)
      log_event("failure", nd.name + " " + std::string(tst::to_string(st)) + ": " + why);
  }
  ag.program.clear();
  ++ag.program_id;
  ag.fly_stage = FlyStage::kNone;
  ag.current = tst::kNoNode;
  if (!ag.queue.empty() && ag.queue.front() == n) ag.queue.pop_front();
  if (st == NodeStatus::kSucceeded) {
    learn(ag, n, false, now());
    announce(ag, n, false, now());
  }
  ag.phase = ag.alive ? Phase::kIdle : Phase::kDead;
  if (st != NodeStatus::kSucceeded) {
    pending_repairs_.push_back(n);
    return;  // the repair re-dispatches
  }
  if (ag.alive) dispatch(ag);
}

void Executor::platform_failed(Agent& ag, const std::string& why) {
  if (!ag.alive) return;
  ag.alive = false;
  ag.in_leg = false;
  const std::string text = ag.name + " lost: " + why;
  result_.execution_errors.push_back(fmt_s(rel(now())) + " " + text);
  if (log_) log_event("failure", text);
  // Everything it held is lost (the cargo system may already have done it this step).
  (void)cargo_->platform_lost(ag.name);
  log_custody();
  if (auto e = net_.find_endpoint("exec:" + ag.name))
    net_.set_endpoint_down(*e, des::Time::ns(std::max(now(), sim_.now().count_ns())),
                           des::Time::ns(kForever));
  NodeId failed = tst::kNoNode;
  if (ag.current != tst::kNoNode && ag.phase == Phase::kAction) {
    failed = ag.current;
    end_node(ag, NodeStatus::kFailed, why);
  } else {
    failed = ag.current != tst::kNoNode ? ag.current
                                        : (ag.queue.empty() ? tst::kNoNode : ag.queue.front());
    ag.current = tst::kNoNode;
    ag.program.clear();
    ++ag.program_id;
    if (failed != tst::kNoNode) pending_repairs_.push_back(failed);
  }
  ag.phase = Phase::kDead;
  // Its future nodes wait for the repair (they are re-allocated or aborted there).
  ag.queue.clear();
}

// ---------------------------------------------------------------------------------------------
// Knowledge over the network

void Executor::learn(Agent& ag, NodeId x, bool start, std::int64_t t) {
  auto& k = ag.known[x];
  if (start) {
    if (!k.first) k.first = t;
  } else {
    if (!k.second) k.second = t;
  }
}

void Executor::announce(Agent& ag, NodeId n, bool start, std::int64_t t) {
  const std::string text =
      std::string(start ? "started " : "done ") + tst_.node(n).name + " " + std::to_string(t);
  for (const auto& other : team_) {
    if (other == ag.name || !agents_[other]->alive) continue;
    sends_.push_back(std::make_unique<PendingSend>(PendingSend{other, text, 0, false}));
    PendingSend* p = sends_.back().get();
    send_exec(ag.name, p);
  }
}

void Executor::send_exec(const std::string& from, PendingSend* p) {
  Agent* a = agent(from);
  Agent* b = agent(p->to);
  if (!a || !b || !a->alive || !b->alive || p->acked) return;
  ++p->tries;
  ++result_.execution_messages;
  des::Message m{"execution", std::vector<std::uint8_t>(p->text.begin(), p->text.end())};
  if (sim_.now().count_ns() < now()) sim_.run_until(des::Time::ns(now()));
  net_.send(a->endpoint, b->endpoint, std::move(m));
  if (p->tries < kMaxRetransmits) {
    at(now() + kRetransmitNs, [this, from, p] { send_exec(from, p); });
  }
}

void Executor::on_exec_message(const std::string& to, const std::string& from,
                               const std::string& text) {
  Agent* ag = agent(to);
  if (!ag || !ag->alive) return;
  std::istringstream in(text);
  std::string verb, node;
  std::int64_t t = 0;
  in >> verb >> node >> t;
  if (verb == "ack") {
    for (auto& p : sends_)
      if (!p->acked && p->to == from && p->text == text.substr(4)) p->acked = true;
    return;
  }
  // Acknowledge (acks are not re-sent: the sender re-sends the original until one arrives).
  if (Agent* src = agent(from); src && src->alive) {
    const std::string ack = "ack " + text;
    ++result_.execution_messages;
    net_.send(ag->endpoint, src->endpoint,
              {"execution", std::vector<std::uint8_t>(ack.begin(), ack.end())});
  }
  const auto id = tst_.find(node);
  if (!id) return;
  learn(*ag, *id, verb == "started", t);
  if (ag->phase == Phase::kReady) try_start(*ag);
}

// ---------------------------------------------------------------------------------------------
// Monitoring and repair

bool Executor::terminal(NodeId n) const {
  const NodeStatus st = status(n);
  return st == NodeStatus::kSucceeded || st == NodeStatus::kFailed || st == NodeStatus::kAborted;
}

bool Executor::all_terminal() const {
  if (!pending_repairs_.empty()) return false;
  for (NodeId n : tst_.preorder()) {
    if (tst_.node(n).is_composite()) continue;
    const NodeStatus st = status(n);
    if (st == NodeStatus::kPending || st == NodeStatus::kRunning) return false;
  }
  return true;
}

void Executor::note_error(NodeId n, const std::string& text) {
  result_.record.note_error(n, rel(now()), text);
  result_.execution_errors.push_back(fmt_s(rel(now())) + " " + text);
  if (log_) log_event("failure", text);
}

void Executor::log_event(const std::string& kind, const std::string& text) {
  if (log_) log_->line(now(), "event", {{"kind", kind}, {"text", text}});
}

void Executor::monitor() {
  for (const auto& name : team_) {
    Agent& ag = *agents_[name];
    if (!ag.alive || ag.phase != Phase::kAction) continue;
    const NodeId n = ag.current;
    auto it = planned_.find(n);
    if (it == planned_.end() || late_flagged_.count(n)) continue;
    const std::int64_t dur = it->second.second - it->second.first;
    if (now() > it->second.second + opt_.late_tolerance_ns + dur / 10) {
      late_flagged_.insert(n);
      note_error(n, tst_.node(n).name + " late: planned end " + fmt_s(rel(it->second.second)) +
                        ", still running");
    }
  }
  if (!deadline_flagged_ && now() > deadline_abs_ && !all_terminal()) {
    deadline_flagged_ = true;
    note_error(tst_.root(), "mission deadline " + fmt_s(rel(deadline_abs_)) + " passed");
  }
  at(now() + kMonitorPeriodNs, [this] { monitor(); });
}

void Executor::log_custody() {
  const auto& h = cargo_->ledger().history();
  for (; custody_logged_ < h.size(); ++custody_logged_) {
    const auto& c = h[custody_logged_];
    if (!log_ || c.is_carrier) continue;
    std::string kind, where;
    switch (c.to.kind) {
      case carrier::Location::Kind::kPlace:
        kind = "place";
        where = c.to.holder;
        break;
      case carrier::Location::Kind::kSlot:
        kind = "slot";
        where = c.to.holder + ":" + std::to_string(c.to.slot);
        break;
      case carrier::Location::Kind::kPlatform:
        kind = "platform";
        where = c.to.holder;
        break;
      case carrier::Location::Kind::kLost:
        kind = "lost";
        break;
    }
    nlohmann::ordered_json f = {{"box", c.item}, {"kind", kind}, {"where", where}};
    if (const carrier::Box* b = cargo_->box(c.item)) {
      const Vector3d p = b->position();
      f["pos"] = {p.x(), p.y(), p.z()};
    }
    f["reason"] = c.reason;
    log_->line(std::max(c.t_ns, now()), "custody", f, 3);
  }
}

void Executor::repair(NodeId failed, const std::string& why) {
  const std::string failed_name = failed != tst::kNoNode ? tst_.node(failed).name : "";
  RepairOutcome rec;
  rec.t_ns = rel(now());
  rec.failed_node = failed_name;
  const auto& ledger = cargo_->ledger();
  for (const auto& b : boxes_) {
    auto w = ledger.where(b);
    if (w && w->kind == carrier::Location::Kind::kLost) rec.lost_boxes.push_back(b);
  }
  std::vector<std::string> live;
  for (const auto& n : team_)
    if (agents_[n]->alive) live.push_back(n);
  // Radio: the repair runs among the live platforms in contact with each other now (greedy, in
  // team order: endpoint up, links to every member so far up both ways). A platform cut off by
  // a radio loss or a partition cannot hear of the repair: it carries on with its plan, so its
  // nodes stay pinned to it (their times are re-planned) and it takes no new node.
  std::vector<std::string> contact, cut_off;
  {
    const des::Time tn = des::Time::ns(now());
    for (const auto& p : live) {
      const des::EndpointId e = agents_[p]->endpoint;
      bool ok = net_.endpoint_up(e, tn);
      for (const auto& q : contact) {
        const des::EndpointId f = agents_[q]->endpoint;
        ok = ok && net_.link_up(e, f, tn) && net_.link_up(f, e, tn);
      }
      (ok ? contact : cut_off).push_back(p);
    }
  }
  auto is_cut_off = [&](NodeId n) {
    auto it = owner_.find(n);
    return it != owner_.end() &&
           std::find(cut_off.begin(), cut_off.end(), it->second) != cut_off.end();
  };

  // What cannot be done any more.
  std::map<NodeId, std::string> impossible;
  auto lost_reason = [&](const std::string& item, bool is_carrier) {
    for (auto it = ledger.history().rbegin(); it != ledger.history().rend(); ++it)
      if (it->item == item && it->is_carrier == is_carrier &&
          it->to.kind == carrier::Location::Kind::kLost)
        return it->reason;
    return std::string("lost");
  };
  for (NodeId n : tst_.preorder()) {
    const auto& nd = tst_.node(n);
    if (nd.is_composite() || status(n) == NodeStatus::kSucceeded ||
        status(n) == NodeStatus::kRunning || status(n) == NodeStatus::kAborted)
      continue;
    const std::string box = text_param(nd, "box"), car = text_param(nd, "carrier");
    if (!box.empty()) {
      auto w = ledger.where(box);
      if (w && w->kind == carrier::Location::Kind::kLost) {
        impossible[n] = "box " + box + " " + lost_reason(box, false);
        continue;
      }
    }
    if (!car.empty() && nd.action == "fly-carrier") {
      auto w = ledger.where_carrier(car);
      if (w && w->kind == carrier::Location::Kind::kLost) {
        impossible[n] = "carrier " + car + " " + lost_reason(car, true);
        continue;
      }
    }
    if (is_cut_off(n)) continue;  // stays with its platform, which can do it
    bool capable = false;
    const auto caps = tst_.required_capabilities(n);
    for (const auto& p : contact) {
      bool ok = true;
      for (const auto& c : caps) ok = ok && agents_[p]->model->has(c);
      capable = capable || ok;
    }
    if (!capable) {
      std::string need;
      for (const auto& c : caps) need += (need.empty() ? "" : ", ") + c;
      impossible[n] = std::string(contact.size() < live.size() ? "no live platform in radio contact"
                                                               : "no live platform") +
                      " can do " + nd.action + " (needs " + need + ")";
    }
  }
  // In a sequence, everything after a child that cannot be done cannot be done either.
  for (bool changed = true; changed;) {
    changed = false;
    for (NodeId p : tst_.preorder()) {
      const auto& pn = tst_.node(p);
      if (pn.kind != tst::NodeKind::kSequence) continue;
      std::string blocker;
      for (NodeId c : pn.children) {
        if (!blocker.empty()) {
          for (NodeId d : tst_.subtree(c)) {
            if (tst_.node(d).is_composite() || impossible.count(d) || terminal(d) ||
                status(d) == NodeStatus::kRunning)
              continue;
            impossible[d] = "comes after " + blocker + ", which cannot be done";
            changed = true;
          }
          continue;
        }
        for (NodeId d : tst_.subtree(c)) {
          if (impossible.count(d) || status(d) == NodeStatus::kAborted) {
            blocker = tst_.node(d).name;
            break;
          }
        }
      }
    }
  }
  for (const auto& [n, reason] : impossible) {
    rec.impossible.emplace_back(tst_.node(n).name, reason);
    reasons_[n] = reason;
    if (status(n) == NodeStatus::kFailed) {
      result_.record.note_error(n, rel(now()), reason);
      continue;
    }
    set_st(n, NodeStatus::kAborted, rel(now()), reason);
    if (log_) {
      nlohmann::ordered_json f = {{"node", tst_.node(n).name},
                                  {"platform", owner_.count(n) ? owner_[n] : std::string()},
                                  {"status", "aborted"},
                                  {"text", reason}};
      log_->line(now(), "node_end", f);
    }
  }
  // The failed node itself stays failed in the record; a fresh copy of it is re-allocated
  // when still possible (its status goes back to pending for the new attempt).
  std::map<NodeId, delegation::FixedNode> fixed;
  tst::Tst rt = tst_;
  std::vector<NodeId> todo;
  for (NodeId n : tst_.preorder()) {
    const auto& nd = tst_.node(n);
    if (nd.is_composite()) continue;
    const NodeStatus st = status(n);
    const auto* e = result_.record.find(n);
    if (st == NodeStatus::kSucceeded && e && e->actual_ts_ns && e->actual_te_ns) {
      fixed[n] = {owner_[n], *e->actual_ts_ns, *e->actual_te_ns};
    } else if (st == NodeStatus::kRunning && e && e->actual_ts_ns) {
      const std::int64_t end = std::max(rel(now()), *e->actual_ts_ns + predicted_duration_[n]);
      fixed[n] = {owner_[n], *e->actual_ts_ns, end};
    } else if (st == NodeStatus::kAborted || impossible.count(n)) {
      if (rt.contains(n)) rt.remove_subtree(n);
    } else if (is_cut_off(n)) {
      // Stays with its platform; when it will happen is for the new schedule to say (it may
      // be waiting, e.g. for news it cannot receive).
      delegation::FixedNode f;
      f.platform = owner_[n];
      f.times = false;
      fixed[n] = f;
    } else {
      todo.push_back(n);
    }
  }
  // Composites left without children go too.
  for (bool changed = true; changed;) {
    changed = false;
    for (NodeId n : rt.preorder()) {
      if (rt.node(n).is_composite() && rt.node(n).children.empty()) {
        if (n == rt.root()) break;
        rt.remove_subtree(n);
        changed = true;
        break;
      }
    }
  }
  delegation::AllocationResult r;
  r.status = delegation::AllocationStatus::kNoAllocation;
  if (!todo.empty() && !rt.empty() && !contact.empty()) {
    // Every platform flying the mission now answers to the mission operator (borrowed ones
    // included), which runs the repair.
    const std::string mission_op =
        !opt_.config.mission_operator.empty()
            ? opt_.config.mission_operator
            : (s_.operators.empty() ? std::string() : s_.operators[0].name);
    std::vector<delegation::TeamMember> team;
    for (const auto& p : contact) {
      delegation::TeamMember m;
      m.model = *agents_[p]->model;
      const Agent& ag = *agents_[p];
      m.start = ag.phase == Phase::kAction ? ag.after_current : ag.nominal;
      m.operator_name = mission_op.empty() ? m.model.operator_name : mission_op;
      team.push_back(std::move(m));
    }
    // Platforms out of radio contact keep their plan: unavailable members holding their
    // pinned nodes, from where they are now.
    for (const auto& p : cut_off) {
      delegation::TeamMember m;
      m.model = *agents_[p]->model;
      const Agent& ag = *agents_[p];
      m.start = ag.phase == Phase::kAction ? ag.after_current : ag.nominal;
      m.operator_name = m.model.operator_name;
      m.available = false;
      team.push_back(std::move(m));
    }
    // Platforms that are gone but did nodes that stay pinned (done before the failure) take
    // part as unavailable members, so the pinned nodes keep their platform.
    for (const auto& [n, f] : fixed) {
      (void)n;
      if (std::find(live.begin(), live.end(), f.platform) != live.end()) continue;
      if (std::any_of(team.begin(), team.end(),
                      [&](const delegation::TeamMember& t) { return t.model.name == f.platform; }))
        continue;
      const Agent& ag = *agents_[f.platform];
      delegation::TeamMember m;
      m.model = *ag.model;
      m.model.home_place.reset();
      m.start = ag.nominal;
      m.operator_name = m.model.operator_name;
      m.available = false;
      team.push_back(std::move(m));
    }
    std::vector<delegation::OperatorSpec> ops;
    for (const auto& o : s_.operators) ops.push_back({o.name, {}});
    delegation::AllocationConfig cfg = opt_.config;
    cfg.on_check = {};
    auto fn = opt_.reallocate ? opt_.reallocate : ReallocateFn(&delegation::reallocate);
    if (sim_.now().count_ns() < now()) sim_.run_until(des::Time::ns(now()));
    tst::Tst with_deadline = rt;
    if (result_.deadline_ns) (void)with_deadline.add_deadline(*result_.deadline_ns);
    const des::Time t_rel = des::Time::ns(rel(now()));
    // In place: a node not started keeps its platform when that one is alive and in contact
    // (its times are re-planned); only the failed node and the nodes of lost platforms are
    // auctioned.
    std::map<NodeId, delegation::FixedNode> kept = fixed;
    for (NodeId n : todo) {
      auto it = owner_.find(n);
      if (n == failed || it == owner_.end() ||
          std::find(contact.begin(), contact.end(), it->second) == contact.end())
        continue;
      delegation::FixedNode f;
      f.platform = it->second;
      f.times = false;
      kept[n] = f;
    }
    // One approach on a simulator and network: the operator's deadline first, without it when
    // no allocation meets it; in place falls back to from-scratch when it finds nothing.
    struct Attempt {
      delegation::AllocationResult r;
      bool dropped_deadline = false;
      bool fell_back = false;
    };
    auto attempt = [&](RepairMode m, des::Simulator& sim, des::Network& net) {
      Attempt a;
      for (const RepairMode step : {m, RepairMode::kFromScratch}) {
        const auto& pins = step == RepairMode::kInPlace ? kept : fixed;
        a.r = delegation::AllocationResult{};
        a.r.status = delegation::AllocationStatus::kNoAllocation;
        a.dropped_deadline = false;
        if (result_.deadline_ns)
          a.r = fn(sim, net, with_deadline, pins, t_rel, team, ops, *s_.cost_model, cfg);
        if (a.r.status != delegation::AllocationStatus::kAllocated) {
          a.dropped_deadline = result_.deadline_ns.has_value();
          a.r = fn(sim, net, rt, pins, t_rel, team, ops, *s_.cost_model, cfg);
        }
        if (a.r.status == delegation::AllocationStatus::kAllocated ||
            step == RepairMode::kFromScratch)
          break;
        a.fell_back = true;
      }
      return a;
    };
    const RepairMode mode = opt_.repair.value_or(s_.execution.repair);
    rec.mode = mode;
    Attempt chosen = attempt(mode, sim_, net_);
    r = chosen.r;
    rec.fell_back = chosen.fell_back;
    const bool dropped_deadline = chosen.dropped_deadline;
    const bool allocated = r.status == delegation::AllocationStatus::kAllocated;
    // The problem the answer solved: the remaining TST (with the deadline unless dropped) and
    // the pins of the approach that answered.
    const tst::Tst& solved = dropped_deadline || !result_.deadline_ns ? rt : with_deadline;
    const auto& pins = mode == RepairMode::kInPlace && !chosen.fell_back ? kept : fixed;
    if (allocated) rec.makespan_s = seconds(r.makespan_ns);
    // What the other approach would have given: computed aside on a loss-free copy of the
    // allocation's network (the protocol's answer does not depend on losses), never flown.
    if (opt_.repair_counterfactual && allocated) {
      if (chosen.fell_back) {
        rec.other_makespan_s = rec.makespan_s;  // from-scratch is what answered
      } else {
        des::Simulator aside;
        des::LinkModel link = cfg.link;
        link.loss = link.duplication = link.reorder = 0.0;
        des::Network aside_net(aside, des::RandomStream::derive(opt_.seed, "repair-aside"), link);
        const RepairMode other =
            mode == RepairMode::kInPlace ? RepairMode::kFromScratch : RepairMode::kInPlace;
        const Attempt o = attempt(other, aside, aside_net);
        if (o.r.status == delegation::AllocationStatus::kAllocated &&
            o.dropped_deadline == dropped_deadline)
          rec.other_makespan_s = seconds(o.r.makespan_ns);
      }
    }
    // The optimum of the remaining problem (unpinned: either approach's answer is one of its
    // allocations), by the independent brute force, when the problem is small.
    if (allocated && opt_.regret_max_nodes > 0 &&
        static_cast<int>(todo.size()) <= opt_.regret_max_nodes) {
      const verify::Problem whole = repair_problem(solved, fixed, rel(now()), team, *s_.cost_model);
      verify::BruteForceOptions bo;
      bo.max_steps = opt_.regret_max_steps;
      const verify::BruteForceResult best = verify::brute_force(whole, bo);
      if (best.feasible()) {
        rec.optimum_s = seconds(best.best_makespan_ns);
        rec.regret_s = *rec.makespan_s - *rec.optimum_s;
      }
    }
    // The independent verifier checks the repair against the problem it posed; a repair that
    // finds none says why.
    if (opt_.verify) {
      const verify::Problem problem =
          repair_problem(solved, pins, rel(now()), team, *s_.cost_model);
      if (!r.schedule.empty()) {
        const verify::Verdict v = verify::verify(problem, answer_of(r));
        rec.verified = v.ok();
        if (!v.ok()) rec.verification = v.text;
        if (!v.ok() && result_.verification_failure.empty())
          result_.verification_failure = "repair after " + failed_name + ": " + v.text;
      }
      if (r.status == delegation::AllocationStatus::kNoAllocation) {
        const verify::Explanation e =
            verify::explain_no_allocation(problem, failure_hint(r, *problem.tst));
        rec.reason = verify::to_json(e, *problem.tst);
        rec.text += "no allocation: " + e.text + "; ";
      }
    }
    if (opt_.trace) net_.set_trace(opt_.trace);
    // Re-attach our receivers (the protocol resets the endpoints it used).
    for (const auto& name : team_) {
      net_.set_receiver(agents_[name]->endpoint, [this, name](const des::Delivery& d) {
        const std::string from = net_.endpoint_name(d.from).substr(5);
        std::string text(d.message.payload.begin(), d.message.payload.end());
        at(d.received.count_ns(), [this, name, from, text] { on_exec_message(name, from, text); });
      });
    }
    rec.status = std::string(delegation::to_string(r.status));
    if (r.status == delegation::AllocationStatus::kAllocated) {
      if (dropped_deadline) rec.text = "deadline dropped: no allocation meets it; ";
      for (NodeId n : todo) {
        auto it = r.allocation.find(n);
        if (it == r.allocation.end()) continue;
        rec.reallocated.emplace_back(tst_.node(n).name, it->second);
        if (status(n) == NodeStatus::kFailed) {
          result_.record.note_repair(n, rel(now()), "re-allocated to " + it->second);
          set_st(n, NodeStatus::kPending, rel(now()));
        }
      }
      // Everyone in contact learns what the protocol carried: the nodes done so far. Those out
      // of contact hear it from the first platform in contact, as execution messages re-sent
      // until their radio is back.
      for (const auto& p : contact)
        for (const auto& [n, f] : fixed)
          if (status(n) == NodeStatus::kSucceeded) {
            learn(*agents_[p], n, true, t0_ + f.start_ns);
            learn(*agents_[p], n, false, t0_ + f.end_ns);
          }
      for (const auto& p : cut_off)
        for (const auto& [n, f] : fixed)
          if (status(n) == NodeStatus::kSucceeded && owner_[n] != p) {
            for (const bool start : {true, false}) {
              const std::string text = std::string(start ? "started " : "done ") +
                                       tst_.node(n).name + " " +
                                       std::to_string(t0_ + (start ? f.start_ns : f.end_ns));
              sends_.push_back(std::make_unique<PendingSend>(PendingSend{p, text, 0, false}));
              send_exec(contact.front(), sends_.back().get());
            }
          }
      apply_plan(r, false);
    }
  } else {
    rec.status = todo.empty()      ? "nothing-left"
                 : live.empty()    ? "no-live-platform"
                 : contact.empty() ? "no-platform-in-radio-contact"
                                   : "nothing-left";
  }
  for (const auto& p : cut_off) {
    std::string mine;
    for (const auto& [n, f] : fixed)
      if (f.platform == p && status(n) == NodeStatus::kPending)
        mine += (mine.empty() ? "" : " ") + tst_.node(n).name;
    rec.text += p + " out of radio contact" + (mine.empty() ? "" : ", keeps " + mine) + "; ";
  }
  if (rec.status != "allocated") {
    for (NodeId n : todo) {
      const std::string reason =
          "not re-allocated after the failure of " + failed_name + " (" + rec.status + ")";
      reasons_[n] = reason;
      rec.impossible.emplace_back(tst_.node(n).name, reason);
      if (status(n) == NodeStatus::kFailed) {
        result_.record.note_error(n, rel(now()), reason);
        continue;
      }
      set_st(n, NodeStatus::kAborted, rel(now()), reason);
      if (log_)
        log_->line(now(), "node_end",
                   {{"node", tst_.node(n).name},
                    {"platform", owner_.count(n) ? owner_[n] : std::string()},
                    {"status", "aborted"},
                    {"text", reason}});
    }
    for (const auto& [name, ag] : agents_) {
      ag->queue.clear();
      if (ag->alive && ag->phase != Phase::kAction) ag->phase = Phase::kDone;
    }
  }
  rec.text += why + ": " + std::to_string(rec.reallocated.size()) + " node(s) re-allocated, " +
              std::to_string(rec.impossible.size()) + " cannot be done";
  if (failed != tst::kNoNode) result_.record.note_repair(failed, rel(now()), rec.text);
  if (log_) {
    nlohmann::ordered_json re = nlohmann::ordered_json::array(),
                           im = nlohmann::ordered_json::array();
    for (const auto& [n, p] : rec.reallocated) re.push_back({{"node", n}, {"platform", p}});
    for (const auto& [n, why2] : rec.impossible) im.push_back({{"node", n}, {"reason", why2}});
    log_->line(now(), "repair",
               {{"failed_node", failed_name},
                {"status", rec.status},
                {"reallocated", re},
                {"lost_boxes", rec.lost_boxes},
                {"impossible", im},
                {"text", rec.text},
                {"verified", rec.verified ? nlohmann::ordered_json(*rec.verified) : nullptr},
                {"mode", to_string(rec.mode)},
                {"makespan_s", opt_seconds(rec.makespan_s)},
                {"other_makespan_s", opt_seconds(rec.other_makespan_s)},
                {"optimum_s", opt_seconds(rec.optimum_s)},
                {"regret_s", opt_seconds(rec.regret_s)}});
    log_event("repair", "repair after " + failed_name + ": " + rec.text);
  }
  result_.repairs.push_back(std::move(rec));
}

// ---------------------------------------------------------------------------------------------
// Main loop

void Executor::sample_poses() {
  if (!log_ || !log_->keeps_samples()) return;  // execution.log_level below "full"
  const std::int64_t t = now();
  for (const auto& name : team_) {
    Agent& ag = *agents_[name];
    auto& h = *ag.heli;
    const auto mode = h.mode();
    const bool moving =
        mode != vehicles::FlightMode::kLanded && mode != vehicles::FlightMode::kFailed;
    const bool falling = mode == vehicles::FlightMode::kFailed && h.velocity().norm() > 0.01;
    if (moving) ag.rotor = std::fmod(ag.rotor + 30.0 * seconds(sample_period_), 2 * M_PI);
    if (!moving && !falling && ag.logged_once && mode == ag.last_mode) continue;
    ag.logged_once = true;
    ag.last_mode = mode;
    const Vector3d p = h.position(), v = h.velocity();
    const Eigen::Quaterniond q = h.orientation();
    const double pos[3] = {p.x(), p.y(), p.z()}, vel[3] = {v.x(), v.y(), v.z()};
    const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
    const std::string node = ag.phase == Phase::kAction && ag.current != tst::kNoNode
                                 ? tst_.node(ag.current).name
                                 : std::string();
    log_->pose(t, name, pos, quat, vel, ag.rotor, node);
  }
  for (const auto& c : carriers_) {
    const carrier::Carrier* car = cargo_->carrier(c);
    if (!car) continue;
    const bool attached = car->host() != nullptr;
    bool& was = carrier_attached_[c];
    if (!attached && !was && t != t0_) continue;
    was = attached;
    const Vector3d p = car->position();
    const Eigen::Quaterniond q = car->orientation();
    const double pos[3] = {p.x(), p.y(), p.z()}, quat[4] = {q.w(), q.x(), q.y(), q.z()};
    log_->carrier_pose(t, c, pos, quat, car->host() ? car->host()->name() : std::string());
  }
}

void Executor::main_loop() {
  const std::int64_t limit = t0_ + opt_.max_duration_ns;
  const auto wall0 = std::chrono::steady_clock::now();
  while (!all_terminal() && now() < limit) {
    if (!pending_repairs_.empty() && !repairing_) {
      repairing_ = true;
      const NodeId f = pending_repairs_.front();
      pending_repairs_.erase(pending_repairs_.begin());
      if (repairs_ < opt_.max_repairs) {
        ++repairs_;
        repair(f, "failure of " + (f != tst::kNoNode ? tst_.node(f).name : std::string("?")));
      } else {
        repair(f, "repair limit reached");
      }
      repairing_ = false;
      continue;
    }
    std::int64_t target = std::min(limit, next_sample_);
    if (!agenda_.empty()) target = std::min(target, agenda_.top().t);
    const std::int64_t tn = sim_.next_event_time().count_ns();
    target = std::min(target, tn);
    if (target > now()) {
      const auto r = world_->advance_to_ns(target, true);
      result_.physics_steps += r.steps;
    }
    const std::int64_t t = now();
    if (sim_.now().count_ns() < t) sim_.run_until(des::Time::ns(t));
    check_flights();
    log_custody();
    while (!agenda_.empty() && agenda_.top().t <= t) {
      auto f = std::move(const_cast<Item&>(agenda_.top()).f);
      agenda_.pop();
      f();
    }
    if (t >= next_sample_) {
      sample_poses();
      while (next_sample_ <= t) next_sample_ += sample_period_;
    }
  }
  result_.physics_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

void Executor::finish() {
  result_.completed = all_terminal();
  if (!result_.completed)
    result_.stop_reason = "stopped by the simulation cap (" + fmt_s(opt_.max_duration_ns) +
                          " of mission time) with nodes left undone";
  for (const auto& [n, st] : status_) {
    const auto* e = result_.record.find(n);
    if (e && e->status != st) result_.record.at(n).status = st;  // e.g. kRepaired, then failed
  }
  result_.physics_sim_s = seconds(now() - t0_);
  bool all_ok = result_.completed;
  std::int64_t makespan = 0;
  for (NodeId n : tst_.preorder()) {
    const auto& nd = tst_.node(n);
    if (nd.is_composite()) continue;
    NodeOutcome o;
    o.node = n;
    o.name = nd.name;
    o.action = nd.action;
    o.platform = owner_.count(n) ? owner_[n] : std::string();
    o.status = status(n);
    if (o.status == NodeStatus::kPending || o.status == NodeStatus::kRunning) {
      reasons_.try_emplace(n, "mission stopped");
      result_.undone.push_back(nd.name + " (" + std::string(tst::to_string(o.status)) + ")");
    }
    if (auto it = planned_.find(n); it != planned_.end()) {
      o.planned_ts_ns = rel(it->second.first);
      o.planned_te_ns = rel(it->second.second);
    }
    if (const auto* e = result_.record.find(n)) {
      o.actual_ts_ns = e->actual_ts_ns;
      o.actual_te_ns = e->actual_te_ns;
      if (o.status == NodeStatus::kSucceeded && e->actual_te_ns)
        makespan = std::max(makespan, *e->actual_te_ns);
    }
    if (auto it = reasons_.find(n); it != reasons_.end()) o.reason = it->second;
    all_ok = all_ok && o.status == NodeStatus::kSucceeded;
    result_.nodes.push_back(o);
  }
  result_.all_succeeded = all_ok;
  result_.makespan_ns = makespan;
  const auto& ledger = cargo_->ledger();
  for (const auto& b : boxes_) {
    const auto w = ledger.where(b);
    if (!w) continue;
    result_.box_final[b] = carrier::to_string(*w);
    if (w->kind == carrier::Location::Kind::kLost) {
      result_.boxes_lost.push_back(b);
    } else if (w->kind == carrier::Location::Kind::kPlace) {
      const world::Place* p = s_.places.find(w->holder);
      if (p && p->kind == world::PlaceKind::kSurvivor) result_.boxes_delivered.push_back(b);
    }
  }
  // Cost-model error per action type: actual ts..te against the model's duration.
  std::map<std::string, std::vector<double>> errs;
  for (const auto& o : result_.nodes) {
    if (o.status != NodeStatus::kSucceeded || !o.actual_ts_ns || !o.actual_te_ns) continue;
    const auto it = predicted_duration_.find(o.node);
    if (it == predicted_duration_.end() || it->second <= 0) continue;
    const double actual = seconds(*o.actual_te_ns - *o.actual_ts_ns);
    const double pred = seconds(it->second);
    errs[o.action].push_back(100.0 * (actual - pred) / pred);
  }
  for (const auto& l : result_.legs) {
    if (l.predicted_motion_s > 0)
      errs["leg:" + l.load].push_back(100.0 * (l.flown_s - l.predicted_motion_s) /
                                      l.predicted_motion_s);
  }
  for (const auto& [type, v] : errs) {
    ActionTypeError e;
    e.action = type;
    e.count = static_cast<int>(v.size());
    double sum = 0;
    for (double x : v) {
      sum += x;
      e.max_abs_error_pct = std::max(e.max_abs_error_pct, std::abs(x));
    }
    e.mean_error_pct = sum / static_cast<double>(v.size());
    result_.action_errors.push_back(e);
  }
}

ExecutionResult Executor::run() {
  setup();
  // Physics catches up with the DES clock (everyone is landed), then the plan starts.
  (void)world_->advance_to_ns(t0_);
  t0_ = now();  // a step boundary
  result_.start_ns = t0_;
  next_sample_ = t0_;
  result_.planned_makespan_ns = alloc_.makespan_ns;
  {
    world_->set_step_observer([this](std::int64_t t) {
      if (opt_.check_custody_every_step) {
        // Every step is verified; the full check runs when the ledger changed since the last
        // one (its state, and so its invariant, only changes with its version).
        ++result_.custody_checks;
        const auto& ledger = cargo_->ledger();
        if (ledger.version() != custody_checked_version_) {
          custody_checked_version_ = ledger.version();
          std::string why;
          if (!ledger.check(&why) && result_.custody_violation.empty())
            result_.custody_violation = fmt_s(rel(t)) + ": " + why;
        }
      }
      for (Agent* a : team_agents_) {
        Agent& ag = *a;
        if (ag.in_leg && ag.fly_stage == FlyStage::kPath)
          ag.leg.min_clearance_m = std::min(ag.leg.min_clearance_m, ag.heli->ground_clearance_m());
      }
      if (opt_.on_step) opt_.on_step(cargo_->ledger(), t);
    });
  }
  // Initial custody lines.
  log_custody();
  if (opt_.trace) net_.set_trace(opt_.trace);
  apply_plan(alloc_, true);
  if (log_) {
    nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
    for (const auto& sn : alloc_.schedule) {
      nodes.push_back(
          {{"node", sn.name},
           {"name", sn.name},
           {"platform", sn.platform},
           {"action", tst_.contains(sn.node) ? tst_.node(sn.node).action : std::string()},
           {"ts_ns", t0_ + sn.start_ns},
           {"te_ns", t0_ + sn.end_ns}});
    }
    log_->line(t0_, "schedule", {{"nodes", nodes}});
    log_event("info", "execution starts");
  }
  for (const auto& name : team_) at(t0_, [this, a = agents_[name].get()] { dispatch(*a); });
  at(t0_ + kMonitorPeriodNs, [this] { monitor(); });
  main_loop();
  finish();
  return std::move(result_);
}

}  // namespace

std::optional<bool> ExecutionResult::met_deadline(std::string* why) const {
  if (!deadline_ns) return std::nullopt;
  std::string reason;
  if (!completed) {
    reason = "the mission did not complete: " + stop_reason;
  } else if (!all_succeeded) {
    std::string failed;
    for (const auto& n : nodes)
      if (n.status != tst::NodeStatus::kSucceeded)
        failed +=
            (failed.empty() ? "" : ", ") + n.name + " " + std::string(tst::to_string(n.status));
    reason = "the mission did not succeed (" + failed + ")";
  } else if (makespan_ns > *deadline_ns) {
    reason = "makespan " + fmt_s(makespan_ns) + " after the deadline " + fmt_s(*deadline_ns);
  }
  if (why) *why = reason;
  return reason.empty();
}

nlohmann::ordered_json ExecutionResult::to_json(bool with_performance) const {
  using oj = nlohmann::ordered_json;
  auto opt_s = [](const std::optional<std::int64_t>& v) -> oj {
    return v ? oj(seconds(*v)) : oj(nullptr);
  };
  oj j;
  j["status"] =
      completed ? (all_succeeded ? "succeeded" : "completed-with-failures") : "incomplete";
  j["makespan_s"] = seconds(makespan_ns);
  j["planned_makespan_s"] = seconds(planned_makespan_ns);
  j["deadline_s"] = deadline_ns ? oj(seconds(*deadline_ns)) : oj(nullptr);
  std::string deadline_why;
  const auto met = met_deadline(&deadline_why);
  j["met_deadline"] = met ? oj(*met) : oj(nullptr);
  if (met && !*met) j["deadline_reason"] = deadline_why;
  if (!completed) j["stopped"] = {{"reason", stop_reason}, {"undone", undone}};
  oj nodes_j = oj::array();
  for (const auto& n : nodes) {
    oj e;
    e["node"] = n.name;
    e["action"] = n.action;
    e["platform"] = n.platform;
    e["status"] = std::string(tst::to_string(n.status));
    e["planned_start_s"] = opt_s(n.planned_ts_ns);
    e["planned_end_s"] = opt_s(n.planned_te_ns);
    e["actual_start_s"] = opt_s(n.actual_ts_ns);
    e["actual_end_s"] = opt_s(n.actual_te_ns);
    e["delay_s"] = n.actual_te_ns && n.planned_te_ns
                       ? oj(seconds(*n.actual_te_ns - *n.planned_te_ns))
                       : oj(nullptr);
    if (!n.reason.empty()) e["reason"] = n.reason;
    nodes_j.push_back(e);
  }
  j["nodes"] = nodes_j;
  oj boxes;
  boxes["delivered"] = boxes_delivered;
  boxes["lost"] = boxes_lost;
  oj fin = oj::object();
  for (const auto& [b, w] : box_final) fin[b] = w;
  boxes["final"] = fin;
  j["boxes"] = boxes;
  oj f = oj::array();
  for (const auto& x : faults)
    f.push_back(
        {{"t_s", seconds(x.t_ns)}, {"kind", x.kind}, {"target", x.target}, {"text", x.text}});
  j["faults"] = f;
  oj r = oj::array();
  for (const auto& x : repairs) {
    oj re = oj::array(), im = oj::array();
    for (const auto& [n, p] : x.reallocated) re.push_back({{"node", n}, {"platform", p}});
    for (const auto& [n, why] : x.impossible) im.push_back({{"node", n}, {"reason", why}});
    r.push_back({{"t_s", seconds(x.t_ns)},
                 {"failed_node", x.failed_node},
                 {"status", x.status},
                 {"reallocated", re},
                 {"impossible", im},
                 {"lost_boxes", x.lost_boxes},
                 {"text", x.text},
                 {"mode", to_string(x.mode)},
                 {"fell_back", x.fell_back},
                 {"makespan_s", opt_seconds(x.makespan_s)},
                 {"other_makespan_s", opt_seconds(x.other_makespan_s)},
                 {"optimum_s", opt_seconds(x.optimum_s)},
                 {"regret_s", opt_seconds(x.regret_s)}});
  }
  j["repairs"] = r;
  j["execution_errors"] = execution_errors;
  oj ce = oj::array();
  for (const auto& e : action_errors)
    ce.push_back({{"type", e.action},
                  {"count", e.count},
                  {"mean_error_pct", e.mean_error_pct},
                  {"max_abs_error_pct", e.max_abs_error_pct}});
  j["cost_model_error"] = ce;
  oj legs_j = oj::array();
  for (const auto& l : legs)
    legs_j.push_back({{"platform", l.platform},
                      {"node", l.node},
                      {"action", l.action},
                      {"load", l.load},
                      {"predicted_s", l.predicted_s},
                      {"predicted_motion_s", l.predicted_motion_s},
                      {"flown_s", l.flown_s},
                      {"settled_s", l.settled_s},
                      {"length_m", l.path_length_m},
                      {"min_clearance_m", l.min_clearance_m}});
  j["legs"] = legs_j;
  j["custody"] = {{"checks", custody_checks}, {"violation", custody_violation}};
  j["execution_messages"] = execution_messages;
  oj phys;
  phys["steps"] = physics_steps;
  phys["sim_time_s"] = physics_sim_s;
  if (with_performance) {
    phys["wall_time_s"] = physics_wall_s;
    phys["realtime_factor"] = physics_wall_s > 0 ? physics_sim_s / physics_wall_s : 0.0;
  }
  j["physics"] = phys;
  return j;
}

ExecutionResult execute_mission(const Scenario& s, const delegation::AllocationResult& allocation,
                                des::Simulator& sim, des::Network& net, MissionLogWriter* log,
                                const ExecutionOptions& options) {
  Executor ex(s, allocation, sim, net, log, options);
  return ex.run();
}

}  // namespace tstsim::scenarios
