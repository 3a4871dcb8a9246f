#include "vehicles/physics_cost_model.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/world/test_worlds.h"

namespace tstsim::vehicles {
namespace {

using world::Place;
using world::PlaceKind;

class PhysicsCost : public ::testing::Test {
 protected:
  // The synthetic ridge (70 m crest at x = 95..105, gap at y = 150..180) and places either side.
  world::Terrain terrain =
      world::Terrain::from_heightmap(world::testing::ridge_heightmap(150, 180), 2.0);
  world::Places places = [this] {
    world::Places p;
    auto add = [&](const char* n, PlaceKind k, double x, double y) {
      p.add(Place{n, k, {x, y, 0}, {}});
    };
    add("D", PlaceKind::kDepot, 10, 20);
    add("T1", PlaceKind::kSurvivor, 30, 20);
    add("T2", PlaceKind::kSurvivor, 50, 20);
    add("T3", PlaceKind::kSurvivor, 80, 20);
    add("T4", PlaceKind::kSurvivor, 80, 60);
    add("X", PlaceKind::kSurvivor, 150, 20);  // behind the ridge
    add("Y", PlaceKind::kSurvivor, 10, 160);  // same distance from D, open ground
    p.add(Place{"A_small", PlaceKind::kArea, {}, {{20, 40}, {60, 40}, {60, 80}, {20, 80}}});
    p.add(Place{"A_big", PlaceKind::kArea, {}, {{10, 40}, {90, 40}, {90, 140}, {10, 140}}});
    p.set_ground_heights(terrain);
    return p;
  }();
  PhysicsCostModel cost{terrain, places, [] {
                          PhysicsCostOptions o;
                          o.world_max_altitude_m = 50.0;  // below the crest: around, not over
                          return o;
                        }()};
  PlatformModel m = [] {
    PlatformModel r = rmax_model("P1");
    r.cruise_agl_m = 15.0;
    r.clearance_m = 5.0;
    r.scan_agl_m = 15.0;
    r.sensor_footprint_m = 20.0;
    r.start_place = "D";
    return r;
  }();

  ActionRequest req(std::string type, std::string from, std::string to) {
    ActionRequest r;
    r.type = std::move(type);
    r.from = std::move(from);
    r.to = std::move(to);
    return r;
  }
  PlatformState hovering_at_depot() {
    TravelEstimate t = cost.travel(m, cost.initial_state(m), "D");
    EXPECT_EQ(t.status, EstimateStatus::kOk);
    return t.after;
  }
};

TEST_F(PhysicsCost, TakeOffThenHoverTravelIsFree) {
  const PlatformState start = cost.initial_state(m);
  EXPECT_FALSE(start.airborne);
  const TravelEstimate up = cost.travel(m, start, "D");
  ASSERT_EQ(up.status, EstimateStatus::kOk);
  EXPECT_GE(up.duration_ns, seconds_to_ns_ceil(m.takeoff_s));
  EXPECT_TRUE(up.after.airborne);
  EXPECT_EQ(up.after.place.value_or(""), "D");
  const TravelEstimate stay = cost.travel(m, up.after, "D");
  EXPECT_EQ(stay.duration_ns, 0);
  EXPECT_EQ(cost.travel(m, start, "nowhere").status, EstimateStatus::kUnknownPlace);
}

TEST_F(PhysicsCost, DurationsMonotoneInDistance) {
  const PlatformState s = hovering_at_depot();
  std::int64_t prev = 0;
  for (const char* to : {"T1", "T2", "T3"}) {
    const ActionEstimate e = cost.estimate(m, s, req("fly-to", "", to));
    ASSERT_TRUE(e.ok()) << to << ": " << e.reason;
    EXPECT_GT(e.duration_ns, prev) << to;
    prev = e.duration_ns;
    const ActionEstimate d = cost.estimate(m, s, req("deliver-box", "D", to));
    ASSERT_TRUE(d.ok()) << d.reason;
    // Carrying a box is slower than flying empty over the same leg.
    EXPECT_GT(d.duration_ns - seconds_to_ns_ceil(m.box_pickup_s + m.box_drop_s), e.duration_ns);
  }
}

TEST_F(PhysicsCost, BlockedLegCostsTheDetour) {
  const PlatformState s = hovering_at_depot();
  const ActionEstimate behind = cost.estimate(m, s, req("fly-to", "", "X"));
  const ActionEstimate open = cost.estimate(m, s, req("fly-to", "", "Y"));
  ASSERT_TRUE(behind.ok() && open.ok());
  EXPECT_FALSE(cost.leg(m, "D", "X").straight);
  EXPECT_TRUE(cost.leg(m, "D", "Y").straight);
  // Same straight-line distance (140 m), but the ridge forces a detour through the gap.
  EXPECT_GT(behind.distance_m, open.distance_m + 100.0);
  EXPECT_GT(behind.duration_ns, open.duration_ns);
}

TEST_F(PhysicsCost, ScanTimeGrowsWithArea) {
  const PlatformState s = hovering_at_depot();
  ActionRequest small = req("scan-area", "", "");
  small.area = "A_small";
  ActionRequest big = small;
  big.area = "A_big";
  const ActionEstimate a = cost.estimate(m, s, small), b = cost.estimate(m, s, big);
  ASSERT_TRUE(a.ok() && b.ok()) << a.reason << b.reason;
  EXPECT_GT(b.duration_ns, a.duration_ns);
  EXPECT_FALSE(a.after.place.has_value());
}

TEST_F(PhysicsCost, LegsArePlannedOnce) {
  const PlatformState s = hovering_at_depot();
  const auto before = cost.leg_cache().misses();
  const ActionEstimate e1 = cost.estimate(m, s, req("fly-to", "", "X"));
  const auto after_first = cost.leg_cache().misses();
  const ActionEstimate e2 = cost.estimate(m, s, req("fly-to", "", "X"));
  EXPECT_EQ(cost.leg_cache().misses(), after_first);
  EXPECT_GT(after_first, before);
  EXPECT_EQ(e1.duration_ns, e2.duration_ns);
}

TEST_F(PhysicsCost, ReturnHomeLands) {
  PlatformModel h = m;
  h.home_place = "D";
  PlatformState s = cost.estimate(h, hovering_at_depot(), req("fly-to", "", "T3")).after;
  const TravelEstimate home = cost.return_home(h, s);
  ASSERT_EQ(home.status, EstimateStatus::kOk);
  EXPECT_FALSE(home.after.airborne);
  EXPECT_EQ(home.after.place.value_or(""), "D");
  EXPECT_GT(home.duration_ns, seconds_to_ns_ceil(h.landing_s));
  EXPECT_EQ(cost.return_home(m, s).duration_ns, 0);  // no home place
}

TEST_F(PhysicsCost, PlaceOnTheRidgeIsAboveTheCeiling) {
  world::Places p = places;
  p.add(Place{"crest", PlaceKind::kSurvivor, {100, 50, 0}, {}});
  p.set_ground_heights(terrain);
  PhysicsCostModel c(terrain, p, [] {
    PhysicsCostOptions o;
    o.world_max_altitude_m = 50.0;
    return o;
  }());
  const ActionEstimate e = c.estimate(m, hovering_at_depot(), req("fly-to", "", "crest"));
  EXPECT_EQ(e.status, EstimateStatus::kNoPath);
}

}  // namespace
}  // namespace tstsim::vehicles
