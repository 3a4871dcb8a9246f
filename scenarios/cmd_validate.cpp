// `tstsim validate FILE`: checks a TST file (and, later, a scenario file) and prints a one-line
// summary; bad input is reported by main() as "error: WHERE: WHAT" with exit code 2.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "common/error.h"
#include "scenarios/cli.h"
#include "tst/stn.h"
#include "tst/tst_json.h"
#include "tst/tst_network.h"

namespace tstsim::cli {
namespace {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::stringstream buf;
  buf << in.rdbuf();
  try {
    return nlohmann::json::parse(buf.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("invalid JSON: ") + e.what());
  }
}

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
  auto* cmd = app.add_subcommand("validate", "check a TST file and print a one-line summary");
  auto path = std::make_shared<std::string>();
  auto verbose = std::make_shared<bool>(false);
  cmd->add_option("FILE", *path, "TST file (JSON, see docs/tst-format.md)")->required();
  cmd->add_flag("-v,--verbose", *verbose, "when inconsistent, also print the negative cycle");
  cmd->callback([path, verbose] {
    const nlohmann::json j = read_json_file(*path);
    // HOOK (scenario files): a top-level "fleet" key marks a scenario file; the scenario
    // loader's validation goes here and should return the same kind of one-line summary.
    if (j.is_object() && j.contains("fleet")) {
      throw InputError(*path + "#/fleet",
                       "this is a scenario file; `tstsim validate` checks TST files only so far");
    }
    std::string witness;
    std::cout << validate_tst_json(j, *path, &witness) << '\n';
    if (*verbose && !witness.empty()) std::cout << witness << '\n';
  });
}

}  // namespace tstsim::cli
