#include "scenarios/gantt.h"

#include <gtest/gtest.h>

namespace tstsim::scenarios {
namespace {

GanttChart chart() {
  GanttChart g;
  g.title = "t <&>";
  g.makespan_s = 1800;
  g.deadline_s = 1700;
  g.rows.push_back(
      {"P1", {{"N3", "load-box", 10, 100, 0}, {"N4", "load-box", 150, 300, 100}}, 400});
  g.rows.push_back({"P2", {}, -1});
  return g;
}

TEST(Gantt, OneBarPerNodeAndTheDeadline) {
  const std::string svg = gantt_svg(chart());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find(">N3<"), std::string::npos);
  EXPECT_NE(svg.find(">N4<"), std::string::npos);
  EXPECT_NE(svg.find(">P2<"), std::string::npos);
  EXPECT_NE(svg.find("deadline 28.3 min"), std::string::npos);
  EXPECT_NE(svg.find("t &lt;&amp;&gt;"), std::string::npos);  // escaped title
  EXPECT_EQ(svg.find("t <&>"), std::string::npos);
}

TEST(Gantt, Deterministic) { EXPECT_EQ(gantt_svg(chart()), gantt_svg(chart())); }

TEST(Gantt, NoDeadlineNoLine) {
  auto g = chart();
  g.deadline_s.reset();
  EXPECT_EQ(gantt_svg(g).find("deadline"), std::string::npos);
}

}  // namespace
}  // namespace tstsim::scenarios
