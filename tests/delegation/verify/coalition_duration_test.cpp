// Durations of a coalition node under the physics cost model (vehicles/cost/planned_path_cost
// _model.h): the cost model prices a member's part as it prices a single action (it knows
// nothing of coalitions), each member posts its own duration bound on the node's one ts/te, so
// in the brute force's optimum te - ts is the slowest member's duration; with the table model
// the same holds for the tabled durations (CoalitionOracleTest.OptimumNeedsATwoMemberCoalition).
#include <gtest/gtest.h>

#include "delegation/verify/brute_force.h"
#include "delegation/verify/verifier.h"
#include "tests/world/test_worlds.h"
#include "vehicles/cost/planned_path_cost_model.h"

namespace tstsim::verify {
namespace coalition_duration_test {

Member scanner(const std::string& name, const std::string& skill, double scan_speed_mps,
               double cruise_speed_mps) {
  Member m;
  m.model = vehicles::rmax_model(name);
  m.model.capabilities = {"fly", "scan", skill};
  m.model.scan_speed_mps = scan_speed_mps;
  m.model.cruise_speed_mps = cruise_speed_mps;
  m.model.cruise_agl_m = 15.0;
  m.model.clearance_m = 5.0;
  m.model.scan_agl_m = 15.0;
  m.model.sensor_footprint_m = 20.0;
  m.model.start_place = "D";
  m.start.place = "D";
  return m;
}

TEST(CoalitionDurationTest, PhysicsNodeLastsAsLongAsItsSlowestMember) {
  const world::Terrain terrain =
      world::Terrain::from_heightmap(world::testing::ridge_heightmap(150, 180), 2.0);
  world::Places places;
  places.add(world::Place{"D", world::PlaceKind::kDepot, {10, 20, 0}, {}});
  places.add(
      world::Place{"A", world::PlaceKind::kArea, {}, {{20, 40}, {60, 40}, {60, 80}, {20, 80}}});
  places.set_ground_heights(terrain);
  vehicles::PlannedPathCostOptions o;
  o.world_max_altitude_m = 50.0;
  const vehicles::PlannedPathCostModel cost(terrain, places, o);

  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent);
  const tst::NodeId x = t.add_action(root, "scan-area");
  t.set_param(x, "area", tst::Param::of_text("A"));
  t.node(x).coalition = tst::Coalition{{"cam", "relay"}};
  Problem p;
  p.tst = &t;
  p.cost = &cost;
  // P1 scans slowly and cruises fast; P2 the other way round.
  p.team = {scanner("P1", "cam", 2.0, 12.0), scanner("P2", "relay", 8.0, 4.0)};

  // Each member's own price, as for a single action.
  vehicles::ActionRequest req;
  req.type = "scan-area";
  req.area = "A";
  const vehicles::ActionEstimate e1 = cost.estimate(p.team[0].model, p.team[0].start, req);
  const vehicles::ActionEstimate e2 = cost.estimate(p.team[1].model, p.team[1].start, req);
  ASSERT_TRUE(e1.ok() && e2.ok());
  ASSERT_GT(e1.duration_ns, e2.duration_ns + 1'000'000'000);  // P1 is the slower scanner
  ASSERT_LT(e1.travel.duration_ns, e2.travel.duration_ns);    // but arrives first

  const BruteForceResult b = brute_force(p);
  ASSERT_TRUE(b.feasible());
  EXPECT_EQ(b.best_members_of,
            (std::map<tst::NodeId, std::vector<std::string>>{{x, {"P1", "P2"}}}));
  const Evaluation ev = evaluate(p, b.best_timelines);
  ASSERT_TRUE(ev.consistent) << ev.failure;
  const auto [ts, te] = ev.times.at(x);
  // Starts when the last member (P2) is there; lasts the slower member's (P1's) duration.
  EXPECT_EQ(ts, std::max(e1.travel.duration_ns, e2.travel.duration_ns));
  EXPECT_EQ(te - ts, std::max(e1.duration_ns, e2.duration_ns));
  EXPECT_EQ(te - ts, e1.duration_ns);
  // The brute force's own optimum is that end (no home place: the completions are te).
  EXPECT_EQ(b.best_makespan_ns, te);
  EXPECT_EQ(ev.makespan_ns, te);
  // The answer passes the verifier; cutting the node to the faster member's duration breaks
  // P1's duration bound.
  Answer a;
  a.platform_of = {{root, "P1"}, {x, "P1"}};
  a.members_of = b.best_members_of;
  a.timelines = b.best_timelines;
  a.times = ev.times;
  a.completion_ns = ev.completion_ns;
  a.makespan_ns = ev.makespan_ns;
  EXPECT_TRUE(verify(p, a).ok()) << verify(p, a).text;
  a.times[x].second = ts + e2.duration_ns;
  a.times[root].second = a.times[x].second;
  const Verdict v = verify(p, a);
  EXPECT_EQ(v.kind, Verdict::Kind::kViolated) << v.text;
  EXPECT_EQ(v.platform, "P1") << v.text;
}

}  // namespace coalition_duration_test
}  // namespace tstsim::verify
