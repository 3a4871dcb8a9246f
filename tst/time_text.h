#pragma once
// Exact text <-> integer-nanosecond conversion for durations and instants in TST files:
// "90s", "30min", "1.5h", "250ms", "-5s", "0". Units: ns, us, ms, s, min, h (and d).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tstsim::tst {

/// Parses a decimal number with an optional unit suffix (default unit: seconds) into exact
/// nanoseconds, e.g. "1.5s" -> 1500000000, "30min", "2h", "-10s". Returns nullopt on a syntax
/// error, a value that is not a whole number of ns, or one outside +-kMaxTimeNs.
[[nodiscard]] std::optional<std::int64_t> parse_duration_text(std::string_view text);

/// Formats nanoseconds with the largest unit that represents the value exactly ("30min",
/// "90s", "1500ms", "7ns", "0s"). parse_duration_text(format_duration(x)) == x.
[[nodiscard]] std::string format_duration(std::int64_t ns);

/// Largest magnitude of a time or duration in a TST file (10^15 ns, about 11.6 days), so that
/// sums along any path of an STN stay far from int64 overflow.
inline constexpr std::int64_t kMaxTimeNs = 1'000'000'000'000'000;

}  // namespace tstsim::tst
