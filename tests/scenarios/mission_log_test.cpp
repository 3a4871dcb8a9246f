// Tests of scenarios/report/mission_log_writer.h (deterministic formatting, time order) and of
// the one line reader common/mission_log_lines.h (its errors).
#include "scenarios/report/mission_log_writer.h"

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
