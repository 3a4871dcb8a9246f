// `tstsim generate logistics --boxes K --platforms N [--seed S] [--cost table|physics] [--out F]`
#include <iostream>
#include <memory>

#include "common/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/logistics.h"
#include "scenarios/scenario.h"

namespace tstsim::cli {

void add_generate_command(CLI::App& app) {
  auto* gen = app.add_subcommand("generate", "generate scenario files");
  gen->require_subcommand(1);
  auto spec = std::make_shared<scenarios::LogisticsSpec>();
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<std::optional<std::uint64_t>>();
  auto* log = gen->add_subcommand(
      "logistics",
      "a LogK-nP scenario shaped like the case study: carrier groups of four boxes "
      "plus direct deliveries (Log5 = 14 nodes, Log17 = 50)");
  log->add_option("--boxes", spec->boxes, "number of boxes K")->required();
  log->add_option("--platforms", spec->platforms, "number of platforms n")->required();
  add_seed_option(log, *seed, "seed of the places and capabilities");
  log->add_option("--cost", spec->cost, "table (abstract, default) | physics (case-study terrain)")
      ->check(CLI::IsMember({"table", "physics"}));
  log->add_option("--heightmap", spec->heightmap,
                  "heightmap path written into a physics scenario (relative to the output file)");
  log->add_option("--out", *out, "output file (default: stdout)");
  log->callback([spec, out, seed] {
    if (*seed) spec->seed = **seed;
    const auto doc = scenarios::make_logistics_scenario(*spec);
    // The document must load: check it before writing (no world build, fast).
    (void)scenarios::scenario_from_json(doc, "generated#", "",
                                        {.build_world = false, .check_files = false});
    const std::string text = doc.dump(2) + "\n";
    if (out->empty()) {
      std::cout << text;
    } else {
      scenarios::write_file_atomic(*out, text);
      std::cerr << "wrote " << *out << " (" << scenarios::logistics_node_count(spec->boxes)
                << " nodes)\n";
    }
  });
  add_generate_mrta_command(gen);
}

}  // namespace tstsim::cli
