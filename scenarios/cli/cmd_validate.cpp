// `tstsim validate FILE`: checks a TST file or a scenario file and prints a one-line summary
// that says exactly what was checked. Exit codes: 0 the checks hold; 1 valid input that cannot
// be allocated (an inconsistent TST, a node no platform can do, a place no capable platform
// reaches: the findings are printed); 2 bad input, reported by main() as "error: WHERE: WHAT".
#include <filesystem>
#include <iostream>
#include <string>

#include "common/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/scenario.h"
#include "scenarios/scenario_check.h"
#include "tst/tst_json.h"
#include "tst/tst_network.h"

namespace tstsim::cli {
namespace {

using scenarios::read_json_file;  // JSON syntax errors located as file:line:column

std::string summary_line(const std::string& path, const tst::Tst& t, std::string* witness,
                         bool* consistent) {
  const tst::TstSummary s = tst::summarize(t);
  std::string line = path + ": TST with " + std::to_string(s.nodes) + " nodes, " +
                     std::to_string(s.constraints) + " constraints, " +
                     (s.consistent ? "consistent" : "inconsistent") +
                     " (temporal network alone; a TST file names no platforms)";
  if (!s.fully_expanded) line += ", not fully expanded (goal nodes)";
  if (witness) *witness = s.witness;
  if (consistent) *consistent = s.consistent;
  return line;
}

}  // namespace

std::string validate_tst_file(const std::string& path) {
  return summary_line(path, tst::tst_from_json(read_json_file(path), path + "#"), nullptr, nullptr);
}

void add_validate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validate",
      "check a TST or scenario file (scenario: TST network, every node priceable and doable, "
      "every place reachable) and print a one-line summary; exit 1 when it cannot be allocated");
  auto path = std::make_shared<std::string>();
  auto verbose = std::make_shared<bool>(false);
  cmd->add_option("FILE", *path,
                  "TST or scenario file (JSON, see docs/tst-format.md, docs/scenario-format.md)")
      ->required();
  cmd->add_flag("-v,--verbose", *verbose, "when inconsistent, also print the negative cycle");
  cmd->callback([path, verbose] {
    const nlohmann::json j = read_json_file(*path);
    if (!scenarios::is_scenario_json(j)) {
      std::string witness;
      bool consistent = true;
      std::cout << summary_line(*path, tst::tst_from_json(j, *path + "#"), &witness, &consistent)
                << '\n';
      if (*verbose && !witness.empty()) std::cout << witness << '\n';
      if (!consistent) exit_with(1);
      return;
    }
    // A top-level "fleet" key marks a scenario file: it is loaded whole (world and cost model
    // built, so places can be checked for reachability), then checked short of allocating.
    const std::string base = std::filesystem::path(*path).parent_path().string();
    const auto s = scenarios::scenario_from_json(j, *path + "#", base);
    const tst::TstSummary t = tst::summarize(s->tst);
    const scenarios::ScenarioCheck c = scenarios::check_scenario(*s);
    std::cout << *path << ": scenario '" << s->name << "' with " << s->fleet.size()
              << " platforms, " << s->operators.size() << " operators, " << s->places.size()
              << " places, " << s->faults.size() << " faults; TST with " << t.nodes << " nodes, "
              << t.constraints << " constraints" << (t.fully_expanded ? "" : " (goal nodes left)")
              << "; " << c.verdict << '\n';
    for (const auto& n : c.notes) std::cout << "note: " << n << '\n';
    if (*verbose && !c.tst_witness.empty()) std::cout << c.tst_witness << '\n';
    if (!c.ok()) {
      std::cout << *path << ": valid input, cannot be allocated:\n";
      for (const auto& f : c.findings) std::cout << "  - " << f << '\n';
      exit_with(1);
    }
  });
}

}  // namespace tstsim::cli
