#include "delegation/verify/lower_bound.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "tst/stn.h"
#include "tst/tst_network.h"

namespace tstsim::verify {
namespace {

using tst::NodeId;

constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();

// Shortest duration of `req` on member `m`: the minimum over its start state and the states
// after each action of the problem estimated from its start; kNone when none is possible.
std::int64_t shortest_duration(const Problem& p, const Member& m,
                               const std::vector<vehicles::ActionRequest>& requests,
                               const vehicles::ActionRequest& req) {
  std::vector<vehicles::PlatformState> states = {m.start};
  for (const auto& r : requests) {
    const vehicles::ActionEstimate e = p.cost->estimate(m.model, m.start, r);
    if (e.ok()) states.push_back(e.after);
  }
  std::int64_t best = kNone;
  for (const auto& s : states) {
    const vehicles::ActionEstimate e = p.cost->estimate(m.model, s, req);
    if (e.ok()) best = std::min(best, e.duration_ns);
  }
  return best;
}

}  // namespace

std::optional<LowerBound> lower_bound(const Problem& p) {
  if (!p.tst || !p.cost || !p.pinned.empty() || p.now_ns > 0) return std::nullopt;
  const tst::Tst& t = *p.tst;
  std::vector<NodeId> actions;
  for (NodeId n : t.preorder()) {
    const tst::Node& x = t.node(n);
    if (x.is_leaf() && !x.is_composite()) actions.push_back(n);
  }
  std::vector<vehicles::ActionRequest> requests;
  for (NodeId n : actions) requests.push_back(read_request(t.node(n)));

  // d[i][m]: shortest duration of action i on member m (kNone: incapable or impossible).
  const std::size_t members = p.team.size();
  std::vector<std::vector<std::int64_t>> d(actions.size(), std::vector<std::int64_t>(members));
  std::vector<std::int64_t> fastest(actions.size(), kNone);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    for (std::size_t m = 0; m < members; ++m) {
      const Member& mem = p.team[m];
      d[i][m] = mem.available && has_capabilities(t, actions[i], mem.model)
                    ? shortest_duration(p, mem, requests, requests[i])
                    : kNone;
      fastest[i] = std::min(fastest[i], d[i][m]);
    }
    if (fastest[i] == kNone) return std::nullopt;
  }

  LowerBound out;
  // (a) the critical path on the TST's own network with the fastest durations.
  tst::Stn stn;
  const tst::TstNetwork net = tst::build_tst_network(t, stn);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const tst::NodeVars& v = net.of(actions[i]);
    stn.add_constraint(v.te, v.ts, -fastest[i]);  // ts - te <= -d: te >= ts + d
  }
  const tst::StnResult r = stn.check();
  if (!r.consistent) return std::nullopt;
  out.critical_path_ns = std::max<std::int64_t>(0, r.earliest[net.of(t.root()).te]);

  // (b) each member's actions no other member can do, one after the other.
  std::vector<std::int64_t> sole(members, 0);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    int only = -1, count = 0;
    for (std::size_t m = 0; m < members; ++m)
      if (d[i][m] != kNone) {
        only = static_cast<int>(m);
        ++count;
      }
    if (count == 1) sole[only] += d[i][only];
  }
  for (std::int64_t s : sole) out.sole_platform_ns = std::max(out.sole_platform_ns, s);

  // (c) total shortest work per capability (and of all actions) over the members having it.
  std::map<std::string, std::vector<std::size_t>> by_cap;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    by_cap[""].push_back(i);
    for (const auto& c : t.required_capabilities(actions[i])) by_cap[c].push_back(i);
  }
  for (const auto& [cap, list] : by_cap) {
    std::set<std::size_t> able;
    std::int64_t work = 0;
    for (std::size_t i : list) {
      work += fastest[i];
      for (std::size_t m = 0; m < members; ++m)
        if (d[i][m] != kNone) able.insert(m);
    }
    out.assignment_ns = std::max(
        out.assignment_ns, work / static_cast<std::int64_t>(std::max<std::size_t>(1, able.size())));
  }
  out.bound_ns = std::max({out.critical_path_ns, out.sole_platform_ns, out.assignment_ns});
  return out;
}

}  // namespace tstsim::verify
