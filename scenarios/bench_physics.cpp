// `tstsim bench physics`: real-time factor of the ODE physics (helicopters + carrier + boxes)
// and the peak memory of the process. For now a synthetic mission over hilly ground (three
// helicopters; P1 flies the loaded carrier, P2 and P3 deliver a box each); to be switched to the
// full case study once execution runs in the DES.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "carrier/carrier.h"
#include "scenarios/cli.h"
#include "vehicles/flight_controller.h"
#include "vehicles/helicopter.h"
#include "vehicles/physics_world.h"

namespace tstsim::cli {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using vehicles::FlightStatus;
using vehicles::Helicopter;

// Rolling hills: a few Gaussian bumps, up to about 80 m.
double hills(double x, double y) {
  struct Bump {
    double cx, cy, h, s;
  };
  static constexpr Bump kBumps[] = {
      {500, 300, 80, 180}, {1100, 700, 60, 220}, {300, 1200, 70, 200}, {1400, 100, 50, 150}};
  double z = 0;
  for (const Bump& b : kBumps) {
    const double r2 = (x - b.cx) * (x - b.cx) + (y - b.cy) * (y - b.cy);
    z += b.h * std::exp(-r2 / (2 * b.s * b.s));
  }
  return z;
}

// A path from `from` to `to` (2-D) sampled every 100 m at `agl` above the highest ground within
// 150 m of the straight line: a stand-in for an OMPL path.
std::vector<Vector3d> terrain_path(const Vector2d& from, const Vector2d& to, double agl) {
  double top = 0;
  const double len = (to - from).norm();
  for (double s = 0; s <= len; s += 10) {
    const Vector2d p = from + (to - from) * (s / len);
    for (double dx = -150; dx <= 150; dx += 50)
      for (double dy = -150; dy <= 150; dy += 50) top = std::max(top, hills(p.x() + dx, p.y() + dy));
  }
  const int n = std::max(1, static_cast<int>(len / 100));
  std::vector<Vector3d> pts;
  for (int i = 0; i <= n; ++i) {
    const Vector2d p = from + (to - from) * (static_cast<double>(i) / n);
    pts.emplace_back(p.x(), p.y(), top + agl);
  }
  return pts;
}

// A helicopter's script: steps run one after another; a step returns false while it waits.
struct Script {
  Helicopter* heli;
  std::vector<std::function<bool()>> steps;
  std::size_t next = 0;
  bool waiting_flight = false;
  bool failed = false;
  std::string failure;
  std::vector<double> leg_error_pct;
};

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

nlohmann::json bench_physics(std::ostream& out) {
  vehicles::PhysicsWorld world;
  const vehicles::GroundHeightFn ground = hills;
  const vehicles::SpeedProfile profile{12.0, 2.0, 3.0};
  const Vector2d depot(0, 0);
  const std::vector<Vector2d> survivors = {{1500, 900}, {1300, 1400}, {900, 1600}};

  std::vector<std::unique_ptr<Helicopter>> helis;
  for (int i = 0; i < 3; ++i) {
    vehicles::HelicopterParams p;
    p.name = "P" + std::to_string(i + 1);
    helis.push_back(std::make_unique<Helicopter>(world, p, ground, depot + Vector2d(4.0 * i, -6)));
  }
  vehicles::WindParams wp;
  wp.mean_mps = Vector3d(3, 1, 0);
  wp.gust_sd_mps = 1.0;
  vehicles::WindField wind(wp, std::uint64_t{42});
  for (auto& h : helis) h->set_wind(&wind);

  carrier::CargoSystem cargo(world, ground);
  for (auto& h : helis) cargo.add_platform(*h);
  cargo.add_carrier("C1", carrier::CarrierParams{}, "depot", depot);
  for (int i = 0; i < 6; ++i)
    cargo.add_box("B" + std::to_string(i + 1), carrier::BoxParams{}, "depot",
                  depot + Vector2d(2.0 + 0.5 * i, -3));
  cargo.set_check_every_step(true);

  // P1 loads four boxes into the carrier, flies it to survivor 0 and sets it down; P2 and P3 each
  // deliver one box to survivors 1 and 2, then all fly home.
  std::vector<Script> scripts(3);
  for (int i = 0; i < 3; ++i) scripts[i].heli = helis[i].get();
  auto fly = [&](Script& s, std::function<std::vector<Vector3d>()> path) {
    s.steps.push_back([&s, path, &profile] {
      const auto pts = path();
      double len = (pts.front() - s.heli->position()).norm();
      for (std::size_t k = 1; k < pts.size(); ++k) len += (pts[k] - pts[k - 1]).norm();
      s.leg_error_pct.push_back(vehicles::profile_leg_time_s(len, 0, profile));  // predicted
      return s.heli->fly_path(pts, profile) == vehicles::CommandResult::kAccepted;
    });
  };
  auto flight = [](Script& s, std::function<vehicles::CommandResult()> cmd) {
    s.steps.push_back([cmd] { return cmd() == vehicles::CommandResult::kAccepted; });
  };
  auto op = [](Script& s, std::function<bool()> f) { s.steps.push_back(std::move(f)); };

  Script& s1 = scripts[0];
  for (int b = 0; b < 4; ++b) {
    const std::string id = "B" + std::to_string(b + 1);
    op(s1, [&cargo, id] { return cargo.pick_box(id, "P1").ok(); });
    op(s1, [&cargo, id, b] { return cargo.load_box(id, "C1", b, "P1").ok(); });
  }
  op(s1, [&cargo] { return cargo.attach_carrier("C1", "P1").ok(); });
  flight(s1, [&s1, &profile] { return s1.heli->takeoff(30, profile); });
  fly(s1, [&] { return terrain_path(s1.heli->position().head<2>(), survivors[0], 40); });
  flight(s1, [&s1, &profile] { return s1.heli->land(profile); });
  op(s1, [&cargo] { return cargo.detach_carrier("C1", "S-area").ok(); });
  op(s1, [&cargo] { return cargo.unload_box("B1", "P1").ok(); });
  op(s1, [&cargo] { return cargo.deliver_box("B1", "P1", "S1").ok(); });
  flight(s1, [&s1, &profile] { return s1.heli->takeoff(30, profile); });
  fly(s1, [&] { return terrain_path(s1.heli->position().head<2>(), depot, 40); });
  flight(s1, [&s1, &profile] { return s1.heli->land(profile); });

  for (int i = 1; i < 3; ++i) {
    Script& s = scripts[i];
    const std::string name = "P" + std::to_string(i + 1);
    const std::string id = "B" + std::to_string(4 + i);
    const Vector2d goal = survivors[i];
    op(s, [&cargo, id, name] { return cargo.pick_box(id, name).ok(); });
    flight(s, [&s, &profile] { return s.heli->takeoff(30, profile); });
    fly(s, [&s, goal] { return terrain_path(s.heli->position().head<2>(), goal, 40); });
    flight(s, [&s, &profile] { return s.heli->land(profile); });
    op(s, [&cargo, id, name, i] { return cargo.deliver_box(id, name, "S" + std::to_string(i + 1)).ok(); });
    flight(s, [&s, &profile] { return s.heli->takeoff(30, profile); });
    fly(s, [&s, depot] { return terrain_path(s.heli->position().head<2>(), depot, 40); });
    flight(s, [&s, &profile] { return s.heli->land(profile); });
  }

  // Run the scripts; a step that issues a flight command waits for the flight to end.
  const auto wall0 = std::chrono::steady_clock::now();
  const std::int64_t limit_ns = 3'600'000'000'000;  // an hour of simulated time at most
  std::vector<double> flown;
  std::vector<std::int64_t> leg_start(3, 0);
  std::vector<bool> in_leg(3, false);
  std::vector<double> errors;
  while (world.now_ns() < limit_ns) {
    bool all_done = true;
    for (int i = 0; i < 3; ++i) {
      Script& s = scripts[i];
      if (s.failed || s.next >= s.steps.size()) continue;
      all_done = false;
      if (s.waiting_flight) {
        if (s.heli->status() == FlightStatus::kInProgress) continue;
        s.waiting_flight = false;
        if (s.heli->status() != FlightStatus::kSucceeded) {
          s.failed = true;
          s.failure = "step " + std::to_string(s.next) + ": flight " +
                      vehicles::to_string(s.heli->status());
          continue;
        }
        if (in_leg[i]) {
          const double t = static_cast<double>(world.now_ns() - leg_start[i]) * 1e-9;
          const double predicted = s.leg_error_pct.back();
          errors.push_back(100.0 * (t - predicted) / predicted);
          in_leg[i] = false;
        }
      }
      const std::size_t legs_before = s.leg_error_pct.size();
      if (!s.steps[s.next]()) {
        s.failed = true;
        s.failure = "step " + std::to_string(s.next) + " refused";
        continue;
      }
      ++s.next;
      if (s.heli->status() == FlightStatus::kInProgress) s.waiting_flight = true;
      if (s.leg_error_pct.size() > legs_before) {
        in_leg[i] = true;
        leg_start[i] = world.now_ns();
      }
    }
    if (all_done) break;
    world.step();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double sim_s = world.now_s();

  int failed = 0;
  for (const Script& s : scripts) failed += s.failed ? 1 : 0;
  double max_err = 0;
  for (double e : errors) max_err = std::max(max_err, std::abs(e));
  const auto& ledger = cargo.ledger();
  const int delivered = ledger.count(carrier::Location::Kind::kPlace) -
                        ledger.count(carrier::Location::Kind::kPlace, "depot");

  nlohmann::json j;
  j["realtime_factor"] = sim_s / wall_s;
  j["peak_rss_mb"] = peak_rss_mb();
  j["sim_time_s"] = sim_s;
  j["wall_time_s"] = wall_s;
  j["steps"] = world.total_steps();
  j["step_ms"] = world.step_s() * 1e3;
  j["helicopters"] = 3;
  j["scripts_failed"] = failed;
  j["boxes_off_depot"] = delivered;
  j["legs"] = errors.size();
  j["max_leg_time_error_pct"] = max_err;

  out << "physics: 3 helicopters + carrier + 6 boxes over hills, synthetic mission\n"
      << "  simulated " << sim_s << " s in " << wall_s << " s wall (" << world.total_steps()
      << " steps of " << world.step_s() * 1e3 << " ms)\n"
      << "  real-time factor " << sim_s / wall_s << "x\n"
      << "  peak RSS " << peak_rss_mb() << " MB\n"
      << "  " << errors.size() << " legs flown, worst flown-vs-predicted time error " << max_err
      << " %; scripts failed: " << failed << "\n";
  for (const Script& s : scripts)
    if (s.failed) out << "  " << s.heli->name() << " failed at " << s.failure << "\n";
  return j;
}

}  // namespace tstsim::cli
