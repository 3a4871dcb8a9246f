// mission_text: what `tstsim run` prints and `tstsim replay` reprints, from the mission log's
// lines alone (any lines: replay reads files it did not write).
#include <cstdio>
#include <sstream>

#include "scenarios/report/mission_text.h"

namespace tstsim::scenarios {
namespace {

std::string fixed1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string pad(std::string s, std::size_t w) {
  if (s.size() < w) s.resize(w, ' ');
  return s;
}

std::string num_or_dash(const nlohmann::json& v) {
  return v.is_number() ? fixed1(v.get<double>()) : std::string("-");
}

}  // namespace

namespace {

// Field access that tolerates any log line (`tstsim replay` reads files it did not write): a
// missing or mistyped field reads as empty, never as an exception or a const operator[] on a
// missing key.
const nlohmann::json& member(const nlohmann::json& o, const char* key) {
  static const nlohmann::json kNull;
  if (!o.is_object()) return kNull;
  const auto it = o.find(key);
  return it == o.end() ? kNull : *it;
}
const nlohmann::json& items(const nlohmann::json& o, const char* key) {
  static const nlohmann::json kEmpty = nlohmann::json::array();
  const auto& v = member(o, key);
  return v.is_array() ? v : kEmpty;
}
std::string text(const nlohmann::json& o, const char* key) {
  const auto& v = member(o, key);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());  // seeds, counts
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());    // node ids
  return {};
}
double number(const nlohmann::json& o, const char* key) {
  const auto& v = member(o, key);
  return v.is_number() ? v.get<double>() : 0.0;
}
// Who did a node: its platform, or a coalition node's members joined by '+' ("P1+P2").
std::string doer(const nlohmann::json& o) {
  std::string who;
  for (const auto& m : items(o, "members"))
    if (m.is_string()) who += (who.empty() ? "" : "+") + m.get<std::string>();
  return who.empty() ? text(o, "platform") : who;
}
// Seconds between two integer ns stamps, without int64 overflow.
double since(const nlohmann::json& v, std::int64_t t0) {
  return v.is_number_integer()
             ? (static_cast<double>(v.get<std::int64_t>()) - static_cast<double>(t0)) * 1e-9
             : 0.0;
}

}  // namespace

std::string mission_text(const std::vector<nlohmann::json>& lines) {
  std::ostringstream o;
  if (lines.empty()) return {};
  const auto& h = lines.front();
  o << "mission " << text(h, "scenario") << " (seed " << text(h, "seed") << ")\n";
  std::int64_t t0 = 0;
  for (const auto& l : lines)
    if (text(l, "type") == "schedule" && member(l, "t_ns").is_number_integer()) {
      t0 = member(l, "t_ns").get<std::int64_t>();
      break;
    }
  for (const auto& l : lines)
    if (text(l, "type") == "allocation_summary") o << text(l, "text");
  o << "\ntimeline (mission time since the execution start):\n";
  auto stamp = [&](const nlohmann::json& l) {
    char b[48];
    std::snprintf(b, sizeof b, "[%8.1fs] ", since(member(l, "t_ns"), t0));
    return std::string(b);
  };
  const nlohmann::json* summary = nullptr;
  for (const auto& l : lines) {
    const std::string type = text(l, "type");
    if (type == "node_start") {
      o << stamp(l) << doer(l) << " starts " << text(l, "node") << " " << text(l, "action");
      if (member(l, "planned_ts_ns").is_number_integer())
        o << " (planned " << fixed1(since(member(l, "planned_ts_ns"), t0)) << "s)";
      o << "\n";
    } else if (type == "node_end") {
      o << stamp(l) << doer(l) << " " << text(l, "status") << " " << text(l, "node");
      if (member(l, "planned_te_ns").is_number_integer())
        o << " (planned end " << fixed1(since(member(l, "planned_te_ns"), t0)) << "s)";
      if (member(l, "text").is_string()) o << ": " << text(l, "text");
      o << "\n";
    } else if (type == "custody") {
      if (text(l, "reason") == "add") continue;
      o << stamp(l) << text(l, "box") << " -> " << text(l, "kind") << " " << text(l, "where")
        << "\n";
    } else if (type == "fault") {
      o << stamp(l) << "FAULT " << text(l, "kind") << " " << text(l, "target") << ": "
        << text(l, "text") << "\n";
    } else if (type == "repair") {
      o << stamp(l) << "REPAIR after " << text(l, "failed_node") << " (" << text(l, "status")
        << "): " << text(l, "text") << "\n";
      for (const auto& x : items(l, "reallocated"))
        o << "             " << text(x, "node") << " -> " << text(x, "platform") << "\n";
      for (const auto& x : items(l, "impossible"))
        o << "             " << text(x, "node") << " cannot be done: " << text(x, "reason") << "\n";
    } else if (type == "event" && text(l, "kind") == "failure" &&
               text(l, "text").rfind("fault:", 0) != 0) {
      o << stamp(l) << "ERROR " << text(l, "text") << "\n";
    } else if (type == "summary") {
      summary = &l;
    }
  }
  if (summary == nullptr) return o.str();
  const auto& s = *summary;
  o << "\nexecution: " << text(s, "status") << "\n";
  if (const auto& st = member(s, "stopped"); st.is_object()) {
    o << "  " << text(st, "reason") << ":";
    for (const auto& n : items(st, "undone"))
      if (n.is_string()) o << " " << n.get<std::string>();
    o << "\n";
  }
  if (!member(s, "nodes").is_array()) {
    o << text(s, "text") << "\n";
    return o.str();
  }
  o << "  makespan " << num_or_dash(member(s, "makespan_s")) << " s (planned "
    << num_or_dash(member(s, "planned_makespan_s")) << " s)";
  if (member(s, "deadline_s").is_number()) {
    const auto& m = member(s, "met_deadline");
    const bool met = m.is_boolean() && m.get<bool>();
    o << ", deadline " << num_or_dash(member(s, "deadline_s")) << " s " << (met ? "met" : "missed");
    if (!met && member(s, "deadline_reason").is_string())
      o << " (" << text(s, "deadline_reason") << ")";
  }
  o << "\n";
  const auto& boxes = member(s, "boxes");
  o << "  boxes delivered " << items(boxes, "delivered").size() << ": ";
  for (const auto& b : items(boxes, "delivered"))
    if (b.is_string()) o << b.get<std::string>() << " ";
  o << "\n  boxes lost " << items(boxes, "lost").size() << ": ";
  for (const auto& b : items(boxes, "lost"))
    if (b.is_string()) o << b.get<std::string>() << " ";
  o << "\n\n  " << pad("node", 6) << pad("action", 16) << pad("platform", 9) << pad("planned", 18)
    << pad("actual", 18) << "status\n";
  for (const auto& n : items(s, "nodes")) {
    o << "  " << pad(text(n, "node"), 6) << pad(text(n, "action"), 16) << pad(doer(n), 9)
      << pad(num_or_dash(member(n, "planned_start_s")) + "-" +
                 num_or_dash(member(n, "planned_end_s")),
             18)
      << pad(num_or_dash(member(n, "actual_start_s")) + "-" +
                 num_or_dash(member(n, "actual_end_s")),
             18)
      << text(n, "status");
    if (member(n, "reason").is_string()) o << " (" << text(n, "reason") << ")";
    o << "\n";
  }
  o << "\n  cost model, flown vs predicted (%):\n";
  for (const auto& e : items(s, "cost_model_error")) {
    char b[160];
    std::snprintf(b, sizeof b, "    %-22s n=%-3.0f mean %+6.1f  max |%5.1f|\n",
                  text(e, "type").substr(0, 60).c_str(), number(e, "count"),
                  number(e, "mean_error_pct"), number(e, "max_abs_error_pct"));
    o << b;
  }
  o << "  faults " << items(s, "faults").size() << ", repairs " << items(s, "repairs").size()
    << ", execution errors " << items(s, "execution_errors").size() << "\n";
  const auto& custody = member(s, "custody");
  const std::string violation = text(custody, "violation");
  o << "  custody checks " << text(custody, "checks")
    << ", violation: " << (violation.empty() ? std::string("none") : violation) << "\n";
  const auto& physics = member(s, "physics");
  o << "  physics " << text(physics, "steps") << " steps, " << fixed1(number(physics, "sim_time_s"))
    << " s simulated\n";
  return o.str();
}

}  // namespace tstsim::scenarios
