#pragma once
// Random allocation scenarios on table cost models and their bridge to the independent verifier
// (delegation/verify/): the problem as the verifier reads it, the agents' answer as it checks
// it, and the exhaustive search (verify::brute_force) every verdict and optimum is compared
// with. Shared by the delegation tests and the verifier's own tests.
//
// Generators: random_scenario (small, metric, one action type; the seeds the older tests rely
// on) and rich_scenario (up to 10 actions and 4 platforms, several action types and
// capabilities, nested sequence/concurrent nodes, synchronization and precedence between
// branches, deadlines; families with metric, non-metric and load-dependent travel).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/verify/brute_force.h"
#include "delegation/verify/network.h"
#include "delegation/verify/verifier.h"
#include "des/random.h"
#include "tst/tst.h"
#include "vehicles/cost/table_cost_model.h"

namespace tstsim::delegation::testing {

/// The allocation settings the protocol tests share: 5 ms latency, 1 MB/s links, no trace.
inline AllocationConfig test_config(Strategy s, Backtracking b, std::uint64_t seed) {
  AllocationConfig c;
  c.strategy = s;
  c.backtracking = b;
  c.seed = seed;
  c.link.base_latency = des::Time::ms(5);
  c.link.bandwidth_bytes_per_s = 1e6;
  c.record_trace = false;
  return c;
}

struct Scenario {
  tst::Tst tst;
  std::vector<TeamMember> team;
  vehicles::TableCostModel cost;
  /// A cost model used instead of `cost` (e.g. load-dependent travel), shared by copies.
  std::shared_ptr<const vehicles::CostModel> model_override;
  /// The cost model the brute force reads, when not model(): for a non-metric table, a table
  /// with the brute force's own metric closure of the raw travel times (Floyd-Warshall).
  std::shared_ptr<const vehicles::CostModel> brute_force_model;
  [[nodiscard]] const vehicles::CostModel& model() const {
    return model_override ? *model_override : cost;
  }
};

/// The operator's constraints in force at the end of a run, as the test knows them (it wrote
/// the script), and a repair's pinned nodes and `now`.
struct InForce {
  std::optional<std::int64_t> deadline_ns;
  std::vector<tst::TemporalConstraint> added;
  std::map<tst::NodeId, FixedNode> fixed;
  std::int64_t now_ns = 0;
};

/// The problem as the verifier reads it: every member of the scenario's team (available ones
/// may take nodes).
inline verify::Problem problem_of(const Scenario& sc, const InForce& f = {}) {
  verify::Problem p;
  p.tst = &sc.tst;
  p.cost = &sc.model();
  for (const auto& m : sc.team) p.team.push_back({m.model, m.start, m.available});
  p.deadline_ns = f.deadline_ns;
  for (const auto& c : f.added) p.added.push_back({c, sc.tst.format_constraint(c)});
  for (const auto& [n, x] : f.fixed)
    p.pinned[n] = {x.platform, x.times, x.start_ns, x.end_ns, x.members};
  p.now_ns = f.now_ns;
  return p;
}

/// The agents' answer as the verifier reads it.
inline verify::Answer answer_of(const AllocationResult& r) {
  verify::Answer a;
  a.platform_of = r.allocation;
  a.members_of = r.members;  // coalition nodes
  a.timelines = r.timelines;
  for (const auto& s : r.schedule) a.times[s.node] = {s.start_ns, s.end_ns};
  a.completion_ns = r.platform_completion_ns;
  a.makespan_ns = r.makespan_ns;
  return a;
}

/// The verifier's verdict on an allocation the agents returned.
inline verify::Verdict verify_answer(const Scenario& sc, const AllocationResult& r,
                                     const InForce& f = {}) {
  return verify::verify(problem_of(sc, f), answer_of(r));
}

struct BruteForce {
  bool feasible = false;
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  std::uint64_t evaluated = 0;  ///< complete allocations evaluated
  std::uint64_t steps = 0;      ///< appends tried
  bool budget_hit = false;
};

/// verify::brute_force on the scenario (optimum: max(completions, te(root))).
inline BruteForce brute_force(const Scenario& sc, const InForce& f, std::uint64_t max_steps = 0) {
  verify::BruteForceOptions o;
  o.max_steps = max_steps;
  verify::Problem p = problem_of(sc, f);
  if (sc.brute_force_model) p.cost = sc.brute_force_model.get();
  const verify::BruteForceResult r = verify::brute_force(p, o);
  BruteForce out;
  out.feasible = r.feasible();
  if (out.feasible) out.best = r.best_makespan_ns;
  out.evaluated = r.leaves;
  out.steps = r.steps;
  out.budget_hit = r.status == verify::BruteForceResult::Status::kBudget;
  return out;
}
inline BruteForce brute_force(const Scenario& sc,
                              std::optional<std::int64_t> mission_deadline = std::nullopt) {
  InForce f;
  f.deadline_ns = mission_deadline;
  return brute_force(sc, f);
}

/// A random small scenario: up to `max_nodes` TST nodes, up to 3 platforms, random
/// capabilities, places in a plane (metric travel tables), deadlines and precedences.
inline Scenario random_scenario(std::uint64_t seed, int max_nodes = 7) {
  des::RandomStream rng(seed);
  Scenario sc;
  const int nplaces = 4;
  std::vector<std::pair<double, double>> xy;
  std::vector<std::string> places;
  for (int i = 0; i < nplaces; ++i) {
    places.push_back("L" + std::to_string(i));
    xy.push_back({static_cast<double>(rng.uniform_int(0, 1000)),
                  static_cast<double>(rng.uniform_int(0, 1000))});
  }
  const int nplat = static_cast<int>(rng.uniform_int(1, 3));
  const std::vector<std::string> extra = {"x", "y"};
  for (int p = 0; p < nplat; ++p) {
    TeamMember m;
    m.model.name = "P" + std::to_string(p + 1);
    m.model.operator_name = "OP1";
    m.model.capabilities = {"fly", "carry-box"};
    for (const auto& c : extra)
      if (rng.bernoulli(0.5)) m.model.capabilities.insert(c);
    const std::string start = places[rng.uniform_int(0, nplaces - 1)];
    m.model.start_place = start;
    if (rng.bernoulli(0.4)) m.model.home_place = places[rng.uniform_int(0, nplaces - 1)];
    m.model.landing_s = 10;
    m.start.place = start;
    m.start.airborne = true;
    m.operator_name = "OP1";
    const double speed = 5.0 * static_cast<double>(rng.uniform_int(1, 3));
    for (int a = 0; a < nplaces; ++a)
      for (int b = 0; b < nplaces; ++b) {
        const double d = std::hypot(xy[a].first - xy[b].first, xy[a].second - xy[b].second);
        sc.cost.set_travel(m.model.name, places[a], places[b], std::ceil(d / speed));
      }
    const double handling = static_cast<double>(rng.uniform_int(0, 60));
    for (int a = 0; a < nplaces; ++a)
      for (int b = 0; b < nplaces; ++b) {
        const double d = std::hypot(xy[a].first - xy[b].first, xy[a].second - xy[b].second);
        sc.cost.set_duration(m.model.name, "deliver-box@" + places[a] + ">" + places[b],
                             std::ceil(d / speed) + handling);
      }
    sc.team.push_back(m);
  }
  // Tree: root composite, then nodes attached to random composites.
  const int total = static_cast<int>(rng.uniform_int(2, max_nodes));
  const auto root_kind = rng.bernoulli(0.5) ? tst::NodeKind::kSequence : tst::NodeKind::kConcurrent;
  sc.tst.add_root(root_kind);
  std::vector<tst::NodeId> composites{sc.tst.root()};
  std::vector<tst::NodeId> prims;
  int made = 1;
  auto add_prim = [&](tst::NodeId parent) {
    const tst::NodeId id = sc.tst.add_action(parent, "deliver-box");
    sc.tst.set_param(id, "from", tst::Param::of_text(places[rng.uniform_int(0, nplaces - 1)]));
    sc.tst.set_param(id, "to", tst::Param::of_text(places[rng.uniform_int(0, nplaces - 1)]));
    std::vector<std::string> caps{"fly", "carry-box"};
    for (const auto& c : extra)
      if (rng.bernoulli(0.3)) caps.push_back(c);
    sc.tst.node(id).capabilities = caps;
    prims.push_back(id);
    ++made;
  };
  while (made < total) {
    // Composites without children get one first.
    tst::NodeId parent =
        composites[rng.uniform_int(0, static_cast<std::int64_t>(composites.size()) - 1)];
    for (auto c : composites)
      if (sc.tst.node(c).children.empty()) parent = c;
    const bool leaf_needed = total - made == 1 || !sc.tst.node(parent).children.empty() == false;
    if (!leaf_needed && rng.bernoulli(0.25) && total - made >= 2) {
      const auto kind = rng.bernoulli(0.5) ? tst::NodeKind::kSequence : tst::NodeKind::kConcurrent;
      composites.push_back(sc.tst.add_node(parent, kind));
      ++made;
    } else {
      add_prim(parent);
    }
  }
  for (auto c : composites)
    if (sc.tst.node(c).children.empty()) add_prim(c);
  // Deadlines and precedences (many instances become infeasible).
  const std::int64_t s = 1'000'000'000;
  if (rng.bernoulli(0.6)) sc.tst.add_deadline(rng.uniform_int(60, 600) * s);
  for (auto id : prims) {
    if (rng.bernoulli(0.25))
      sc.tst.set_time_bounds(id, tst::TimePoint::kEnd,
                             {std::nullopt, rng.uniform_int(30, 400) * s});
  }
  for (std::size_t a = 0; a < prims.size(); ++a)
    for (std::size_t b = a + 1; b < prims.size(); ++b)
      if (rng.bernoulli(0.15))
        sc.tst.add_tree_constraint(tst::TemporalConstraint::precedence(tst::TimeRef::te(prims[a]),
                                                                       tst::TimeRef::ts(prims[b])));
  return sc;
}

/// Travel while carrying a box takes `factor` times as long: a load-box action leaves the
/// platform loaded (a second load-box is refused: one box at a time), deliver-box and
/// unload-deliver leave it empty. Inserting a node can therefore change a later leg's duration
/// (a state-dependent cost model).
class LoadedCostModel final : public vehicles::CostModel {
 public:
  LoadedCostModel(vehicles::TableCostModel base, std::int64_t factor)
      : base_(std::move(base)), factor_(factor) {}
  [[nodiscard]] vehicles::TravelEstimate travel(const vehicles::PlatformModel& m,
                                                const vehicles::PlatformState& from,
                                                const std::string& place) const override {
    vehicles::TravelEstimate t = base_.travel(m, from, place);
    if (from.box) t.duration_ns *= factor_;
    return t;
  }
  [[nodiscard]] vehicles::TravelEstimate travel_to(const vehicles::PlatformModel& m,
                                                   const vehicles::PlatformState& from,
                                                   const vehicles::Vec3& to) const override {
    return base_.travel_to(m, from, to);
  }
  [[nodiscard]] vehicles::ActionEstimate estimate(
      const vehicles::PlatformModel& m, const vehicles::PlatformState& before,
      const vehicles::ActionRequest& req) const override {
    if (req.type == "load-box" && before.box) {
      vehicles::ActionEstimate e;
      e.status = vehicles::EstimateStatus::kOverPayload;
      e.reason = "already carries a box";
      return e;
    }
    vehicles::ActionEstimate e = base_.estimate(m, before, req);
    if (!e.ok()) return e;
    if (before.box) {
      e.travel.duration_ns *= factor_;
      if (req.type == "fly-to") e.duration_ns *= factor_;
    }
    e.after.box = before.box;
    if (req.type == "load-box") e.after.box = req.box.empty() ? "box" : req.box;
    if (req.type == "deliver-box" || req.type == "unload-deliver") e.after.box.reset();
    return e;
  }
  [[nodiscard]] std::optional<vehicles::Vec3> place_position(const std::string& p) const override {
    return base_.place_position(p);
  }
  [[nodiscard]] vehicles::TravelEstimate return_home(
      const vehicles::PlatformModel& m, const vehicles::PlatformState& from) const override {
    vehicles::TravelEstimate t = base_.return_home(m, from);
    if (from.box) t.duration_ns *= factor_;
    return t;
  }

 private:
  vehicles::TableCostModel base_;
  std::int64_t factor_;
};

/// Which travel tables rich_scenario makes.
enum class Family {
  kMetric,     ///< travel = distance / speed (triangle inequality holds)
  kNonMetric,  ///< some entries inflated: a detour through another place can be shorter
  kLoaded,     ///< metric, but a platform carrying a box flies slower (LoadedCostModel)
};

[[nodiscard]] inline const char* to_string(Family f) {
  return f == Family::kMetric ? "metric" : f == Family::kNonMetric ? "non-metric" : "loaded";
}

/// Floyd-Warshall on one platform's raw travel matrix (seconds): the shortest route through the
/// known places.
inline std::vector<std::vector<double>> metric_closure(std::vector<std::vector<double>> d) {
  const std::size_t n = d.size();
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) d[i][j] = std::min(d[i][j], d[i][k] + d[k][j]);
  return d;
}

/// A random scenario of the given family: up to `max_actions` actions (deliver-box,
/// scan-area; load-box and fly-to in the loaded family) under nested sequence / concurrent
/// nodes, 1 to `max_platforms` platforms with random extra capabilities (scan, x, y), 5
/// places, and (when `constrained`) random time bounds, a TST deadline, synchronization (x.ts
/// == y.ts, x.te == y.te) and precedence between branches.
inline Scenario rich_scenario(std::uint64_t seed, Family family, int max_actions = 10,
                              int max_platforms = 4, bool constrained = true) {
  des::RandomStream rng =
      des::RandomStream::derive(seed, 0x5eed0000u + static_cast<std::uint64_t>(family));
  Scenario sc;
  const int nplaces = 5;
  std::vector<std::string> places;
  std::vector<std::pair<double, double>> xy;
  for (int i = 0; i < nplaces; ++i) {
    places.push_back("L" + std::to_string(i));
    xy.push_back({static_cast<double>(rng.uniform_int(0, 1000)),
                  static_cast<double>(rng.uniform_int(0, 1000))});
  }
  auto pick_place = [&] { return places[rng.uniform_int(0, nplaces - 1)]; };
  const int nplat = static_cast<int>(rng.uniform_int(1, max_platforms));
  vehicles::TableCostModel closed;
  for (int p = 0; p < nplat; ++p) {
    TeamMember m;
    m.model.name = "P" + std::to_string(p + 1);
    m.model.operator_name = "OP1";
    m.model.capabilities = {"fly", "carry-box"};
    if (rng.bernoulli(0.6)) m.model.capabilities.insert("scan");
    if (rng.bernoulli(0.5)) m.model.capabilities.insert("x");
    if (rng.bernoulli(0.5)) m.model.capabilities.insert("y");
    m.model.start_place = pick_place();
    if (rng.bernoulli(0.3)) m.model.home_place = pick_place();
    m.start.place = m.model.start_place;
    m.start.airborne = true;
    m.operator_name = "OP1";
    const double speed = static_cast<double>(rng.uniform_int(5, 15));
    std::vector<std::vector<double>> raw(nplaces, std::vector<double>(nplaces, 0.0));
    for (int a = 0; a < nplaces; ++a)
      for (int b = 0; b < nplaces; ++b) {
        if (a == b) continue;
        raw[a][b] =
            std::ceil(std::hypot(xy[a].first - xy[b].first, xy[a].second - xy[b].second) / speed);
        if (family == Family::kNonMetric && rng.bernoulli(0.3))
          raw[a][b] *= static_cast<double>(rng.uniform_int(3, 10));
      }
    const auto shortest = metric_closure(raw);
    const double handling = static_cast<double>(rng.uniform_int(0, 60));
    for (auto* table : {&sc.cost, &closed}) {
      const auto& travel = table == &sc.cost ? raw : shortest;
      for (int a = 0; a < nplaces; ++a)
        for (int b = 0; b < nplaces; ++b) {
          table->set_travel(m.model.name, places[a], places[b], travel[a][b]);
          table->set_duration(m.model.name, "deliver-box@" + places[a] + ">" + places[b],
                              raw[a][b] + handling);
        }
    }
    for (int a = 0; a < nplaces; ++a) {
      const double scan = static_cast<double>(rng.uniform_int(60, 300));
      const double load = static_cast<double>(rng.uniform_int(20, 60));
      for (auto* table : {&sc.cost, &closed}) {
        table->set_duration(m.model.name, "scan-area@" + places[a], scan);
        table->set_duration(m.model.name, "load-box@" + places[a] + ">" + places[a], load);
      }
    }
    sc.team.push_back(m);
  }
  if (family == Family::kNonMetric)
    sc.brute_force_model = std::make_shared<vehicles::TableCostModel>(closed);
  if (family == Family::kLoaded) sc.model_override = std::make_shared<LoadedCostModel>(sc.cost, 2);

  // The tree: composites attached at random, actions under them.
  const int actions = static_cast<int>(rng.uniform_int(2, max_actions));
  sc.tst.add_root(rng.bernoulli(0.5) ? tst::NodeKind::kSequence : tst::NodeKind::kConcurrent);
  std::vector<tst::NodeId> composites{sc.tst.root()}, prims;
  int boxes = 0;
  auto add_action = [&](tst::NodeId parent) {
    const double u = rng.uniform01();
    tst::NodeId id;
    if (family == Family::kLoaded && u < 0.2) {
      id = sc.tst.add_action(parent, "load-box");
      const std::string at = pick_place();
      sc.tst.set_param(id, "from", tst::Param::of_text(at));
      sc.tst.set_param(id, "to", tst::Param::of_text(at));
      sc.tst.set_param(id, "box", tst::Param::of_text("B" + std::to_string(++boxes)));
    } else if (family == Family::kLoaded && u < 0.3) {
      id = sc.tst.add_action(parent, "fly-to");
      sc.tst.set_param(id, "to", tst::Param::of_text(pick_place()));
    } else if (u < 0.6) {
      id = sc.tst.add_action(parent, "deliver-box");
      sc.tst.set_param(id, "from", tst::Param::of_text(pick_place()));
      sc.tst.set_param(id, "to", tst::Param::of_text(pick_place()));
      std::vector<std::string> caps{"fly", "carry-box"};
      for (const char* c : {"x", "y"})
        if (rng.bernoulli(0.25)) caps.push_back(c);
      sc.tst.node(id).capabilities = caps;
    } else {
      id = sc.tst.add_action(parent, "scan-area");
      sc.tst.set_param(id, "area", tst::Param::of_text(pick_place()));
      if (rng.bernoulli(0.3)) sc.tst.node(id).capabilities = {"fly", "scan", "x"};
    }
    prims.push_back(id);
  };
  int made = 0;
  while (made < actions) {
    tst::NodeId parent =
        composites[rng.uniform_int(0, static_cast<std::int64_t>(composites.size()) - 1)];
    for (auto c : composites)
      if (sc.tst.node(c).children.empty()) parent = c;
    if (!sc.tst.node(parent).children.empty() && actions - made >= 2 && composites.size() < 4 &&
        rng.bernoulli(0.3)) {
      composites.push_back(sc.tst.add_node(
          parent, rng.bernoulli(0.5) ? tst::NodeKind::kSequence : tst::NodeKind::kConcurrent));
      continue;
    }
    add_action(parent);
    ++made;
  }
  for (auto c : composites)
    if (sc.tst.node(c).children.empty()) add_action(c);
  // Mostly, some platform has what a node needs (a few instances keep a node nobody can do).
  for (auto id : prims) {
    bool anyone = false;
    for (const auto& m : sc.team) {
      bool all = true;
      for (const auto& c : sc.tst.required_capabilities(id)) all = all && m.model.has(c);
      anyone = anyone || all;
    }
    if (!anyone && rng.bernoulli(0.9)) {
      auto& node = sc.tst.node(id);
      node.capabilities = {};
      for (const auto& c : tst::default_capabilities(node.action))
        if (sc.team.front().model.has(c)) node.capabilities.push_back(c);
      node.capabilities.push_back("fly");
      std::sort(node.capabilities.begin(), node.capabilities.end());
      node.capabilities.erase(std::unique(node.capabilities.begin(), node.capabilities.end()),
                              node.capabilities.end());
    }
  }

  if (!constrained) return sc;
  const std::int64_t s = 1'000'000'000;
  if (rng.bernoulli(0.4)) sc.tst.add_deadline(rng.uniform_int(200, 2000) * s);
  for (auto id : prims) {
    if (rng.bernoulli(0.12))
      sc.tst.set_time_bounds(id, tst::TimePoint::kEnd,
                             {std::nullopt, rng.uniform_int(100, 1200) * s});
    if (rng.bernoulli(0.08))
      sc.tst.set_time_bounds(id, tst::TimePoint::kStart,
                             {rng.uniform_int(0, 300) * s, std::nullopt});
  }
  // The top-level branch of each action (for precedence between branches).
  auto branch = [&](tst::NodeId n) {
    while (sc.tst.node(n).parent != sc.tst.root()) n = sc.tst.node(n).parent;
    return n;
  };
  for (std::size_t a = 0; a < prims.size(); ++a)
    for (std::size_t b = a + 1; b < prims.size(); ++b) {
      if (branch(prims[a]) != branch(prims[b]) && rng.bernoulli(0.08))
        sc.tst.add_tree_constraint(tst::TemporalConstraint::precedence(tst::TimeRef::te(prims[a]),
                                                                       tst::TimeRef::ts(prims[b])));
    }
  if (prims.size() >= 2) {
    for (const auto point : {tst::TimePoint::kStart, tst::TimePoint::kEnd}) {
      if (!rng.bernoulli(0.2)) continue;
      const auto a = prims[rng.uniform_int(0, static_cast<std::int64_t>(prims.size()) - 1)];
      const auto b = prims[rng.uniform_int(0, static_cast<std::int64_t>(prims.size()) - 1)];
      if (a != b)
        sc.tst.add_tree_constraint(tst::TemporalConstraint::same_time({a, point}, {b, point}));
    }
  }
  return sc;
}

inline std::vector<OperatorSpec> one_operator() { return {OperatorSpec{"OP1", {}}}; }

/// The small instances of one seed the protocol tests compare with brute force: a
/// random_scenario and a 7-action, 3-platform rich_scenario of each travel family.
inline std::vector<Scenario> seed_scenarios(std::uint64_t seed) {
  std::vector<Scenario> scs;
  scs.push_back(random_scenario(seed));
  for (Family f : {Family::kMetric, Family::kNonMetric, Family::kLoaded})
    scs.push_back(rich_scenario(seed, f, 7, 3));
  return scs;
}

/// Every scan, load and delivery of rich_scenario's places L0..L9 lasts 0 s for every team
/// member: a cycle of lower bounds through such actions can weigh 0 (consistent, every time
/// equal), which the precedence rule must not refuse.
inline void zero_durations(Scenario& sc) {
  for (const TeamMember& m : sc.team)
    for (int a = 0; a < 10; ++a) {
      const std::string pa = "L" + std::to_string(a);
      sc.cost.set_duration(m.model.name, "scan-area@" + pa, 0.0);
      for (int b = 0; b < 10; ++b) {
        const std::string pb = "L" + std::to_string(b);
        sc.cost.set_duration(m.model.name, "load-box@" + pa + ">" + pb, 0.0);
        sc.cost.set_duration(m.model.name, "deliver-box@" + pa + ">" + pb, 0.0);
      }
    }
}

/// A platform of operator OP1 with `capabilities`, starting airborne at `place` (also its
/// model's start place), for the hand-built scenarios.
inline TeamMember airborne_member(const std::string& name,
                                  const std::vector<std::string>& capabilities,
                                  const std::string& place) {
  TeamMember m;
  m.model.name = name;
  m.model.operator_name = "OP1";
  m.model.capabilities = {capabilities.begin(), capabilities.end()};
  m.model.start_place = place;
  m.start.place = place;
  m.start.airborne = true;
  m.operator_name = "OP1";
  return m;
}

/// `name`'s travel between the places L0 and L1 of the hand-built scenarios: 10 s each way.
inline void two_place_travel(Scenario& sc, const std::string& name) {
  for (const char* a : {"L0", "L1"})
    for (const char* b : {"L0", "L1"}) sc.cost.set_travel(name, a, b, std::string(a) == b ? 0 : 10);
}

/// The coalition tests' hand-built world: places L0..L3; platform P(p+1) starts airborne at
/// `start[p]` with fly, carry-box and `caps[p]`; its travel from its start to place b is
/// `to_s[p][b]` (either way), 50 s between any two other places.
inline Scenario four_place_scenario(const std::vector<std::vector<std::string>>& caps,
                                    const std::vector<std::string>& start,
                                    const std::vector<std::vector<double>>& to_s) {
  Scenario sc;
  const std::vector<std::string> places{"L0", "L1", "L2", "L3"};
  for (std::size_t p = 0; p < caps.size(); ++p) {
    const std::string name = "P" + std::to_string(p + 1);
    std::vector<std::string> c{"fly", "carry-box"};
    c.insert(c.end(), caps[p].begin(), caps[p].end());
    sc.team.push_back(airborne_member(name, c, start[p]));
    for (std::size_t a = 0; a < places.size(); ++a)
      for (std::size_t b = 0; b < places.size(); ++b) {
        double t = a == b ? 0 : 50;
        if (places[a] == start[p] && a != b) t = to_s[p][b];
        if (places[b] == start[p] && a != b) t = to_s[p][a];
        sc.cost.set_travel(name, places[a], places[b], t);
      }
  }
  return sc;
}

}  // namespace tstsim::delegation::testing
