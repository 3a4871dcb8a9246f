// `tstsim run SCENARIO [--seed N] [--out DIR] [--video FILE] [--no-verify] [--log-level L]`:
// allocate (the operator scripts included), execute in the physics-backed DES, write
// DIR/report.json, DIR/mission.jsonl and DIR/gantt.svg, and print the mission's timeline and
// summary (`tstsim replay` reprints it). The allocation and every repair's are checked by the
// independent verifier (exit 3 naming the violated constraint if one fails).
// `--bid RULE`, `--improve BUDGET` and `--lookahead`: docs/delegation.md, "Bids", "Improve" and
// "Look-ahead bids".
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "common/error.h"
#include "delegation/improve.h"
#include "render/mission_log.h"
#include "render/video.h"
#include "scenarios/cli/cli.h"
#include "scenarios/execution/mission.h"
#include "scenarios/report/gantt.h"
#include "scenarios/report/output_files.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "scenarios/verification.h"

namespace tstsim::cli {

void add_run_command(CLI::App& app) {
  struct Args {
    std::string scenario;
    std::optional<std::uint64_t> seed;
    std::string out = "out";
    std::string video;
    std::string mcap;
    std::string bid, improve;
    bool no_verify = false;
    bool lookahead = false;
    std::string log_level;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "run",
      "allocate a scenario's TST, fly it in the physics-backed simulation, write "
      "report.json, mission.jsonl and gantt.svg");
  cmd->add_option("scenario", a->scenario, "scenario file (JSON)")->required();
  add_seed_option(cmd, a->seed, "run seed (default: the scenario's)");
  cmd->add_option(
         "--bid", a->bid,
         "node auction bid: marginal (the paper's) | makespan | scarce | network | trial | "
         "ordered (default: the scenario's, else ordered)")
      ->check(CLI::IsMember({"marginal", "makespan", "scarce", "network", "trial", "ordered"}));
  cmd->add_option("--improve", a->improve,
                  "after the first allocation, branch and bound within messages=N | checks=N | "
                  "protocol_s=X | cpu_s=X | unlimited");
  cmd->add_flag("--lookahead", a->lookahead,
                "look-ahead bids for sub-TSTs (docs/delegation.md, Look-ahead bids)");
  cmd->add_option("--out", a->out, "output folder (created if missing)");
  cmd->add_option("--video", a->video,
                  "also render the mission log to this video (1280x720, 30 fps, 60x speed)");
  cmd->add_option("--mcap", a->mcap,
                  "also export the mission log to this MCAP file (Foxglove, Rerun; zstd)");
  cmd->add_flag("--no-verify", a->no_verify,
                "skip the independent verifier of the allocation and the repairs (the report then "
                "says \"verified\": false)");
  cmd->add_option("--log-level", a->log_level,
                  "full (default: the scenario's execution.log_level) | events (no pose samples) "
                  "| none (no mission.jsonl)")
      ->check(CLI::IsMember({"full", "events", "none"}));
  cmd->callback([a] {
    auto s = scenarios::load_scenario(a->scenario);
    if (!a->bid.empty()) s->allocation.bid = a->bid;
    if (a->lookahead) s->allocation.lookahead = true;
    if (!a->improve.empty()) {
      (void)delegation::improve_budget_from_string(a->improve, "--improve");
      s->allocation.improve = a->improve;
    }
    const scenarios::LogLevel level =
        a->log_level.empty() ? s->execution.log_level : *scenarios::parse_log_level(a->log_level);
    // The video and the MCAP export are made from the poses of the log just written.
    if (level != scenarios::LogLevel::kFull) {
      const std::string why = std::string(
                                  "needs the pose samples of the mission log (log level "
                                  "full); this run's log level is ") +
                              scenarios::to_string(level);
      if (!a->video.empty()) throw InputError("--video", why);
      if (!a->mcap.empty()) throw InputError("--mcap", why);
    }
    // Every output path is checked before the run, and nothing is written on a failure.
    scenarios::prepare_output_dir(a->out, "--out");
    const std::string report_path = a->out + "/report.json", gantt_path = a->out + "/gantt.svg",
                      log_path = a->out + "/mission.jsonl";
    for (const auto& p : {report_path, gantt_path, log_path})
      scenarios::check_output_file(p, "--out");
    if (!a->video.empty()) scenarios::check_output_file(a->video, "--video");
    if (!a->mcap.empty()) scenarios::check_output_file(a->mcap, "--mcap");
    scenarios::RunOptions o;
    o.seed = a->seed;
    o.log_dir = a->out;
    o.verify = !a->no_verify;
    o.log_level = level;
    scenarios::RunOutput r = scenarios::run_mission(*s, o);
    const scenarios::Verification check =
        scenarios::check_allocation(*s, r.allocation, !a->no_verify);
    scenarios::add_to_report(r.report, check, s->tst);
    scenarios::add_repair_verdicts(r.report, r.execution);
    std::vector<scenarios::OutputFile> files = {
        {report_path, r.report.dump(2) + "\n"},
        {gantt_path, scenarios::gantt_svg(scenarios::allocation_gantt(*s, r.allocation))}};
    if (level != scenarios::LogLevel::kNone) files.push_back({log_path, r.mission_log});
    scenarios::write_files_atomic(files, "--out");
    std::cout << r.printed;
    if (check.reason) std::cout << "no allocation: " << check.reason->text << "\n";
    std::cout << std::flush;
    const auto& e = r.execution;
    if (e.physics_wall_s > 0) {
      std::fprintf(stderr, "physics: %.1f s simulated in %.2f s wall (%.0fx real time)\n",
                   e.physics_sim_s, e.physics_wall_s, e.physics_sim_s / e.physics_wall_s);
    }
    if (level == scenarios::LogLevel::kNone) {
      std::fprintf(stderr,
                   "wrote %s/report.json, %s/gantt.svg (log level none: no mission.jsonl)\n",
                   a->out.c_str(), a->out.c_str());
    } else {
      std::fprintf(
          stderr, "wrote %s/report.json, %s/mission.jsonl, %s/gantt.svg%s\n", a->out.c_str(),
          a->out.c_str(), a->out.c_str(),
          level == scenarios::LogLevel::kEvents ? " (log level events: no pose samples)" : "");
    }
    if (!a->video.empty()) {
      // Rendered from the log just written (render/ reads logs only).
      render::RenderJob job;
      job.out = a->video;
      const auto timeline = render::read_mission_log(a->out + "/mission.jsonl");
      const auto res = render::render_mission(timeline, job);
      std::fprintf(stderr, "rendered %lld frames to %s\n", static_cast<long long>(res.frames),
                   a->video.c_str());
    }
    if (!a->mcap.empty()) export_mcap_file(a->out + "/mission.jsonl", a->mcap, "zstd");
    // An answer the independent verifier rejects is a defect of the allocator: say which
    // constraint it violates and fail.
    if (check.failed() || !e.verification_failure.empty()) {
      std::fprintf(stderr, "error: %s failed independent verification: %s\n",
                   check.failed() ? "the allocation" : "a repair's allocation",
                   (check.failed() ? check.verdict.text : e.verification_failure).c_str());
      exit_with(3);
    }
    // The box custody invariant is checked after every physics step; a violation is a defect of
    // the simulator, not of the scenario: say so and fail.
    if (!e.custody_violation.empty()) {
      std::fprintf(stderr, "error: box custody violated at %s\n", e.custody_violation.c_str());
      exit_with(3);
    }
    // A normal negative outcome (README): no allocation, or a mission that did not succeed.
    if (r.allocation.status != delegation::AllocationStatus::kAllocated) {
      std::fprintf(stderr, "run: no allocation (%s): the mission was not flown\n",
                   std::string(delegation::to_string(r.allocation.status)).c_str());
      exit_with(1);
    }
    if (!e.all_succeeded) {
      std::fprintf(stderr, "run: the mission did not succeed (%s)\n",
                   e.completed ? "completed with failures" : "incomplete");
      exit_with(1);
    }
  });
}

}  // namespace tstsim::cli
