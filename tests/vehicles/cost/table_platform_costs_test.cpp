// TableCostModel::for_platform (estimates by request index, strings resolved once) against the
// string-keyed estimate() / return_home() on a table with several platforms (by name, by type and
// "*"), a loaded table, home places, every action type, unknown types, unknown places, missing
// capabilities and states at every place, an unknown one and none: every field equal, errors
// included; and the durations it gives against the test's own closure of the cells. Random
// question sequences (states drawn at random, chained, and asked again with another energy or
// another position, airborne flag, box or carrier) against estimate(), bit for bit, and the
// energy sums against the test's own arithmetic.
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "vehicles/cost/table_cost_model.h"

namespace tstsim::vehicles::platform_costs_test {
namespace {

const char* kTable = R"({
  "places": ["depot", "C", "S1", "S2", "A1", "far"],
  "travel_s": {
    "*":    [[0, 10.5, 120, 130, 40, null], [11, 0, 100, 90, 35, null],
             [121, 101, 0, 33.25, 70, null], [131, 91, 34, 0, 66, null],
             [41, 36, 71, 67, 0, null], [null, null, null, null, null, 0]],
    "P2":   [[0, 20, null, 260, null, null], [21, 0, 200, 180, null, null],
             [241, 201, 0, 66, null, null], [261, 181, 67, 0, null, null],
             [null, null, null, null, 0, null], [null, null, null, null, null, 0]],
    "fast": [[0, 5, 60, 65, 20, 500], [5.5, 0, 50, 45, 17.5, null],
             [60.5, 50.5, 0, 16.625, 35, null], [65.5, 45.5, 17, 0, 33, null],
             [20.5, 18, 35.5, 33.5, 0, null], [null, null, null, null, null, 0]]
  },
  "loaded_travel_s": {
    "*":  [[0, 30, 400, 150, null, null], [31, 0, 140, 120, null, null],
           [null, null, 0, null, null, null], [null, null, 150, 0, null, null],
           [null, null, null, null, 0, null], [null, null, null, null, null, 0]],
    "P3": [[0, 12, 160, null, null, null], [null, 0, 90, null, null, null],
           [null, null, 0, null, null, null], [null, null, null, 0, null, null],
           [null, null, null, null, 0, null], [null, null, null, null, null, 0]]
  },
  "durations_s": {
    "*":    {"load-box": 60, "deliver-box@depot>S2": 150.125, "inspect@S1": 44},
    "P1":   {"deliver-box@S2": 99, "deliver-box@depot>S1": 77, "scan-area@A1": 300},
    "fast": {"scan-area": 120.5, "inspect": 9, "unload-deliver@C>S2": 61}
  }
})";

PlatformState at(const std::string& place, bool airborne = true) {
  PlatformState s;
  s.place = place;
  s.airborne = airborne;
  s.energy_used_j = 1234.5;
  return s;
}

void expect_same_state(const PlatformState& a, const PlatformState& b, const std::string& what) {
  EXPECT_EQ(a.position.x, b.position.x) << what;
  EXPECT_EQ(a.position.y, b.position.y) << what;
  EXPECT_EQ(a.position.z, b.position.z) << what;
  EXPECT_EQ(a.place, b.place) << what;
  EXPECT_EQ(a.airborne, b.airborne) << what;
  EXPECT_EQ(a.box, b.box) << what;
  EXPECT_EQ(a.carrier, b.carrier) << what;
  EXPECT_EQ(a.energy_used_j, b.energy_used_j) << what;
}

void expect_same_travel(const TravelEstimate& a, const TravelEstimate& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.duration_ns, b.duration_ns) << what;
  EXPECT_EQ(a.distance_m, b.distance_m) << what;
  EXPECT_EQ(a.energy_j, b.energy_j) << what;
  expect_same_state(a.after, b.after, what + " (travel after)");
}

void expect_same(const ActionEstimate& a, const ActionEstimate& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
  expect_same_travel(a.travel, b.travel, what);
  EXPECT_EQ(a.duration_ns, b.duration_ns) << what;
  EXPECT_EQ(a.max_duration_ns, b.max_duration_ns) << what;
  EXPECT_EQ(a.energy_j, b.energy_j) << what;
  EXPECT_EQ(a.start_place, b.start_place) << what;
  EXPECT_EQ(a.end_place, b.end_place) << what;
  EXPECT_EQ(a.distance_m, b.distance_m) << what;
  expect_same_state(a.after, b.after, what + " (after)");
}

ActionRequest request(const std::string& type, const std::string& from, const std::string& to,
                      const std::string& area = "") {
  ActionRequest r;
  r.type = type;
  r.from = from;
  r.to = to;
  r.area = area;
  return r;
}

// Every kind of request the model prices or refuses, with known and unknown places.
std::vector<ActionRequest> requests() {
  std::vector<ActionRequest> rs;
  const std::vector<std::string> places = {"depot", "C", "S1", "S2", "A1", "far", "nowhere", ""};
  for (const char* type : {"load-box", "deliver-box", "unload-deliver", "fly-carrier", "fly-to"}) {
    for (const std::string& from : places)
      for (const std::string& to : places) rs.push_back(request(type, from, to));
  }
  for (const std::string& area : places) rs.push_back(request("scan-area", "", "", area));
  for (const std::string& p : places) {
    rs.push_back(request("inspect", p, ""));
    rs.push_back(request("inspect", "", p));
    rs.push_back(request("inspect", "", "", p));
    rs.push_back(request("dance", p, "S1"));
  }
  ActionRequest cam = request("inspect", "", "S1");
  cam.capabilities = {"camera"};  // nobody has it: kIncapable
  rs.push_back(cam);
  ActionRequest carrier = request("fly-carrier", "C", "S2");
  carrier.capabilities = {"fly-carrier"};
  rs.push_back(carrier);
  return rs;
}

std::vector<PlatformModel> fleet() {
  PlatformModel p1 = rmax_model("P1");  // P1's durations, "*" travel
  PlatformModel p2 = rmax_model("P2");  // its own travel cells, "*" where null
  p2.home_place = "depot";
  PlatformModel p3 = rmax_model("P3");  // its own loaded table
  p3.capabilities.insert("fly-carrier");
  p3.home_place = "far";
  PlatformModel p4 = rmax_model("P4");  // matched by its type "fast"
  p4.type = "fast";
  p4.home_place = "nowhere";
  p4.power_hover_w = 9000.0;
  PlatformModel p5 = rmax_model("P5");  // a scout: no carry-box
  p5.capabilities = {"fly", "scan"};
  return {p1, p2, p3, p4, p5};
}

TEST(TablePlatformCosts, AgreesWithTheStringKeyedEstimates) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(kTable), "x");
  const std::vector<ActionRequest> rs = requests();
  std::vector<PlatformState> states;
  for (const char* p : {"depot", "C", "S1", "S2", "A1", "far", "nowhere"}) {
    states.push_back(at(p));
    states.push_back(at(p, false));
  }
  states.push_back(PlatformState{});  // at no named place
  PlatformState loaded = at("C");
  loaded.box = "B1";
  loaded.carrier = "K1";
  states.push_back(loaded);
  int ok = 0, refused = 0;
  for (const PlatformModel& m : fleet()) {
    const std::unique_ptr<PlatformCosts> costs = t.for_platform(m, rs);
    ASSERT_NE(costs, nullptr);
    // Twice over, states in the outer loop: each request is prepared once and reused from
    // other states.
    for (int pass = 0; pass < 2; ++pass) {
      for (const PlatformState& s : states) {
        for (std::size_t r = 0; r < rs.size(); ++r) {
          const std::string what = m.name + " from " + s.place.value_or("(none)") + " " +
                                   rs[r].type + " " + rs[r].from + ">" + rs[r].to + " @" +
                                   rs[r].area;
          const ActionEstimate want = t.estimate(m, s, rs[r]);
          expect_same(costs->estimate(s, r), want, what);
          (want.ok() ? ok : refused) += 1;
        }
        expect_same_travel(costs->return_home(s), t.return_home(m, s),
                           m.name + " home from " + s.place.value_or("(none)"));
      }
    }
    // Chained: each estimate from the state the previous one left (the allocator's timelines).
    PlatformState s = m.start_place.empty() ? at("depot") : at(m.start_place);
    for (std::size_t r = 0; r < rs.size(); ++r) {
      const ActionEstimate want = t.estimate(m, s, rs[r]);
      expect_same(costs->estimate(s, r), want, m.name + " chained " + std::to_string(r));
      if (want.ok()) s = want.after;
    }
  }
  // The mix covers both answers (and every refusal kind: below).
  EXPECT_GT(ok, 1000);
  EXPECT_GT(refused, 1000);
}

// The same errors, word for word, for each way an estimate fails.
TEST(TablePlatformCosts, RefusesWithTheSameErrors) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(kTable), "x");
  const std::vector<ActionRequest> rs = {
      request("deliver-box", "depot", "S1"),    // 0: ok for P1
      request("deliver-box", "nowhere", "S1"),  // 1: unknown start place
      request("deliver-box", "depot", ""),      // 2: no destination
      request("dance", "depot", "S1"),          // 3: unknown type, no duration
      request("scan-area", "", "", "S2"),       // 4: no scan duration for P1 at S2
      request("fly-to", "", "far"),             // 5: no route to far: no duration
  };
  const PlatformModel p1 = rmax_model("P1");
  PlatformModel scout = rmax_model("P5");
  scout.capabilities = {"fly", "scan"};
  const auto c1 = t.for_platform(p1, rs);
  const auto cs = t.for_platform(scout, rs);
  const std::vector<std::pair<std::size_t, EstimateStatus>> expected = {
      {1, EstimateStatus::kUnknownPlace},
      {2, EstimateStatus::kUnknownPlace},
      {3, EstimateStatus::kUnknownAction},
      {4, EstimateStatus::kUnknownAction},
      {5, EstimateStatus::kUnknownAction}};
  for (const auto& [r, status] : expected) {
    const ActionEstimate got = c1->estimate(at("C"), r);
    EXPECT_EQ(got.status, status) << r << ": " << got.reason;
    EXPECT_FALSE(got.reason.empty()) << r;
    expect_same(got, t.estimate(p1, at("C"), rs[r]), "P1 request " + std::to_string(r));
  }
  // Travel to the start fails before the duration is looked up.
  const ActionEstimate stranded = c1->estimate(at("far"), 0);
  EXPECT_EQ(stranded.status, EstimateStatus::kUnknownPlace);
  expect_same(stranded, t.estimate(p1, at("far"), rs[0]), "from far");
  const ActionEstimate incapable = cs->estimate(at("C"), 0);
  EXPECT_EQ(incapable.status, EstimateStatus::kIncapable);
  expect_same(incapable, t.estimate(scout, at("C"), rs[0]), "scout");
  const ActionEstimate nowhere = c1->estimate(PlatformState{}, 0);
  EXPECT_EQ(nowhere.status, EstimateStatus::kBadState);
  expect_same(nowhere, t.estimate(p1, PlatformState{}, rs[0]), "no place");
  PlatformModel home_unknown = p1;
  home_unknown.home_place = "nowhere";
  const auto ch = t.for_platform(home_unknown, rs);
  EXPECT_EQ(ch->return_home(at("C")).status, EstimateStatus::kUnknownPlace);
}

// An independent check of what both answer: fly-to lasts the closed travel between its places
// (the test's own Floyd-Warshall over the platform's cells: its name's table, else its type's,
// else "*", a null cell falling through to the next), for platforms keyed by name, type and "*".
TEST(TablePlatformCosts, MovingActionsLastTheClosedTravel) {
  const nlohmann::json j = nlohmann::json::parse(kTable);
  const TableCostModel t = TableCostModel::parse(j, "x");
  const std::vector<std::string> places = j["places"];
  const std::size_t n = places.size();
  std::vector<ActionRequest> rs;
  for (std::size_t b = 0; b < n; ++b) rs.push_back(request("fly-to", "", places[b]));
  int compared = 0;
  for (const PlatformModel& m : fleet()) {
    std::vector<std::optional<std::int64_t>> d(n * n);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        if (a == b) {
          d[a * n + b] = 0;
          continue;
        }
        for (const std::string& key : {m.name, m.type, std::string("*")}) {
          if (!j["travel_s"].contains(key)) continue;
          const auto& cell = j["travel_s"][key][a][b];
          if (cell.is_null()) continue;
          d[a * n + b] = static_cast<std::int64_t>(std::ceil(cell.get<double>() * 1e9 - 1e-3));
          break;
        }
      }
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = 0; b < n; ++b)
          if (d[a * n + k] && d[k * n + b] &&
              (!d[a * n + b] || *d[a * n + k] + *d[k * n + b] < *d[a * n + b]))
            d[a * n + b] = *d[a * n + k] + *d[k * n + b];
    const auto costs = t.for_platform(m, rs);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const ActionEstimate e = costs->estimate(at(places[a]), b);
        const std::string what = m.name + " " + places[a] + "->" + places[b];
        ASSERT_EQ(e.ok(), d[a * n + b].has_value()) << what << ": " << e.reason;
        if (!e.ok()) continue;
        EXPECT_EQ(e.travel.duration_ns, 0) << what;
        EXPECT_EQ(e.duration_ns, *d[a * n + b]) << what;
        EXPECT_EQ(e.after.place.value_or(""), places[b]) << what;
        ++compared;
      }
  }
  EXPECT_GT(compared, 100);
  // The loaded table's route depot -> C -> S1 (30 + 140 < 400) prices deliver-box for P2.
  const std::vector<ActionRequest> box = {request("unload-deliver", "depot", "S1")};
  const PlatformModel p2 = rmax_model("P2");
  const auto c2 = t.for_platform(p2, box);
  const ActionEstimate e = c2->estimate(at("S2"), 0);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.duration_ns, 170'000'000'000);
  EXPECT_EQ(e.end_place, "S1");
}

// Bit patterns: == on doubles would let 0.0 stand for -0.0.
std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

void expect_bits_state(const PlatformState& a, const PlatformState& b, const std::string& what) {
  EXPECT_EQ(bits(a.position.x), bits(b.position.x)) << what;
  EXPECT_EQ(bits(a.position.y), bits(b.position.y)) << what;
  EXPECT_EQ(bits(a.position.z), bits(b.position.z)) << what;
  EXPECT_EQ(a.place, b.place) << what;
  EXPECT_EQ(a.airborne, b.airborne) << what;
  EXPECT_EQ(a.box, b.box) << what;
  EXPECT_EQ(a.carrier, b.carrier) << what;
  EXPECT_EQ(bits(a.energy_used_j), bits(b.energy_used_j)) << what;
}

// Every field of two estimates, doubles by their bits.
void expect_bits(const ActionEstimate& a, const ActionEstimate& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
  EXPECT_EQ(a.travel.status, b.travel.status) << what;
  EXPECT_EQ(a.travel.duration_ns, b.travel.duration_ns) << what;
  EXPECT_EQ(bits(a.travel.distance_m), bits(b.travel.distance_m)) << what;
  EXPECT_EQ(bits(a.travel.energy_j), bits(b.travel.energy_j)) << what;
  expect_bits_state(a.travel.after, b.travel.after, what + " (travel after)");
  EXPECT_EQ(a.duration_ns, b.duration_ns) << what;
  EXPECT_EQ(a.max_duration_ns, b.max_duration_ns) << what;
  EXPECT_EQ(bits(a.energy_j), bits(b.energy_j)) << what;
  EXPECT_EQ(a.start_place, b.start_place) << what;
  EXPECT_EQ(a.end_place, b.end_place) << what;
  EXPECT_EQ(bits(a.distance_m), bits(b.distance_m)) << what;
  expect_bits_state(a.after, b.after, what + " (after)");
}

// An energy whose sums round differently when added in another order: random mantissas over
// many magnitudes, and the signed zeros.
double random_energy(std::mt19937_64& rng) {
  switch (rng() % 8) {
    case 0:
      return 0.0;
    case 1:
      return -0.0;
    default: {
      std::uniform_real_distribution<double> mant(1.0, 2.0);
      std::uniform_int_distribution<int> exp(-30, 40);
      return std::ldexp(mant(rng), exp(rng));
    }
  }
}

PlatformState random_state(std::mt19937_64& rng) {
  static const std::vector<std::string> places = {"depot", "C", "S1", "S2", "A1", "far", "nowhere"};
  static const std::vector<std::optional<std::string>> loads = {std::nullopt, "B1", "K2"};
  PlatformState s;
  if (rng() % 16 != 0) s.place = places[rng() % places.size()];
  s.airborne = rng() % 2 == 0;
  s.box = loads[rng() % loads.size()];
  s.carrier = loads[rng() % loads.size()];
  std::uniform_real_distribution<double> xy(-500.0, 500.0);
  s.position = {xy(rng), xy(rng), rng() % 4 == 0 ? -0.0 : xy(rng)};
  s.energy_used_j = random_energy(rng);
  return s;
}

// Random questions to for_platform's estimates and to estimate() for each platform: fresh
// random states, the state the last answer left (the allocator's timelines), and earlier
// questions asked again with only the energy changed or with one other field changed (a memo
// keyed on too little answers those wrongly). Every answer equal bit for bit; and the energy
// sums the test's own: travel.after = before + travel (before itself for fly-to, which starts
// where the platform is), after = (before + travel) + action, in that order.
TEST(TablePlatformCosts, RandomQuestionsAgreeBitForBit) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(kTable), "x");
  const std::vector<ActionRequest> rs = requests();
  std::mt19937_64 rng(20261217);
  int repeated = 0, ok = 0, refused = 0, sums_differ = 0;
  for (const PlatformModel& m : fleet()) {
    const std::unique_ptr<PlatformCosts> costs = t.for_platform(m, rs);
    std::vector<std::pair<std::size_t, PlatformState>> asked;
    PlatformState chained = at("depot");
    for (int q = 0; q < 6000; ++q) {
      std::size_t r = rng() % rs.size();
      PlatformState s;
      const unsigned kind = rng() % 8;
      if (kind < 3 && !asked.empty()) {  // an earlier question again
        std::tie(r, s) = asked[rng() % asked.size()];
        s.energy_used_j = random_energy(rng);
        switch (rng() % 6) {  // and, mostly, one other field changed too
          case 0:
            s.airborne = !s.airborne;
            break;
          case 1:
            s.box = s.box ? std::nullopt : std::optional<std::string>("B9");
            break;
          case 2:
            s.carrier = s.carrier ? std::nullopt : std::optional<std::string>("K9");
            break;
          case 3:
            s.position.x = -s.position.x;
            break;
          case 4:
            s.place = s.place == std::optional<std::string>("S1") ? "C" : "S1";
            break;
          default:
            break;
        }
        ++repeated;
      } else if (kind < 6) {
        s = chained;
        s.energy_used_j = random_energy(rng);
      } else {
        s = random_state(rng);
      }
      const std::string what = m.name + " q" + std::to_string(q) + " request " + std::to_string(r) +
                               " from " + s.place.value_or("(none)");
      const ActionEstimate want = t.estimate(m, s, rs[r]);
      const ActionEstimate got = costs->estimate(s, r);
      expect_bits(got, want, what);
      if (HasFailure()) return;  // the first difference says it all
      asked.emplace_back(r, s);
      if (!got.ok()) {
        ++refused;
        continue;
      }
      ++ok;
      const double travel_after =
          rs[r].type == "fly-to" ? s.energy_used_j : s.energy_used_j + got.travel.energy_j;
      EXPECT_EQ(bits(got.travel.after.energy_used_j), bits(travel_after)) << what;
      const double after = s.energy_used_j + got.travel.energy_j + got.energy_j;
      EXPECT_EQ(bits(got.after.energy_used_j), bits(after)) << what;
      if (bits(after) != bits(s.energy_used_j + (got.travel.energy_j + got.energy_j)))
        ++sums_differ;
      if (rng() % 2 == 0) chained = got.after;
    }
  }
  // Both answers, many repeats, and sums whose order shows.
  EXPECT_GT(ok, 5000);
  EXPECT_GT(refused, 2000);
  EXPECT_GT(repeated, 5000);
  EXPECT_GT(sums_differ, 100);
}

}  // namespace
}  // namespace tstsim::vehicles::platform_costs_test
