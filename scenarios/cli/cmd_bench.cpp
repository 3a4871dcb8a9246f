// `tstsim bench NAME [--json]`: the one place every module's benchmark is run from.
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "scenarios/cli/cli.h"

namespace tstsim::cli {
namespace {

struct BenchEntry {
  const char* name;
  const char* help;
  BenchFn fn;
};

// Add a row here when a module gains its benchmark.
const std::vector<BenchEntry>& benches() {
  static const std::vector<BenchEntry> kBenches = {
      {"allocate",
       "distributed allocation: Log5/Log17 x 2P/4P, scaling to 200 nodes x 10 platforms",
       &bench_allocate},
      {"des", "event queue (hold model, 10k pending) and simulated network throughput", &bench_des},
      {"render", "end-to-end render + encode fps at 1280x720 (case-study scene)", &bench_render},
      {"legs", "flight legs on the case-study world: one query, cached repeat, 20x4 table, OcTree",
       &bench_legs},
      {"stn", "STN full check (10k vars, 50k constraints) and add-and-check", &bench_stn},
      {"physics", "ODE physics real-time factor (3 helicopters + carrier) and peak RSS",
       &bench_physics},
      {"study", "study runner: 40 allocate runs with 1 and 2 jobs, speedup, overhead per run",
       &bench_study},
      {"quality",
       "allocation quality: auction and random makespans against the exhaustive optimum on 50 "
       "generated MRTA instances and the Table 1 families",
       &bench_quality},
  };
  return kBenches;
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "run one module's benchmark and print its figures");
  auto name = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  std::string names;
  for (const auto& b : benches()) names += std::string(names.empty() ? "" : ", ") + b.name;
  cmd->add_option("name", *name, "benchmark to run: " + names)->required();
  cmd->add_flag("--json", *json, "print one JSON object with the figures instead of text");
  auto instances = std::make_shared<int>(0);
  cmd->add_option("--instances", *instances,
                  "quality only: number of generated MRTA instances (default 50)");
  auto quick = std::make_shared<bool>(false);
  cmd->add_flag("--quick", *quick,
                "allocate only: skip the growth rows above 400 nodes (minutes less)");
  auto only = std::make_shared<std::string>();
  cmd->add_option("--only", *only,
                  "allocate only: 'scale' runs the 998-node growth row alone (its keys only)");
  cmd->callback([name, json, names, instances, quick, only] {
    if (*instances != 0 && *name != "quality")
      throw InputError("bench --instances", "only the quality benchmark takes --instances");
    if (*quick && *name != "allocate")
      throw InputError("bench --quick", "only the allocate benchmark takes --quick");
    if (!only->empty() && *name != "allocate")
      throw InputError("bench --only", "only the allocate benchmark takes --only");
    if (!only->empty() && *only != "scale")
      throw InputError("bench --only",
                       "expected 'scale' (the 998-node row alone), got '" + *only + "'");
    for (const auto& b : benches()) {
      if (*name != b.name) continue;
      auto run = [&](std::ostream& o) {
        if (!only->empty()) return bench_allocate(o, *quick, true);
        if (*quick) return bench_allocate(o, true);
        return *instances != 0 ? bench_quality(o, *instances) : b.fn(o);
      };
      if (*json) {
        std::ostringstream sink;
        std::cout << run(sink).dump() << '\n';
      } else {
        run(std::cout);
      }
      return;
    }
    throw InputError("bench NAME",
                     "unknown benchmark '" + *name + "' (expected one of: " + names + ")");
  });
}

}  // namespace tstsim::cli
