#include "tst/execution_record.h"

#include <gtest/gtest.h>

namespace tstsim::tst {
namespace {

TEST(ExecutionRecord, TracksAllocationStatusAndHistory) {
  Tst t;
  const NodeId r = t.add_root(NodeKind::kSequence);
  const NodeId a = t.add_action(r, "fly-to");
  ExecutionRecord rec(t);
  EXPECT_EQ(rec.entries().size(), 2u);
  EXPECT_EQ(rec.find(a)->status, NodeStatus::kPending);
  rec.allocate(a, "P1", 5);
  rec.set_planned(a, 100, 200);
  rec.instantiate(a, "speed", Param::of_number(6.5));
  rec.set_status(a, NodeStatus::kRunning, 110);
  rec.note_error(a, 150, "engine fault");
  rec.set_status(a, NodeStatus::kFailed, 150, "crashed");
  rec.note_repair(a, 160, "replaced by N5");
  const NodeExecution& e = *rec.find(a);
  EXPECT_EQ(e.platform, "P1");
  EXPECT_EQ(e.actual_ts_ns, 110);
  EXPECT_EQ(e.actual_te_ns, 150);
  EXPECT_EQ(e.status, NodeStatus::kRepaired);
  EXPECT_EQ(e.history.size(), 5u);
  // The specification is untouched.
  EXPECT_TRUE(t.node(a).params.empty());
  const nlohmann::json j = rec.to_json(t);
  EXPECT_EQ(j["nodes"][1]["name"], "N1");
  EXPECT_EQ(j["nodes"][1]["platform"], "P1");
  EXPECT_EQ(j["nodes"][1]["status"], "repaired");
  EXPECT_EQ(j["nodes"][1]["instantiated"]["speed"], 6.5);
  EXPECT_EQ(j["nodes"][1]["history"][2]["kind"], "error");
  EXPECT_EQ(j["nodes"][0]["platform"], nullptr);
  // Nodes added by a repair get entries on first use.
  rec.allocate(7, "P3", 170);
  EXPECT_EQ(rec.find(7)->platform, "P3");
  rec.deallocate(7, 180);
  EXPECT_TRUE(rec.find(7)->platform.empty());
}

TEST(ExecutionRecord, StatusNames) {
  for (NodeStatus s : {NodeStatus::kPending, NodeStatus::kRunning, NodeStatus::kSucceeded,
                       NodeStatus::kFailed, NodeStatus::kAborted, NodeStatus::kRepaired}) {
    EXPECT_EQ(node_status_from_string(to_string(s)), s);
  }
  EXPECT_FALSE(node_status_from_string("exploded"));
}

}  // namespace
}  // namespace tstsim::tst
