// `tstsim table1 [--runs 10] [--seed S] [--cost table|physics] [--out DIR] [--jobs N]`: our
// Log5/Log17 x 2P/4P x auction/random rows beside the paper's Table 1. A thin wrapper over the
// shipped study scenarios/studies/table1.json (its repeat, seeds and cost model set from the
// options), run with `tstsim study`'s runner.
// `--bid RULE`: docs/delegation.md, "Bids" (the one-value factor /allocation/bid, marginal in
// table1.json: the paper's bid, whatever the default; --bid replaces it); `--lookahead`:
// "Look-ahead bids" (a one-value factor /allocation/lookahead).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "common/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/study/study_campaign.h"
#include "scenarios/study/study_spec.h"

namespace tstsim::cli {
namespace {
namespace fs = std::filesystem;

// The paper's Table 1 (A, D, C, kB, makespan; R rows: mean of 10 runs and the range).
struct PaperRow {
  const char* scenario;
  int a, d, c, kb;
  double makespan, lo, hi;
};
constexpr PaperRow kPaper[] = {
    {"Log5-2P-A", 12, 16, 6, 52, 253, 0, 0},     {"Log5-2P-R", -1, 13, 6, 27, 289, 257, 321},
    {"Log5-4P-A", 31, 18, 7, 89, 224, 0, 0},     {"Log5-4P-R", -1, 20, 6, 142, 221, 201, 242},
    {"Log17-2P-A", 40, 46, 32, 177, 543, 0, 0},  {"Log17-2P-R", -1, 49, 32, 114, 561, 451, 679},
    {"Log17-4P-A", 141, 78, 18, 160, 365, 0, 0}, {"Log17-4P-R", -1, 73, 24, 142, 389, 311, 511},
};

}  // namespace

void add_table1_command(CLI::App& app) {
  struct Opts {
    int runs = 10;
    std::optional<std::uint64_t> seed;
    std::string cost = "table";
    std::string out;
    int jobs = 0;
    std::string bid;
    bool lookahead = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "table1",
      "run Log5/Log17 x 2P/4P x auction/random (the study scenarios/studies/table1.json) and "
      "print the rows beside the paper's Table 1");
  cmd->add_option("--runs", o->runs, "seeds per row (the paper used 10)")
      ->check(CLI::Range(1, 1000));
  add_seed_option(cmd, o->seed, "seed of the generated instances and of the first run (default 1)");
  cmd->add_option("--cost", o->cost, "table | physics")->check(CLI::IsMember({"table", "physics"}));
  cmd->add_option("--out", o->out, "keep the study folder here (default: a temporary folder)");
  cmd->add_flag("--lookahead", o->lookahead,
                "look-ahead bids for sub-TSTs (docs/delegation.md, Look-ahead bids)");
  cmd->add_option("--jobs,-j", o->jobs, "runs at once (default: the number of cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--bid", o->bid,
                  "node auction bid: marginal (the paper's; the default here) | makespan | "
                  "scarce | network | trial | ordered")
      ->check(CLI::IsMember({"marginal", "makespan", "scarce", "network", "trial", "ordered"}));
  cmd->callback([o] {
    const std::string path = TSTSIM_STUDIES_DIR "/table1.json";
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot open the shipped study");
    std::stringstream text;
    text << in.rdbuf();
    auto doc = nlohmann::ordered_json::parse(text.str());
    doc["repeat"] = o->runs;
    doc["seed"] = o->seed.value_or(1);
    doc["base"]["seed"] = o->seed.value_or(1);
    doc["base"]["cost"] = o->cost;
    // table1.json pins the paper's bid (marginal) as a one-value factor; --bid replaces it.
    if (!o->bid.empty()) doc["factors"]["/allocation/bid"] = {o->bid};  // one value: same grid
    if (o->lookahead) doc["factors"]["/allocation/lookahead"] = {true};
    if (o->cost == "physics") doc["base"]["heightmap"] = TSTSIM_DATA_DIR "/case-study-terrain.png";
    auto spec = study::study_from_json(doc, path + "#", TSTSIM_STUDIES_DIR);
    spec.path = path;

    std::string tmp;
    study::StudyOptions so;
    if (o->out.empty()) {
      tmp = (fs::temp_directory_path() / "tstsim-table1-XXXXXX").string();
      if (!mkdtemp(tmp.data())) throw InputError(tmp, "cannot make a temporary folder");
      so.out = tmp + "/study";
    } else {
      so.out = o->out;
    }
    so.jobs = o->jobs;
    so.child_main = [](const std::vector<std::string>& args) { return run_cli(args); };
    so.progress = study::ProgressMode::kNone;
    const auto outcome = study::run_study(spec, so);
    const auto records = study::read_records(so.out, spec);
    if (!tmp.empty()) fs::remove_all(tmp);
    if (outcome.interrupted) exit_with(130);

    std::printf("%-11s | %-34s | %-40s\n", "", "paper (Table 1)", "tstsim");
    std::printf("%-11s | %4s %4s %4s %5s %-14s | %5s %5s %6s %7s %-18s\n", "scenario", "A", "D",
                "C", "kB", "makespan", "A", "D", "C", "kB", "makespan (s)");
    // Grid order of table1.json: boxes, platforms, strategy: the paper's row order.
    std::size_t row = 0;
    for (std::size_t g = 0; g < spec.grid_points(); ++g) {
      double a = 0, d = 0, c = 0, kb = 0, ms = 0, lo = 1e300, hi = 0;
      int n = 0, found = 0;
      for (const auto& r : records) {
        if (r.grid_point != g) continue;
        ++n;
        a += r.metric("msgs_auction").value_or(0);
        d += r.metric("msgs_delegation").value_or(0);
        c += r.metric("msgs_constraint").value_or(0);
        kb += r.metric("bytes").value_or(0) / 1000.0;
        if (const auto m = r.metric("alloc_makespan_s")) {
          ms += *m;
          lo = std::min(lo, *m);
          hi = std::max(hi, *m);
          ++found;
        }
      }
      const auto point = study::run_point(spec, g * static_cast<std::size_t>(spec.repeat));
      const bool random = spec.factors[2].values[point.value_index[2]].label == "random";
      const auto& p = kPaper[row++];
      char paper_ms[32], ours_ms[48];
      if (p.lo > 0)
        std::snprintf(paper_ms, sizeof paper_ms, "%.0f (%.0f-%.0f)", p.makespan, p.lo, p.hi);
      else
        std::snprintf(paper_ms, sizeof paper_ms, "%.0f", p.makespan);
      if (found == 0)
        std::snprintf(ours_ms, sizeof ours_ms, "none found");
      else if (random)
        std::snprintf(ours_ms, sizeof ours_ms, "%.0f (%.0f-%.0f)", ms / found, lo, hi);
      else
        std::snprintf(ours_ms, sizeof ours_ms, "%.0f", ms / found);
      char pa[16];
      if (p.a < 0)
        std::snprintf(pa, sizeof pa, "-");
      else
        std::snprintf(pa, sizeof pa, "%d", p.a);
      const double runs = std::max(1, n);
      std::printf("%-11s | %4s %4d %4d %5d %-14s | %5.0f %5.0f %6.0f %7.1f %-18s\n", p.scenario, pa,
                  p.d, p.c, p.kb, paper_ms, a / runs, d / runs, c / runs, kb / runs, ours_ms);
    }
    std::printf(
        "\nPaper makespans have no stated unit; ours are seconds of mission time. Our C counts "
        "every\n"
        "message of the distributed Bellman-Ford consistency check (see docs/delegation.md).\n");
    for (const auto& r : records)
      if (r.status != "ok")
        std::fprintf(stderr, "note: run %zu: %s %s\n", r.index, r.status.c_str(), r.reason.c_str());
  });
}

}  // namespace tstsim::cli
