// `tstsim bench physics`: the physics real-time factor of the full case study (allocation with
// the operator script, then the whole mission flown in ODE: three helicopters, the carrier and
// five boxes, 2 ms steps, custody ledger kept, mission log written in memory) and the peak memory
// of the process. `realtime_factor` = simulated mission time / wall time of the execution loop
// (physics, executor, logging); `cpu_realtime_factor` the same over the process CPU time of the
// execution (less sensitive to a loaded machine). The mission is flown once per
// `execution.log_level` (full, events, none: `realtime_factor_<level>` and
// `cpu_realtime_factor_<level>`); the unsuffixed figures are those of `full` (the default).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "scenarios/cli/cli.h"
#include "scenarios/execution/mission.h"
#include "scenarios/scenario.h"

#ifndef TSTSIM_DATA_DIR
#define TSTSIM_DATA_DIR "scenarios/data"
#endif

namespace tstsim::cli {
namespace {

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

nlohmann::json bench_physics(std::ostream& out) {
  const std::string path = std::string(TSTSIM_DATA_DIR) + "/case-study.json";
  const auto w0 = std::chrono::steady_clock::now();
  const auto s = scenarios::load_scenario(path);
  const double load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  struct Level {
    scenarios::LogLevel level;
    double rtf = 0, cpu_rtf = 0, cpu_s = 0;
  };
  Level levels[] = {
      {scenarios::LogLevel::kFull}, {scenarios::LogLevel::kEvents}, {scenarios::LogLevel::kNone}};
  scenarios::RunOutput r;  // the full-log run's
  for (Level& l : levels) {
    scenarios::RunOptions o;
    o.log_level = l.level;
    const double c0 = cpu_s();
    scenarios::RunOutput run = scenarios::run_mission(*s, o);
    l.cpu_s = cpu_s() - c0;
    const auto& x = run.execution;
    l.rtf = x.physics_wall_s > 0 ? x.physics_sim_s / x.physics_wall_s : 0.0;
    l.cpu_rtf = l.cpu_s > 0 ? x.physics_sim_s / l.cpu_s : 0.0;
    if (l.level == scenarios::LogLevel::kFull) r = std::move(run);
  }
  const auto& e = r.execution;
  const double rtf = levels[0].rtf, cpu_rtf = levels[0].cpu_rtf, run_cpu_s = levels[0].cpu_s;
  double worst_leg = 0;
  for (const auto& a : e.action_errors)
    if (a.action.rfind("leg:", 0) == 0) worst_leg = std::max(worst_leg, a.max_abs_error_pct);

  nlohmann::json j;
  j["realtime_factor"] = rtf;
  j["cpu_realtime_factor"] = cpu_rtf;
  for (const Level& l : levels) {
    const std::string suffix = std::string("_") + scenarios::to_string(l.level);
    j["realtime_factor" + suffix] = l.rtf;
    j["cpu_realtime_factor" + suffix] = l.cpu_rtf;
  }
  j["peak_rss_mb"] = peak_rss_mb();
  j["sim_time_s"] = e.physics_sim_s;
  j["wall_time_s"] = e.physics_wall_s;
  j["run_cpu_time_s"] = run_cpu_s;
  j["scenario_load_s"] = load_s;
  j["steps"] = e.physics_steps;
  j["step_ms"] = s->execution.physics_step_s * 1e3;
  j["helicopters"] = r.allocation.team.size();
  j["boxes_delivered"] = e.boxes_delivered.size();
  j["all_succeeded"] = e.all_succeeded;
  j["makespan_s"] = static_cast<double>(e.makespan_ns) * 1e-9;
  j["legs"] = e.legs.size();
  j["max_leg_time_error_pct"] = worst_leg;
  j["mission_log_mb"] = static_cast<double>(r.mission_log.size()) / 1e6;

  out << "physics: the case study flown end to end (" << r.allocation.team.size()
      << " helicopters, carrier, " << e.boxes_delivered.size() << " boxes delivered)\n"
      << "  simulated " << e.physics_sim_s << " s in " << e.physics_wall_s << " s wall ("
      << e.physics_steps << " steps of " << s->execution.physics_step_s * 1e3 << " ms)\n"
      << "  real-time factor " << rtf << "x (wall), " << cpu_rtf
      << "x (cpu, allocation included)\n";
  for (const Level& l : levels)
    out << "    log level " << scenarios::to_string(l.level) << ": " << l.rtf << "x (wall), "
        << l.cpu_rtf << "x (cpu)\n";
  out << "  peak RSS " << peak_rss_mb() << " MB; mission log "
      << static_cast<double>(r.mission_log.size()) / 1e6 << " MB\n"
      << "  " << e.legs.size() << " legs flown, worst flown-vs-predicted flight time error "
      << worst_leg << " %\n";
  return j;
}

}  // namespace tstsim::cli
