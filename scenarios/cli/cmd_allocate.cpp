// `tstsim allocate SCENARIO [--strategy auction|random|exhaustive] [--seed N]
//  [--backtracking backjump|chronological] [--bid marginal|makespan|scarce|network] [--improve
//  BUDGET] [--lookahead]
//  [--out DIR] [--json] [--no-verify]`
// Every allocation is checked by the independent verifier (exit 3 naming the violated
// constraint if it fails); "no allocation" comes with the reason.
#include <iostream>
#include <memory>

#include "scenarios/cli/cli.h"
#include "scenarios/report/gantt.h"
#include "scenarios/report/output_files.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "scenarios/verification.h"

namespace tstsim::cli {

void add_allocate_command(CLI::App& app) {
  struct Opts {
    std::string scenario, strategy, backtracking, bid, improve, out;
    std::optional<std::uint64_t> seed;
    bool json = false;
    bool no_verify = false;
    bool lookahead = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "allocate",
      "allocate a scenario's TST to its team with the distributed search and print "
      "the schedule");
  cmd->add_option("scenario", o->scenario, "scenario file (docs/scenario-format.md)")->required();
  auto* strategy = cmd->add_option("--strategy", o->strategy, "auction | random | exhaustive")
                       ->check(CLI::IsMember({"auction", "random", "exhaustive"}));
  add_seed_option(cmd, o->seed, "run seed (default: the scenario's)");
  auto* bt = cmd->add_option("--backtracking", o->backtracking, "backjump | chronological")
                 ->check(CLI::IsMember({"backjump", "chronological"}));
  auto* bid =
      cmd->add_option(
             "--bid", o->bid,
             "node auction bid: marginal (the paper's) | makespan | scarce | network | trial | "
             "ordered (default: the scenario's, else ordered)")
          ->check(CLI::IsMember({"marginal", "makespan", "scarce", "network", "trial", "ordered"}));
  auto* improve = cmd->add_option("--improve", o->improve,
                                  "after the first allocation, branch and bound within "
                                  "messages=N | checks=N | protocol_s=X | cpu_s=X | unlimited");
  cmd->add_flag("--lookahead", o->lookahead,
                "look-ahead bids: price whole sub-TSTs a platform can do alone against their "
                "node-by-node allocation (docs/delegation.md, Look-ahead bids)");
  cmd->add_option(
      "--out", o->out,
      "write report.json, gantt.svg and trace.log (protocol messages) into this directory");
  cmd->add_flag("--json", o->json, "print the report (JSON) instead of the table");
  cmd->add_flag("--no-verify", o->no_verify,
                "skip the independent verifier (the report then says \"verified\": false)");
  cmd->callback([o, strategy, bt, bid, improve] {
    auto s = scenarios::load_scenario(o->scenario);
    // Every output path is checked before the work, and nothing is written on a failure.
    const std::vector<std::string> names = {"report.json", "gantt.svg", "trace.log"};
    if (!o->out.empty()) {
      scenarios::prepare_output_dir(o->out, "--out");
      for (const auto& n : names) scenarios::check_output_file(o->out + "/" + n, "--out");
    }
    scenarios::AllocateOverrides ov;
    if (*strategy) ov.strategy = o->strategy;
    if (*bt) ov.backtracking = o->backtracking;
    if (*bid) ov.bid = o->bid;
    if (*improve) ov.improve = o->improve;
    if (o->lookahead) ov.lookahead = true;
    ov.seed = o->seed;
    auto config = scenarios::make_config(*s, ov);
    // The protocol trace is only written with --out (trace.log); without it, recording one
    // line per message is most of the cpu of a trial-priced run (602 nodes: 34 s with, 12 s
    // without).
    config.record_trace = !o->out.empty();
    const auto result = scenarios::run_allocation(*s, config);
    const scenarios::Verification check = scenarios::check_allocation(*s, result, !o->no_verify);
    const delegation::Guarantee guarantee = scenarios::answer_guarantee(*s, result);
    auto report = scenarios::allocation_report(*s, result, &guarantee);
    scenarios::add_to_report(report, check, s->tst);
    if (!o->out.empty())
      scenarios::write_files_atomic(
          {{o->out + "/" + names[0], report.dump(2) + "\n"},
           {o->out + "/" + names[1], scenarios::gantt_svg(scenarios::allocation_gantt(*s, result))},
           {o->out + "/" + names[2], scenarios::trace_text(result.trace)}},
          "--out");
    if (o->json) {
      std::cout << report.dump(2) << '\n';
    } else {
      std::cout << scenarios::allocation_summary(
          *s, result, check.reason ? &*check.reason : nullptr, &guarantee);
      std::cout << "verified   "
                << (!check.ran       ? "no (--no-verify)"
                    : check.failed() ? "FAILED: " + check.verdict.text
                    : result.schedule.empty()
                        ? std::string("yes (no allocation to check)")
                        : std::string(
                              "yes (independent verifier: every constraint rebuilt from the "
                              "scenario holds, earliest schedule, makespan as rebuilt)"))
                << "\n";
      // CPU time is not deterministic: reported here and in report.json, never in logs.
      std::cout << "cpu        " << result.cpu_time_s << " s\n";
      if (!o->out.empty())
        std::cout << "wrote " << o->out << "/report.json, " << o->out << "/gantt.svg, " << o->out
                  << "/trace.log\n";
    }
    if (check.failed()) {
      std::cerr << "error: the allocation failed independent verification: " << check.verdict.text
                << "\n";
      exit_with(3);
    }
    if (result.status != delegation::AllocationStatus::kAllocated) exit_with(1);
  });
}

}  // namespace tstsim::cli
