#include "scenarios/optimality.h"

#include <algorithm>
#include <cstdio>

#include "delegation/verify/lower_bound.h"
#include "scenarios/runner.h"

namespace tstsim::scenarios {

Optimality optimality_of(const Scenario& s, const delegation::AllocationResult& r,
                         const delegation::Guarantee& g) {
  Optimality o;
  if (!r.improve.active() && r.strategy != delegation::Strategy::kExhaustive) return o;
  o.computed = true;
  std::size_t actions = 0;
  for (tst::NodeId n : s.tst.preorder())
    if (s.tst.node(n).is_leaf()) ++actions;
  if (!s.cost_model || actions > kMaxLowerBoundActions) return o;
  verify::Problem p;
  p.tst = &s.tst;
  p.cost = s.cost_model.get();
  for (const auto& m : make_team(s)) {
    const bool in_team = std::find(r.team.begin(), r.team.end(), m.model.name) != r.team.end();
    p.team.push_back({m.model, m.start, m.available && in_team});
  }
  const auto lb = verify::lower_bound(p);
  const bool allocated = r.status == delegation::AllocationStatus::kAllocated;
  o.optimal = allocated && r.exhausted && g.level == delegation::Guarantee::Level::kComplete;
  if (lb) o.relaxation_bound_ns = lb->bound_ns;
  // A finished branch and bound on a complete search proves the makespan optimal: it is then the
  // lower bound, and the gap is 0.
  o.lower_bound_ns = o.optimal ? std::optional<std::int64_t>(r.makespan_ns) : o.relaxation_bound_ns;
  if (o.lower_bound_ns && allocated && *o.lower_bound_ns > 0)
    o.gap_pct = 100.0 * static_cast<double>(r.makespan_ns - *o.lower_bound_ns) /
                static_cast<double>(*o.lower_bound_ns);
  return o;
}

void add_optimality(nlohmann::json& report, const Optimality& o) {
  if (!o.computed) return;
  report["lower_bound_s"] = o.lower_bound_ns
                                ? nlohmann::json(static_cast<double>(*o.lower_bound_ns) * 1e-9)
                                : nlohmann::json(nullptr);
  report["relaxation_bound_s"] =
      o.relaxation_bound_ns ? nlohmann::json(static_cast<double>(*o.relaxation_bound_ns) * 1e-9)
                            : nlohmann::json(nullptr);
  report["optimality_gap_pct"] = o.gap_pct ? nlohmann::json(*o.gap_pct) : nlohmann::json(nullptr);
  report["optimal"] = o.optimal;
}

std::string optimality_line(const Optimality& o) {
  if (!o.computed) return {};
  char buf[160];
  std::string out = "optimality ";
  if (o.lower_bound_ns) {
    std::snprintf(buf, sizeof buf, "lower bound %.1f s",
                  static_cast<double>(*o.lower_bound_ns) * 1e-9);
    out += buf;
    if (o.optimal && o.relaxation_bound_ns) {
      std::snprintf(buf, sizeof buf, " (the finished search; relaxation %.1f s)",
                    static_cast<double>(*o.relaxation_bound_ns) * 1e-9);
      out += buf;
    }
  } else {
    out += "no lower bound";
  }
  if (o.gap_pct) {
    std::snprintf(buf, sizeof buf, ", gap %.1f %%", *o.gap_pct);
    out += buf;
  }
  out += o.optimal ? ", optimal (branch and bound finished)" : ", not proven optimal";
  return out + "\n";
}

}  // namespace tstsim::scenarios
