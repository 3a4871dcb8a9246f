#pragma once
// Simulated time: a strong type over int64 nanoseconds, used for instants and durations alike.
// All arithmetic is checked: overflow throws std::overflow_error, it never wraps.

#include <compare>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <stdexcept>
#include <string>

namespace tstsim::des {

namespace detail {
[[noreturn]] void throw_time_overflow(const char* op);
}  // namespace detail

/// An instant (nanoseconds since mission time 0) or a duration (nanoseconds). Value type;
/// trivially copyable. No floating point inside: conversions to and from seconds are explicit.
class Time {
 public:
  /// Zero.
  constexpr Time() noexcept = default;

  /// `n` nanoseconds.
  [[nodiscard]] static constexpr Time ns(std::int64_t n) noexcept { return Time(n); }
  /// `n` microseconds; throws std::overflow_error when out of range.
  [[nodiscard]] static constexpr Time us(std::int64_t n) { return scaled(n, 1'000, "us"); }
  /// `n` milliseconds; throws std::overflow_error when out of range.
  [[nodiscard]] static constexpr Time ms(std::int64_t n) { return scaled(n, 1'000'000, "ms"); }
  /// `n` seconds; throws std::overflow_error when out of range.
  [[nodiscard]] static constexpr Time s(std::int64_t n) { return scaled(n, 1'000'000'000, "s"); }
  /// `n` minutes; throws std::overflow_error when out of range.
  [[nodiscard]] static constexpr Time minutes(std::int64_t n) {
    return scaled(n, 60'000'000'000, "minutes");
  }
  /// `seconds` rounded to the nearest nanosecond (halves away from zero). Throws
  /// std::overflow_error when not finite or outside the int64 nanosecond range.
  [[nodiscard]] static Time from_seconds(double seconds);
  /// `milliseconds` rounded to the nearest nanosecond; same errors as from_seconds.
  [[nodiscard]] static Time from_milliseconds(double milliseconds);

  [[nodiscard]] static constexpr Time zero() noexcept { return Time(0); }
  /// The largest representable time (about 292 years); "never" for deadlines and outages.
  [[nodiscard]] static constexpr Time max() noexcept {
    return Time(std::numeric_limits<std::int64_t>::max());
  }
  /// The smallest (most negative) representable time.
  [[nodiscard]] static constexpr Time min() noexcept {
    return Time(std::numeric_limits<std::int64_t>::min());
  }

  /// The raw count of nanoseconds.
  [[nodiscard]] constexpr std::int64_t count_ns() const noexcept { return ns_; }
  /// Seconds as a double (for output and physics; may lose precision beyond 2^53 ns).
  [[nodiscard]] constexpr double to_seconds() const noexcept {
    return static_cast<double>(ns_) / 1e9;
  }
  /// Milliseconds as a double.
  [[nodiscard]] constexpr double to_milliseconds() const noexcept {
    return static_cast<double>(ns_) / 1e6;
  }
  /// Minutes as a double.
  [[nodiscard]] constexpr double to_minutes() const noexcept {
    return static_cast<double>(ns_) / 60e9;
  }

  friend constexpr auto operator<=>(Time, Time) noexcept = default;
  friend constexpr bool operator==(Time, Time) noexcept = default;

  friend constexpr Time operator+(Time a, Time b) {
    std::int64_t r = 0;
    if (__builtin_add_overflow(a.ns_, b.ns_, &r)) detail::throw_time_overflow("+");
    return Time(r);
  }
  friend constexpr Time operator-(Time a, Time b) {
    std::int64_t r = 0;
    if (__builtin_sub_overflow(a.ns_, b.ns_, &r)) detail::throw_time_overflow("-");
    return Time(r);
  }
  constexpr Time operator-() const {
    if (ns_ == std::numeric_limits<std::int64_t>::min()) detail::throw_time_overflow("unary -");
    return Time(-ns_);
  }
  friend constexpr Time operator*(Time a, std::int64_t k) {
    std::int64_t r = 0;
    if (__builtin_mul_overflow(a.ns_, k, &r)) detail::throw_time_overflow("*");
    return Time(r);
  }
  friend constexpr Time operator*(std::int64_t k, Time a) { return a * k; }
  /// Truncating division (towards zero). Throws std::domain_error on division by zero and
  /// std::overflow_error for Time::min() / -1.
  friend constexpr Time operator/(Time a, std::int64_t k) {
    if (k == 0) throw std::domain_error("tstsim::des::Time: division by zero");
    if (k == -1) return -a;
    return Time(a.ns_ / k);
  }
  /// How many whole `b` fit in `a` (truncating). Throws like operator/(Time, int64).
  friend constexpr std::int64_t operator/(Time a, Time b) {
    if (b.ns_ == 0) throw std::domain_error("tstsim::des::Time: division by zero");
    if (b.ns_ == -1) return (-a).ns_;
    return a.ns_ / b.ns_;
  }
  /// Remainder of a / b (sign of a). Throws std::domain_error when b is zero.
  friend constexpr Time operator%(Time a, Time b) {
    if (b.ns_ == 0) throw std::domain_error("tstsim::des::Time: division by zero");
    if (b.ns_ == -1) return Time(0);
    return Time(a.ns_ % b.ns_);
  }
  constexpr Time& operator+=(Time b) { return *this = *this + b; }
  constexpr Time& operator-=(Time b) { return *this = *this - b; }
  constexpr Time& operator*=(std::int64_t k) { return *this = *this * k; }

 private:
  constexpr explicit Time(std::int64_t n) noexcept : ns_(n) {}
  static constexpr Time scaled(std::int64_t n, std::int64_t unit, const char* what) {
    std::int64_t r = 0;
    if (__builtin_mul_overflow(n, unit, &r)) detail::throw_time_overflow(what);
    return Time(r);
  }

  std::int64_t ns_ = 0;  // nanoseconds
};

/// Exact, locale-independent text: seconds with nine decimals and an "s", e.g. "1.500000000s",
/// "-0.000000001s". Byte-identical on every platform (used in traces and logs).
[[nodiscard]] std::string to_string(Time t);
/// Writes to_string(t).
std::ostream& operator<<(std::ostream& os, Time t);

}  // namespace tstsim::des
