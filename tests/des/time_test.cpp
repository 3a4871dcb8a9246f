#include "des/time.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace tstsim::des {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

static_assert(Time::ms(1).count_ns() == 1'000'000);
static_assert(Time::minutes(2) == Time::s(120));
static_assert(sizeof(Time) == sizeof(std::int64_t));

TEST(Time, UnitsAreExactNanoseconds) {
  EXPECT_EQ(Time::ns(7).count_ns(), 7);
  EXPECT_EQ(Time::us(3).count_ns(), 3'000);
  EXPECT_EQ(Time::ms(-4).count_ns(), -4'000'000);
  EXPECT_EQ(Time::s(5).count_ns(), 5'000'000'000);
  EXPECT_EQ(Time::minutes(30).count_ns(), 1'800'000'000'000);
  EXPECT_EQ(Time::zero().count_ns(), 0);
  EXPECT_EQ(Time().count_ns(), 0);
  EXPECT_EQ(Time::max().count_ns(), kMax);
  EXPECT_EQ(Time::min().count_ns(), kMin);
}

TEST(Time, ConversionsToFloatingPoint) {
  EXPECT_DOUBLE_EQ(Time::ms(1500).to_seconds(), 1.5);
  EXPECT_DOUBLE_EQ(Time::us(2500).to_milliseconds(), 2.5);
  EXPECT_DOUBLE_EQ(Time::s(90).to_minutes(), 1.5);
}

TEST(Time, FromSecondsRoundsToNearestNanosecond) {
  EXPECT_EQ(Time::from_seconds(0.1).count_ns(), 100'000'000);
  EXPECT_EQ(Time::from_seconds(1.5).count_ns(), 1'500'000'000);
  EXPECT_EQ(Time::from_seconds(1.4e-9).count_ns(), 1);
  EXPECT_EQ(Time::from_seconds(1.6e-9).count_ns(), 2);
  EXPECT_EQ(Time::from_seconds(-1.6e-9).count_ns(), -2);
  EXPECT_EQ(Time::from_milliseconds(0.25).count_ns(), 250'000);
  EXPECT_EQ(Time::from_seconds(9.2e9).count_ns(), 9'200'000'000'000'000'000);
}

TEST(Time, FromSecondsOutOfRangeThrows) {
  EXPECT_THROW((void)Time::from_seconds(9.3e9), std::overflow_error);
  EXPECT_THROW((void)Time::from_seconds(-9.3e9), std::overflow_error);
  EXPECT_THROW((void)Time::from_seconds(std::numeric_limits<double>::infinity()),
               std::overflow_error);
  EXPECT_THROW((void)Time::from_seconds(std::numeric_limits<double>::quiet_NaN()),
               std::overflow_error);
  EXPECT_THROW((void)Time::from_milliseconds(1e20), std::overflow_error);
}

TEST(Time, UnitConstructorsOverflowThrow) {
  EXPECT_THROW((void)Time::us(kMax / 1000 + 1), std::overflow_error);
  EXPECT_EQ(Time::us(kMax / 1000).count_ns(), kMax / 1000 * 1000);
  EXPECT_THROW((void)Time::s(kMax), std::overflow_error);
  EXPECT_NO_THROW((void)Time::minutes(153'722'867));
  EXPECT_THROW((void)Time::minutes(153'722'868), std::overflow_error);
  EXPECT_THROW((void)Time::ms(kMin / 1'000'000 - 1), std::overflow_error);
}

TEST(Time, ArithmeticAndComparisons) {
  const Time a = Time::ms(3);
  const Time b = Time::us(500);
  EXPECT_EQ(a + b, Time::us(3500));
  EXPECT_EQ(a - b, Time::us(2500));
  EXPECT_EQ(b - a, Time::us(-2500));
  EXPECT_EQ(-a, Time::ms(-3));
  EXPECT_EQ(a * 4, Time::ms(12));
  EXPECT_EQ(4 * a, Time::ms(12));
  EXPECT_EQ(a / 2, Time::us(1500));
  EXPECT_EQ(Time::ns(-7) / 2, Time::ns(-3));  // truncates towards zero
  EXPECT_EQ(a / b, 6);
  EXPECT_EQ(Time::ms(7) % Time::ms(3), Time::ms(1));
  EXPECT_LT(b, a);
  EXPECT_GT(a, b);
  EXPECT_LE(a, a);
  EXPECT_NE(a, b);
  Time c = a;
  c += b;
  EXPECT_EQ(c, Time::us(3500));
  c -= a;
  EXPECT_EQ(c, b);
  c *= 3;
  EXPECT_EQ(c, Time::us(1500));
}

TEST(Time, OverflowIsAnErrorNotAWrap) {
  EXPECT_THROW((void)(Time::max() + Time::ns(1)), std::overflow_error);
  EXPECT_THROW((void)(Time::min() - Time::ns(1)), std::overflow_error);
  EXPECT_THROW((void)(Time::min() + Time::min()), std::overflow_error);
  EXPECT_THROW((void)(Time::ns(0) - Time::min()), std::overflow_error);
  EXPECT_THROW((void)(-Time::min()), std::overflow_error);
  EXPECT_THROW((void)(Time::max() * 2), std::overflow_error);
  EXPECT_THROW((void)(Time::s(1) * kMax), std::overflow_error);
  EXPECT_THROW((void)(Time::min() * -1), std::overflow_error);
  EXPECT_THROW((void)(Time::min() / -1), std::overflow_error);
  EXPECT_THROW((void)(Time::min() / Time::ns(-1)), std::overflow_error);
  Time t = Time::max();
  EXPECT_THROW(t += Time::ns(1), std::overflow_error);
  EXPECT_EQ(t, Time::max());  // unchanged after the failed operation
  // The largest sums that do fit are exact.
  EXPECT_EQ((Time::max() - Time::ns(1)) + Time::ns(1), Time::max());
  EXPECT_EQ(Time::min() + Time::max(), Time::ns(-1));
}

TEST(Time, DivisionByZeroThrows) {
  EXPECT_THROW((void)(Time::s(1) / 0), std::domain_error);
  EXPECT_THROW((void)(Time::s(1) / Time::zero()), std::domain_error);
  EXPECT_THROW((void)(Time::s(1) % Time::zero()), std::domain_error);
}

TEST(Time, PrintsExactSecondsWithNineDecimals) {
  EXPECT_EQ(to_string(Time::zero()), "0.000000000s");
  EXPECT_EQ(to_string(Time::ms(1500)), "1.500000000s");
  EXPECT_EQ(to_string(Time::ns(1)), "0.000000001s");
  EXPECT_EQ(to_string(Time::ns(-1)), "-0.000000001s");
  EXPECT_EQ(to_string(Time::s(-12) - Time::ns(5)), "-12.000000005s");
  EXPECT_EQ(to_string(Time::minutes(30)), "1800.000000000s");
  EXPECT_EQ(to_string(Time::max()), "9223372036.854775807s");
  EXPECT_EQ(to_string(Time::min()), "-9223372036.854775808s");
  std::ostringstream os;
  os << Time::us(250);
  EXPECT_EQ(os.str(), "0.000250000s");
}

}  // namespace
}  // namespace tstsim::des
