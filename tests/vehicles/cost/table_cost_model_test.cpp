#include "vehicles/cost/table_cost_model.h"

#include <cmath>
#include <map>
#include <optional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"

namespace tstsim::vehicles {
namespace {

const char* kTable = R"({
  "places": ["depot", "C", "S1", "S2"],
  "travel_s": {
    "*":  [[0, 10.5, 120, 130], [11, 0, 100, 90], [121, 101, 0, 33.25], [131, 91, 34, 0]],
    "P2": [[0, 20, null, 260], [21, 0, 200, 180], [241, 201, 0, 66], [261, 181, 67, 0]]
  },
  "durations_s": {
    "*": {"load-box": 60, "deliver-box": 150.125},
    "P1": {"deliver-box@S2": 99, "deliver-box@depot>S1": 77, "scan-area@A1": 300}
  }
})";

PlatformState at(const std::string& place) {
  PlatformState s;
  s.place = place;
  s.airborne = true;
  return s;
}

// The test's own closure of a matrix of seconds (nullopt = no cell): Floyd-Warshall over the
// cells rounded up to whole nanoseconds, as the model documents.
std::vector<std::optional<std::int64_t>> closed_ns(
    const std::vector<std::vector<std::optional<double>>>& cells) {
  const std::size_t n = cells.size();
  std::vector<std::optional<std::int64_t>> d(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j)
        d[i * n + j] = 0;
      else if (cells[i][j])
        d[i * n + j] = static_cast<std::int64_t>(std::ceil(*cells[i][j] * 1e9 - 1e-3));
    }
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (d[i * n + k] && d[k * n + j] &&
            (!d[i * n + j] || *d[i * n + k] + *d[k * n + j] < *d[i * n + j]))
          d[i * n + j] = *d[i * n + k] + *d[k * n + j];
  return d;
}

// Travel is the metric closure of the given cells (a platform's cells: its own table where it
// gives one, the "*" table elsewhere); a metric cell is reproduced exactly.
TEST(TableCostModel, TravelIsTheClosureOfTheGivenCells) {
  const nlohmann::json j = nlohmann::json::parse(kTable);
  const TableCostModel t = TableCostModel::parse(j, "s.json#/costs");
  const std::vector<std::string> places = j["places"];
  const std::size_t n = places.size();
  int shortened = 0;
  for (const std::string plat : {"P1", "P2"}) {
    const PlatformModel m = rmax_model(plat);
    const auto& mat = j["travel_s"].contains(plat) ? j["travel_s"][plat] : j["travel_s"]["*"];
    std::vector<std::vector<std::optional<double>>> cells(n, std::vector<std::optional<double>>(n));
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t c = 0; c < n; ++c) {
        // A null cell is "not given here": the "*" table answers.
        const auto& cell = mat[r][c].is_null() ? j["travel_s"]["*"][r][c] : mat[r][c];
        if (!cell.is_null()) cells[r][c] = cell.get<double>();
      }
    const auto d = closed_ns(cells);
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t c = 0; c < n; ++c) {
        const TravelEstimate e = t.travel(m, at(places[r]), places[c]);
        ASSERT_EQ(e.status, EstimateStatus::kOk) << plat << " " << r << " " << c;
        EXPECT_EQ(e.duration_ns, *d[r * n + c]) << plat << " " << places[r] << "->" << places[c];
        EXPECT_EQ(e.after.place.value_or(""), places[c]);
        if (r != c && *d[r * n + c] < static_cast<std::int64_t>(*cells[r][c] * 1e9)) ++shortened;
      }
    }
  }
  EXPECT_GT(shortened, 0);  // the table is not metric: the closure matters here
  // Metric cells come out exactly.
  EXPECT_EQ(t.travel(rmax_model("P1"), at("depot"), "C").duration_ns, 10'500'000'000);
  EXPECT_EQ(t.travel(rmax_model("P1"), at("S1"), "S2").duration_ns, 33'250'000'000);
}

// Random tables, some cells null (a route or none), many ties, a platform table over "*": every
// closed time, its seconds and the places a changed entry lists as its route match the test's own
// Floyd-Warshall with next-place tracking (same strict "shorter" rule, so ties keep the earlier
// route). Seeds with cells of 1e8 s take the model's general loop (its kInf bound), the others
// its working-copy loop. Seeds 61-100 are metric tables (places in a plane, 20 s per leg on top
// of the distance, as `tstsim generate` makes them), which the model's first pass finds closed;
// on the even ones P1 has one cell 500 s longer, which a route through another place replaces.
TEST(TableCostModel, ClosureAgreesWithAPlainFloydWarshallOnRandomTables) {
  int routes_changed = 0, unreachable = 0, metric_changed = 0, metric_inflated = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    std::uint64_t x = seed * 0x9E3779B97F4A7C15ULL;
    auto next_rand = [&x](int mod) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      return static_cast<int>(x % static_cast<std::uint64_t>(mod));
    };
    // Three places on some metric seeds: the inflated cell's only other route is through the
    // last place.
    const int n = seed > 60 && seed % 10 == 2 ? 3 : 2 + next_rand(11);
    const bool huge = seed % 5 == 0;
    std::vector<std::string> places;
    for (int i = 0; i < n; ++i) places.push_back("L" + std::to_string(i));
    auto random_matrix = [&](int null_pct) {
      nlohmann::json mat = nlohmann::json::array();
      for (int i = 0; i < n; ++i) {
        nlohmann::json row = nlohmann::json::array();
        for (int k = 0; k < n; ++k) {
          if (i == k)
            row.push_back(0);
          else if (next_rand(100) < null_pct)
            row.push_back(nullptr);
          else if (huge)
            row.push_back(1e8 * (1 + next_rand(3)));
          else
            row.push_back(next_rand(4) == 0 ? 0.5 * (1 + next_rand(40)) : 1.0 + next_rand(12));
        }
        mat.push_back(row);
      }
      return mat;
    };
    nlohmann::json j;
    j["places"] = places;
    const bool metric = seed > 60;
    if (metric) {
      std::vector<std::pair<int, int>> xy;
      for (int i = 0; i < n; ++i) xy.push_back({next_rand(1000), next_rand(1000)});
      nlohmann::json mat = nlohmann::json::array(), p1 = nlohmann::json::array();
      for (int i = 0; i < n; ++i) {
        nlohmann::json row = nlohmann::json::array(), none = nlohmann::json::array();
        for (int k = 0; k < n; ++k) {
          const double dist = std::hypot(xy[i].first - xy[k].first, xy[i].second - xy[k].second);
          row.push_back(i == k ? 0.0 : std::round(dist / 10.0 + 20.0));
          none.push_back(nullptr);
        }
        mat.push_back(row);
        p1.push_back(none);
      }
      if (seed % 2 == 0 && n > 2) {
        p1[0][1] = mat[0][1].get<double>() + 500.0;
        ++metric_inflated;
      }
      j["travel_s"]["*"] = mat;
      j["travel_s"]["P1"] = p1;
    } else {
      j["travel_s"]["*"] = random_matrix(45);
      j["travel_s"]["P1"] = random_matrix(70);
    }
    const TableCostModel t = TableCostModel::parse(j, "x");
    for (const std::string plat : {"P1", "P2"}) {
      const PlatformModel m = rmax_model(plat);
      const std::size_t nn = static_cast<std::size_t>(n) * n;
      std::vector<std::int64_t> d(nn, -1);
      std::vector<double> sec(nn, 0.0);
      std::vector<int> nxt(nn, -1);
      std::vector<std::optional<double>> given(nn);
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
          const std::size_t q = static_cast<std::size_t>(r) * n + c;
          if (r == c) {
            d[q] = 0;
            nxt[q] = c;
            continue;
          }
          nlohmann::json cell = nullptr;
          if (plat == "P1") cell = j["travel_s"]["P1"][r][c];
          if (cell.is_null()) cell = j["travel_s"]["*"][r][c];
          if (cell.is_null()) continue;
          given[q] = cell.get<double>();
          d[q] = static_cast<std::int64_t>(std::ceil(*given[q] * 1e9 - 1e-3));
          sec[q] = *given[q];
          nxt[q] = c;
        }
      for (int k = 0; k < n; ++k)
        for (int i = 0; i < n; ++i)
          for (int c = 0; c < n; ++c) {
            const std::size_t ik = static_cast<std::size_t>(i) * n + k;
            const std::size_t kc = static_cast<std::size_t>(k) * n + c;
            const std::size_t ic = static_cast<std::size_t>(i) * n + c;
            if (d[ik] < 0 || d[kc] < 0) continue;
            if (d[ic] >= 0 && d[ik] + d[kc] >= d[ic]) continue;
            d[ic] = d[ik] + d[kc];
            sec[ic] = sec[ik] + sec[kc];
            nxt[ic] = nxt[ik];
          }
      std::map<std::string, TravelClosureEntry> by;
      for (const auto& e : t.travel_closure({m})) by[e.from + ">" + e.to] = e;
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
          const std::size_t q = static_cast<std::size_t>(r) * n + c;
          const std::string what =
              "seed " + std::to_string(seed) + " " + plat + " " + places[r] + "->" + places[c];
          const auto ns = t.travel_ns(m, places[r], places[c]);
          if (d[q] < 0) {
            EXPECT_FALSE(ns.has_value()) << what;
            ++unreachable;
            continue;
          }
          ASSERT_TRUE(ns.has_value()) << what;
          EXPECT_EQ(*ns, d[q]) << what;
          EXPECT_EQ(t.travel_s(m, places[r], places[c]).value_or(-1.0), sec[q]) << what;
          const bool changed = r != c && !(given[q] && std::ceil(*given[q] * 1e9 - 1e-3) ==
                                                           static_cast<double>(d[q]));
          const auto it = by.find(places[r] + ">" + places[c]);
          ASSERT_EQ(it != by.end(), changed) << what;
          if (!changed) continue;
          ++routes_changed;
          if (metric) ++metric_changed;
          std::vector<std::string> via;
          for (int v = nxt[q]; v != c; v = nxt[static_cast<std::size_t>(v) * n + c])
            via.push_back(places[v]);
          EXPECT_EQ(it->second.via, via) << what;
          EXPECT_EQ(it->second.closed_s, sec[q]) << what;
        }
    }
  }
  EXPECT_GT(routes_changed, 100);
  EXPECT_GT(unreachable, 0);
  // Only the inflated cells change in the metric tables (one route each, on P1 only).
  EXPECT_GT(metric_inflated, 10);
  EXPECT_EQ(metric_changed, metric_inflated);
}

// Counterexample 3 of issue 16 at the model: B -> C is tabled 1000 s, B -> D -> C is 3 s.
TEST(TableCostModel, ARouteThroughAnotherPlaceReplacesALongerOrMissingCell) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(R"({
    "places": ["A", "B", "C", "D"],
    "travel_s": {"*": [[0, 10, null, null], [10, 0, 1000, 1], [500, 500, 0, 500], [500, 500, 2, 0]]}
  })"),
                                                 "x");
  const PlatformModel m = rmax_model("P1");
  EXPECT_EQ(t.travel(m, at("B"), "C").duration_ns, 3'000'000'000);
  EXPECT_EQ(t.travel(m, at("A"), "C").duration_ns, 13'000'000'000);  // missing: A -> B -> D -> C
  EXPECT_EQ(t.travel(m, at("A"), "D").duration_ns, 11'000'000'000);
  EXPECT_EQ(t.travel(m, at("C"), "A").duration_ns, 500'000'000'000);
  const auto changed = t.travel_closure({m, rmax_model("P2")});  // one key "*": listed once
  std::map<std::string, TravelClosureEntry> by;
  for (const auto& e : changed) by[e.from + ">" + e.to] = e;
  ASSERT_EQ(by.size(), changed.size());
  ASSERT_TRUE(by.count("B>C"));
  EXPECT_EQ(by["B>C"].platform_key, "*");
  EXPECT_EQ(by["B>C"].table, "travel_s");
  EXPECT_EQ(by["B>C"].given_s, 1000.0);
  EXPECT_EQ(by["B>C"].closed_s, 3.0);
  EXPECT_EQ(by["B>C"].via, std::vector<std::string>{"D"});
  ASSERT_TRUE(by.count("A>C"));
  EXPECT_FALSE(by["A>C"].given_s.has_value());
  EXPECT_EQ(by["A>C"].via, (std::vector<std::string>{"B", "D"}));
  EXPECT_FALSE(by.count("C>A"));  // 500 s given, no shorter route
  // A moving action without a tabled duration lasts the closed travel.
  ActionRequest r;
  r.type = "deliver-box";
  r.from = "B";
  r.to = "C";
  EXPECT_EQ(t.estimate(m, at("A"), r).duration_ns, 3'000'000'000);
  // Unreachable: no cell and no route, or a place the table does not name.
  const TableCostModel island = TableCostModel::parse(
      nlohmann::json::parse(R"({"places": ["A", "B"], "travel_s": {"*": [[0, null], [5, 0]]}})"),
      "x");
  EXPECT_EQ(island.travel(m, at("A"), "B").status, EstimateStatus::kUnknownPlace);
  const auto why = island.unreachable_reason(m, at("A"), "B");
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("no tabled travel from 'A' to 'B'"), std::string::npos) << *why;
  EXPECT_FALSE(island.unreachable_reason(m, at("B"), "A").has_value());
  EXPECT_NE(island.unreachable_reason(m, at("A"), "Q")->find("does not name 'Q'"),
            std::string::npos);
}

TEST(TableCostModel, ReproducesDurationsMostSpecificFirst) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(kTable), "x");
  const PlatformModel p1 = rmax_model("P1"), p2 = rmax_model("P2");
  ActionRequest r;
  r.type = "deliver-box";
  r.from = "depot";
  r.to = "S1";
  ActionEstimate e = t.estimate(p1, at("C"), r);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.travel.duration_ns, 11'000'000'000);
  EXPECT_EQ(e.duration_ns, 77'000'000'000);  // deliver-box@depot>S1
  EXPECT_EQ(e.after.place.value_or(""), "S1");
  r.to = "S2";
  EXPECT_EQ(t.estimate(p1, at("C"), r).duration_ns, 99'000'000'000);   // deliver-box@S2
  EXPECT_EQ(t.estimate(p2, at("C"), r).duration_ns, 150'125'000'000);  // "*"
  // No tabled duration for a moving action: the tabled travel from start to end.
  r.type = "unload-deliver";
  r.from = "C";
  r.to = "S1";
  EXPECT_EQ(t.estimate(p1, at("C"), r).duration_ns, 100'000'000'000);
  // fly-to: its flight is the action.
  ActionRequest f;
  f.type = "fly-to";
  f.to = "S2";
  e = t.estimate(p2, at("S1"), f);
  EXPECT_EQ(e.travel.duration_ns, 0);
  EXPECT_EQ(e.duration_ns, 66'000'000'000);
  ActionRequest s;
  s.type = "scan-area";
  s.area = "A1";
  EXPECT_EQ(t.estimate(p1, at("A1"), s).duration_ns, 300'000'000'000);
  EXPECT_EQ(t.estimate(p2, at("A1"), s).status, EstimateStatus::kUnknownAction);
  PlatformModel scout = p1;
  scout.capabilities = {"fly", "scan"};
  EXPECT_EQ(t.estimate(scout, at("C"), r).status, EstimateStatus::kIncapable);
  EXPECT_EQ(t.estimate(p1, PlatformState{}, r).status, EstimateStatus::kBadState);
}

TEST(TableCostModel, SymmetricAndHome) {
  const TableCostModel t =
      TableCostModel::parse(nlohmann::json::parse(R"({"places": ["a", "b"], "symmetric": true,
                                "travel_s": {"rmax": [[0, 42], [null, 0]]}})"),
                            "x");
  PlatformModel m = rmax_model("P9");  // matched by its type
  EXPECT_EQ(t.travel(m, at("b"), "a").duration_ns, 42'000'000'000);
  m.home_place = "a";
  EXPECT_EQ(t.return_home(m, at("b")).duration_ns, 42'000'000'000);
}

void expect_error_at(const char* json, const std::string& where) {
  try {
    (void)TableCostModel::parse(nlohmann::json::parse(json), "s.json#/costs");
    FAIL() << "expected InputError for " << json;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
  }
}

TEST(TableCostModel, ErrorsSayWhere) {
  expect_error_at(R"([])", "s.json#/costs");
  expect_error_at(R"({"travel": {}})", "s.json#/costs/travel");
  expect_error_at(R"({"places": ["a", "a"]})", "s.json#/costs/places/1");
  expect_error_at(R"({"places": ["a", "b"], "travel_s": {"*": [[0, 1]]}})",
                  "s.json#/costs/travel_s/*");
  expect_error_at(R"({"places": ["a", "b"], "travel_s": {"*": [[0, 1], [1, -2]]}})",
                  "s.json#/costs/travel_s/*/1/1");
  expect_error_at(
      R"({"places": ["a", "b"], "symmetric": true, "travel_s": {"*": [[0, 1], [2, 0]]}})",
      "s.json#/costs/travel_s/*/0/1");
  expect_error_at(R"({"durations_s": {"P1": {"@a": 3}}})", "s.json#/costs/durations_s/P1/@a");
  expect_error_at(R"({"places": ["a"], "loaded_travel_s": {"*": [[-1]]}})",
                  "s.json#/costs/loaded_travel_s/*/0/0");
  expect_error_at(R"({"durations_s": {"P1": {"load-box": "x"}}})",
                  "s.json#/costs/durations_s/P1/load-box");
}

// A type the model does not know is priced by the table's durations alone; a type with no
// duration for a platform is kUnknownAction with a reason naming the type and the keys.
TEST(TableCostModel, AnyActionTypeIsPricedByItsDurations) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(R"({
    "places": ["A", "B"], "travel_s": {"*": [[0, 30], [30, 0]]},
    "durations_s": {"*": {"inspect@B": 40}, "P2": {"inspect": 7}}})"),
                                                 "x");
  ActionRequest r;
  r.type = "inspect";
  r.to = "B";  // a "place" parameter: where the action happens
  r.capabilities = {"camera"};
  PlatformModel p1 = rmax_model("P1");
  p1.capabilities = {"camera"};
  const ActionEstimate e = t.estimate(p1, at("A"), r);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.travel.duration_ns, 30'000'000'000);  // to B, where it starts
  EXPECT_EQ(e.duration_ns, 40'000'000'000);
  EXPECT_EQ(e.start_place, "B");
  EXPECT_EQ(e.end_place, "B");
  PlatformModel p2 = p1;
  p2.name = "P2";
  EXPECT_EQ(t.estimate(p2, at("A"), r).duration_ns, 40'000'000'000);  // TYPE@PLACE first
  r.to.clear();
  r.from = "A";
  EXPECT_EQ(t.estimate(p2, at("B"), r).duration_ns, 7'000'000'000);
  const ActionEstimate none = t.estimate(p1, at("B"), r);
  EXPECT_EQ(none.status, EstimateStatus::kUnknownAction);
  EXPECT_NE(none.reason.find("'inspect'"), std::string::npos) << none.reason;
  EXPECT_NE(none.reason.find("inspect under P1, rmax, *"), std::string::npos) << none.reason;
  r.type = "dance";
  EXPECT_EQ(t.estimate(p1, at("B"), r).status, EstimateStatus::kUnknownAction);
}

// A node's capabilities replace its type's defaults (today's bug: a scan-area node listing its
// own capabilities still needed fly and scan).
TEST(TableCostModel, NodeCapabilitiesReplaceTheTypeDefaults) {
  const TableCostModel t = TableCostModel::parse(
      nlohmann::json::parse(R"({"durations_s": {"*": {"scan-area@A1": 300}}})"), "x");
  ActionRequest s;
  s.type = "scan-area";
  s.area = "A1";
  s.capabilities = {"camera"};
  PlatformModel cam = rmax_model("P1");
  cam.capabilities = {"camera"};
  const ActionEstimate e = t.estimate(cam, at("A1"), s);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.duration_ns, 300'000'000'000);
  const ActionEstimate no = t.estimate(rmax_model("P2"), at("A1"), s);  // fly, scan, carry-box
  EXPECT_EQ(no.status, EstimateStatus::kIncapable);
  EXPECT_NE(no.reason.find("'camera'"), std::string::npos) << no.reason;
  s.capabilities.clear();
  EXPECT_EQ(t.estimate(cam, at("A1"), s).status, EstimateStatus::kIncapable);
  EXPECT_TRUE(t.estimate(rmax_model("P2"), at("A1"), s).ok());
}

// The loaded part of a load-carrying action uses the loaded table (closed over itself) when it
// has no tabled duration; travel between actions and fly-to use the empty table.
TEST(TableCostModel, LoadedTravelPricesTheLoadedPartOfMovingActions) {
  const TableCostModel t = TableCostModel::parse(nlohmann::json::parse(R"({
    "places": ["D", "S", "M"],
    "travel_s": {"*": [[0, 100, 60], [100, 0, 60], [60, 60, 0]]},
    "loaded_travel_s": {"*": [[0, 400, 150], [null, 0, null], [null, 150, 0]],
                        "P2": [[0, 120, null], [null, 0, null], [null, null, 0]]}})"),
                                                 "x");
  const PlatformModel p1 = rmax_model("P1"), p2 = rmax_model("P2");
  ActionRequest d;
  d.type = "deliver-box";
  d.from = "D";
  d.to = "S";
  EXPECT_EQ(t.estimate(p1, at("S"), d).travel.duration_ns, 100'000'000'000);  // empty
  EXPECT_EQ(t.estimate(p1, at("S"), d).duration_ns, 300'000'000'000);         // loaded D -> M -> S
  EXPECT_EQ(t.estimate(p2, at("S"), d).duration_ns, 120'000'000'000);         // P2's own cell first
  EXPECT_EQ(t.loaded_travel_ns(p2, "D", "M"), 150'000'000'000);               // "*" fills the rest
  ActionRequest f;
  f.type = "fly-to";
  f.to = "S";
  EXPECT_EQ(t.estimate(p1, at("D"), f).duration_ns, 100'000'000'000);
  // A pair the loaded table has no route for falls back to the empty travel.
  d.from = "S";
  d.to = "D";
  EXPECT_EQ(t.estimate(p1, at("S"), d).duration_ns, 100'000'000'000);
  bool loaded_entry = false;
  for (const auto& e : t.travel_closure({p1}))
    loaded_entry = loaded_entry || (e.table == "loaded_travel_s" && e.from == "D" && e.to == "S" &&
                                    e.closed_s == 300.0 && e.given_s == 400.0);
  EXPECT_TRUE(loaded_entry);
}

// Copies are independent and equal (the closure cache is not shared).
TEST(TableCostModel, CopiesPriceTheSame) {
  TableCostModel a;
  a.set_travel("*", "A", "B", 10);
  a.set_travel("*", "B", "C", 10);
  a.set_travel("*", "A", "C", 50);
  const PlatformModel m = rmax_model("P1");
  EXPECT_EQ(a.travel(m, at("A"), "C").duration_ns, 20'000'000'000);
  TableCostModel b = a;
  b.set_travel("*", "A", "C", 5);  // invalidates b's closure only
  EXPECT_EQ(b.travel(m, at("A"), "C").duration_ns, 5'000'000'000);
  EXPECT_EQ(a.travel(m, at("A"), "C").duration_ns, 20'000'000'000);
}

}  // namespace
}  // namespace tstsim::vehicles
