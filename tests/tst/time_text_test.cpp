#include "tst/time_text.h"

#include <gtest/gtest.h>

namespace tstsim::tst {
namespace {

TEST(TimeText, ParsesUnitsExactly) {
  EXPECT_EQ(parse_duration_text("90s"), 90'000'000'000);
  EXPECT_EQ(parse_duration_text("30min"), 1'800'000'000'000);
  EXPECT_EQ(parse_duration_text("1.5h"), 5'400'000'000'000);
  EXPECT_EQ(parse_duration_text("250ms"), 250'000'000);
  EXPECT_EQ(parse_duration_text("7ns"), 7);
  EXPECT_EQ(parse_duration_text("3us"), 3'000);
  EXPECT_EQ(parse_duration_text("12"), 12'000'000'000);  // default unit: seconds
  EXPECT_EQ(parse_duration_text("-5s"), -5'000'000'000);
  EXPECT_EQ(parse_duration_text(" 0.1 s "), 100'000'000);
  EXPECT_EQ(parse_duration_text("1d"), 86'400'000'000'000);
}

TEST(TimeText, RejectsBadText) {
  EXPECT_FALSE(parse_duration_text(""));
  EXPECT_FALSE(parse_duration_text("s"));
  EXPECT_FALSE(parse_duration_text("10 parsecs"));
  EXPECT_FALSE(parse_duration_text("10m"));            // ambiguous: not a unit
  EXPECT_FALSE(parse_duration_text("1.0000000005s"));  // not a whole number of ns
  EXPECT_FALSE(parse_duration_text("100000000h"));     // beyond kMaxTimeNs
}

TEST(TimeText, FormatRoundTrips) {
  EXPECT_EQ(format_duration(0), "0s");
  EXPECT_EQ(format_duration(1'800'000'000'000), "30min");
  EXPECT_EQ(format_duration(90'000'000'000), "90s");
  EXPECT_EQ(format_duration(1'500'000'000), "1500ms");
  EXPECT_EQ(format_duration(-7'200'000'000'000), "-2h");
  for (std::int64_t v : {1LL, -3LL, 999LL, 123'456'789LL, 5'400'000'000'000LL, -60'000'000'000LL}) {
    EXPECT_EQ(parse_duration_text(format_duration(v)), v) << v;
  }
}

}  // namespace
}  // namespace tstsim::tst
