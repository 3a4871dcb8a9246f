// `tstsim validate FILE`: checks a TST file or a scenario file and prints a one-line
// summary; bad input is reported by main() as "error: WHERE: WHAT" with exit code 2.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "common/error.h"
#include "scenarios/cli.h"
#include "scenarios/scenario.h"
#include "tst/stn.h"
#include "tst/tst_json.h"
#include "tst/tst_network.h"

namespace tstsim::cli {
namespace {

using scenarios::read_json_file;  // JSON syntax errors located as file:line:column

std::string summary_line(const std::string& path, const tst::Tst& t, std::string* witness) {
  const tst::TstSummary s = tst::summarize(t);
  std::string line = path + ": TST with " + std::to_string(s.nodes) + " nodes, " +
                     std::to_string(s.constraints) + " constraints, " +
                     (s.consistent ? "consistent" : "inconsistent");
  if (!s.fully_expanded) line += ", not fully expanded (goal nodes)";
  if (witness) *witness = s.witness;
  return line;
}

std::string validate_tst_json(const nlohmann::json& j, const std::string& path,
                              std::string* witness) {
  return summary_line(path, tst::tst_from_json(j, path + "#"), witness);
}

}  // namespace

std::string validate_tst_file(const std::string& path) {
  return validate_tst_json(read_json_file(path), path, nullptr);
}

void add_validate_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("validate", "check a TST or scenario file and print a one-line summary");
  auto path = std::make_shared<std::string>();
  auto verbose = std::make_shared<bool>(false);
  cmd->add_option("FILE", *path,
                  "TST or scenario file (JSON, see docs/tst-format.md, docs/scenario-format.md)")
      ->required();
  cmd->add_flag("-v,--verbose", *verbose, "when inconsistent, also print the negative cycle");
  cmd->callback([path, verbose] {
    const nlohmann::json j = read_json_file(*path);
    // A top-level "fleet" key marks a scenario file: the whole scenario is validated (without
    // building the OcTree), then its TST is summarised like a TST file.
    if (scenarios::is_scenario_json(j)) {
      const std::string base = std::filesystem::path(*path).parent_path().string();
      const auto s = scenarios::scenario_from_json(j, *path + "#", base, {.build_world = false});
      std::string witness;
      std::string line = summary_line(*path, s->tst, &witness);
      const std::string tst_prefix = *path + ": TST";
      line = *path + ": scenario '" + s->name + "' with " + std::to_string(s->fleet.size()) +
             " platforms, " + std::to_string(s->operators.size()) + " operators, " +
             std::to_string(s->places.size()) + " places, " + std::to_string(s->faults.size()) +
             " faults; TST" + line.substr(tst_prefix.size());
      std::cout << line << '\n';
      if (*verbose && !witness.empty()) std::cout << witness << '\n';
      return;
    }
    std::string witness;
    std::cout << validate_tst_json(j, *path, &witness) << '\n';
    if (*verbose && !witness.empty()) std::cout << witness << '\n';
  });
}

}  // namespace tstsim::cli
