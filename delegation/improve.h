#pragma once
// `--improve BUDGET` (docs/delegation.md, "Improve"): after the first allocation the operator
// goes on rejecting with a tighter makespan bound (the exhaustive strategy's branch and bound,
// started from the auction's first allocation) until the budget is spent or the search has
// proved that no better allocation exists; the best allocation found is returned.
// The budget counts what is spent after the first proposal reached the operator and is checked
// before every trial insertion (one insertion's check may overrun it).

#include <cstdint>
#include <string>

#include "des/time.h"

namespace tstsim::delegation {

/// How much the improvement may spend after the first allocation.
struct ImproveBudget {
  enum class Kind {
    kNone,          ///< no improvement (the default)
    kMessages,      ///< messages sent by the agents (every category)
    kProtocolTime,  ///< simulated protocol time
    kCpuTime,       ///< thread cpu time (not deterministic)
    kChecks,        ///< distributed consistency checks
    kUnlimited,     ///< until the branch and bound finishes
  };
  Kind kind = Kind::kNone;
  std::uint64_t count = 0;  ///< kMessages, kChecks
  des::Time protocol;       ///< kProtocolTime
  double cpu_s = 0.0;       ///< kCpuTime

  [[nodiscard]] bool active() const { return kind != Kind::kNone; }
};

/// "messages=N" | "checks=N" | "protocol_s=X" | "cpu_s=X" | "unlimited" (N a positive integer,
/// X a positive number of seconds); throws InputError(where, ...) otherwise.
[[nodiscard]] ImproveBudget improve_budget_from_string(const std::string& text,
                                                       const std::string& where);
/// The text form improve_budget_from_string reads ("none" for kNone).
[[nodiscard]] std::string to_string(const ImproveBudget& b);

/// What the improvement has spent, measured from the first proposal (instrumentation of one run).
struct ImproveClock {
  bool started = false;
  std::uint64_t messages0 = 0, checks0 = 0;
  des::Time time0;
  double cpu0 = 0.0;

  /// Starts the clock (the first proposal arrived); later calls do nothing.
  void start(std::uint64_t messages, des::Time now, std::uint64_t checks);
  /// True when the budget is spent (never before start()).
  [[nodiscard]] bool spent(const ImproveBudget& b, std::uint64_t messages, des::Time now,
                           std::uint64_t checks) const;
};

/// Thread cpu time (s) of the calling thread.
[[nodiscard]] double thread_cpu_seconds();

}  // namespace tstsim::delegation
