// `tstsim import mrta FILE.json [--split] [--out F] [--solution SOL.json]` and
// `tstsim generate mrta --tasks M --robots N --skills S [--multi-skill P] [--precedence K]
// [--one-skill-per-robot] [--robot-skills MAX] [--split] [--seed S] [--as scenario|instance]
// [--out F]`: the MRTA benchmark's instances as tstsim scenarios (scenarios/mrta/,
// docs/mrta.md); multi-skill tasks are coalition nodes unless --split.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "common/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/mrta/mrta_instance.h"
#include "scenarios/mrta/mrta_scenario.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"

namespace tstsim::cli {
namespace {

// The document must load before it is written (no world to build: table cost model).
void check_loads(const nlohmann::json& doc) {
  (void)scenarios::scenario_from_json(doc, "generated#", "",
                                      {.build_world = false, .check_files = false});
}

void emit(const std::string& out, const std::string& text, const std::string& what) {
  if (out.empty()) {
    std::cout << text;
  } else {
    scenarios::write_file_atomic(out, text);
    std::cerr << "wrote " << out << " (" << what << ")\n";
  }
}

void print_mapping_notes(const mrta::MrtaMapping& m, bool split) {
  if (!split)
    std::cerr << "mapping: exact (multi-skill tasks are coalition nodes)\n";
  else if (m.restrictions.empty())
    std::cerr << "mapping: exact (no robot holds two skills of one multi-skill task)\n";
  for (const auto& r : m.restrictions) std::cerr << "restriction: " << r << '\n';
  for (const auto& n : m.notes) std::cerr << "note: " << n << '\n';
}

std::string stem_of(const std::string& path) {
  std::string s =
      path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  if (s.size() > 5 && s.substr(s.size() - 5) == ".json") s.resize(s.size() - 5);
  return s.empty() ? "mrta" : s;
}

}  // namespace

void add_generate_mrta_command(CLI::App* gen) {
  auto spec = std::make_shared<mrta::MrtaGeneratorSpec>();
  auto out = std::make_shared<std::string>();
  auto as = std::make_shared<std::string>("scenario");
  auto seed = std::make_shared<std::optional<std::uint64_t>>();
  auto split = std::make_shared<bool>(false);
  auto* cmd = gen->add_subcommand(
      "mrta",
      "a random MRTA instance (skills, multi-skill tasks, precedence, Euclidean travel, start and "
      "end depots) as a table-cost scenario");
  cmd->add_option("--tasks", spec->tasks, "number of tasks M")->required();
  cmd->add_option("--robots", spec->robots, "number of robots N")->required();
  cmd->add_option("--skills", spec->skills, "number of skills S")->required();
  cmd->add_option("--multi-skill", spec->multi_skill,
                  "probability P that a task needs several skills (default 0)");
  cmd->add_option("--precedence", spec->precedence, "number K of precedence pairs (default 0)");
  cmd->add_flag("--one-skill-per-robot", spec->one_skill_per_robot,
                "each robot exactly one skill (default: a random non-empty set)");
  cmd->add_option("--robot-skills", spec->max_robot_skills,
                  "at most MAX skills per robot (default: no limit)");
  cmd->add_flag("--split", *split,
                "map a multi-skill task to one action per skill with equal times (default: one "
                "coalition node covering its skills)");
  add_seed_option(cmd, *seed, "seed of the instance");
  cmd->add_option("--as", *as, "scenario (default) | instance (the benchmark's JSON)")
      ->check(CLI::IsMember({"scenario", "instance"}));
  cmd->add_option("--out", *out, "output file (default: stdout)");
  cmd->callback([spec, out, as, seed, split] {
    if (*seed) spec->seed = **seed;
    const mrta::MrtaInstance inst = mrta::generate_mrta(*spec);
    if (*as == "instance") {
      emit(*out, mrta::mrta_to_json(inst).dump(2) + "\n", "MRTA instance");
      return;
    }
    const std::string name = "mrta-" + std::to_string(spec->tasks) + "t-" +
                             std::to_string(spec->robots) + "r-" + std::to_string(spec->skills) +
                             "s-seed" + std::to_string(spec->seed);
    const mrta::MrtaMapping m =
        mrta::mrta_scenario(inst, name, "generated, seed " + std::to_string(spec->seed),
                            *split ? mrta::MultiSkill::kSplit : mrta::MultiSkill::kCoalition);
    check_loads(m.scenario);
    print_mapping_notes(m, *split);
    emit(*out, m.scenario.dump(2) + "\n", std::to_string(spec->tasks) + " tasks");
  });
}

void add_import_command(CLI::App& app) {
  auto* imp = app.add_subcommand("import", "convert published benchmark instances to scenarios");
  imp->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto solution = std::make_shared<std::string>();
  auto split = std::make_shared<bool>(false);
  auto* cmd = imp->add_subcommand("mrta",
                                  "an MRTA benchmark instance (Q, R, T_e, T_t, task_locations, "
                                  "precedence_constraints) as a table-cost scenario");
  cmd->add_option("file", *file, "the instance JSON")->required();
  cmd->add_option("--out", *out, "output scenario file (default: stdout)");
  cmd->add_flag("--split", *split,
                "map a multi-skill task to one action per skill with equal times (default: one "
                "coalition node covering its skills)");
  cmd->add_option("--solution", *solution,
                  "the benchmark's solution JSON (its `makespan`): allocate the scenario with "
                  "the default strategy and print the gap to it");
  cmd->callback([file, out, solution, split] {
    const mrta::MrtaInstance inst =
        mrta::mrta_from_json(scenarios::read_json_file(*file), *file + "#");
    std::optional<mrta::MrtaSolution> sol;
    if (!solution->empty())
      sol = mrta::mrta_solution_from_json(scenarios::read_json_file(*solution), *solution + "#");
    const mrta::MrtaMapping m =
        mrta::mrta_scenario(inst, stem_of(*file), "imported from " + *file,
                            *split ? mrta::MultiSkill::kSplit : mrta::MultiSkill::kCoalition);
    check_loads(m.scenario);
    print_mapping_notes(m, *split);
    emit(*out, m.scenario.dump(2) + "\n", std::to_string(inst.tasks) + " tasks");
    if (!sol) return;
    const auto s = scenarios::scenario_from_json(m.scenario, "imported#", ".");
    const auto r = scenarios::run_allocation(*s, scenarios::make_config(*s, {}));
    if (r.status != delegation::AllocationStatus::kAllocated) {
      std::cerr << "allocation: no allocation found; benchmark makespan " << sol->makespan_s
                << " s\n";
      exit_with(1);
    }
    const double ms = static_cast<double>(r.makespan_ns) / 1e9;
    char line[256];
    std::snprintf(line, sizeof line,
                  "allocation (%s): makespan %.1f s; benchmark makespan %.1f s; gap %+.2f%%%s\n",
                  std::string(delegation::to_string(r.strategy)).c_str(), ms, sol->makespan_s,
                  sol->makespan_s > 0 ? 100.0 * (ms - sol->makespan_s) / sol->makespan_s : 0.0,
                  m.restrictions.empty() ? "" : " (the split is a restriction: see above)");
    std::cerr << line;
  });
}

}  // namespace tstsim::cli
