#include "scenarios/gantt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace tstsim::scenarios {
namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// A nice tick step (1, 2, 5 × 10^k seconds, at least a minute) for a span of `span_s`.
double tick_step(double span_s) {
  const double raw = std::max(span_s / 10.0, 60.0);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

const char* kPalette[] = {"#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2",
                          "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

}  // namespace

std::string gantt_svg(const GanttChart& chart) {
  const double left = 70, right = 30, top = 40, row_h = 34, bottom = 40, width = 1000;
  double span = std::max(chart.makespan_s, 1.0);
  if (chart.deadline_s) span = std::max(span, *chart.deadline_s);
  for (const auto& r : chart.rows) {
    span = std::max(span, r.completion_s);
    for (const auto& b : r.bars) span = std::max(span, b.end_s);
  }
  span *= 1.05;
  const double plot_w = width - left - right;
  const double height = top + row_h * static_cast<double>(chart.rows.size()) + bottom;
  auto x = [&](double t) { return left + plot_w * t / span; };

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\""
    << num(height) << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << num(left) << "\" y=\"20\" font-size=\"14\">" << esc(chart.title)
    << " — makespan " << num(chart.makespan_s / 60.0) << " min</text>\n";
  const double step = tick_step(span);
  for (double t = 0; t <= span; t += step) {
    o << "<line x1=\"" << num(x(t)) << "\" y1=\"" << num(top) << "\" x2=\"" << num(x(t))
      << "\" y2=\"" << num(height - bottom) << "\" stroke=\"#ddd\"/>\n";
    o << "<text x=\"" << num(x(t)) << "\" y=\"" << num(height - bottom + 14)
      << "\" text-anchor=\"middle\">" << num(t / 60.0) << " min</text>\n";
  }
  for (std::size_t i = 0; i < chart.rows.size(); ++i) {
    const auto& r = chart.rows[i];
    const double y = top + row_h * static_cast<double>(i);
    o << "<text x=\"" << num(left - 8) << "\" y=\"" << num(y + row_h / 2 + 4)
      << "\" text-anchor=\"end\">" << esc(r.platform) << "</text>\n";
    const char* colour = kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
    for (const auto& b : r.bars) {
      if (b.travel_from_s >= 0 && b.travel_from_s < b.start_s) {
        o << "<rect x=\"" << num(x(b.travel_from_s)) << "\" y=\"" << num(y + row_h * 0.35)
          << "\" width=\"" << num(x(b.start_s) - x(b.travel_from_s)) << "\" height=\""
          << num(row_h * 0.3) << "\" fill=\"" << colour << "\" opacity=\"0.3\"/>\n";
      }
      const double w = std::max(x(b.end_s) - x(b.start_s), 1.0);
      o << "<rect x=\"" << num(x(b.start_s)) << "\" y=\"" << num(y + 4) << "\" width=\"" << num(w)
        << "\" height=\"" << num(row_h - 8) << "\" fill=\"" << colour
        << "\" stroke=\"#333\" stroke-width=\"0.5\"><title>" << esc(b.label) << ": "
        << esc(b.detail) << " [" << num(b.start_s) << " s, " << num(b.end_s)
        << " s]</title></rect>\n";
      if (w > 18)
        o << "<text x=\"" << num(x(b.start_s) + w / 2) << "\" y=\"" << num(y + row_h / 2 + 4)
          << "\" text-anchor=\"middle\" fill=\"white\">" << esc(b.label) << "</text>\n";
    }
    if (r.completion_s >= 0)
      o << "<circle cx=\"" << num(x(r.completion_s)) << "\" cy=\"" << num(y + row_h / 2)
        << "\" r=\"3\" fill=\"#333\"><title>" << esc(r.platform) << " done (home) at "
        << num(r.completion_s) << " s</title></circle>\n";
  }
  if (chart.deadline_s) {
    const double dx = x(*chart.deadline_s);
    o << "<line x1=\"" << num(dx) << "\" y1=\"" << num(top - 6) << "\" x2=\"" << num(dx)
      << "\" y2=\"" << num(height - bottom) << "\" stroke=\"#d00\" stroke-width=\"2\" "
      << "stroke-dasharray=\"6,3\"/>\n";
    o << "<text x=\"" << num(dx + 4) << "\" y=\"" << num(top - 8) << "\" fill=\"#d00\">deadline "
      << num(*chart.deadline_s / 60.0) << " min</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace tstsim::scenarios
