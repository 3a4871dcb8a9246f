// `tstsim table1 [--runs 10] [--seed S] [--cost table|physics]`: our Log5/Log17 x 2P/4P x
// auction/random rows beside the paper's Table 1.
#include <cstdio>
#include <iostream>
#include <memory>

#include "scenarios/cli.h"
#include "scenarios/logistics.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"

namespace tstsim::cli {
namespace {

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
    std::uint64_t seed = 1;
    std::string cost = "table";
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "table1",
      "run Log5/Log17 x 2P/4P x auction/random and print the rows beside the paper's "
      "Table 1");
  cmd->add_option("--runs", o->runs, "random-order runs per row (the paper used 10)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", o->seed, "seed of the generated instances");
  cmd->add_option("--cost", o->cost, "table | physics")->check(CLI::IsMember({"table", "physics"}));
  cmd->callback([o] {
    std::printf("%-11s | %-34s | %-40s\n", "", "paper (Table 1)", "tstsim");
    std::printf("%-11s | %4s %4s %4s %5s %-14s | %5s %5s %6s %7s %-18s\n", "scenario", "A", "D",
                "C", "kB", "makespan", "A", "D", "C", "kB", "makespan (s)");
    std::size_t row = 0;
    for (int boxes : {5, 17}) {
      for (int platforms : {2, 4}) {
        scenarios::LogisticsSpec spec;
        spec.boxes = boxes;
        spec.platforms = platforms;
        spec.seed = o->seed;
        spec.cost = o->cost;
        if (o->cost == "physics") spec.heightmap = TSTSIM_DATA_DIR "/case-study-terrain.png";
        const auto doc = scenarios::make_logistics_scenario(spec);
        auto s = scenarios::scenario_from_json(doc, "generated#", "");
        for (const char* strat : {"auction", "random"}) {
          const bool random = std::string(strat) == "random";
          const int runs = random ? o->runs : 1;
          double a = 0, d = 0, c = 0, kb = 0, ms = 0, lo = 1e300, hi = 0;
          int found = 0;
          for (int r = 0; r < runs; ++r) {
            scenarios::AllocateOverrides ov;
            ov.strategy = strat;
            ov.seed = o->seed + static_cast<std::uint64_t>(r);
            const auto res = scenarios::run_allocation(*s, scenarios::make_config(*s, ov));
            a += static_cast<double>(res.auction.messages);
            d += static_cast<double>(res.delegation.messages);
            c += static_cast<double>(res.constraint.messages);
            kb += static_cast<double>(res.total_bytes) / 1000.0;
            if (res.status == delegation::AllocationStatus::kAllocated) {
              const double m = static_cast<double>(res.makespan_ns) * 1e-9;
              ms += m;
              lo = std::min(lo, m);
              hi = std::max(hi, m);
              ++found;
            }
          }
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
          std::printf("%-11s | %4s %4d %4d %5d %-14s | %5.0f %5.0f %6.0f %7.1f %-18s\n", p.scenario,
                      pa, p.d, p.c, p.kb, paper_ms, random ? a / runs : a, d / runs, c / runs,
                      kb / runs, ours_ms);
        }
      }
    }
    std::printf(
        "\nPaper makespans have no stated unit; ours are seconds of mission time. Our C counts "
        "every\n"
        "message of the distributed Bellman-Ford consistency check (see docs/delegation.md).\n");
  });
}

}  // namespace tstsim::cli
