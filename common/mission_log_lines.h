#pragma once
// The one reader of mission.jsonl's lines (docs/mission-log.md), shared by `tstsim replay`
// (scenarios/report/mission_text.h reads the lines as JSON) and the renderer and exporters
// (render/mission_log.h builds a Timeline from them): the file split into lines, each line
// parsed as JSON, the framing every line must have (an object with an integer `t_ns` and a
// string `type`; the first a `header`, no second one; times never going back) checked with
// located errors ("<name>:<line>"). What a line of a given type holds is each consumer's
// business. Header-only, like the rest of common/.

#include <cstdint>
#include <fstream>
#include <istream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_fields.h"
#include "common/json_input.h"

namespace tstsim {

/// The framing checks of mission-log lines in order: each line an object with an integer `t_ns`
/// and a string `type`, the first line the `header`, no second header, `t_ns` never below the
/// previous line's. Keeps the state those checks need (also for lines appended one by one
/// while a simulation runs).
class MissionLogFraming final {
 public:
  /// Checks `line` (`where` = "<name>:<line>" prefixes the InputError) and returns its type.
  std::string check(const nlohmann::json& line, const std::string& where) {
    // The line's object is located at "<name>:<line>", a value in it at
    // "<name>:<line>#<JSON pointer>" (render/mission_log.cpp reads the rest the same way).
    (void)object_at(line, where, "a JSON object");
    const std::int64_t t =
        integer_at(require_key(line, "t_ns", where), where + "#/t_ns", "an integer (nanoseconds)");
    const nlohmann::json* ty = present_key(line, "type");
    if (ty == nullptr) throw missing_key_error(where, "type");
    std::string type = string_at(*ty, where + "#/type");
    if (!has_header_) {
      if (type != "header")
        throw InputError(where, "expected the 'header' line first, got '" + type + "'");
    } else if (type == "header") {
      throw InputError(where, "a second 'header' line");
    }
    if (any_line_ && t < last_ns_)
      throw InputError(where, "t_ns " + std::to_string(t) + " goes back in time (previous " +
                                  std::to_string(last_ns_) + ")");
    has_header_ = true;
    any_line_ = true;
    last_ns_ = t;
    return type;
  }
  /// True once the header line passed check().
  [[nodiscard]] bool has_header() const noexcept { return has_header_; }

 private:
  bool has_header_ = false;
  bool any_line_ = false;
  std::int64_t last_ns_ = 0;
};

/// Reads mission.jsonl from `in` (`name`, the file name, prefixes errors as "name:LINE: ..."),
/// calling `on_line(json, where, line_no)` for each non-blank line in order. Before the
/// header: a text that is one whole JSON document (a scenario given by mistake) or a first
/// line that is no mission-log line is named for what it is (not_a_mission_log). A line that
/// is not JSON: "not valid JSON (...)". A nlohmann::json::exception thrown by `on_line` (a
/// field of the wrong JSON type) becomes "malformed line (...)". No line at all: "empty
/// mission log (no header line)". Framing is `on_line`'s to check (MissionLogFraming), since
/// a consumer may check it with its own record of the lines.
template <typename OnLine>
void for_each_mission_log_line(std::istream& in, const std::string& name, OnLine&& on_line) {
  using nlohmann::json;
  std::string text;
  int line_no = 0;
  bool any = false;
  while (std::getline(in, text)) {
    ++line_no;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = name + ":" + std::to_string(line_no);
    json line;
    try {
      line = json::parse(text);
    } catch (const json::exception& e) {
      if (!any) {
        // Perhaps a whole JSON document (a scenario, pretty-printed): say what it is.
        std::string rest = text + "\n";
        rest.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        const json doc = json::parse(rest, nullptr, false);
        if (!doc.is_discarded())
          throw InputError(name, not_a_mission_log(describe_json_document(doc)));
      }
      throw InputError(where, std::string("not valid JSON (") + e.what() + ")");
    }
    if (!any && (!line.is_object() || !line.contains("t_ns") || !line.contains("type")))
      throw InputError(where, not_a_mission_log(describe_json_document(line)));
    any = true;
    try {
      on_line(std::as_const(line), where, line_no);
    } catch (const json::exception& e) {
      throw InputError(where, std::string("malformed line (") + e.what() + ")");
    }
  }
  if (in.bad()) throw InputError(name, "read error");
  if (!any) throw InputError(name, "empty mission log (no header line)");
}

/// Opens the mission log at `path` for for_each_mission_log_line (InputError when it is not a
/// regular file or cannot be opened).
[[nodiscard]] inline std::ifstream open_mission_log(const std::string& path) {
  check_input_file(path, "a mission log (mission.jsonl)");
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the mission log");
  return in;
}

/// Every line of the mission log read from `in`, framing checked (MissionLogFraming).
[[nodiscard]] inline std::vector<nlohmann::json> read_mission_log_lines(std::istream& in,
                                                                        const std::string& name) {
  std::vector<nlohmann::json> lines;
  MissionLogFraming framing;
  for_each_mission_log_line(in, name,
                            [&](const nlohmann::json& line, const std::string& where, int) {
                              (void)framing.check(line, where);
                              lines.push_back(line);
                            });
  return lines;
}

/// read_mission_log_lines of the text `text` (a log held in memory).
[[nodiscard]] inline std::vector<nlohmann::json> parse_mission_log_lines(const std::string& text,
                                                                         const std::string& name) {
  std::istringstream in(text);
  return read_mission_log_lines(in, name);
}

/// read_mission_log_lines of the file at `path`.
[[nodiscard]] inline std::vector<nlohmann::json> read_mission_log_lines_file(
    const std::string& path) {
  std::ifstream in = open_mission_log(path);
  return read_mission_log_lines(in, path);
}

}  // namespace tstsim
