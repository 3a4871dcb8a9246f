#pragma once
// Reading input with located errors (tstsim::InputError): files as text and JSON (the path is a
// regular file no larger than a documented size, its text is UTF-8 JSON, a syntax error or an
// out-of-range number literal is located as "<file>:<line>:<column>"). Reading the fields of the
// parsed document (typed getters, numbers within their documented bounds, unknown keys) is
// common/json_fields.h, included here. Header-only, like the rest of common/.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_fields.h"

namespace tstsim {

/// Largest input file read whole (bytes): 256 MiB. A 50 MB scenario parses in about a second
/// (docs/scenario-format.md, "Sizes"); the parsed document takes about ten times its text.
inline constexpr std::uint64_t kMaxInputFileBytes = 256ull << 20;

/// Line and column (1-based) of byte `offset` in `text`.
inline std::string line_column(const std::string& text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  const std::size_t end = std::min(offset, text.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

/// Checks that `path` is an existing regular file (not a folder, a device or a pipe); `what`
/// names what was expected ("a scenario file") in the InputError otherwise.
inline void check_input_file(const std::string& path, const std::string& what = "a file") {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(path, "file not found (expected " + what + ")");
  if (fs::is_directory(st))
    throw InputError(path, "is a folder, not a file (expected " + what + ")");
  if (!fs::is_regular_file(st))
    throw InputError(path, "is not a regular file (expected " + what + ")");
}

/// The whole text of the file at `path`, which must be a regular file of at most `max_bytes`
/// bytes; `what` names what was expected ("a scenario file") in the errors.
[[nodiscard]] inline std::string read_input_file(const std::string& path,
                                                 const std::string& what = "a file",
                                                 std::uint64_t max_bytes = kMaxInputFileBytes) {
  namespace fs = std::filesystem;
  check_input_file(path, what);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw InputError(path, "the file has " + std::to_string(size) + " bytes, above the limit of " +
                               std::to_string(max_bytes) + " bytes for " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file for reading (expected " + what + ")");
  std::stringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return buf.str();
}

/// Parses JSON `text` read from `name`. Syntax errors and number literals out of the double
/// range are InputErrors at "<name>:<line>:<column>"; UTF-16/32 text is named as such.
[[nodiscard]] inline nlohmann::json parse_json_text(const std::string& text,
                                                    const std::string& name) {
  auto starts = [&](const char* bom, std::size_t n) { return text.compare(0, n, bom, n) == 0; };
  if (starts("\xFF\xFE", 2) || starts("\xFE\xFF", 2) || starts("\0\0\xFE\xFF", 4))
    throw InputError(name, "the text is UTF-16 or UTF-32 (byte order mark); expected UTF-8 JSON");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string msg = e.what();
    const auto pos = msg.find("syntax error");
    if (pos != std::string::npos) msg = msg.substr(pos);
    throw InputError(name + ":" + line_column(text, e.byte == 0 ? 0 : e.byte - 1),
                     "invalid JSON: " + msg);
  } catch (const nlohmann::json::exception& e) {
    // e.g. "number overflow parsing '1e400'": locate the literal itself.
    std::string msg = e.what();
    const auto q0 = msg.find('\''), q1 = msg.rfind('\'');
    std::string where = name;
    if (q0 != std::string::npos && q1 > q0 + 1) {
      const auto at = text.find(msg.substr(q0 + 1, q1 - q0 - 1));
      if (at != std::string::npos) where += ":" + line_column(text, at);
    }
    const auto pos = msg.find("] ");
    if (pos != std::string::npos) msg = msg.substr(pos + 2);
    throw InputError(where, "invalid JSON: " + msg + " (expected a number within +-1.8e308)");
  }
}

/// read_input_file + parse_json_text.
[[nodiscard]] inline nlohmann::json read_json_file(const std::string& path,
                                                   const std::string& what = "a JSON file") {
  return parse_json_text(read_input_file(path, what), path);
}

/// What kind of tstsim file a JSON document looks like, for errors that say what was found:
/// "a scenario file (it has \"fleet\")", "a TST file (it has \"nodes\")", "a study file (it has
/// \"factors\")", else "a JSON document".
[[nodiscard]] inline std::string describe_json_document(const nlohmann::json& j) {
  if (j.is_object()) {
    if (j.contains("fleet")) return "a scenario file (it has \"fleet\")";
    if (j.contains("nodes")) return "a TST file (it has \"nodes\")";
    if (j.contains("factors")) return "a study file (it has \"factors\")";
  }
  return std::string("a JSON document (") + j.type_name() + ")";
}

/// The message for a file that is not a mission log, e.g. a scenario given to `tstsim render`.
[[nodiscard]] inline std::string not_a_mission_log(const std::string& found) {
  return "this is " + found +
         ", not a mission log: expected JSON Lines (one JSON object per line, the first of type "
         "\"header\"), as `tstsim run` writes to OUT/mission.jsonl";
}

}  // namespace tstsim
