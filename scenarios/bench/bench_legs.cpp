// `tstsim bench legs`: flight legs on the case-study world. One uncached leg query, a cached
// repeat, the full leg table (20 places x 4 platform types, 2 threads) and the OcTree memory.
// Wall-clock time is used only to report speed, never in results.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <ostream>
#include <thread>
#include <vector>

#include <octomap/OcTree.h>

#include "scenarios/cli/cli.h"
#include "vehicles/cost/planned_path_cost_model.h"
#include "world/case_study.h"

#ifndef TSTSIM_DATA_DIR
#define TSTSIM_DATA_DIR "scenarios/data"
#endif

namespace tstsim::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of this process (all threads), so a busy shared machine does not inflate figures.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Four platform types with different planner profiles (clearance, ceiling), so the table
// really plans 4 x 380 legs.
std::vector<vehicles::PlatformModel> fleet() {
  std::vector<vehicles::PlatformModel> f;
  const double clearance[] = {10.0, 12.0, 15.0, 10.0};
  const double ceiling[] = {200.0, 200.0, 200.0, 180.0};
  for (int k = 0; k < 4; ++k) {
    vehicles::PlatformModel m = vehicles::rmax_model("P" + std::to_string(k + 1));
    m.type = "rmax-" + std::to_string(k + 1);
    m.clearance_m = clearance[k];
    m.max_altitude_m = ceiling[k];
    m.start_place = "P" + std::to_string(k + 1) + "-start";
    f.push_back(m);
  }
  return f;
}

// The planned leg between two places' hover points, straight from the leg cache:
// PlannedPathCostModel::leg() answers from the travel closure, which plans every leg of a type on
// its first question.
const world::FlightPath& planned(const vehicles::PlannedPathCostModel& cost,
                                 const vehicles::PlatformModel& m, const std::string& from,
                                 const std::string& to) {
  const world::Vec3 a = *cost.hover_point(m, *cost.place_position(from), m.cruise_agl_m);
  const world::Vec3 b = *cost.hover_point(m, *cost.place_position(to), m.cruise_agl_m);
  const world::LegCache& cache = cost.leg_cache();
  return cache.leg(cache.profile(cost.planner_options(m)), a, b);
}

}  // namespace

nlohmann::json bench_legs(std::ostream& out) {
  const std::string png = std::string(TSTSIM_DATA_DIR) + "/case-study-terrain.png";
  auto t0 = Clock::now();
  const world::Terrain terrain = world::load_case_study_terrain(png);
  const double build_s = seconds_since(t0);
  const double octree_mb = static_cast<double>(terrain.octree_memory_bytes()) / 1e6;
  const world::Places places = world::case_study_places(&terrain);
  out << "case-study terrain: " << terrain.bounds().max.x << " x " << terrain.bounds().max.y
      << " m, voxel " << terrain.resolution() << " m, OcTree " << octree_mb << " MB ("
      << terrain.octree().size() << " nodes), built in " << build_s << " s\n";

  vehicles::PlannedPathCostOptions opt;
  opt.world_max_altitude_m = world::kCaseStudyMaxAltitude;
  const auto models = fleet();
  std::vector<std::string> names;
  for (const auto& p : places.all()) names.push_back(p.name);

  // One leg query (uncached), after the planner and its roadmap exist.
  double leg_query_ms = 0.0, roadmap_ms = 0.0, mean_query_ms = 0.0, max_query_ms = 0.0;
  double cached_leg_us = 0.0, cached_leg_cpu_us = 0.0, cached_lookup_us = 0.0;
  {
    vehicles::PlannedPathCostModel cost(terrain, places, opt);
    const auto& m = models[0];
    t0 = Clock::now();
    (void)planned(cost, m, "S1", "S2");   // straight: creates the planner; no roadmap yet
    (void)planned(cost, m, "OP1", "S9");  // blocked: builds the roadmap once
    roadmap_ms = seconds_since(t0) * 1e3;
    t0 = Clock::now();
    const world::FlightPath& p = planned(cost, m, "depot", "carrier-dest");
    leg_query_ms = seconds_since(t0) * 1e3;
    out << "leg depot -> carrier-dest: " << world::to_string(p.status) << ", "
        << (p.straight ? "straight" : "planned") << ", " << p.length_m << " m, climb " << p.climb_m
        << " m, " << p.waypoints.size() << " waypoints: " << leg_query_ms
        << " ms (planner + roadmap set-up before it: " << roadmap_ms << " ms)\n";
    // Every other leg of this platform type, uncached, one at a time.
    int n = 0;
    for (const auto& a : names) {
      for (const auto& b : names) {
        if (a == b) continue;
        t0 = Clock::now();
        (void)planned(cost, m, a, b);
        const double ms = seconds_since(t0) * 1e3;
        mean_query_ms += ms;
        max_query_ms = std::max(max_query_ms, ms);
        ++n;
      }
    }
    mean_query_ms /= n;
    out << "all " << n << " legs of one type, uncached: mean " << mean_query_ms << " ms, max "
        << max_query_ms << " ms\n";
    // Cached repeat through the cost model (hover points + cache lookup).
    vehicles::PlatformState s = cost.travel(m, cost.initial_state(m), "depot").after;
    const int reps = 200000;
    std::int64_t sink = 0;
    t0 = Clock::now();
    const double c0 = process_cpu_s();
    for (int k = 0; k < reps; ++k) sink += cost.travel(m, s, "carrier-dest").duration_ns;
    cached_leg_us = seconds_since(t0) * 1e6 / reps;
    cached_leg_cpu_us = (process_cpu_s() - c0) * 1e6 / reps;
    // The leg-cache lookup alone (what an allocation repeats most).
    const world::Vec3 a = *cost.hover_point(m, *cost.place_position("depot"), m.cruise_agl_m);
    const world::Vec3 b =
        *cost.hover_point(m, *cost.place_position("carrier-dest"), m.cruise_agl_m);
    const world::LegCache& cache = cost.leg_cache();
    const int profile = cache.profile(cost.planner_options(m));
    double len = 0.0;
    t0 = Clock::now();
    for (int k = 0; k < reps; ++k) len += cache.leg(profile, a, b).length_m;
    cached_lookup_us = seconds_since(t0) * 1e6 / reps;
    out << "cached travel depot -> carrier-dest: " << cached_leg_us << " us per query wall, "
        << cached_leg_cpu_us << " us CPU (" << sink / reps << " ns of flight); leg-cache lookup "
        << "alone " << cached_lookup_us << " us (" << len / reps << " m)\n";
  }

  // The full table: 20 places, 4 platform types, ordered pairs, 2 threads, fresh caches.
  double leg_table_s = 0.0, leg_table_cpu_s = 0.0;
  std::size_t legs = 0, found = 0;
  {
    vehicles::PlannedPathCostModel cost(terrain, places, opt);
    struct Job {
      std::size_t model, from, to;
    };
    std::vector<Job> jobs;
    for (std::size_t m = 0; m < models.size(); ++m) {
      for (std::size_t a = 0; a < names.size(); ++a) {
        for (std::size_t b = 0; b < names.size(); ++b) {
          if (a != b) jobs.push_back({m, a, b});
        }
      }
    }
    std::vector<int> ok(jobs.size(), 0);
    t0 = Clock::now();
    const double c0 = process_cpu_s();
    auto work = [&](std::size_t first) {
      for (std::size_t k = first; k < jobs.size(); k += 2) {
        const auto& j = jobs[k];
        ok[k] = planned(cost, models[j.model], names[j.from], names[j.to]).status ==
                world::PathStatus::kFound;
      }
    };
    std::thread t1(work, 0), t2(work, 1);
    t1.join();
    t2.join();
    leg_table_s = seconds_since(t0);
    leg_table_cpu_s = process_cpu_s() - c0;
    legs = jobs.size();
    found = static_cast<std::size_t>(std::count(ok.begin(), ok.end(), 1));
    out << "leg table: " << names.size() << " places x " << models.size() << " types = " << legs
        << " legs (" << found << " found) in " << leg_table_s << " s on 2 threads ("
        << leg_table_cpu_s << " s CPU)\n";
  }
  return {{"leg_query_ms", leg_query_ms},
          {"cached_leg_us", cached_leg_us},
          {"leg_table_s", leg_table_s},
          {"octree_mb", octree_mb},
          {"cached_leg_cpu_us", cached_leg_cpu_us},
          {"cached_lookup_us", cached_lookup_us},
          {"leg_table_cpu_s", leg_table_cpu_s},
          {"leg_query_mean_ms", mean_query_ms},
          {"leg_query_max_ms", max_query_ms},
          {"planner_setup_ms", roadmap_ms},
          {"terrain_build_s", build_s},
          {"legs", legs},
          {"legs_found", found}};
}

}  // namespace tstsim::cli
