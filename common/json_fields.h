#pragma once
// Reading the fields of a parsed JSON document with located errors: every accessor takes the
// JSON pointer of the value it reads (`where`, e.g. "scenario.json#/fleet/0/name") and throws
// tstsim::InputError(where, what) when the value is not what was expected, in one wording for
// every input format of the project (scenarios, TSTs, studies, cost tables, places, platform
// models, mission-log lines):
//   - a wrong JSON type:  "expected a string, got a number"
//   - a value out of its documented range:  "expected a number in [0, 1] (probability), got 2"
//   - a key not in the format:  at the key's pointer, "unknown key \"fleeet\" (expected one of:
//     format, name, ...)"
//   - a required key absent:  at the object, "missing key \"name\""
// Pointers are built with json_pointer_child, which escapes member names per RFC 6901 ("~" as
// "~0", "/" as "~1"), so a location can be followed back into the document. Templates over the
// JSON type (nlohmann::json and nlohmann::ordered_json). Header-only, like the rest of common/.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace tstsim {

/// One reference token of a JSON pointer for the member name `key` (RFC 6901: "~" is written
/// "~0", "/" is written "~1").
[[nodiscard]] inline std::string json_pointer_token(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

/// The pointer of member `key` of the object at `where`: where + "/" + the escaped key.
[[nodiscard]] inline std::string json_pointer_child(const std::string& where,
                                                    std::string_view key) {
  std::string out = where;
  out += '/';
  out += json_pointer_token(key);
  return out;
}

/// The pointer of element `index` of the array at `where`.
[[nodiscard]] inline std::string json_pointer_child(const std::string& where, std::size_t index) {
  return where + "/" + std::to_string(index);
}

/// What a JSON value is, for "got ..." in messages: "a string", "a number", "an object", "an
/// array", "a boolean", "null".
template <class Json>
[[nodiscard]] std::string json_type_phrase(const Json& j) {
  if (j.is_string()) return "a string";
  if (j.is_number()) return "a number";
  if (j.is_object()) return "an object";
  if (j.is_array()) return "an array";
  if (j.is_boolean()) return "a boolean";
  if (j.is_null()) return "null";
  return std::string("a ") + j.type_name();
}

/// The InputError for a value of the wrong JSON type: "expected <expected>, got a string".
template <class Json>
[[nodiscard]] InputError json_type_error(const Json& j, const std::string& where,
                                         std::string_view expected) {
  return InputError(where, "expected " + std::string(expected) + ", got " + json_type_phrase(j));
}

/// The InputError for member `key` of the object at `where`, which the format does not have;
/// `expected` says what it has ("one of: a, b" or a reference to the docs).
[[nodiscard]] inline InputError unknown_key_error(const std::string& where, std::string_view key,
                                                  std::string_view expected) {
  return InputError(
      json_pointer_child(where, key),
      "unknown key \"" + std::string(key) + "\" (expected " + std::string(expected) + ")");
}

/// Checks that every member of the object `obj` (at `where`) is one of `keys`; the first one
/// that is not is an InputError at its own pointer, listing `keys` in the order given.
template <class Json>
void only_keys(const Json& obj, const std::string& where,
               std::initializer_list<std::string_view> keys) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    for (std::string_view k : keys) known = known || it.key() == k;
    if (known) continue;
    std::string list = "one of: ";
    bool first = true;
    for (std::string_view k : keys) {
      if (!first) list += ", ";
      list += k;
      first = false;
    }
    throw unknown_key_error(where, it.key(), list);
  }
}

/// The InputError for the required member `key` absent from the object at `where`: "missing
/// key \"key\"", followed by " (note)" when `note` says what the key is for.
[[nodiscard]] inline InputError missing_key_error(const std::string& where, std::string_view key,
                                                  std::string_view note = {}) {
  return InputError(where, "missing key \"" + std::string(key) + "\"" +
                               (note.empty() ? std::string() : " (" + std::string(note) + ")"));
}

/// Member `key` of the object `obj` (at `where`); missing_key_error when it is absent.
template <class Json>
[[nodiscard]] const Json& require_key(const Json& obj, std::string_view key,
                                      const std::string& where, std::string_view note = {}) {
  auto it = obj.find(key);
  if (it == obj.end()) throw missing_key_error(where, key, note);
  return *it;
}

/// Member `key` of the object `obj`, or nullptr when it is absent or null (for formats whose
/// optional fields may be written as null).
template <class Json>
[[nodiscard]] const Json* present_key(const Json& obj, std::string_view key) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return nullptr;
  return &*it;
}

/// `j` itself when it is an object; InputError at `where` otherwise ("expected <what>, got an
/// array"; `what` names the object, "a platform object").
template <class Json>
const Json& object_at(const Json& j, const std::string& where,
                      std::string_view what = "an object") {
  if (!j.is_object()) throw json_type_error(j, where, what);
  return j;
}

/// `j` itself when it is an array; InputError at `where` otherwise ("expected <what>, got ...").
template <class Json>
const Json& array_at(const Json& j, const std::string& where, std::string_view what = "an array") {
  if (!j.is_array()) throw json_type_error(j, where, what);
  return j;
}

/// The string at `where`; `what` names it in the error ("a string", "a place name").
template <class Json>
[[nodiscard]] std::string string_at(const Json& j, const std::string& where,
                                    std::string_view what = "a string") {
  if (!j.is_string()) throw json_type_error(j, where, what);
  return j.template get<std::string>();
}

/// The finite number at `where`.
template <class Json>
[[nodiscard]] double number_at(const Json& j, const std::string& where,
                               std::string_view what = "a number") {
  if (!j.is_number()) throw json_type_error(j, where, what);
  const double v = j.template get<double>();
  if (!std::isfinite(v))
    throw InputError(where, "expected " + std::string(what) + ", got " + j.dump());
  return v;
}

/// The boolean at `where`: "expected true or false, got a string".
template <class Json>
[[nodiscard]] bool bool_at(const Json& j, const std::string& where) {
  if (!j.is_boolean()) throw json_type_error(j, where, "true or false");
  return j.template get<bool>();
}

/// The JSON integer at `where` within [lo, hi] (no fraction, not written as 1e3); `what` names
/// it ("an integer node id"), and the range is said in the error.
template <class Json>
[[nodiscard]] std::int64_t integer_at(const Json& j, const std::string& where, std::int64_t lo,
                                      std::int64_t hi, std::string_view what = "an integer") {
  const std::string expected =
      std::string(what) + " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!j.is_number_integer()) {
    if (j.is_number()) throw InputError(where, "expected " + expected + ", got " + j.dump());
    throw json_type_error(j, where, expected);
  }
  if (j.is_number_unsigned() && j.template get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    throw InputError(where, "expected " + expected + ", got " + j.dump());
  const auto v = j.template get<std::int64_t>();
  if (v < lo || v > hi) throw InputError(where, "expected " + expected + ", got " + j.dump());
  return v;
}

/// The JSON integer at `where` (any value of int64); `what` names it ("an integer (ns)").
template <class Json>
[[nodiscard]] std::int64_t integer_at(const Json& j, const std::string& where,
                                      std::string_view what = "an integer") {
  if (!j.is_number_integer()) {
    if (j.is_number())
      throw InputError(where, "expected " + std::string(what) + ", got " + j.dump());
    throw json_type_error(j, where, what);
  }
  if (j.is_number_unsigned() &&
      j.template get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw InputError(where, "expected " + std::string(what) + ", got " + j.dump());
  return j.template get<std::int64_t>();
}

/// A bound as text: "0.01", "1e+06", "100".
inline std::string format_bound(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// The finite number at `j`, within [lo, hi]; InputError at `where` saying the range and unit
/// (e.g. "m/s") otherwise. `lo_open` excludes lo itself ("(0, 100]").
[[nodiscard]] inline double number_in_range(const nlohmann::json& j, const std::string& where,
                                            double lo, double hi, const std::string& unit,
                                            bool lo_open = false) {
  const std::string range = std::string(lo_open ? "(" : "[") + format_bound(lo) + ", " +
                            format_bound(hi) + "]" + (unit.empty() ? "" : " " + unit);
  if (!j.is_number()) throw json_type_error(j, where, "a number in " + range);
  const double v = j.get<double>();
  if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo))
    throw InputError(where, "expected a number in " + range + ", got " + j.dump());
  return v;
}

/// A whole number in [lo, hi] (a JSON integer, or a number with no fraction such as 1e3).
[[nodiscard]] inline std::uint64_t integer_in_range(const nlohmann::json& j,
                                                    const std::string& where, std::uint64_t lo,
                                                    std::uint64_t hi, const std::string& unit) {
  const std::string range =
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]" + (unit.empty() ? "" : " " + unit);
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v >= lo && v <= hi) return v;
  } else if (j.is_number_float()) {
    const double d = j.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && d >= static_cast<double>(lo) &&
        d <= static_cast<double>(hi))
      return static_cast<std::uint64_t>(d);
  } else if (!j.is_number_integer()) {
    throw json_type_error(j, where, "a whole number in " + range);
  }
  throw InputError(where, "expected a whole number in " + range + ", got " + j.dump());
}

}  // namespace tstsim
