#include "scenarios/report/gantt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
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

// Conservative width of `text` at `font_px` in a sans-serif font: 0.62 em per character (wider
// than the average glyph), so labels placed with it stay inside the picture.
double text_width(const std::string& text, double font_px) {
  std::size_t chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) != 0x80;  // UTF-8: count code points
  return 0.62 * font_px * static_cast<double>(chars);
}

const char* kPalette[] = {"#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2",
                          "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

// The tooltip suffix of a coalition bar: " (coalition: P1, P2)".
std::string coalition_text(const GanttBar& b) {
  std::string t = " (coalition:";
  for (std::size_t i = 0; i < b.members.size(); ++i) t += (i ? ", " : " ") + b.members[i];
  return t + ")";
}

}  // namespace

std::string gantt_svg(const GanttChart& chart) {
  constexpr double kFont = 11, kMargin = 4;
  const double right = 30, top = 40, row_h = 34, bottom = 40, width = 1000;
  // Room on the left for the longest platform name (right-aligned 8 px before the plot).
  double left = 70;
  for (const auto& r : chart.rows)
    left = std::max(left, text_width(r.platform, kFont) + 8 + kMargin);
  // An x for a label of `w` pixels anchored at `anchor` ("start", "middle", "end") near `x`,
  // moved so the whole label lies within [kMargin, width - kMargin].
  auto inside = [&](double x, double w, const char* anchor) {
    const double lo = std::string(anchor) == "start" ? x
                      : std::string(anchor) == "end" ? x - w
                                                     : x - w / 2;
    const double shift = std::max(kMargin - lo, 0.0) - std::max(lo + w - (width - kMargin), 0.0);
    return x + shift;
  };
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
  const std::string title = chart.title + " — makespan " + num(chart.makespan_s / 60.0) + " min";
  o << "<text x=\"" << num(inside(left, text_width(title, 14), "start"))
    << "\" y=\"20\" font-size=\"14\">" << esc(title) << "</text>\n";
  const double step = tick_step(span);
  for (double t = 0; t <= span; t += step) {
    o << "<line x1=\"" << num(x(t)) << "\" y1=\"" << num(top) << "\" x2=\"" << num(x(t))
      << "\" y2=\"" << num(height - bottom) << "\" stroke=\"#ddd\"/>\n";
    const std::string tick = num(t / 60.0) + " min";
    o << "<text x=\"" << num(inside(x(t), text_width(tick, kFont), "middle")) << "\" y=\""
      << num(height - bottom + 14) << "\" text-anchor=\"middle\">" << tick << "</text>\n";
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
        << esc(b.detail) << " [" << num(b.start_s) << " s, " << num(b.end_s) << " s]"
        << (b.coalition.empty() ? std::string() : esc(coalition_text(b))) << "</title></rect>\n";
      if (w > 18)
        o << "<text x=\"" << num(x(b.start_s) + w / 2) << "\" y=\"" << num(y + row_h / 2 + 4)
          << "\" text-anchor=\"middle\" fill=\"white\">" << esc(b.label) << "</text>\n";
    }
    if (r.completion_s >= 0)
      o << "<circle cx=\"" << num(x(r.completion_s)) << "\" cy=\"" << num(y + row_h / 2)
        << "\" r=\"3\" fill=\"#333\"><title>" << esc(r.platform) << " done (home) at "
        << num(r.completion_s) << " s</title></circle>\n";
  }
  // Coalition links: one dashed connector per coalition node from its first member's row to its
  // last, at the bars' start, drawn over the rows.
  std::map<std::string, std::pair<std::size_t, std::size_t>> rows_of;  // key -> first, last row
  std::map<std::string, const GanttBar*> bar_of;
  for (std::size_t i = 0; i < chart.rows.size(); ++i)
    for (const auto& b : chart.rows[i].bars) {
      if (b.coalition.empty()) continue;
      auto [it, fresh] = rows_of.try_emplace(b.coalition, i, i);
      if (fresh) bar_of[b.coalition] = &b;
      it->second.second = i;
    }
  for (const auto& [key, span_rows] : rows_of) {
    if (span_rows.first == span_rows.second) continue;
    const GanttBar& b = *bar_of[key];
    const double lx = x(b.start_s) + 1.5;
    const double y1 = top + row_h * static_cast<double>(span_rows.first) + row_h - 4;
    const double y2 = top + row_h * static_cast<double>(span_rows.second) + 4;
    o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(y1) << "\" x2=\"" << num(lx) << "\" y2=\""
      << num(y2) << "\" stroke=\"#333\" stroke-width=\"1.5\" stroke-dasharray=\"3,2\">"
      << "<title>" << esc(b.label + coalition_text(b)) << "</title></line>\n";
  }
  if (chart.deadline_s) {
    const double dx = x(*chart.deadline_s);
    o << "<line x1=\"" << num(dx) << "\" y1=\"" << num(top - 6) << "\" x2=\"" << num(dx)
      << "\" y2=\"" << num(height - bottom) << "\" stroke=\"#d00\" stroke-width=\"2\" "
      << "stroke-dasharray=\"6,3\"/>\n";
    // Right of the line, or left of it when it would run past the right edge.
    const std::string label = "deadline " + num(*chart.deadline_s / 60.0) + " min";
    const double w = text_width(label, kFont);
    const bool fits_right = dx + 4 + w <= width - kMargin;
    const char* anchor = fits_right ? "start" : "end";
    const double lx = inside(fits_right ? dx + 4 : dx - 4, w, anchor);
    o << "<text x=\"" << num(lx) << "\" y=\"" << num(top - 8) << "\" text-anchor=\"" << anchor
      << "\" fill=\"#d00\">" << label << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace tstsim::scenarios
