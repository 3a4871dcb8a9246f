#pragma once
// Gantt chart of an allocated schedule as a standalone SVG: one row per platform, one bar per
// primitive node (its scheduled [ts, te]), the travel before it shaded, the deadline drawn. A
// coalition node (done jointly by several platforms) is a bar on every member's row, the bars
// linked by a dashed connector.

#include <optional>
#include <string>
#include <vector>

namespace tstsim::scenarios {

struct GanttBar {
  std::string label;          ///< Node name, e.g. "N3".
  std::string detail;         ///< Tooltip text, e.g. "load-box B1 at depot".
  double start_s = 0;         ///< Scheduled start (s since mission start).
  double end_s = 0;           ///< Scheduled end (s).
  double travel_from_s = -1;  ///< Start of the repositioning flight before it (< 0: none).
  /// Non-empty for a coalition node's bar: the key (the node's name) shared by its bars on the
  /// members' rows, which the chart links; `members` lists the members for the tooltip.
  std::string coalition;
  std::vector<std::string> members;
};

struct GanttRow {
  std::string platform;
  std::vector<GanttBar> bars;
  double completion_s = -1;  ///< Completion incl. the flight home (< 0: none drawn).
};

struct GanttChart {
  std::string title;
  std::vector<GanttRow> rows;
  std::optional<double> deadline_s;
  double makespan_s = 0;
};

/// The chart as SVG text (deterministic: same chart => same bytes).
[[nodiscard]] std::string gantt_svg(const GanttChart& chart);

}  // namespace tstsim::scenarios
