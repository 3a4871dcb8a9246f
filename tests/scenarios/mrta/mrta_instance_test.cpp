// Tests of scenarios/mrta/mrta_instance.h: the benchmark JSON reader (round trip, one InputError
// with its JSON pointer per bad file) and the seeded generator (deterministic, the shape the
// spec asks for, acyclic precedence).
#include "scenarios/mrta/mrta_instance.h"

#include <gtest/gtest.h>

#include <functional>
#include <set>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace tstsim::mrta {
namespace {
using nlohmann::json;

json tiny() {
  return json::parse(R"({
    "Q": [[1, 0], [0, 1]],
    "R": [[0, 0], [1, 0], [1, 1], [0, 0]],
    "T_e": [0, 8, 5, 0],
    "T_t": [[0, 10, 10, 14], [10, 0, 14, 10], [10, 14, 0, 10], [14, 10, 10, 0]],
    "task_locations": [[0, 0], [10, 0], [0, 10], [10, 10]],
    "precedence_constraints": [[1, 2], [0, 1], [2, 3]]})");
}

TEST(MrtaInstance, ReadsTheBenchmarkKeys) {
  const MrtaInstance in = mrta_from_json(tiny(), "tiny.json#");
  EXPECT_EQ(in.tasks, 2);
  EXPECT_EQ(in.robots, 2);
  EXPECT_EQ(in.skills, 2);
  EXPECT_EQ(in.skills_of_task(2), (std::vector<int>{0, 1}));
  EXPECT_EQ(in.skills_of_robot(1), (std::vector<int>{1}));
  EXPECT_DOUBLE_EQ(in.exec_s[1], 8.0);
  EXPECT_DOUBLE_EQ(in.travel_s[1][2], 14.0);
  // [0, 1] and [2, 3] always hold (from the start depot, to the end depot): dropped.
  EXPECT_EQ(in.precedence, (std::vector<std::pair<int, int>>{{1, 2}}));
}

TEST(MrtaInstance, RoundTripsThroughJson) {
  const MrtaInstance in = mrta_from_json(tiny(), "tiny.json#");
  const json back = mrta_to_json(in);
  EXPECT_EQ(mrta_to_json(mrta_from_json(back, "back#")), back);
}

struct BadCase {
  const char* name;
  std::function<void(json&)> edit;
  const char* where;
  const char* what;  // a part of the message
};

TEST(MrtaInstance, EachBadFileIsOneInputErrorAtItsPointer) {
  const std::vector<BadCase> cases = {
      {"not an object", [](json& j) { j = json::array(); }, "f#", "expected an MRTA instance"},
      {"no Q", [](json& j) { j.erase("Q"); }, "f#", "missing key \"Q\""},
      {"no T_t", [](json& j) { j.erase("T_t"); }, "f#", "missing key \"T_t\""},
      {"Q not 0/1", [](json& j) { j["Q"][1][0] = 2; }, "f#/Q/1/0", "expected 0 or 1, got 2"},
      {"Q ragged", [](json& j) { j["Q"][1] = {1}; }, "f#/Q/1", "expected 2 entries"},
      {"Q empty", [](json& j) { j["Q"] = json::array(); }, "f#/Q", "at least one row"},
      {"R too short",
       [](json& j) {
         j["R"] = {{0, 0}, {1, 0}};
       },
       "f#/R", "at least 3 rows"},
      {"R row short", [](json& j) { j["R"][2] = {1}; }, "f#/R/2", "expected 2 entries"},
      {"task with no skill",
       [](json& j) {
         j["R"][1] = {0, 0};
       },
       "f#/R/1", "at least one skill"},
      {"T_e length",
       [](json& j) {
         j["T_e"] = {0, 1, 0};
       },
       "f#/T_e", "expected 4 entries"},
      {"T_e negative", [](json& j) { j["T_e"][2] = -1; }, "f#/T_e/2", "expected a time"},
      {"T_e text", [](json& j) { j["T_e"][2] = "5"; }, "f#/T_e/2", "expected a time"},
      {"T_t ragged",
       [](json& j) {
         j["T_t"][3] = {1, 2};
       },
       "f#/T_t/3", "expected 4 entries"},
      {"T_t huge", [](json& j) { j["T_t"][0][1] = 1e12; }, "f#/T_t/0/1", "[0, 1e9]"},
      {"location", [](json& j) { j["task_locations"][2] = {1}; }, "f#/task_locations/2",
       "expected a point"},
      {"prec pair", [](json& j) { j["precedence_constraints"][0] = {1}; },
       "f#/precedence_constraints/0", "expected a pair"},
      {"prec range",
       [](json& j) {
         j["precedence_constraints"][0] = {1, 4};
       },
       "f#/precedence_constraints/0", "expected task indices in [0, 3]"},
      {"prec self",
       [](json& j) {
         j["precedence_constraints"][0] = {2, 2};
       },
       "f#/precedence_constraints/0", "cannot precede itself"},
      {"prec end first",
       [](json& j) {
         j["precedence_constraints"][0] = {3, 1};
       },
       "f#/precedence_constraints/0", "end depot cannot precede"},
      {"prec before start",
       [](json& j) {
         j["precedence_constraints"][0] = {1, 0};
       },
       "f#/precedence_constraints/0", "end depot cannot precede"},
      {"prec cycle",
       [](json& j) {
         j["precedence_constraints"] = {{1, 2}, {2, 1}};
       },
       "f#/precedence_constraints", "cycle"},
  };
  for (const BadCase& c : cases) {
    json j = tiny();
    c.edit(j);
    try {
      (void)mrta_from_json(j, "f#");
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), c.where) << c.name << ": " << e.what();
      EXPECT_NE(e.detail().find(c.what), std::string::npos) << c.name << ": " << e.what();
    }
  }
}

TEST(MrtaInstance, SolutionMakespan) {
  EXPECT_DOUBLE_EQ(mrta_solution_from_json(json{{"makespan", 41.5}}, "s#").makespan_s, 41.5);
  EXPECT_THROW((void)mrta_solution_from_json(json{{"cost", 1}}, "s#"), InputError);
  EXPECT_THROW((void)mrta_solution_from_json(json{{"makespan", -1}}, "s#"), InputError);
}

TEST(MrtaGenerator, SameSpecSameInstanceOtherSeedOtherInstance) {
  MrtaGeneratorSpec spec;
  spec.tasks = 10;
  spec.multi_skill = 0.3;
  spec.precedence = 5;
  spec.seed = 11;
  const json a = mrta_to_json(generate_mrta(spec));
  EXPECT_EQ(mrta_to_json(generate_mrta(spec)), a);
  spec.seed = 12;
  EXPECT_NE(mrta_to_json(generate_mrta(spec)), a);
}

// Every robot has a skill, every skill is held, K distinct precedence pairs without a cycle,
// multi-skill tasks only with P > 0, travel metric and Euclidean within rounding.
TEST(MrtaGenerator, HasTheShapeTheSpecAsksFor) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    for (double p : {0.0, 0.5, 1.0}) {
      MrtaGeneratorSpec spec;
      spec.tasks = 7;
      spec.robots = 4;
      spec.skills = 3;
      spec.multi_skill = p;
      spec.precedence = 6;
      spec.seed = seed;
      const MrtaInstance in = generate_mrta(spec);
      ASSERT_EQ(in.tasks, 7);
      std::set<int> held;
      for (int r = 0; r < in.robots; ++r) {
        ASSERT_FALSE(in.skills_of_robot(r).empty());
        for (int s : in.skills_of_robot(r)) held.insert(s);
      }
      EXPECT_EQ(held.size(), 3u);
      for (int i = 1; i <= in.tasks; ++i) {
        const auto need = in.skills_of_task(i).size();
        if (p == 0.0) {
          EXPECT_EQ(need, 1u);
        }
        if (p == 1.0) {
          EXPECT_GE(need, 2u);
        }
      }
      ASSERT_EQ(in.precedence.size(), 6u);
      std::set<std::pair<int, int>> distinct(in.precedence.begin(), in.precedence.end());
      EXPECT_EQ(distinct.size(), 6u);
      // Acyclic: reading the instance back checks it (a cycle is an InputError).
      EXPECT_NO_THROW((void)mrta_from_json(mrta_to_json(in), "gen#"));
      const int n = in.tasks + 2;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          const double d = std::hypot(in.locations[a].first - in.locations[b].first,
                                      in.locations[a].second - in.locations[b].second);
          EXPECT_LE(in.travel_s[a][b], std::round(d) + 1e-9);
          EXPECT_GE(in.travel_s[a][b], d - 0.5 * n);
          for (int k = 0; k < n; ++k)
            EXPECT_LE(in.travel_s[a][b], in.travel_s[a][k] + in.travel_s[k][b]);
        }
    }
  }
}

TEST(MrtaGenerator, OneSkillPerRobot) {
  MrtaGeneratorSpec spec;
  spec.robots = 5;
  spec.skills = 3;
  spec.one_skill_per_robot = true;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    spec.seed = seed;
    const MrtaInstance in = generate_mrta(spec);
    for (int r = 0; r < in.robots; ++r) EXPECT_EQ(in.skills_of_robot(r).size(), 1u);
    for (int s = 0; s < 3; ++s) EXPECT_EQ(in.skills_of_robot(s), std::vector<int>{s});
  }
  spec.robots = 2;
  EXPECT_THROW((void)generate_mrta(spec), InputError);
}

TEST(MrtaGenerator, RefusesSpecsOutOfRange) {
  auto refuses = [](const std::function<void(MrtaGeneratorSpec&)>& edit, const char* where) {
    MrtaGeneratorSpec spec;
    edit(spec);
    try {
      (void)generate_mrta(spec);
      ADD_FAILURE() << where << ": accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where);
    }
  };
  refuses([](auto& s) { s.tasks = 0; }, "--tasks");
  refuses([](auto& s) { s.robots = 0; }, "--robots");
  refuses([](auto& s) { s.skills = 0; }, "--skills");
  refuses([](auto& s) { s.multi_skill = 1.5; }, "--multi-skill");
  refuses([](auto& s) { s.tasks = 3, s.precedence = 4; }, "--precedence");
  refuses([](auto& s) { s.max_robot_skills = -1; }, "--robot-skills");
  refuses([](auto& s) { s.robots = 2, s.skills = 5, s.max_robot_skills = 2; }, "--robot-skills");
}

// --robot-skills MAX: no robot holds more than MAX skills, every skill is still held, some robots
// hold MAX (the cap binds, not the draw); without it the instances are those of before (the
// option draws nothing when unset).
TEST(MrtaGenerator, RobotSkillsAtMostMax) {
  int at_max = 0, several = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    for (int cap : {1, 2, 3}) {
      MrtaGeneratorSpec spec;
      spec.tasks = 8;
      spec.robots = 3;
      spec.skills = cap == 1 ? 3 : 4;
      spec.multi_skill = 0.5;
      spec.max_robot_skills = cap;
      spec.seed = seed;
      const MrtaInstance in = generate_mrta(spec);
      std::set<int> held;
      for (int r = 0; r < in.robots; ++r) {
        const auto mine = in.skills_of_robot(r);
        ASSERT_FALSE(mine.empty());
        ASSERT_LE(static_cast<int>(mine.size()), cap) << "seed " << seed;
        at_max += static_cast<int>(mine.size()) == cap ? 1 : 0;
        several += mine.size() > 1 ? 1 : 0;
        held.insert(mine.begin(), mine.end());
      }
      EXPECT_EQ(static_cast<int>(held.size()), spec.skills) << "seed " << seed;
      int multi = 0;
      for (int i = 1; i <= in.tasks; ++i) multi += in.skills_of_task(i).size() > 1 ? 1 : 0;
      EXPECT_GT(multi, 0) << "seed " << seed;  // --multi-skill 0.5 over 8 tasks
    }
  }
  EXPECT_GT(at_max, 200);
  EXPECT_GT(several, 100);
  // Unset: the same instance as a spec that never had the option.
  MrtaGeneratorSpec a;
  a.seed = 5;
  a.multi_skill = 0.4;
  MrtaGeneratorSpec b = a;
  b.max_robot_skills = 0;
  EXPECT_EQ(mrta_to_json(generate_mrta(a)), mrta_to_json(generate_mrta(b)));
  // A cap at S changes nothing either.
  b.max_robot_skills = a.skills;
  EXPECT_EQ(mrta_to_json(generate_mrta(a)), mrta_to_json(generate_mrta(b)));
}

}  // namespace
}  // namespace tstsim::mrta
