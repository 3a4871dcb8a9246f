// `tstsim replay DIR/mission.jsonl`: re-reads a mission log and prints the mission's timeline and
// summary exactly as `tstsim run` printed them, without re-simulating.
#include <iostream>
#include <memory>
#include <string>

#include "common/mission_log_lines.h"
#include "scenarios/cli/cli.h"
#include "scenarios/report/mission_text.h"

namespace tstsim::cli {

void add_replay_command(CLI::App& app) {
  auto log = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("replay", "print a mission log's timeline and summary");
  cmd->add_option("log", *log, "mission.jsonl written by tstsim run")->required();
  cmd->callback([log] {
    std::cout << scenarios::mission_text(read_mission_log_lines_file(*log)) << std::flush;
  });
}

}  // namespace tstsim::cli
