#include "scenarios/runner.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/error.h"
#include "delegation/guarantee.h"
#include "scenarios/optimality.h"

namespace tstsim::scenarios {
using nlohmann::json;

std::vector<delegation::TeamMember> make_team(const Scenario& s) {
  std::vector<delegation::TeamMember> team;
  for (const auto& f : s.fleet) {
    delegation::TeamMember m;
    m.model = f.model;
    const auto pos = s.cost_model->place_position(f.model.start_place);
    m.start = vehicles::landed_at(f.model.start_place, pos.value_or(vehicles::Vec3{}));
    for (const auto& op : s.operators)
      for (const auto& p : op.platforms)
        if (p == f.model.name) m.operator_name = op.name;
    if (m.operator_name.empty()) m.operator_name = f.model.operator_name;
    m.available = f.available;
    team.push_back(std::move(m));
  }
  return team;
}

std::vector<delegation::OperatorSpec> make_operators(const Scenario& s) {
  std::vector<delegation::OperatorSpec> ops;
  for (const auto& o : s.operators) ops.push_back({o.name, o.script});
  return ops;
}

delegation::AllocationConfig make_config(const Scenario& s, const AllocateOverrides& o) {
  delegation::AllocationConfig c;
  c.strategy = o.strategy ? delegation::strategy_from_string(*o.strategy, "--strategy")
                          : s.allocation.strategy;
  c.backtracking = delegation::backtracking_from_string(
      o.backtracking.value_or(s.allocation.backtracking),
      o.backtracking ? "--backtracking" : s.path + "#/allocation/backtracking");
  c.bid = delegation::bid_rule_from_string(o.bid.value_or(s.allocation.bid),
                                           o.bid ? "--bid" : s.path + "#/allocation/bid");
  const std::string improve = o.improve.value_or(s.allocation.improve);
  if (!improve.empty() && improve != "none")
    c.improve = delegation::improve_budget_from_string(
        improve, o.improve ? "--improve" : s.path + "#/allocation/improve");
  c.lookahead = o.lookahead.value_or(s.allocation.lookahead);
  c.seed = o.seed.value_or(s.seed);
  c.link = s.link;
  c.mission_operator = s.mission_operator;
  return c;
}

delegation::AllocationResult run_allocation(const Scenario& s,
                                            const delegation::AllocationConfig& c) {
  TSTSIM_DEMAND(s.cost_model != nullptr);
  return delegation::allocate_mission(s.tst, make_team(s), make_operators(s), *s.cost_model, c);
}

json travel_closure_json(const Scenario& s) {
  std::vector<vehicles::PlatformModel> models;
  for (const auto& f : s.fleet) models.push_back(f.model);
  json out = json::array();
  for (const auto& e : s.cost_model->travel_closure(models))
    out.push_back({{"platform", e.platform_key},
                   {"table", e.table},
                   {"from", e.from},
                   {"to", e.to},
                   {"given_s", e.given_s ? json(*e.given_s) : json(nullptr)},
                   {"closed_s", e.closed_s},
                   {"via", e.via}});
  return out;
}

delegation::Guarantee answer_guarantee(const Scenario& s, const delegation::AllocationResult& r) {
  delegation::Guarantee g = delegation::analyze_guarantee(s.tst, make_team(s), *s.cost_model);
  if (!r.unreachable.empty()) {
    std::string names;
    for (const auto& p : r.unreachable) names += (names.empty() ? "" : ", ") + p;
    g.level = delegation::Guarantee::Level::kSound;
    g.reason = "platforms unreachable during the search (" + names +
               "): the search went on without them, so it is not complete for the team" +
               (g.reason.empty() ? std::string() : "; " + g.reason);
  }
  return g;
}

json allocation_report(const Scenario& s, const delegation::AllocationResult& r,
                       const delegation::Guarantee* g) {
  json j = delegation::to_json(r, s.tst);
  json out = {{"scenario", s.name}, {"scenario_file", s.path}, {"cost_model", s.cost_model_kind}};
  for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = it.value();
  // What the answer is worth (delegation/guarantee.h) and where travel is a route (docs/world.md).
  const delegation::Guarantee guarantee = g ? *g : answer_guarantee(s, r);
  out["guarantee"] = delegation::to_json(guarantee);
  add_optimality(out, optimality_of(s, r, guarantee));
  out["travel_closure"] = travel_closure_json(s);
  return out;
}

GanttChart allocation_gantt(const Scenario& s, const delegation::AllocationResult& r) {
  GanttChart g;
  g.title = s.name + " (" + std::string(delegation::to_string(r.strategy)) + ", seed " +
            std::to_string(r.seed) + ")";
  g.makespan_s = static_cast<double>(r.makespan_ns) * 1e-9;
  if (r.deadline_ns) g.deadline_s = static_cast<double>(*r.deadline_ns) * 1e-9;
  std::map<tst::NodeId, const delegation::ScheduledNode*> by_node;
  for (const auto& sn : r.schedule) by_node[sn.node] = &sn;
  for (const auto& name : r.team) {
    GanttRow row;
    row.platform = name;
    const auto tl = r.timelines.find(name);
    double prev_end = 0.0;
    if (tl != r.timelines.end()) {
      for (tst::NodeId id : tl->second) {
        const auto it = by_node.find(id);
        if (it == by_node.end()) continue;
        const auto& node = s.tst.node(id);
        GanttBar b;
        b.label = node.name;
        b.detail = node.action;
        for (const char* k : {"box", "from", "to", "area"}) {
          const auto p = node.params.find(k);
          if (p != node.params.end() && p->second.kind == tst::Param::Kind::kText)
            b.detail += std::string(" ") + k + "=" + p->second.text;
        }
        b.start_s = static_cast<double>(it->second->start_ns) * 1e-9;
        b.end_s = static_cast<double>(it->second->end_ns) * 1e-9;
        b.travel_from_s = prev_end;
        if (!it->second->members.empty()) {  // a coalition node: a bar on every member's row
          b.coalition = node.name;
          b.members = it->second->members;
        }
        prev_end = b.end_s;
        row.bars.push_back(std::move(b));
      }
    }
    const auto c = r.platform_completion_ns.find(name);
    if (c != r.platform_completion_ns.end())
      row.completion_s = static_cast<double>(c->second) * 1e-9;
    g.rows.push_back(std::move(row));
  }
  return g;
}

namespace {
std::string clock(std::int64_t ns) {
  const double s = static_cast<double>(ns) * 1e-9;
  const int m = static_cast<int>(s / 60.0);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%3d:%05.2f", m, s - 60.0 * m);
  return buf;
}
}  // namespace

std::string allocation_summary(const Scenario& s, const delegation::AllocationResult& r,
                               const verify::Explanation* reason,
                               const delegation::Guarantee* given) {
  std::ostringstream o;
  char buf[256];
  o << "scenario   " << s.name << "  (" << s.tst.size() << " nodes, team";
  for (const auto& p : r.team) o << ' ' << p;
  o << ")\n";
  o << "strategy   " << delegation::to_string(r.strategy) << ", "
    << delegation::to_string(r.backtracking) << ", seed " << r.seed;
  if (r.bid != delegation::BidRule::kMarginal) o << ", bid " << delegation::to_string(r.bid);
  if (r.improve.active()) o << ", improve " << delegation::to_string(r.improve);
  if (r.lookahead) o << ", lookahead";
  o << "\n";
  o << "status     " << delegation::to_string(r.status) << "\n";
  if (reason) o << "reason     " << reason->text << "\n";
  for (const auto& p : r.proposals) {
    if (p.found)
      std::snprintf(buf, sizeof buf, "proposal %d found, makespan %.1f min -> %s (%s)\n", p.index,
                    static_cast<double>(p.makespan_ns) / 60e9, p.approved ? "approved" : "rejected",
                    p.reason.c_str());
    else
      std::snprintf(buf, sizeof buf, "proposal %d none (%s)\n", p.index, p.reason.c_str());
    o << buf;
  }
  if (r.status == delegation::AllocationStatus::kAllocated) {
    o << "\n  node  kind         action          platform      start        end\n";
    for (const auto& sn : r.schedule) {
      const auto& node = s.tst.node(sn.node);
      std::snprintf(buf, sizeof buf, "  %-5s %-12s %-15s %-8s  %s  %s\n", sn.name.c_str(),
                    std::string(tst::to_string(node.kind)).c_str(),
                    node.action.empty() ? "-" : node.action.c_str(), sn.platform.c_str(),
                    clock(sn.start_ns).c_str(), clock(sn.end_ns).c_str());
      o << buf;
    }
    std::snprintf(buf, sizeof buf, "\nmakespan   %.1f min (%.1f s)\n",
                  static_cast<double>(r.makespan_ns) / 60e9,
                  static_cast<double>(r.makespan_ns) * 1e-9);
    o << buf;
    o << optimality_line(optimality_of(s, r, given ? *given : answer_guarantee(s, r)));
  }
  std::snprintf(buf, sizeof buf,
                "messages   A %llu  D %llu  C %llu  (%.1f kB)\n"
                "search     %llu consistency checks, %llu backjumps, %llu backtracks\n"
                "protocol   %.3f s simulated\n",
                static_cast<unsigned long long>(r.auction.messages),
                static_cast<unsigned long long>(r.delegation.messages),
                static_cast<unsigned long long>(r.constraint.messages),
                static_cast<double>(r.total_bytes) / 1000.0,
                static_cast<unsigned long long>(r.consistency_checks),
                static_cast<unsigned long long>(r.backjumps),
                static_cast<unsigned long long>(r.backtracks), r.protocol_time.to_seconds());
  o << buf;
  if (r.lookahead)
    o << "lookahead  " << r.lookahead_groups
      << " sub-TSTs compared with node by node, group bid taken " << r.lookahead_taken << "\n";
  const delegation::Guarantee g = given ? *given : answer_guarantee(s, r);
  o << "guarantee  "
    << (g.level == delegation::Guarantee::Level::kComplete ? std::string("complete")
                                                           : "sound only: " + g.reason)
    << "\n";
  const json closure = travel_closure_json(s);
  if (!closure.empty()) {
    const json& e = closure.front();
    std::string given = "no";
    if (!e["given_s"].is_null()) {
      std::snprintf(buf, sizeof buf, "%.1f s", e["given_s"].get<double>());
      given = buf;
    }
    std::snprintf(buf, sizeof buf,
                  "closure    %zu travel entr%s shorter through other places (report.json "
                  "travel_closure), e.g. %s -> %s for %s: %s given, %.1f s via",
                  closure.size(), closure.size() == 1 ? "y" : "ies",
                  e["from"].get<std::string>().c_str(), e["to"].get<std::string>().c_str(),
                  e["platform"].get<std::string>().c_str(), given.c_str(),
                  e["closed_s"].get<double>());
    o << buf;
    for (const auto& v : e["via"]) o << ' ' << v.get<std::string>();
    o << "\n";
  }
  return o.str();
}

std::string trace_text(const std::vector<std::string>& trace) {
  std::string out;
  for (const auto& line : trace) {
    out += line;
    out += '\n';
  }
  return out;
}

void write_allocation_outputs(const std::string& dir, const json& report, const GanttChart& gantt,
                              const std::vector<std::string>* trace) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("--out " + dir, "cannot create the directory: " + ec.message());
  write_file_atomic(dir + "/report.json", report.dump(2) + "\n");
  write_file_atomic(dir + "/gantt.svg", gantt_svg(gantt));
  if (trace) write_file_atomic(dir + "/trace.log", trace_text(*trace));
}

}  // namespace tstsim::scenarios
