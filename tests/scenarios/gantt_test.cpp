#include "scenarios/report/gantt.h"

#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

namespace tstsim::scenarios {
namespace {

GanttChart chart() {
  GanttChart g;
  g.title = "t <&>";
  g.makespan_s = 1800;
  g.deadline_s = 1700;
  g.rows.push_back(
      {"P1",
       {{"N3", "load-box", 10, 100, 0, {}, {}}, {"N4", "load-box", 150, 300, 100, {}, {}}},
       400});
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

// A coalition node: its bar on every member's row (rows 0 and 2 here), one dashed connector
// from the first member's row to the last, the members in the tooltips; a coalition with one
// row drawn (a member without the node in this chart) gets no connector.
TEST(Gantt, CoalitionBarsAreLinkedAcrossTheMembersRows) {
  GanttChart g = chart();
  g.rows.push_back({"P3", {}, -1});
  GanttBar joint{"N7", "scan-area", 400, 500, 300, "N7", {"P1", "P3"}};
  g.rows[0].bars.push_back(joint);
  g.rows[2].bars.push_back(joint);
  GanttBar lone{"N8", "fly-to", 600, 650, 500, "N8", {"P2", "P9"}};
  g.rows[1].bars.push_back(lone);
  const std::string svg = gantt_svg(g);
  const std::regex link(
      R"re(<line x1="([0-9.]+)" y1="([0-9.]+)" x2="([0-9.]+)" y2="([0-9.]+)" stroke="#333" stroke-width="1.5" stroke-dasharray="3,2"><title>([^<]*)</title></line>)re");
  std::vector<std::smatch> links;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), link); it != std::sregex_iterator();
       ++it)
    links.push_back(*it);
  ASSERT_EQ(links.size(), 1u) << svg;
  EXPECT_EQ(links[0][5].str(), "N7 (coalition: P1, P3)");
  EXPECT_EQ(links[0][1].str(), links[0][3].str());  // vertical
  // From the bottom of row 0 (top 40 + 34 - 4) to the top of row 2 (40 + 2 * 34 + 4).
  EXPECT_EQ(links[0][2].str(), "70.0");
  EXPECT_EQ(links[0][4].str(), "112.0");
  // The bars' tooltips name the members; the plain bars' do not.
  EXPECT_NE(svg.find("N7: scan-area [400.0 s, 500.0 s] (coalition: P1, P3)</title>"),
            std::string::npos);
  EXPECT_NE(svg.find("N3: load-box [10.0 s, 100.0 s]</title>"), std::string::npos);
  // A chart without coalitions draws no connector.
  EXPECT_EQ(gantt_svg(chart()).find("stroke-dasharray=\"3,2\""), std::string::npos);
}

TEST(Gantt, Deterministic) { EXPECT_EQ(gantt_svg(chart()), gantt_svg(chart())); }

TEST(Gantt, NoDeadlineNoLine) {
  auto g = chart();
  g.deadline_s.reset();
  EXPECT_EQ(gantt_svg(g).find("deadline"), std::string::npos);
}

// Every <text> of the SVG lies inside [0, width], its extent estimated at 0.58 em per character
// (a typical sans-serif average) from its x, text-anchor and font size.
void expect_labels_inside(const std::string& svg) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex(R"re(<svg[^>]* width="([0-9.]+)")re")));
  const double width = std::stod(m[1]);
  const std::regex text_re(R"re(<text([^>]*)>([^<]*)</text>)re");
  int n = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text_re);
       it != std::sregex_iterator(); ++it, ++n) {
    const std::string attrs = (*it)[1], content = (*it)[2];
    std::smatch a;
    ASSERT_TRUE(std::regex_search(attrs, a, std::regex(R"re( x="(-?[0-9.]+)")re"))) << attrs;
    const double x = std::stod(a[1]);
    double size = 11;
    if (std::regex_search(attrs, a, std::regex(R"re(font-size="([0-9.]+)")re")))
      size = std::stod(a[1]);
    std::string anchor = "start";
    if (std::regex_search(attrs, a, std::regex(R"re(text-anchor="([a-z]+)")re"))) anchor = a[1];
    // Characters as shown: entities count once, UTF-8 continuation bytes not at all.
    const std::string shown = std::regex_replace(content, std::regex("&[a-z]+;"), "&");
    std::size_t chars = 0;
    for (unsigned char c : shown) chars += (c & 0xC0) != 0x80;
    const double w = 0.58 * size * static_cast<double>(chars);
    const double lo = anchor == "start" ? x : anchor == "end" ? x - w : x - w / 2;
    EXPECT_GE(lo, 0.0) << content;
    EXPECT_LE(lo + w, width) << content << " at x=" << x << " (" << anchor << ")";
  }
  EXPECT_GT(n, 5);
}

TEST(Gantt, EveryLabelInsideThePicture) {
  GanttChart g = chart();
  expect_labels_inside(gantt_svg(g));
  // The deadline at the chart's right end (it sets the span): its label flips to the left.
  g.deadline_s = 1800;
  const std::string svg = gantt_svg(g);
  EXPECT_NE(svg.find("text-anchor=\"end\" fill=\"#d00\">deadline 30.0 min"), std::string::npos);
  expect_labels_inside(svg);
  // A deadline past the schedule, and platform names longer than the default margin.
  g.deadline_s = 4000;
  g.rows[0].platform = "borrowed-helicopter-P3-of-OP2";
  g.title = std::string(60, 'T');
  expect_labels_inside(gantt_svg(g));
}

}  // namespace
}  // namespace tstsim::scenarios
