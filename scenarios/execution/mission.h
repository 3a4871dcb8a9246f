#pragma once
// A whole `tstsim run` (scenarios/execution/mission.cpp): allocation with the operator scripts
// and execution on one simulator, the mission log in memory, report.json and the printed text.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "carrier/custody.h"
#include "delegation/allocator.h"
#include "scenarios/execution/execute.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/scenario.h"

namespace tstsim::scenarios {

/// A whole `tstsim run`: allocation (with the operator scripts) and execution on one simulator,
/// the mission log in memory, and the outputs.
struct RunOutput {
  delegation::AllocationResult allocation;
  ExecutionResult execution;
  std::string mission_log;               ///< mission.jsonl text (empty at LogLevel::kNone)
  LogLevel log_level = LogLevel::kFull;  ///< the level the run kept
  nlohmann::json report;                 ///< report.json (allocation report + `execution`)
  std::string printed;  ///< what `tstsim run` prints (and `tstsim replay` reprints)
};

struct RunOptions {
  std::optional<std::uint64_t> seed;
  bool check_custody_every_step = true;          ///< see ExecutionOptions
  std::optional<std::vector<FaultSpec>> faults;  ///< default: the scenario's
  std::function<void(const carrier::CustodyLedger&, std::int64_t t_ns)> on_step;
  /// Where the heightmap path in the log's header is made relative to ("" = absolute path).
  std::string log_dir;
  bool verify = true;                ///< see ExecutionOptions
  std::optional<RepairMode> repair;  ///< see ExecutionOptions
  ReallocateFn reallocate;           ///< see ExecutionOptions
  /// How much of the mission log to keep (default: the scenario's `execution.log_level`).
  /// kEvents drops the pose samples; kNone leaves RunOutput::mission_log empty.
  std::optional<LogLevel> log_level;
};

/// Allocate and execute scenario `s`. Throws InputError on bad input; a failed allocation is
/// reported (execution skipped), not thrown.
[[nodiscard]] RunOutput run_mission(const Scenario& s, const RunOptions& options);

// mission_text (what `tstsim run` prints and `tstsim replay` reprints):
// scenarios/report/mission_text.h.

}  // namespace tstsim::scenarios
