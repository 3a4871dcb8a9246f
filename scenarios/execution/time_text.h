#pragma once
// Times of the execution as seconds and text (scenarios/execution/): integer nanoseconds inside,
// seconds only where the mission log, the report and the printed text show them.

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios::execution {

/// `ns` in seconds.
[[nodiscard]] inline double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// Seconds, or null.
[[nodiscard]] inline nlohmann::ordered_json opt_seconds(const std::optional<double>& s) {
  return s ? nlohmann::ordered_json(*s) : nlohmann::ordered_json(nullptr);
}

/// "12.3s".
[[nodiscard]] inline std::string fmt_s(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1fs", seconds(ns));
  return b;
}

}  // namespace tstsim::scenarios::execution
