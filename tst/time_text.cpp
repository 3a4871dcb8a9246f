#include "tst/time_text.h"

#include <cctype>

namespace tstsim::tst {
namespace {

struct Unit {
  const char* name;
  std::int64_t ns;
};
constexpr Unit kUnits[] = {{"ns", 1},
                           {"us", 1'000},
                           {"ms", 1'000'000},
                           {"s", 1'000'000'000},
                           {"min", 60'000'000'000},
                           {"h", 3'600'000'000'000},
                           {"d", 86'400'000'000'000}};

}  // namespace

std::optional<std::int64_t> parse_duration_text(std::string_view text) {
  auto trim = [](std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
  };
  std::string_view s = trim(text);
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  __int128 int_part = 0;
  __int128 frac_part = 0;
  __int128 frac_scale = 1;
  std::size_t i = 0;
  bool digits = false;
  for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) {
    int_part = int_part * 10 + (s[i] - '0');
    digits = true;
    if (int_part > __int128(kMaxTimeNs) * 10) return std::nullopt;
  }
  if (i < s.size() && s[i] == '.') {
    ++i;
    for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) {
      if (frac_scale > __int128(1'000'000'000'000'000'000)) return std::nullopt;
      frac_part = frac_part * 10 + (s[i] - '0');
      frac_scale *= 10;
      digits = true;
    }
  }
  if (!digits) return std::nullopt;
  std::string_view unit = trim(s.substr(i));
  std::int64_t unit_ns = 1'000'000'000;
  if (!unit.empty()) {
    bool found = false;
    for (const Unit& u : kUnits) {
      if (unit == u.name) {
        unit_ns = u.ns;
        found = true;
      }
    }
    if (!found) return std::nullopt;
  }
  const __int128 frac_ns = frac_part * unit_ns;
  if (frac_ns % frac_scale != 0) return std::nullopt;  // not a whole number of ns
  __int128 total = int_part * unit_ns + frac_ns / frac_scale;
  if (total > kMaxTimeNs) return std::nullopt;
  return static_cast<std::int64_t>(negative ? -total : total);
}

std::string format_duration(std::int64_t ns) {
  if (ns == 0) return "0s";
  // The largest unit (up to hours) that divides the value exactly.
  for (int k = 5; k >= 0; --k) {
    if (ns % kUnits[k].ns == 0) return std::to_string(ns / kUnits[k].ns) + kUnits[k].name;
  }
  return std::to_string(ns) + "ns";
}

}  // namespace tstsim::tst
