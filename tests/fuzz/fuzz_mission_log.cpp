// Fuzz target: the mission-log reader (common/mission_log_lines.h) into the Timeline the renderer
// and the MCAP exporter read (render/mission_log.h), and into what `tstsim replay` prints
// (scenarios/report/mission_text.h). Bad input
// must be an InputError; a log that reads must answer the renderer's queries and print.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "common/error.h"
#include "common/mission_log_lines.h"
#include "render/mission_log.h"
#include "scenarios/report/mission_text.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    std::istringstream in(text);
    const tstsim::render::Timeline t = tstsim::render::parse_mission_log(in, "fuzz.jsonl", "");
    const std::int64_t a = t.start_ns(), b = t.end_ns();
    const std::int64_t times[] = {a, a / 2 + b / 2, b, b - 1};
    for (const std::int64_t at : times) {
      for (const auto& [name, poses] : t.poses()) {
        (void)t.platform_pose(name, at);
        (void)t.current_node(name, at);
      }
      for (const auto& [name, poses] : t.carrier_poses()) (void)t.carrier_pose(name, at);
      for (const auto& box : t.header().boxes) (void)t.box_custody(box, at);
      (void)t.boxes_delivered(at);
      (void)t.events_between(a, at);
    }
  } catch (const tstsim::InputError&) {
  }
  try {
    (void)tstsim::scenarios::mission_text(tstsim::parse_mission_log_lines(text, "fuzz.jsonl"));
  } catch (const tstsim::InputError&) {
  }
  return 0;
}
