#include "delegation/verify/verifier.h"

#include <algorithm>
#include <set>

#include "delegation/verify/cover.h"
#include "tst/stn.h"
#include "tst/stn_oracle.h"

namespace tstsim::verify {
namespace {

using tst::kNoNode;
using tst::NodeId;
using tst::VarId;

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

Verdict fail(Verdict::Kind kind, std::string text, NodeId node = kNoNode,
             std::string platform = {}) {
  Verdict v;
  v.kind = kind;
  v.text = std::move(text);
  v.node = node;
  v.platform = std::move(platform);
  return v;
}

// The edges of the whole network: the problem's and every timeline's (closed).
struct Built {
  std::vector<Edge> edges;
  std::vector<int> members;  // members with at least one action
  std::string failure;
  std::string failed_platform;
  NodeId failed_node = kNoNode;
};

Built build(const Network& net, const std::map<std::string, std::vector<NodeId>>& timelines) {
  Built b;
  b.edges = net.problem_edges();
  for (const auto& [platform, line] : timelines) {
    if (line.empty()) continue;
    const int m = net.problem().member_index(platform);
    if (m < 0) {
      b.failure = "timeline of " + platform + ", which is not in the team";
      b.failed_platform = platform;
      return b;
    }
    Chain chain = net.start_chain(m);
    for (NodeId n : line) {
      StepResult s = net.append(chain, n);
      if (!s.ok) {
        b.failure = s.failure;
        b.failed_platform = platform;
        b.failed_node = n;
        return b;
      }
      b.edges.insert(b.edges.end(), s.edges.begin(), s.edges.end());
    }
    StepResult s = net.close(chain);
    if (!s.ok) {
      b.failure = s.failure;
      b.failed_platform = platform;
      b.failed_node = line.back();
      return b;
    }
    b.edges.insert(b.edges.end(), s.edges.begin(), s.edges.end());
    b.members.push_back(m);
  }
  return b;
}

tst::StnResult solve(const Network& net, const std::vector<Edge>& edges) {
  tst::Stn stn;
  for (std::size_t v = 1; v < net.num_vars(); ++v)
    (void)stn.add_variable(net.var_name(static_cast<VarId>(v)));
  for (const Edge& e : edges) (void)stn.add_constraint(e.from, e.to, e.weight);
  return tst::oracle_check(stn);
}

// "N3 ends 30.0 s", "P1 completes 31.0 s".
std::string value_words(const Network& net, VarId v, std::int64_t value) {
  if (v == tst::kOrigin) return {};
  std::string name = net.var_name(v);
  const std::string t = duration_text(value);
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".ts") == 0)
    return name.substr(0, name.size() - 3) + " starts " + t;
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".te") == 0)
    return name.substr(0, name.size() - 3) + " ends " + t;
  const auto sp = name.find(' ');
  return name.substr(0, sp) + " completes " + t;
}

}  // namespace

const char* to_string(Verdict::Kind k) {
  switch (k) {
    case Verdict::Kind::kVerified:
      return "verified";
    case Verdict::Kind::kBadAllocation:
      return "bad-allocation";
    case Verdict::Kind::kBadCoalition:
      return "bad-coalition";
    case Verdict::Kind::kBadTimeline:
      return "bad-timeline";
    case Verdict::Kind::kCostFailed:
      return "cost-failed";
    case Verdict::Kind::kViolated:
      return "violated";
    case Verdict::Kind::kNotEarliest:
      return "not-earliest";
    case Verdict::Kind::kCompletion:
      return "completion";
    case Verdict::Kind::kMakespan:
      return "makespan";
  }
  return "?";
}

Verdict verify(const Problem& p, const Answer& a) {
  using K = Verdict::Kind;
  const tst::Tst& t = *p.tst;
  const Network net(p);

  // 1. Who does what.
  for (NodeId n : t.preorder()) {
    const tst::Node& x = t.node(n);
    if (x.kind == tst::NodeKind::kGoal)
      return fail(K::kBadAllocation, x.name + " is a goal node (the TST is not fully expanded)", n);
    const auto it = a.platform_of.find(n);
    if (it == a.platform_of.end()) return fail(K::kBadAllocation, x.name + " has no platform", n);
    const std::string& platform = it->second;
    const int m = p.member_index(platform);
    if (m < 0)
      return fail(K::kBadAllocation,
                  x.name + " is allocated to " + platform + ", which is not in the team", n,
                  platform);
    if (x.kind != tst::NodeKind::kAction) continue;
    const auto mo = a.members_of.find(n);
    if (!x.coalition && mo != a.members_of.end())
      return fail(K::kBadCoalition, x.name + " has members but is not a coalition node", n,
                  platform);
    if (x.coalition && mo == a.members_of.end())
      return fail(K::kBadCoalition, x.name + " is a coalition node without members", n, platform);
    // The platforms doing the node: its members, or its one platform.
    const std::vector<std::string> doers =
        x.coalition ? mo->second : std::vector<std::string>{platform};
    if (doers.empty())
      return fail(K::kBadCoalition, x.name + " is a coalition node without members", n, platform);
    const auto pin = p.pinned.find(n);
    if (pin != p.pinned.end() &&
        std::find(doers.begin(), doers.end(), pin->second.platform) == doers.end())
      return fail(
          K::kBadAllocation,
          x.name + " is pinned to " + pin->second.platform + " but allocated to " + platform, n,
          platform);
    int previous = -1;
    std::vector<const vehicles::PlatformModel*> models;
    for (const std::string& who : doers) {
      const int w = p.member_index(who);
      if (w < 0)
        return fail(K::kBadAllocation,
                    x.name + " is allocated to " + who + ", which is not in the team", n, who);
      if (w <= previous)
        return fail(K::kBadCoalition,
                    x.name + "'s members are not distinct in fleet order (" + who + " after " +
                        p.team[static_cast<std::size_t>(previous)].model.name + ")",
                    n, who);
      previous = w;
      const bool pinned_here = pin != p.pinned.end() && pin->second.holds(who);
      if (!pinned_here && !p.team[w].available)
        return fail(K::kBadAllocation,
                    x.name + " is allocated to " + who + ", which is not available", n, who);
      std::vector<std::string> missing;
      if (!has_capabilities(t, n, p.team[w].model, &missing)) {
        std::string lacks;
        for (const auto& c : missing) lacks += (lacks.empty() ? "" : ", ") + c;
        return fail(K::kBadAllocation,
                    net.node_label(n) + " is allocated to " + who + ", which lacks " + lacks, n,
                    who);
      }
      models.push_back(&p.team[w].model);
    }
    if (!x.coalition) continue;
    if (pin != p.pinned.end() && !pin->second.members.empty()) {
      // Kept by its members: exactly those (the order is fleet order, checked above).
      std::vector<std::string> want = pin->second.members, got = doers;
      std::sort(want.begin(), want.end());
      std::sort(got.begin(), got.end());
      if (want != got)
        return fail(K::kBadCoalition,
                    x.name + " is pinned to its members " + join(pin->second.members) +
                        " but its members are " + join(doers),
                    n, platform);
    }
    if (doers.front() != platform)
      return fail(K::kBadCoalition,
                  x.name + "'s leader is " + platform + " but its first member is " + doers.front(),
                  n, platform);
    const tst::Coalition& co = *x.coalition;
    const std::string who_all = join(doers);
    if (const auto gap = uncovered(co, models); !gap.empty())
      return fail(K::kBadCoalition, x.name + "'s members " + who_all + " do not cover " + join(gap),
                  n, platform);
    if (const int d = droppable_member(co, models); d >= 0)
      return fail(K::kBadCoalition,
                  x.name + "'s members " + who_all + " are not a minimal cover: " +
                      doers[static_cast<std::size_t>(d)] + " can be dropped",
                  n, doers[static_cast<std::size_t>(d)]);
    if (!size_allowed(co, doers.size()))
      return fail(K::kBadCoalition,
                  x.name + " has " + std::to_string(doers.size()) + " members; its size is " +
                      std::to_string(co.min_size) + ".." +
                      (co.max_size == 0 ? std::string("any") : std::to_string(co.max_size)),
                  n, platform);
  }
  for (const auto& [n, platform] : a.platform_of)
    if (!t.contains(n))
      return fail(
          K::kBadAllocation,
          "node id " + std::to_string(n) + " (allocated to " + platform + ") is not in the TST", n,
          platform);
  for (const auto& [n, who] : a.members_of)
    if (!t.contains(n))
      return fail(K::kBadCoalition,
                  "node id " + std::to_string(n) + " (members " + join(who) + ") is not in the TST",
                  n);

  // Timelines hold exactly the primitive nodes on a timeline, each on its platform's (every
  // member's, for a coalition node).
  auto does = [&](NodeId n, const std::string& platform) {
    const auto mo = a.members_of.find(n);
    if (mo == a.members_of.end()) return a.platform_of.at(n) == platform;
    return std::find(mo->second.begin(), mo->second.end(), platform) != mo->second.end();
  };
  std::map<NodeId, std::set<std::string>> seen;
  for (const auto& [platform, line] : a.timelines) {
    if (p.member_index(platform) < 0)
      return fail(K::kBadTimeline, "timeline of " + platform + ", which is not in the team",
                  kNoNode, platform);
    for (NodeId n : line) {
      if (!t.contains(n) || t.node(n).kind != tst::NodeKind::kAction)
        return fail(K::kBadTimeline,
                    platform + "'s timeline holds node id " + std::to_string(n) +
                        ", not a primitive action of the TST",
                    n, platform);
      if (net.pinned_in_time(n))
        return fail(K::kBadTimeline,
                    t.node(n).name + " is done or running (pinned in time) but on " + platform +
                        "'s timeline",
                    n, platform);
      if (!does(n, platform))
        return fail(K::kBadTimeline,
                    t.node(n).name + " is on " + platform + "'s timeline but allocated to " +
                        (a.members_of.count(n) ? join(a.members_of.at(n)) : a.platform_of.at(n)),
                    n, platform);
      if (!seen[n].insert(platform).second)
        return fail(K::kBadTimeline, t.node(n).name + " is on a timeline twice", n, platform);
    }
  }
  for (NodeId n : net.timeline_nodes()) {
    const auto mo = a.members_of.find(n);
    const std::vector<std::string> doers =
        mo != a.members_of.end() ? mo->second : std::vector<std::string>{a.platform_of.at(n)};
    for (const std::string& who : doers)
      if (!seen[n].count(who))
        return fail(K::kBadTimeline,
                    t.node(n).name + (doers.size() > 1 ? " is not on member " + who + "'s timeline"
                                                       : std::string(" is on no timeline")),
                    n, who);
  }

  // 2. The whole network, priced by the cost model.
  const Built b = build(net, a.timelines);
  if (!b.failure.empty()) return fail(K::kCostFailed, b.failure, b.failed_node, b.failed_platform);

  // 3. Every constraint at the reported times.
  std::vector<std::int64_t> value(net.num_vars(), 0);
  for (NodeId n : net.nodes()) {
    const auto it = a.times.find(n);
    if (it == a.times.end())
      return fail(K::kBadAllocation, "no times reported for " + t.node(n).name, n);
    value[net.ts(n)] = it->second.first;
    value[net.te(n)] = it->second.second;
  }
  for (int m : b.members) {
    const std::string& name = p.team[m].model.name;
    const auto it = a.completion_ns.find(name);
    if (it == a.completion_ns.end())
      return fail(K::kCompletion, "no completion reported for " + name, kNoNode, name);
    value[net.done(m)] = it->second;
  }
  for (const Edge& e : b.edges) {
    // Wide arithmetic: reported values are arbitrary.
    const __int128 lhs = static_cast<__int128>(value[e.to]) - value[e.from];
    if (lhs <= e.weight) continue;
    std::string words;
    for (VarId v : {e.to, e.from}) {
      const std::string w = value_words(net, v, value[v]);
      if (!w.empty()) words += (words.empty() ? "" : ", ") + w;
    }
    return fail(K::kViolated, net.describe(e) + " violated: " + words, e.item.node,
                e.item.member >= 0 ? p.team[e.item.member].model.name : std::string());
  }

  // 4. The earliest solution of the rebuilt network.
  const tst::StnResult r = solve(net, b.edges);
  if (!r.consistent) {
    // Unreachable when every constraint holds at the reported times (they are a solution);
    // kept so that a defect here is named, not hidden.
    std::string cycle;
    for (tst::ConstraintId id : r.witness)
      cycle += (cycle.empty() ? "" : "; ") + net.describe(b.edges[static_cast<std::size_t>(id)]);
    return fail(K::kViolated, "the rebuilt network is inconsistent: " + cycle);
  }
  for (NodeId n : net.nodes()) {
    const auto& [ts, te] = a.times.at(n);
    const std::int64_t ets = r.earliest[net.ts(n)], ete = r.earliest[net.te(n)];
    if (ts != ets)
      return fail(K::kNotEarliest,
                  t.node(n).name + ".ts is " + duration_text(ts) + "; the earliest solution has " +
                      duration_text(ets),
                  n);
    if (te != ete)
      return fail(K::kNotEarliest,
                  t.node(n).name + ".te is " + duration_text(te) + "; the earliest solution has " +
                      duration_text(ete),
                  n);
  }

  // 5. Completions and makespan.
  std::int64_t makespan = r.earliest[net.te(t.root())];
  std::set<std::string> with_actions;
  for (int m : b.members) {
    const std::string& name = p.team[m].model.name;
    with_actions.insert(name);
    const std::int64_t c = r.earliest[net.done(m)];
    makespan = std::max(makespan, c);
    if (a.completion_ns.at(name) != c)
      return fail(K::kCompletion,
                  name + " completes at " + duration_text(a.completion_ns.at(name)) +
                      " as reported; rebuilt: " + duration_text(c),
                  kNoNode, name);
  }
  for (const auto& [name, c] : a.completion_ns)
    if (!with_actions.count(name))
      return fail(K::kCompletion,
                  "a completion (" + duration_text(c) + ") is reported for " + name +
                      ", which has no action",
                  kNoNode, name);
  if (a.makespan_ns != makespan)
    return fail(K::kMakespan, "makespan " + duration_text(a.makespan_ns) +
                                  " as reported; max(completions, " + t.node(t.root()).name +
                                  ".te) is " + duration_text(makespan));
  Verdict ok;
  ok.text = "verified";
  return ok;
}

Evaluation evaluate(const Problem& p, const std::map<std::string, std::vector<NodeId>>& timelines) {
  Evaluation out;
  const Network net(p);
  const Built b = build(net, timelines);
  if (!b.failure.empty()) {
    out.failure = b.failure;
    return out;
  }
  const tst::StnResult r = solve(net, b.edges);
  if (!r.consistent) return out;
  out.consistent = true;
  for (NodeId n : net.nodes()) out.times[n] = {r.earliest[net.ts(n)], r.earliest[net.te(n)]};
  out.makespan_ns = r.earliest[net.te(p.tst->root())];
  for (int m : b.members) {
    const std::int64_t c = r.earliest[net.done(m)];
    out.completion_ns[p.team[m].model.name] = c;
    out.makespan_ns = std::max(out.makespan_ns, c);
  }
  return out;
}

}  // namespace tstsim::verify
