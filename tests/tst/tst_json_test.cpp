#include "tst/tst_json.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/error.h"
#include "tst/tst_network.h"

namespace tstsim::tst {
namespace {

using nlohmann::json;

std::string data_path(const std::string& name) {
  return std::string(TSTSIM_SOURCE_DIR) + "/tests/tst/data/" + name;
}

const char* kFig1Extended = R"({
  "nodes": [
    {"id": 0, "kind": "S", "children": ["N1", "N4"]},
    {"id": 1, "kind": "C", "children": ["N2", "N3"]},
    {"id": 2, "kind": "action", "action": "scan-area", "ts": {"min": 10},
     "params": {"area": [[0, 0], [10.5, 0], [10, 20]], "speed": {"min": 2, "max": 8},
                "altitude": 30, "note": "north field"},
     "constraints": ["te - ts <= 1800", "ts >= 10s"]},
    {"id": 3, "kind": "action", "action": "scan-area", "te": "45min",
     "capabilities": ["fly", "scan", "thermal"]},
    {"id": 4, "name": "N4", "kind": "action", "action": "fly-to",
     "params": {"to": "Dest4", "pos": [100, 200, 30], "speed": null}}
  ],
  "constraints": ["N2.ts == N3.ts", "N0.te <= 1h", "N4.ts - N1.te <= 120"]
})";

TEST(TstJson, LoadsFig1File) {
  const Tst t = load_tst_file(data_path("fig1.tst.json"));
  EXPECT_EQ(t.size(), 5u);
  EXPECT_EQ(t.node(0).kind, NodeKind::kSequence);
  EXPECT_EQ(t.node(1).kind, NodeKind::kConcurrent);
  EXPECT_EQ(t.node(2).action, "scan-area");
  EXPECT_EQ(t.node(2).params.at("area").kind, Param::Kind::kPolygon);
  EXPECT_TRUE(t.node(2).params.at("speed").is_open());
  EXPECT_EQ(t.node(4).params.at("to").text, "Dest4");
}

TEST(TstJson, ParsesEveryField) {
  const Tst t = tst_from_json(json::parse(kFig1Extended), "m.json#");
  const Node& n2 = t.node(2);
  EXPECT_EQ(n2.name, "N2");
  EXPECT_EQ(n2.ts.min, 10'000'000'000);
  EXPECT_FALSE(n2.ts.max);
  EXPECT_EQ(n2.params.at("speed"), Param::of_range(2, 8));
  EXPECT_EQ(n2.params.at("altitude"), Param::of_number(30));
  EXPECT_EQ(n2.params.at("note"), Param::of_text("north field"));
  EXPECT_EQ(n2.params.at("area").polygon.at(1), (Point2{10.5, 0}));
  ASSERT_EQ(n2.constraints.size(), 2u);
  EXPECT_EQ(t.format_constraint(n2.constraints[0], 2), "te - ts <= 30min");
  EXPECT_EQ(t.node(3).te.min, 2'700'000'000'000);
  EXPECT_EQ(t.node(3).te.max, 2'700'000'000'000);
  EXPECT_EQ(t.required_capabilities(3), (std::vector<std::string>{"fly", "scan", "thermal"}));
  EXPECT_EQ(t.node(4).params.at("pos"), Param::of_point({100, 200, 30}));
  ASSERT_EQ(t.tree_constraints().size(), 3u);
  EXPECT_EQ(t.format_constraint(t.tree_constraints().at(2)), "N4.ts - N1.te <= 2min");
}

TEST(TstJson, RoundTripIsExactAfterOneNormalisingSave) {
  for (const std::string& text : {std::string(kFig1Extended), [] {
                                    std::ifstream in(data_path("fig1.tst.json"));
                                    std::stringstream s;
                                    s << in.rdbuf();
                                    return s.str();
                                  }()}) {
    const Tst a = tst_from_json(json::parse(text), "a#");
    const std::string once = tst_to_string(a);
    const Tst b = tst_from_json(json::parse(once), "b#");
    EXPECT_TRUE(a == b);
    EXPECT_EQ(tst_to_string(b), once);  // byte for byte
  }
}

TEST(TstJson, FileSaveLoad) {
  const Tst a = tst_from_json(json::parse(kFig1Extended), "a#");
  const std::string path =
      (std::filesystem::temp_directory_path() / "tstsim_tst_json_test.json").string();
  save_tst_file(a, path);
  const Tst b = load_tst_file(path);
  EXPECT_TRUE(a == b);
  std::filesystem::remove(path);
}

TEST(TstJson, RoundTripAfterEditing) {
  Tst a = tst_from_json(json::parse(kFig1Extended), "a#");
  a.remove_subtree(3);
  a.add_deadline(1'800'000'000'000);
  const NodeId n = a.add_action(1, "deliver-box", "Deliver");
  a.set_param(n, "box", Param::of_text("B1"));
  a.set_time_bounds(n, TimePoint::kEnd, {{}, 3'000'000'000'000});
  const std::string once = tst_to_string(a);
  const Tst b = tst_from_json(json::parse(once), "b#");
  EXPECT_TRUE(a == b);
  EXPECT_EQ(b.node(n).name, "Deliver");
  EXPECT_FALSE(b.contains(3));
  EXPECT_EQ(tst_to_string(b), once);
}

struct BadCase {
  const char* name;
  const char* json_text;
  const char* where;
  const char* what;  // substring of the detail
};

class TstJsonBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(TstJsonBad, LocatedError) {
  const BadCase& c = GetParam();
  try {
    (void)tst_from_json(json::parse(c.json_text), "bad.json#");
    FAIL() << "expected InputError for " << c.name;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), c.where) << c.name << ": " << e.what();
    EXPECT_NE(e.detail().find(c.what), std::string::npos) << c.name << ": " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllErrors, TstJsonBad,
    ::testing::Values(
        BadCase{"not_object", "[1]", "bad.json#", "expected a TST object"},
        BadCase{"no_nodes", "{}", "bad.json#", "missing key \"nodes\""},
        BadCase{"empty_nodes", R"({"nodes": []})", "bad.json#/nodes", "non-empty array"},
        BadCase{"unknown_top_key", R"({"nodes": [], "nodez": 1})", "bad.json#/nodez",
                "unknown key \"nodez\" (expected one of: format, nodes, constraints)"},
        BadCase{"bad_format", R"({"format": "x/2", "nodes": []})", "bad.json#/format",
                "unsupported format"},
        BadCase{"unknown_kind",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1"]},
                              {"id": 1, "kind": "parallel"}]})",
                "bad.json#/nodes/1/kind", "unknown node kind 'parallel'"},
        BadCase{"missing_kind", R"({"nodes": [{"id": 0}]})", "bad.json#/nodes/0",
                "missing key \"kind\""},
        BadCase{"missing_id", R"({"nodes": [{"kind": "action"}]})", "bad.json#/nodes/0",
                "missing key \"id\""},
        BadCase{"bad_id", R"({"nodes": [{"id": -3, "kind": "action"}]})", "bad.json#/nodes/0/id",
                "expected a node id in [0, "},
        BadCase{"duplicate_id",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1"]},
                              {"id": 0, "name": "N1", "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/1/id", "duplicate node id 0"},
        BadCase{"duplicate_name",
                R"({"nodes": [{"id": 0, "name": "A", "kind": "S", "children": ["A"]},
                              {"id": 1, "name": "A", "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/1/name", "duplicate node name 'A'"},
        BadCase{
            "invalid_name",
            R"({"nodes": [{"id": 0, "name": "my node", "kind": "action", "action": "fly-to"}]})",
            "bad.json#/nodes/0/name", "not valid"},
        BadCase{"unknown_node_key",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to", "colour": 1}]})",
                "bad.json#/nodes/0/colour", "unknown key \"colour\""},
        BadCase{"unknown_child",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1", "N7"]},
                              {"id": 1, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/0/children/1", "unknown node 'N7'"},
        BadCase{"two_parents",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1", "N2"]},
                              {"id": 1, "kind": "C", "children": ["N2"]},
                              {"id": 2, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/1/children/0", "already has parent 'N0'"},
        BadCase{"self_child", R"({"nodes": [{"id": 0, "kind": "S", "children": ["N0"]}]})",
                "bad.json#/nodes/0/children/0", "own child"},
        BadCase{"two_roots",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to"},
                              {"id": 1, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/1", "exactly one root"},
        BadCase{"children_cycle",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to"},
                              {"id": 1, "kind": "S", "children": ["N2"]},
                              {"id": 2, "kind": "S", "children": ["N1"]}]})",
                "bad.json#/nodes/1", "not reachable from the root"},
        BadCase{"action_with_children",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to", "children": ["N1"]},
                              {"id": 1, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/0/children", "is a leaf"},
        BadCase{"goal_with_children",
                R"({"nodes": [{"id": 0, "kind": "goal", "children": ["N1"]},
                              {"id": 1, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/0/children", "is a leaf"},
        BadCase{"composite_without_children", R"({"nodes": [{"id": 0, "kind": "C"}]})",
                "bad.json#/nodes/0/children", "at least one child"},
        BadCase{"action_without_type", R"({"nodes": [{"id": 0, "kind": "action"}]})",
                "bad.json#/nodes/0/action", "needs an action type"},
        BadCase{"unknown_action_type",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "teleport"}]})",
                "bad.json#/nodes/0/action", "unknown action type 'teleport'"},
        BadCase{"composite_with_action",
                R"({"nodes": [{"id": 0, "kind": "S", "action": "fly-to", "children": ["N1"]},
                              {"id": 1, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/0/action", "only action and goal nodes"},
        BadCase{"bad_time",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to", "ts": "soon"}]})",
                "bad.json#/nodes/0/ts", "bad time \"soon\""},
        BadCase{
            "bad_time_type",
            R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to", "te": {"max": true}}]})",
            "bad.json#/nodes/0/te/max", "expected a time"},
        BadCase{
            "negative_time",
            R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to", "ts": {"max": "-5s"}}]})",
            "bad.json#/nodes/0/ts", "expected >= 0"},
        BadCase{"bounds_reversed",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "te": {"min": "10min", "max": "5min"}}]})",
                "bad.json#/nodes/0/te", "min is greater than max"},
        BadCase{"negative_duration",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1"]},
                              {"id": 1, "kind": "action", "action": "fly-to",
                               "constraints": ["ts >= 0", "te - ts <= -30s"]}]})",
                "bad.json#/nodes/1/constraints/1", "negative duration"},
        BadCase{"negative_duration_windows",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "ts": {"min": "20min"}, "te": {"max": "10min"}}]})",
                "bad.json#/nodes/0/te", "negative duration"},
        BadCase{"node_constraint_other_node",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1"]},
                              {"id": 1, "kind": "action", "action": "fly-to",
                               "constraints": ["te <= N0.te"]}]})",
                "bad.json#/nodes/1/constraints/0", "own ts/te"},
        BadCase{"constraint_missing_node",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1"]},
                              {"id": 1, "kind": "action", "action": "fly-to"}],
                    "constraints": ["N1.te <= N5.ts"]})",
                "bad.json#/constraints/0", "unknown node 'N5'"},
        BadCase{"constraint_syntax",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to"}],
                    "constraints": ["N0.te < 5s"]})",
                "bad.json#/constraints/0", "missing relation"},
        BadCase{"constraint_not_string",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to"}],
                    "constraints": [{"before": "N0"}]})",
                "bad.json#/constraints/0", "expected a string"},
        BadCase{"precedence_cycle",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1", "N2"]},
                              {"id": 1, "kind": "action", "action": "fly-to"},
                              {"id": 2, "kind": "action", "action": "fly-to"}],
                    "constraints": ["N0.ts <= 1h", "N2.te <= N1.ts"]})",
                "bad.json#/constraints/1", "precedence cycle"},
        BadCase{"bad_param",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "params": {"to": true}}]})",
                "bad.json#/nodes/0/params/to", "expected null (open)"},
        // A member name with "/" and "~" is escaped in the pointer (RFC 6901).
        BadCase{"param_key_escaped",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "params": {"a/b~c": true}}]})",
                "bad.json#/nodes/0/params/a~1b~0c", "got a boolean"},
        BadCase{"bad_polygon",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "scan-area",
                               "params": {"area": [[0, 0], [1, 1]]}}]})",
                "bad.json#/nodes/0/params/area", "at least 3 vertices"},
        BadCase{"bad_vertex",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "scan-area",
                               "params": {"area": [[0, 0], [1, 1], [2]]}}]})",
                "bad.json#/nodes/0/params/area/2", "expected a vertex"},
        BadCase{"bad_range",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "params": {"speed": {"min": 9, "max": 3}}}]})",
                "bad.json#/nodes/0/params/speed", "min is greater than max"},
        BadCase{"time_in_params",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "params": {"ts": 3}}]})",
                "bad.json#/nodes/0/params/ts", "node fields"},
        BadCase{"bad_capabilities",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "capabilities": ["fly", 3]}]})",
                "bad.json#/nodes/0/capabilities/1", "expected a string"},
        BadCase{"coalition_covers_empty",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": []}}]})",
                "bad.json#/nodes/0/coalition/covers", "at least one capability"},
        BadCase{"coalition_covers_missing",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"size": {"min": 2}}}]})",
                "bad.json#/nodes/0/coalition", "missing key \"covers\""},
        BadCase{"coalition_covers_not_strings",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan", 7]}}]})",
                "bad.json#/nodes/0/coalition/covers/1", "expected a string, got a number"},
        BadCase{"coalition_covers_not_array",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": "scan"}}]})",
                "bad.json#/nodes/0/coalition/covers", "expected an array"},
        BadCase{"coalition_covers_duplicate",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan", "lift", "scan"]}}]})",
                "bad.json#/nodes/0/coalition/covers/2", "duplicate capability 'scan'"},
        BadCase{"coalition_covers_empty_name",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": [""]}}]})",
                "bad.json#/nodes/0/coalition/covers/0", "empty string"},
        BadCase{"coalition_min_zero",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan"], "size": {"min": 0}}}]})",
                "bad.json#/nodes/0/coalition/size/min", "expected a member count in [1, 1000]"},
        BadCase{"coalition_max_below_min",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan"], "size": {"min": 3, "max": 2}}}]})",
                "bad.json#/nodes/0/coalition/size/max", "max 2 is less than min 3"},
        BadCase{"coalition_size_fraction",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan"], "size": {"max": 1.5}}}]})",
                "bad.json#/nodes/0/coalition/size/max", "expected a member count"},
        BadCase{"coalition_unknown_key",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan"], "members": 2}}]})",
                "bad.json#/nodes/0/coalition/members", "unknown key \"members\""},
        BadCase{"coalition_size_unknown_key",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": {"covers": ["scan"], "size": {"least": 2}}}]})",
                "bad.json#/nodes/0/coalition/size/least", "unknown key \"least\""},
        BadCase{"coalition_not_object",
                R"({"nodes": [{"id": 0, "kind": "action", "action": "fly-to",
                               "coalition": ["scan"]}]})",
                "bad.json#/nodes/0/coalition", "expected a coalition object"},
        BadCase{"coalition_on_composite",
                R"({"nodes": [{"id": 0, "kind": "S", "children": ["N1"],
                               "coalition": {"covers": ["scan"]}},
                              {"id": 1, "kind": "action", "action": "fly-to"}]})",
                "bad.json#/nodes/0/coalition", "only for action nodes (this is a sequence"},
        BadCase{"coalition_on_goal",
                R"({"nodes": [{"id": 0, "kind": "goal", "action": "survey",
                               "coalition": {"covers": ["scan"]}}]})",
                "bad.json#/nodes/0/coalition", "only for action nodes (this is a goal"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(TstJson, CoalitionRoundTrip) {
  const Tst a = tst_from_json(json::parse(R"({"nodes": [
    {"id": 0, "kind": "C", "children": ["Lift", "Survey", "Plain"]},
    {"id": 1, "name": "Lift", "kind": "action", "action": "fly-to",
     "coalition": {"covers": ["heavy-lift", "camera"], "size": {"min": 2, "max": 3}}},
    {"id": 2, "name": "Survey", "kind": "action", "action": "scan-area",
     "coalition": {"covers": ["relay"]}},
    {"id": 3, "name": "Plain", "kind": "action", "action": "fly-to"}]})"),
                              "a#");
  const auto& lift = a.node(1).coalition;
  ASSERT_TRUE(lift.has_value());
  EXPECT_EQ(lift->covers, (std::vector<std::string>{"heavy-lift", "camera"}));
  EXPECT_EQ(lift->min_size, 2);
  EXPECT_EQ(lift->max_size, 3);
  ASSERT_TRUE(a.node(2).coalition.has_value());
  EXPECT_EQ(a.node(2).coalition->min_size, 1);
  EXPECT_EQ(a.node(2).coalition->max_size, 0);  // no maximum
  EXPECT_FALSE(a.node(3).coalition.has_value());
  // Covers keep their order; default sizes are not written.
  const json saved = tst_to_json(a);
  EXPECT_EQ(saved["nodes"][1]["coalition"],
            json::parse(R"({"covers": ["heavy-lift", "camera"], "size": {"min": 2, "max": 3}})"));
  EXPECT_EQ(saved["nodes"][2]["coalition"], json::parse(R"({"covers": ["relay"]})"));
  EXPECT_FALSE(saved["nodes"][3].contains("coalition"));
  const Tst b = tst_from_json(saved, "b#");
  EXPECT_TRUE(a == b);
  EXPECT_EQ(tst_to_string(b), tst_to_string(a));
  // Equality sees the coalition.
  Tst c = b;
  c.node(1).coalition->max_size = 0;
  EXPECT_FALSE(c == b);
  c.node(1).coalition.reset();
  EXPECT_FALSE(c == b);
  // A branch copy keeps it.
  Tst d = b;
  const NodeId copy = d.replace_branch(3, tst_from_json(json::parse(R"({"nodes": [
    {"id": 0, "name": "Pair", "kind": "action", "action": "fly-to",
     "coalition": {"covers": ["x", "y"], "size": {"max": 2}}}]})"),
                                                        "e#"));
  ASSERT_TRUE(d.node(copy).coalition.has_value());
  EXPECT_EQ(d.node(copy).coalition->covers, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(d.node(copy).coalition->max_size, 2);
}

TEST(TstJson, CoalitionModelRulesWithoutTheLoader) {
  // Tst::validate applies the same rules to a tree built in code.
  auto bad = [](auto edit, const std::string& where_part) {
    Tst t;
    const NodeId r = t.add_root(NodeKind::kSequence);
    const NodeId a = t.add_action(r, "fly-to");
    t.node(a).coalition = Coalition{{"scan", "lift"}, 1, 0};
    t.validate();  // the base is valid
    edit(t, r, a);
    try {
      t.validate();
      ADD_FAILURE() << "expected InputError at " << where_part;
    } catch (const InputError& e) {
      EXPECT_NE(e.where().find(where_part), std::string::npos) << e.what();
    }
  };
  bad([](Tst& t, NodeId, NodeId a) { t.node(a).coalition->covers.clear(); }, "coalition/covers");
  bad([](Tst& t, NodeId, NodeId a) { t.node(a).coalition->covers.push_back("scan"); },
      "coalition/covers[2]");
  bad([](Tst& t, NodeId, NodeId a) { t.node(a).coalition->min_size = 0; }, "coalition/size/min");
  bad([](Tst& t, NodeId, NodeId a) { t.node(a).coalition->max_size = -1; }, "coalition/size/max");
  bad(
      [](Tst& t, NodeId, NodeId a) {
        t.node(a).coalition->min_size = 3;
        t.node(a).coalition->max_size = 2;
      },
      "coalition/size/max");
  bad([](Tst& t, NodeId r, NodeId) { t.node(r).coalition = Coalition{{"scan"}}; },
      "node N0 coalition");
}

TEST(TstJson, EmbeddedPointerPrefix) {
  const json scenario = json::parse(R"({"tst": {"nodes": [{"id": 0, "kind": "dance"}]}})");
  try {
    (void)tst_from_json(scenario["tst"], "scenario.json#/tst");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "scenario.json#/tst/nodes/0/kind");
  }
}

TEST(TstJson, FileErrors) {
  try {
    (void)load_tst_file("/nonexistent/x.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/nonexistent/x.json");
    EXPECT_NE(e.detail().find("file not found"), std::string::npos);
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "tstsim_tst_json_bad.json").string();
  std::ofstream(path) << "{\"nodes\": [";
  try {
    (void)load_tst_file(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path + ":1:12");  // line:column of the end of the text
    EXPECT_NE(e.detail().find("invalid JSON"), std::string::npos);
  }
  std::filesystem::remove(path);
}

TEST(TstJson, Durations) {
  EXPECT_EQ(duration_from_json(json(90), "w"), 90'000'000'000);
  EXPECT_EQ(duration_from_json(json(0.25), "w"), 250'000'000);
  EXPECT_EQ(duration_from_json(json("30min"), "w"), 1'800'000'000'000);
  EXPECT_THROW((void)duration_from_json(json(1e9), "w"), InputError);
  EXPECT_THROW((void)duration_from_json(json(nullptr), "w"), InputError);
}

}  // namespace
}  // namespace tstsim::tst
