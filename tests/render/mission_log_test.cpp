#include "render/mission_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "render/synthetic_log.h"

namespace tstsim::render {
namespace {

const char* kHeader =
    R"({"t_ns":0,"type":"header","format":"tstsim-mission/1","scenario":"t","seed":7,)"
    R"("terrain":{"heightmap":"hm.png","metres_per_pixel":2,"height_scale":0.5,"origin":[10,20]},)"
    R"("places":[{"name":"depot","kind":"depot","pos":[1,2,3]},{"name":"S1","kind":"survivor","pos":[50,60,0]}],)"
    R"("areas":[{"name":"A1","polygon":[[0,0],[10,0],[10,10]]}],)"
    R"("platforms":[{"name":"P1","operator":"OP1","capabilities":["fly-to"],"color":[1,0,0]},{"name":"P2"}],)"
    R"("boxes":[{"name":"B1"},{"name":"B2"}],"carriers":[{"name":"C1","slots":4}],"pose_rate_hz":10})";

Timeline parse(const std::string& body) {
  std::istringstream in(std::string(kHeader) + "\n" + body);
  return parse_mission_log(in, "m.jsonl", "/logs");
}

// The InputError message of parsing `body` after the header ("" when it parses).
std::string error_of(const std::string& body) {
  try {
    (void)parse(body);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MissionLog, ReadsTheHeader) {
  const Timeline tl = parse("");
  const LogHeader& h = tl.header();
  EXPECT_EQ(h.format, "tstsim-mission/1");
  EXPECT_EQ(h.seed, 7u);
  EXPECT_EQ(h.terrain.heightmap, "/logs/hm.png");
  EXPECT_DOUBLE_EQ(h.terrain.metres_per_pixel, 2.0);
  EXPECT_DOUBLE_EQ(h.terrain.height_scale, 0.5);
  EXPECT_DOUBLE_EQ(h.terrain.origin.y(), 20.0);
  ASSERT_EQ(h.places.size(), 2u);
  EXPECT_EQ(h.places[1].kind, "survivor");
  EXPECT_DOUBLE_EQ(h.places[0].pos.z(), 3.0);
  ASSERT_EQ(h.areas.size(), 1u);
  EXPECT_EQ(h.areas[0].polygon.size(), 3u);
  ASSERT_EQ(h.platforms.size(), 2u);
  EXPECT_FLOAT_EQ(h.platforms[0].color.x(), 1.f);
  EXPECT_EQ(h.platforms[0].capabilities.at(0), "fly-to");
  EXPECT_GT(h.platforms[1].color.norm(), 0.f);  // palette colour when none is given
  EXPECT_EQ(h.boxes.size(), 2u);
  EXPECT_EQ(h.carriers.at(0).slots, 4);
}

TEST(MissionLog, InterpolatesPositionsLinearlyAndAttitudesBySlerp) {
  // 90 degrees of yaw between the two samples: halfway is 45 degrees (slerp), not the
  // normalized average of components (which happens to agree here) nor a lerp of angles past
  // the short arc; check a quarter point too, where nlerp and slerp differ.
  const double s = std::sqrt(0.5);
  const Timeline tl = parse(
      R"({"t_ns":1000000000,"type":"pose","platform":"P1","pos":[0,0,10],"quat":[1,0,0,0],"vel":[2,0,0],"rotor":0.1,"node":"N1"})"
      "\n"
      R"({"t_ns":3000000000,"type":"pose","platform":"P1","pos":[20,-10,30],"quat":[)" +
      std::to_string(s) + R"(,0,0,)" + std::to_string(s) +
      R"(],"vel":[4,0,0],"rotor":6.2,"node":"N2"})");
  const auto mid = tl.platform_pose("P1", 2'000'000'000);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->pos.x(), 10.0, 1e-9);
  EXPECT_NEAR(mid->pos.y(), -5.0, 1e-9);
  EXPECT_NEAR(mid->pos.z(), 20.0, 1e-9);
  EXPECT_NEAR(mid->vel.x(), 3.0, 1e-9);
  EXPECT_EQ(mid->node, "N1");
  const auto quarter = tl.platform_pose("P1", 1'500'000'000);
  ASSERT_TRUE(quarter);
  const Eigen::Vector3d fwd = quarter->quat * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(fwd.y(), fwd.x()), M_PI / 8, 1e-6);  // 22.5 degrees exactly
  // Rotor angle goes the short way across 2*pi: 0.1 -> 6.2 is -0.183 rad, not +6.1.
  EXPECT_NEAR(mid->rotor, 0.1 + 0.5 * (6.2 - 0.1 - 2 * M_PI), 1e-9);
  // Held before the first and after the last sample; nothing for unknown platforms.
  EXPECT_NEAR(tl.platform_pose("P1", 0)->pos.z(), 10.0, 1e-12);
  EXPECT_NEAR(tl.platform_pose("P1", 9'000'000'000)->pos.x(), 20.0, 1e-12);
  EXPECT_FALSE(tl.platform_pose("P2", 0));
  EXPECT_EQ(tl.start_ns(), 0);
  EXPECT_EQ(tl.end_ns(), 3'000'000'000);
}

TEST(MissionLog, SlerpTakesTheShortArcWhenQuaternionSignsDiffer) {
  // q and -q are the same attitude: interpolating between them must not spin around.
  const Timeline tl =
      parse(R"({"t_ns":0,"type":"pose","platform":"P1","pos":[0,0,0],"quat":[1,0,0,0]})"
            "\n"
            R"({"t_ns":10,"type":"pose","platform":"P1","pos":[0,0,0],"quat":[-1,0,0,0]})");
  const auto p = tl.platform_pose("P1", 5);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->quat.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-9);
}

TEST(MissionLog, TracksCustodyNodesEventsAndCarrier) {
  const Timeline tl = parse(
      R"({"t_ns":0,"type":"custody","box":"B1","kind":"place","where":"depot","pos":null})"
      "\n"
      R"({"t_ns":0,"type":"schedule","nodes":[{"node":"N3","name":"deliver","platform":"P1","action":"deliver-box","ts_ns":0,"te_ns":9}]})"
      "\n"
      R"({"t_ns":5,"type":"node_start","node":"N3","platform":"P1"})"
      "\n"
      R"({"t_ns":6,"type":"carrier_pose","carrier":"C1","pos":[0,0,0],"attached_to":null})"
      "\n"
      R"({"t_ns":7,"type":"custody","box":"B1","kind":"platform","where":"P1"})"
      "\n"
      R"({"t_ns":8,"type":"event","kind":"failure","text":"P2 crashed"})"
      "\n"
      R"({"t_ns":9,"type":"custody","box":"B1","kind":"place","where":"S1","pos":[50,60,0]})"
      "\n"
      R"({"t_ns":9,"type":"node_end","node":"N3","platform":"P1","status":"succeeded"})"
      "\n"
      R"({"t_ns":16,"type":"carrier_pose","carrier":"C1","pos":[10,0,20],"attached_to":"P1"})"
      "\n"
      R"({"t_ns":17,"type":"some-future-type","whatever":[1,2]})");
  EXPECT_EQ(tl.box_custody("B1", 6)->where, "depot");
  EXPECT_EQ(tl.box_custody("B1", 7)->kind, "platform");
  EXPECT_EQ(tl.boxes_delivered(8), 0);
  EXPECT_EQ(tl.boxes_delivered(9), 1);
  EXPECT_FALSE(tl.box_custody("B2", 100));
  EXPECT_EQ(tl.current_node("P1", 4), "");
  EXPECT_EQ(tl.current_node("P1", 5), "N3");
  EXPECT_EQ(tl.current_node("P1", 9), "");
  EXPECT_EQ(tl.node_label("N3"), "deliver deliver-box");
  EXPECT_EQ(tl.events_between(0, 7).size(), 0u);
  ASSERT_EQ(tl.events_between(7, 8).size(), 1u);
  EXPECT_EQ(tl.events_between(7, 8)[0].kind, "failure");
  const auto c = tl.carrier_pose("C1", 11);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->pos.x(), 5.0, 1e-9);
  EXPECT_EQ(c->attached_to, "");
  EXPECT_EQ(tl.carrier_pose("C1", 16)->attached_to, "P1");
  EXPECT_EQ(tl.end_ns(), 17);
}

// A coalition node's lines name its members: the node is every member's current node (the HUD
// shows it on each), not only the leader's; a member that is not a string is located bad input.
TEST(MissionLog, ACoalitionNodeIsTheCurrentNodeOfEveryMember) {
  const Timeline tl = parse(
      R"({"t_ns":5,"type":"node_start","node":"N1","platform":"P1","members":["P1","P2"]})"
      "\n"
      R"({"t_ns":9,"type":"node_end","node":"N1","platform":"P1","members":["P1","P2"],"status":"succeeded"})");
  ASSERT_EQ(tl.node_transitions().size(), 2u);
  EXPECT_EQ(tl.node_transitions()[0].members, (std::vector<std::string>{"P1", "P2"}));
  for (const char* p : {"P1", "P2"}) {
    EXPECT_EQ(tl.current_node(p, 4), "") << p;
    EXPECT_EQ(tl.current_node(p, 5), "N1") << p;
    EXPECT_EQ(tl.current_node(p, 9), "") << p;
  }
  EXPECT_EQ(tl.current_node("P3", 5), "");
  EXPECT_THROW(
      (void)parse(R"({"t_ns":5,"type":"node_start","node":"N1","platform":"P1","members":[7]})"),
      InputError);
}

TEST(MissionLog, MalformedLinesNameTheirLineNumber) {
  // Line 1 is the header; the body starts at line 2.
  EXPECT_NE(error_of("{not json").find("m.jsonl:2:"), std::string::npos);
  EXPECT_NE(error_of("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("\n\n"
                     R"({"type":"pose"})")
                .find("m.jsonl:4: missing key \"t_ns\""),
            std::string::npos);
  const std::string bad_pos = error_of(R"({"t_ns":1,"type":"pose","platform":"P1","pos":[1,2]})");
  EXPECT_NE(bad_pos.find("m.jsonl:2#/pos: expected an array of 3 numbers, got an array of 2"),
            std::string::npos)
      << bad_pos;
  // A value inside the line is located by its JSON pointer in the line.
  EXPECT_NE(error_of(R"({"t_ns":1,"type":"pose","platform":"P1","pos":[1,2,"x"]})")
                .find("m.jsonl:2#/pos/2: expected a number, got a string"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t_ns":1.5,"type":"event","text":"x"})").find("m.jsonl:2#/t_ns: "),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t_ns":1,"type":"schedule","nodes":[{"node":"A"},{"node":true}]})")
                .find("m.jsonl:2#/nodes/1/node: expected a string, got a boolean"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t_ns":5,"type":"event","text":"a"})"
                     "\n"
                     R"({"t_ns":4,"type":"event","text":"b"})")
                .find("m.jsonl:3: t_ns 4 goes back in time"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"t_ns":1,"type":"custody","box":"B1","kind":"teleported"})").find("m.jsonl:2"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"t_ns":1,"type":"pose","platform":"P1","pos":[0,0,0],"quat":[0,0,0,0]})")
                .find("non-zero quaternion"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"t_ns":1,"type":"event","text":"fine","extra":{"a":1}})"), "");
}

TEST(MissionLog, FirstLineMustBeTheHeaderAndFilesMustExist) {
  std::istringstream in(R"({"t_ns":0,"type":"pose","platform":"P1","pos":[0,0,0]})");
  try {
    (void)parse_mission_log(in, "x.jsonl", "");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.jsonl:1: expected the 'header' line first"),
              std::string::npos);
  }
  std::istringstream empty("\n\n");
  EXPECT_THROW((void)parse_mission_log(empty, "e.jsonl", ""), InputError);
  EXPECT_THROW((void)read_mission_log("/nonexistent/mission.jsonl"), InputError);
}

TEST(MissionLog, SyntheticLogReadsBackWithEveryTrack) {
  const auto dir = std::filesystem::path(TSTSIM_BINARY_DIR) / "render-test-out" / "synthetic";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "mission.jsonl").string();
  write_synthetic_log(path);
  const Timeline tl = read_mission_log(path);
  EXPECT_EQ(tl.header().platforms.size(), 3u);
  EXPECT_EQ(tl.header().boxes.size(), 5u);
  EXPECT_EQ(tl.end_ns(), 640'000'000'000);
  // 10 Hz for 640 s, inclusive of both ends.
  EXPECT_EQ(tl.poses().at("P1").size(), 6401u);
  EXPECT_EQ(tl.carrier_poses().at("C1").size(), 6401u);
  EXPECT_EQ(tl.boxes_delivered(0), 0);
  EXPECT_EQ(tl.boxes_delivered(tl.end_ns()), 5);
  EXPECT_EQ(tl.carrier_pose("C1", 150'000'000'000)->attached_to, "P1");
  EXPECT_TRUE(std::filesystem::exists(tl.header().terrain.heightmap));
  // Flying platforms stay above the terrain they were planned over.
  EXPECT_GT(tl.platform_pose("P1", 150'000'000'000)->pos.z(),
            tl.platform_pose("P1", 0)->pos.z() - 200.0);
  // Deterministic: writing it again gives the same bytes.
  const std::string again = (dir / "again.jsonl").string();
  write_synthetic_log(again);
  std::ifstream a(path), b(again);
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  // The heightmap names differ (they follow the log's stem); compare everything after line 1.
  EXPECT_EQ(sa.str().substr(sa.str().find('\n')), sb.str().substr(sb.str().find('\n')));
}

}  // namespace
}  // namespace tstsim::render
