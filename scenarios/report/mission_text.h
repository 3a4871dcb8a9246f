#pragma once
// mission_text: the text `tstsim run` prints and `tstsim replay` reprints, from the mission
// log's lines alone (read with common/mission_log_lines.h).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios {

/// The text `tstsim run` prints and `tstsim replay` reprints, from the mission log lines alone.
/// Any lines: a missing or mistyped field reads as empty.
[[nodiscard]] std::string mission_text(const std::vector<nlohmann::json>& lines);

}  // namespace tstsim::scenarios
