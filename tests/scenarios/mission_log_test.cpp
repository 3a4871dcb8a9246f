// Tests of scenarios/report/mission_log_writer.h (deterministic formatting, time order) and of
// the one line reader common/mission_log_lines.h (its errors).
#include "scenarios/report/mission_log_writer.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/mission_log_lines.h"

namespace tstsim::scenarios {
namespace {

TEST(DumpFixed, KeysInOrderFixedDecimalsTrimmed) {
  nlohmann::ordered_json j;
  j["z"] = 1.5;
  j["a"] = 2.0;
  j["n"] = 7;
  j["neg0"] = -0.0000001;
  j["pi"] = 3.14159265;
  j["s"] = "x\"y";
  j["v"] = {0.1, 1e-9, -2.25};
  EXPECT_EQ(dump_fixed(j, 3),
            R"({"z":1.5,"a":2,"n":7,"neg0":0,"pi":3.142,"s":"x\"y","v":[0.1,0,-2.25]})");
  EXPECT_EQ(dump_fixed(nlohmann::ordered_json(std::nan("")), 3), "null");
}

// The formatter before issue 15 (snprintf "%.*f", then trimmed), kept as the oracle of the
// allocation-free one: every number must print the same bytes.
std::string printf_reference(double v, int decimals) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

TEST(DumpFixed, NumbersPrintAsPrintfDidTiesLargeAndTinyIncluded) {
  std::vector<double> values = {0.0,    -0.0,           0.125, 0.375,  2.5,     -2.5,  0.5,
                                1.5,    1e-7,           -1e-7, 0.0005, -0.0005, 1e15,  1.7e308,
                                -1e300, 123456789.0125, 0.1,   2.675,  1.005,   4e-320};
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> mag(-12, 6);
  for (int i = 0; i < 20000; ++i) {
    const double v = std::pow(10.0, mag(rng)) * ((rng() & 1) ? 1 : -1);
    values.push_back(v);
    values.push_back(std::round(v * 1e4) / 1e4 + 0.00005);  // near ties at 4 decimals
  }
  for (const int d : {0, 1, 3, 4, 6}) {
    for (const double v : values) {
      ASSERT_EQ(dump_fixed(nlohmann::ordered_json(v), d), printf_reference(v, d))
          << v << " at " << d << " decimals";
    }
  }
}

TEST(DumpFixed, StringsAsNlohmannDumpsThem) {
  for (const std::string s : {"P1", "", "x\"y", "a\\b", "tab\tnl\n", "\x01", "caf\xc3\xa9",
                              "del\x7f", "N13 deliver-box"}) {
    nlohmann::ordered_json j;
    j["k"] = s;
    EXPECT_EQ(dump_fixed(j), "{\"k\":" + nlohmann::json(s).dump() + "}") << s;
  }
}

TEST(MissionLogWriter, EventsLevelKeepsNoPoseSamples) {
  const double p[3] = {1, 2, 3}, q[4] = {1, 0, 0, 0}, v[3] = {0, 0, 0};
  auto fill = [&](MissionLogWriter& w) {
    w.line(0, "header", {{"format", "tstsim-mission/1"}});
    w.pose(5, "P1", p, q, v, 0.5, "N1");
    w.carrier_pose(5, "C1", p, q, "P1");
    w.line(7, "event", {{"text", "a"}});
    w.pose(3, "P2", p, q, v, 0.5, "");
  };
  MissionLogWriter full, events(LogLevel::kEvents);
  fill(full);
  fill(events);
  EXPECT_TRUE(full.keeps_samples());
  EXPECT_FALSE(events.keeps_samples());
  EXPECT_EQ(events.count("pose"), 0u);
  EXPECT_EQ(events.line_count(), 2u);
  const std::string expected =
      "{\"t_ns\":0,\"type\":\"header\",\"format\":\"tstsim-mission/1\"}\n"
      "{\"t_ns\":7,\"type\":\"event\",\"text\":\"a\"}\n";
  EXPECT_EQ(events.text(), expected);
  EXPECT_EQ(full.text(false), expected);
  EXPECT_EQ(full.line_count(), 5u);
  EXPECT_EQ(full.text().find("{\"t_ns\":3,\"type\":\"pose\""), full.text().find('\n') + 1);
}

TEST(LogLevel, NamesRoundTripAndUnknownIsRejected) {
  for (const LogLevel l : {LogLevel::kFull, LogLevel::kEvents, LogLevel::kNone})
    EXPECT_EQ(parse_log_level(to_string(l)), l);
  EXPECT_FALSE(parse_log_level("poses"));
  EXPECT_FALSE(parse_log_level("Full"));
}

TEST(MissionLogWriter, SortsByTimeStably) {
  MissionLogWriter w;
  w.line(0, "header", {{"format", "tstsim-mission/1"}});
  w.line(20, "event", {{"text", "b"}});
  w.line(10, "event", {{"text", "a"}});
  w.line(20, "event", {{"text", "c"}});
  const double p[3] = {1.23456, 2, 3}, q[4] = {1, 0, 0, 0}, v[3] = {0, 0, 0};
  w.pose(15, "P1", p, q, v, 0.5, "");
  EXPECT_EQ(w.text(),
            "{\"t_ns\":0,\"type\":\"header\",\"format\":\"tstsim-mission/1\"}\n"
            "{\"t_ns\":10,\"type\":\"event\",\"text\":\"a\"}\n"
            "{\"t_ns\":15,\"type\":\"pose\",\"platform\":\"P1\",\"pos\":[1.235,2,3],"
            "\"quat\":[1,0,0,0],\"vel\":[0,0,0],\"rotor\":0.5,\"node\":null}\n"
            "{\"t_ns\":20,\"type\":\"event\",\"text\":\"b\"}\n"
            "{\"t_ns\":20,\"type\":\"event\",\"text\":\"c\"}\n");
  EXPECT_EQ(w.count("event"), 3u);
  EXPECT_EQ(w.max_t_ns(), 20);
  const auto lines = parse_mission_log_lines(w.text(), "m");
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[2]["pos"][0].get<double>(), 1.235);
}

TEST(ParseMissionLog, LocatesErrors) {
  auto where = [](const std::string& text) {
    try {
      (void)parse_mission_log_lines(text, "m.jsonl");
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("no error");
  };
  EXPECT_EQ(where(""), "m.jsonl");
  EXPECT_EQ(where("{\"t_ns\":0,\"type\":\"event\"}\n"), "m.jsonl:1");  // no header first
  EXPECT_EQ(where("{\"t_ns\":0,\"type\":\"header\"}\n{bad\n"), "m.jsonl:2");
  EXPECT_EQ(where("{\"t_ns\":0,\"type\":\"header\"}\n{\"type\":\"x\"}\n"), "m.jsonl:2");
  EXPECT_EQ(where("{\"t_ns\":0,\"type\":\"header\"}\n\n{\"t_ns\":5,\"type\":\"x\"}\n"), "no error");
}

}  // namespace
}  // namespace tstsim::scenarios
