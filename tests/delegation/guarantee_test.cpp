// Tests of delegation/guarantee.h and of the travel closure seen through the allocator: issue
// 16's counterexample 3 (travel that breaks the triangle inequality), load-dependent tables, a
// non-monotone instance the guarantee detects (and the search really misses). Every verdict is
// checked against a brute force that shares nothing with the cost model: it reads the raw
// numbers of the instance, computes its own closure and builds its own timeline constraints,
// checked with the centralized STN oracle.
#include "delegation/guarantee.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "des/random.h"
#include "tests/delegation/test_scenarios.h"
#include "tests/test_scale.h"
#include "tst/stn.h"
#include "tst/stn_oracle.h"
#include "tst/tst.h"
#include "tst/tst_network.h"
#include "vehicles/cost/table_cost_model.h"

namespace tstsim::delegation {
namespace {

constexpr std::int64_t kS = 1'000'000'000;                    // ns per s
using Matrix = std::vector<std::vector<std::optional<int>>>;  // whole seconds; nullopt: no cell

// The raw instance: a root over primitive actions, platforms with their own travel tables.
struct Raw {
  std::vector<std::string> places;
  struct Platform {
    std::string name;
    std::vector<std::string> caps;
    int start = 0;
    Matrix travel;
    Matrix loaded;  // empty: no loaded table
  };
  struct Action {
    std::string type = "deliver-box";
    int from = 0, to = 0;
    std::optional<int> duration_s;  // tabled (same for every platform), else travel
    std::vector<std::string> caps{"fly", "carry-box"};
  };
  std::vector<Platform> platforms;
  tst::NodeKind root = tst::NodeKind::kConcurrent;
  std::vector<Action> actions;
  std::optional<int> deadline_s;
};

// What the allocator is given: the TST, the team and a table cost model filled from the raw
// numbers (the input model).
struct Built {
  tst::Tst tst;
  std::vector<TeamMember> team;
  vehicles::TableCostModel cost;
  std::vector<tst::NodeId> ids;
};

Built build(const Raw& raw) {
  Built b;
  for (const auto& p : raw.platforms) {
    for (std::size_t i = 0; i < raw.places.size(); ++i)
      for (std::size_t j = 0; j < raw.places.size(); ++j) {
        if (p.travel[i][j])
          b.cost.set_travel(p.name, raw.places[i], raw.places[j], *p.travel[i][j]);
        if (!p.loaded.empty() && p.loaded[i][j])
          b.cost.set_loaded_travel(p.name, raw.places[i], raw.places[j], *p.loaded[i][j]);
      }
    TeamMember m;
    m.model.name = p.name;
    m.model.operator_name = "OP1";
    m.model.capabilities = {p.caps.begin(), p.caps.end()};
    m.model.start_place = raw.places[p.start];
    m.start.place = raw.places[p.start];
    m.start.airborne = true;
    m.operator_name = "OP1";
    b.team.push_back(m);
  }
  b.tst.add_root(raw.root);
  for (const auto& a : raw.actions) {
    const tst::NodeId id = b.tst.add_action(b.tst.root(), a.type);
    b.tst.set_param(id, "from", tst::Param::of_text(raw.places[a.from]));
    b.tst.set_param(id, "to", tst::Param::of_text(raw.places[a.to]));
    b.tst.node(id).capabilities = a.caps;
    if (a.duration_s)
      b.cost.set_duration("*", a.type + "@" + raw.places[a.from] + ">" + raw.places[a.to],
                          *a.duration_s);
    b.ids.push_back(id);
  }
  if (raw.deadline_s) b.tst.add_deadline(*raw.deadline_s * kS);
  return b;
}

// The brute force's own closure (Floyd-Warshall over whole seconds).
Matrix closure(const Matrix& m) {
  Matrix d = m;
  const std::size_t n = d.size();
  for (std::size_t i = 0; i < n; ++i) d[i][i] = 0;
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (d[i][k] && d[k][j] && (!d[i][j] || *d[i][k] + *d[k][j] < *d[i][j]))
          d[i][j] = *d[i][k] + *d[k][j];
  return d;
}

struct BruteForce {
  bool feasible = false;
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  std::uint64_t evaluated = 0;
};

// Every assignment to capable platforms x every timeline order; `closed` false: the raw table
// as given (no routes through other places), for the "before the fix" semantics.
BruteForce brute_force(const Raw& raw, const tst::Tst& tst, const std::vector<tst::NodeId>& ids,
                       bool closed = true) {
  const std::size_t np = raw.platforms.size(), na = raw.actions.size();
  std::vector<Matrix> T(np), L(np);
  for (std::size_t p = 0; p < np; ++p) {
    T[p] = closed ? closure(raw.platforms[p].travel) : raw.platforms[p].travel;
    for (std::size_t i = 0; i < T[p].size(); ++i) T[p][i][i] = 0;
    if (!raw.platforms[p].loaded.empty())
      L[p] = closed ? closure(raw.platforms[p].loaded) : raw.platforms[p].loaded;
  }
  auto carries = [](const std::string& t) {
    return t == "deliver-box" || t == "load-box" || t == "unload-deliver" || t == "fly-carrier";
  };
  auto duration = [&](std::size_t p, const Raw::Action& a) -> std::optional<int> {
    if (a.duration_s) return a.duration_s;
    if (carries(a.type) && !L[p].empty() && (a.from == a.to || L[p][a.from][a.to]))
      return a.from == a.to ? 0 : *L[p][a.from][a.to];
    return T[p][a.from][a.to];
  };
  BruteForce out;
  std::vector<std::vector<std::size_t>> lines(np);
  auto evaluate = [&] {
    ++out.evaluated;
    tst::Stn stn;
    const tst::TstNetwork net = tst::build_tst_network(tst, stn);
    std::vector<tst::VarId> last;
    for (std::size_t p = 0; p < np; ++p) {
      int at = raw.platforms[p].start;
      tst::VarId prev = tst::kOrigin;
      for (std::size_t k : lines[p]) {
        const auto& a = raw.actions[k];
        const auto travel = T[p][at][a.from];
        const auto d = duration(p, a);
        if (!travel || !d) return;
        const auto& v = net.of(ids[k]);
        stn.add_constraint(v.ts, prev, -*travel * kS);
        stn.add_constraint(v.te, v.ts, -*d * kS);
        prev = v.te;
        at = a.to;
      }
      if (!lines[p].empty()) last.push_back(prev);
    }
    const tst::StnResult r = tst::oracle_check(stn);
    if (!r.consistent) return;
    std::int64_t makespan = 0;
    for (auto v : last) makespan = std::max(makespan, r.earliest[v]);
    out.feasible = true;
    out.best = std::min(out.best, makespan);
  };
  std::function<void(std::size_t)> orders = [&](std::size_t p) {
    if (p == np) return evaluate();
    std::sort(lines[p].begin(), lines[p].end());
    do orders(p + 1);
    while (std::next_permutation(lines[p].begin(), lines[p].end()));
  };
  std::function<void(std::size_t)> assign = [&](std::size_t k) {
    if (k == na) {
      auto saved = lines;
      orders(0);
      lines = saved;
      return;
    }
    for (std::size_t p = 0; p < np; ++p) {
      bool capable = true;
      for (const auto& c : raw.actions[k].caps)
        capable = capable &&
                  std::count(raw.platforms[p].caps.begin(), raw.platforms[p].caps.end(), c) > 0;
      if (!capable) continue;
      lines[p].push_back(k);
      assign(k + 1);
      lines[p].pop_back();
    }
  };
  assign(0);
  return out;
}

AllocationConfig config(Strategy s, Backtracking b, std::uint64_t seed = 3) {
  return testing::test_config(s, b, seed);
}

std::vector<OperatorSpec> one_operator() { return {OperatorSpec{"OP1", {}}}; }

Matrix full(std::size_t n, int value) {
  return Matrix(n, std::vector<std::optional<int>>(n, value));
}

// Issue 16, counterexample 3: B -> C is tabled 1000 s, B -> D -> C is 3 s; P1 starts at B and
// must do x at B (10 s) then y at C (10 s) within 100 s. Today's table model took the 1000 s
// cell: every strategy and backtracking mode answered "no allocation". Travel is now the
// shortest route through the tabled places: 23 s, as the brute force with its own closure says.
Raw counterexample_3(bool with_d_node) {
  Raw raw;
  raw.places = {"A", "B", "C", "D"};
  Raw::Platform p;
  p.name = "P1";
  p.caps = {"fly", "carry-box"};
  p.start = 1;  // B
  p.travel = full(4, 500);
  for (int i = 0; i < 4; ++i) p.travel[i][i] = 0;
  p.travel[1][2] = 1000;  // B -> C
  p.travel[1][3] = 1;     // B -> D
  p.travel[3][2] = 2;     // D -> C
  raw.platforms = {p};
  raw.root = with_d_node ? tst::NodeKind::kConcurrent : tst::NodeKind::kSequence;
  Raw::Action x{"deliver-box", 1, 1, 10};
  Raw::Action y{"deliver-box", 2, 2, 10};
  raw.actions = {x, y};
  // The variant the backjump's skip got wrong: a zero-length node at D that the brute force
  // over the raw table uses as the stepping stone.
  if (with_d_node) raw.actions.push_back({"deliver-box", 3, 3, 0});
  raw.deadline_s = 100;
  return raw;
}

TEST(TravelClosure, Counterexample3NonMetricTravelIsAllocatedLikeTheBruteForce) {
  for (const bool d_node : {false, true}) {
    const Raw raw = counterexample_3(d_node);
    const Built b = build(raw);
    const BruteForce bf = brute_force(raw, b.tst, b.ids);
    ASSERT_TRUE(bf.feasible);
    EXPECT_EQ(bf.best, 23 * kS);
    if (d_node) {
      EXPECT_EQ(brute_force(raw, b.tst, b.ids, false).best, 23 * kS);  // via the node
    }
    for (const Strategy s : {Strategy::kAuction, Strategy::kRandom, Strategy::kExhaustive})
      for (const Backtracking bt : {Backtracking::kBackjump, Backtracking::kChronological}) {
        const AllocationResult r =
            allocate_mission(b.tst, b.team, one_operator(), b.cost, config(s, bt));
        ASSERT_EQ(r.status, AllocationStatus::kAllocated)
            << to_string(s) << " " << to_string(bt) << " d_node " << d_node;
        if (s == Strategy::kExhaustive) {
          EXPECT_EQ(r.makespan_ns, bf.best);
        }
      }
    // The closure says so, and the instance is complete.
    const auto changed = b.cost.travel_closure({b.team[0].model});
    bool b_to_c = false;
    for (const auto& e : changed)
      b_to_c = b_to_c || (e.from == "B" && e.to == "C" && e.given_s == 1000.0 &&
                          e.closed_s == 3.0 && e.via == std::vector<std::string>{"D"});
    EXPECT_TRUE(b_to_c);
    const Guarantee g = analyze_guarantee(b.tst, b.team, b.cost);
    EXPECT_EQ(g.level, Guarantee::Level::kComplete) << g.reason;
    EXPECT_EQ(to_json(g), "complete");
  }
}

// A random instance whose travel depends on load: 3-4 places, random non-metric empty tables,
// loaded tables at least as slow as the empty ones cell by cell, 1-3 platforms, 2-5 moving
// actions without tabled durations (their duration is the loaded route), a deadline.
Raw random_loaded(std::uint64_t seed) {
  des::RandomStream rng(seed);
  Raw raw;
  const int n = static_cast<int>(rng.uniform_int(3, 4));
  for (int i = 0; i < n; ++i) raw.places.push_back("L" + std::to_string(i));
  const int np = static_cast<int>(rng.uniform_int(1, 3));
  for (int p = 0; p < np; ++p) {
    Raw::Platform pl;
    pl.name = "P" + std::to_string(p + 1);
    pl.caps = {"fly", "carry-box"};
    if (rng.bernoulli(0.5)) pl.caps.push_back("x");
    pl.start = static_cast<int>(rng.uniform_int(0, n - 1));
    pl.travel = Matrix(n, std::vector<std::optional<int>>(n));
    pl.loaded = Matrix(n, std::vector<std::optional<int>>(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) {
          pl.travel[i][j] = pl.loaded[i][j] = 0;
          continue;
        }
        if (rng.bernoulli(0.15)) continue;  // missing cell
        // Often far off the triangle inequality.
        const int t = rng.bernoulli(0.3) ? static_cast<int>(rng.uniform_int(200, 900))
                                         : static_cast<int>(rng.uniform_int(5, 80));
        pl.travel[i][j] = t;
        if (rng.bernoulli(0.8)) pl.loaded[i][j] = t + static_cast<int>(rng.uniform_int(0, 60));
      }
    raw.platforms.push_back(pl);
  }
  raw.root = rng.bernoulli(0.5) ? tst::NodeKind::kSequence : tst::NodeKind::kConcurrent;
  const int na = static_cast<int>(rng.uniform_int(2, 5));
  for (int k = 0; k < na; ++k) {
    Raw::Action a;
    a.type = rng.bernoulli(0.5) ? "deliver-box" : "load-box";
    a.from = static_cast<int>(rng.uniform_int(0, n - 1));
    a.to = static_cast<int>(rng.uniform_int(0, n - 1));
    if (rng.bernoulli(0.25)) a.caps.push_back("x");
    raw.actions.push_back(a);
  }
  raw.deadline_s = static_cast<int>(rng.uniform_int(100, 600));
  return raw;
}

// On load-dependent tables the search is complete, as the guarantee says: its verdict and
// exhaustive optimum equal the brute force's on every instance.
TEST(TravelClosure, LoadDependentTablesAgreeWithBruteForceAndAreComplete) {
  int instances = 0, feasible = 0, none_confirmed = 0;
  constexpr std::uint64_t kFull = 150;
  const std::uint64_t n = test::scaled_count(kFull);
  for (std::uint64_t seed = 1; seed <= n; ++seed) {
    const Raw raw = random_loaded(seed);
    const Built b = build(raw);
    const Guarantee g = analyze_guarantee(b.tst, b.team, b.cost);
    ASSERT_EQ(g.level, Guarantee::Level::kComplete) << "seed " << seed << ": " << g.reason;
    const BruteForce bf = brute_force(raw, b.tst, b.ids);
    ++instances;
    for (const Backtracking bt : {Backtracking::kBackjump, Backtracking::kChronological}) {
      const AllocationResult r =
          allocate_mission(b.tst, b.team, one_operator(), b.cost, config(Strategy::kAuction, bt));
      ASSERT_EQ(r.status == AllocationStatus::kAllocated, bf.feasible)
          << "seed " << seed << " " << to_string(bt);
    }
    const AllocationResult ex =
        allocate_mission(b.tst, b.team, one_operator(), b.cost,
                         config(Strategy::kExhaustive, Backtracking::kBackjump));
    ASSERT_EQ(ex.status == AllocationStatus::kAllocated, bf.feasible) << "seed " << seed;
    if (bf.feasible) {
      ++feasible;
      EXPECT_EQ(ex.makespan_ns, bf.best) << "seed " << seed;
    } else {
      ++none_confirmed;
    }
  }
  std::printf(
      "load-dependent tables: %d instances, %d allocated, %d no-allocation confirmed by "
      "brute force\n",
      instances, feasible, none_confirmed);
  EXPECT_GT(feasible, test::scaled_threshold(20, n, kFull));
  EXPECT_GT(none_confirmed, test::scaled_threshold(5, n, kFull));
}

// A non-monotone instance: x (deliver-box A -> C) is tabled 1 s, though travel A -> C takes
// 100 s. Inserting x before y (at C) shortens the way to y, so pruning y's failure loses the
// allocation [x, y]: the search answers "no allocation", the brute force finds 6 s, and the
// guarantee says so beforehand, naming the platform, the nodes and the numbers.
TEST(Guarantee, DetectsANonMonotoneInstanceWhereTheSearchMissesAnAllocation) {
  Raw raw;
  raw.places = {"A", "C"};
  Raw::Platform p;
  p.name = "P1";
  p.caps = {"fly", "carry-box"};
  p.start = 0;
  p.travel = {{0, 100}, {100, 0}};
  raw.platforms = {p};
  raw.actions = {{"deliver-box", 1, 1, 5}, {"deliver-box", 0, 1, 1}};  // y first in pre-order
  raw.deadline_s = 50;
  const Built b = build(raw);
  const BruteForce bf = brute_force(raw, b.tst, b.ids);
  ASSERT_TRUE(bf.feasible);
  EXPECT_EQ(bf.best, 6 * kS);
  for (const Backtracking bt : {Backtracking::kBackjump, Backtracking::kChronological}) {
    const AllocationResult r =
        allocate_mission(b.tst, b.team, one_operator(), b.cost, config(Strategy::kAuction, bt));
    EXPECT_EQ(r.status, AllocationStatus::kNoAllocation) << to_string(bt);  // the miss is real
  }
  const Guarantee g = analyze_guarantee(b.tst, b.team, b.cost);
  ASSERT_EQ(g.level, Guarantee::Level::kSound);
  EXPECT_TRUE(g.checked);
  const std::string& why = g.reason;
  for (const char* part : {"P1", b.tst.node(b.ids[0]).name.c_str(),
                           b.tst.node(b.ids[1]).name.c_str(), "100.0 s", "1.0 s"})
    EXPECT_NE(why.find(part), std::string::npos) << part << " not in: " << why;
  std::printf("guarantee: %s\n", why.c_str());
  const nlohmann::json j = to_json(g);
  EXPECT_EQ(j["level"], "sound");
  EXPECT_EQ(j["reason"], why);
}

// fly-to lasts the flight from wherever the platform is: with two possible predecessor places
// its duration depends on the timeline position, which the guarantee reports.
TEST(Guarantee, PositionDependentDurationIsReported) {
  Raw raw;
  raw.places = {"A", "B", "C"};
  Raw::Platform p;
  p.name = "P1";
  p.caps = {"fly", "carry-box"};
  p.travel = {{0, 10, 30}, {10, 0, 20}, {30, 20, 0}};
  raw.platforms = {p};
  raw.actions = {{"deliver-box", 1, 1, 5}};
  const Built built = build(raw);
  // Alone, the fly-to has one possible predecessor (the start; it cannot follow itself).
  tst::Tst alone;
  alone.add_root(tst::NodeKind::kSequence);
  const tst::NodeId lone = alone.add_action(alone.root(), "fly-to");
  alone.set_param(lone, "to", tst::Param::of_text("C"));
  const Guarantee one = analyze_guarantee(alone, built.team, built.cost);
  EXPECT_EQ(one.level, Guarantee::Level::kComplete) << one.reason;
  // With a node at B before it, it lasts 20 s instead of 30 s.
  tst::Tst t = built.tst;
  const tst::NodeId f = t.add_action(t.root(), "fly-to");
  t.set_param(f, "to", tst::Param::of_text("C"));
  const Guarantee g = analyze_guarantee(t, built.team, built.cost);
  ASSERT_EQ(g.level, Guarantee::Level::kSound);
  EXPECT_NE(g.reason.find("the duration of " + t.node(f).name + " (fly-to) depends on where P1"),
            std::string::npos)
      << g.reason;
}

// A node's own capabilities replace its action type's defaults in the allocation too: a
// scan-area node that needs only a camera goes to the platform with a camera (which cannot
// "fly" or "scan" by name). Before, the cost model still demanded fly and scan and the
// allocation failed without saying why.
TEST(Capabilities, ANodesOwnListReplacesTheTypeDefaults) {
  vehicles::TableCostModel cost;
  cost.set_travel("*", "H", "A1", 30);
  cost.set_duration("*", "scan-area@A1", 120);
  TeamMember cam;
  cam.model.name = "P1";
  cam.model.capabilities = {"camera"};
  cam.model.start_place = "H";
  cam.start.place = "H";
  cam.start.airborne = true;
  cam.operator_name = "OP1";
  tst::Tst t;
  t.add_root(tst::NodeKind::kSequence);
  const tst::NodeId s = t.add_action(t.root(), "scan-area");
  t.set_param(s, "area", tst::Param::of_text("A1"));
  t.node(s).capabilities = {"camera"};
  EXPECT_EQ(action_request(t.node(s)).capabilities, std::vector<std::string>{"camera"});
  const AllocationResult r = allocate_mission(t, {cam}, one_operator(), cost,
                                              config(Strategy::kAuction, Backtracking::kBackjump));
  ASSERT_EQ(r.status, AllocationStatus::kAllocated);
  EXPECT_EQ(r.allocation.at(s), "P1");
  EXPECT_EQ(r.makespan_ns, 150 * kS);
}

// Beyond the work bound the guarantee says "not checked" (and claims only soundness).
TEST(Guarantee, OverTheBoundIsNotChecked) {
  const Raw raw = counterexample_3(true);
  const Built b = build(raw);
  GuaranteeOptions o;
  o.max_estimates = 3;
  const Guarantee g = analyze_guarantee(b.tst, b.team, b.cost, o);
  EXPECT_EQ(g.level, Guarantee::Level::kSound);
  EXPECT_FALSE(g.checked);
  EXPECT_EQ(g.reason.rfind("not checked", 0), 0u) << g.reason;
  const Guarantee full_check = analyze_guarantee(b.tst, b.team, b.cost);
  EXPECT_TRUE(full_check.checked);
  EXPECT_GT(full_check.estimates, 3u);
}

}  // namespace
}  // namespace tstsim::delegation
