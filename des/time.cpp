#include "des/time.h"

#include <cmath>
#include <ostream>

namespace tstsim::des {

namespace detail {
void throw_time_overflow(const char* op) {
  throw std::overflow_error(std::string("tstsim::des::Time: overflow in ") + op);
}
}  // namespace detail

namespace {
Time from_scaled_double(double value, double ns_per_unit, const char* what) {
  const double v = value * ns_per_unit;
  // 2^63 is exactly representable; everything strictly inside (-2^63 - 0.5, 2^63) rounds in range.
  constexpr double kLimit = 9223372036854775808.0;
  if (!(v >= -kLimit && v < kLimit)) detail::throw_time_overflow(what);
  return Time::ns(std::llround(v));
}
}  // namespace

Time Time::from_seconds(double seconds) { return from_scaled_double(seconds, 1e9, "from_seconds"); }

Time Time::from_milliseconds(double milliseconds) {
  return from_scaled_double(milliseconds, 1e6, "from_milliseconds");
}

std::string to_string(Time t) {
  const std::int64_t n = t.count_ns();
  // Work in unsigned magnitude so Time::min() prints without overflow.
  const std::uint64_t mag =
      n < 0 ? static_cast<std::uint64_t>(-(n + 1)) + 1 : static_cast<std::uint64_t>(n);
  const std::uint64_t whole = mag / 1'000'000'000;
  std::uint64_t frac = mag % 1'000'000'000;
  char digits[9];
  for (int i = 8; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + frac % 10);
    frac /= 10;
  }
  std::string out = n < 0 ? "-" : "";
  out += std::to_string(whole);
  out += '.';
  out.append(digits, 9);
  out += 's';
  return out;
}

std::ostream& operator<<(std::ostream& os, Time t) { return os << to_string(t); }

}  // namespace tstsim::des
