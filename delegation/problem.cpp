#include "delegation/problem.h"

#include <algorithm>
#include <utility>

#include "common/error.h"
#include "delegation/coalition.h"
#include "tst/stn.h"
#include "tst/tst_network.h"

namespace tstsim::delegation::detail {

Problem make_problem(const tst::Tst& tst, const std::vector<TeamMember>& team,
                     const std::vector<OperatorSpec>& operators,
                     const std::map<tst::NodeId, FixedNode>& fixed, std::int64_t t0,
                     bool coalitions_first) {
  Problem pb;
  pb.tst = &tst;
  for (const TeamMember& m : team) {
    pb.platform_name.push_back(m.model.name);
    pb.platform_available.push_back(m.available ? 1 : 0);
  }
  for (const OperatorSpec& o : operators) pb.operator_name.push_back(o.name);
  pb.order = allocation_order(tst, coalitions_first);  // coalition.h
  pb.n = static_cast<int>(pb.order.size());
  pb.num_platforms = static_cast<int>(team.size());
  pb.t0 = t0;
  tst::NodeId max_id = 0;
  for (auto id : pb.order) max_id = std::max(max_id, id);
  pb.index_of.assign(static_cast<std::size_t>(max_id) + 1, -1);
  for (int i = 0; i < pb.n; ++i) pb.index_of[pb.order[i]] = i;
  pb.parent.assign(pb.n, -1);
  pb.end.assign(pb.n, 0);
  pb.children.assign(pb.n, {});
  pb.primitive.assign(pb.n, 0);
  pb.caps.assign(pb.n, {});
  pb.request.assign(pb.n, {});
  pb.name.assign(pb.n, {});
  pb.blob.assign(pb.n, {});
  pb.fixed_pid.assign(pb.n, -1);
  pb.fixed_times.assign(pb.n, 0);
  pb.fixed_members.assign(pb.n, {});
  pb.tcs_of.assign(pb.n, {});
  pb.coal_slot.assign(pb.n, -1);
  for (int i = 0; i < pb.n; ++i) {
    const tst::Node& node = tst.node(pb.order[i]);
    if (node.kind == tst::NodeKind::kGoal)
      throw InputError("tst node " + node.name, "goal node left: the TST must be fully expanded");
    pb.name[i] = node.name;
    pb.parent[i] = node.parent == tst::kNoNode ? -1 : pb.index_of[node.parent];
    for (auto c : node.children) pb.children[i].push_back(pb.index_of[c]);
    std::sort(pb.children[i].begin(), pb.children[i].end());  // in allocation order
    pb.primitive[i] = node.kind == tst::NodeKind::kAction ? 1 : 0;
    pb.caps[i] = tst.required_capabilities(node.id);
    if (pb.primitive[i]) pb.request[i] = action_request(node);
    if (pb.primitive[i] && node.coalition) {
      pb.coal_slot[i] = static_cast<int>(pb.coal.size());
      pb.coal.push_back(*node.coalition);
    }
  }
  for (int i = pb.n - 1; i >= 0; --i) {
    pb.end[i] = i + 1;
    for (int c : pb.children[i]) pb.end[i] = std::max(pb.end[i], pb.end[c]);
  }
  // The sub-TST text a cfp carries: names, kinds, actions and text parameters.
  std::vector<std::string> line(pb.n);
  for (int i = 0; i < pb.n; ++i) {
    const tst::Node& node = tst.node(pb.order[i]);
    std::string s = node.name + ":" + std::string(tst::to_string(node.kind)).substr(0, 1);
    if (!node.action.empty()) s += ":" + node.action;
    for (const auto& [k, p] : node.params)
      if (p.kind == tst::Param::Kind::kText) s += " " + k + "=" + p.text;
    line[i] = s + ";";
  }
  for (int i = 0; i < pb.n; ++i)
    for (int j = i; j < pb.end[i]; ++j) pb.blob[i] += line[j];

  // TST constraints via the tst module's network builder.
  tst::Stn stn;
  const tst::TstNetwork net = tst::build_tst_network(tst, stn);
  std::vector<int> var_of(stn.num_variables(), kOriginVar);
  std::vector<int> node_of(stn.num_variables(), -1);
  for (int i = 0; i < pb.n; ++i) {
    const tst::NodeVars& v = net.of(pb.order[i]);
    var_of[v.ts] = pb.var_ts(i);
    var_of[v.te] = pb.var_te(i);
    node_of[v.ts] = node_of[v.te] = i;
  }
  auto add = [&](TConstraint c) {
    const int id = static_cast<int>(pb.tcs.size());
    if (c.n0 == c.n1) c.n1 = -1;
    if (c.n0 < 0) std::swap(c.n0, c.n1);
    pb.tcs.push_back(c);
    if (c.n0 >= 0) pb.tcs_of[c.n0].push_back(id);
    if (c.n1 >= 0) pb.tcs_of[c.n1].push_back(id);
  };
  for (tst::ConstraintId id : stn.active_constraints()) {
    const tst::Constraint& c = stn.constraint(id);
    add({var_of[c.from], var_of[c.to], c.weight, node_of[c.from], node_of[c.to]});
  }
  // Re-allocation: pinned nodes, free actions not before t0.
  std::map<std::string, int> pid_of;
  for (int p = 0; p < pb.num_platforms; ++p) pid_of[team[p].model.name] = p;
  for (const auto& [id, f] : fixed) {
    if (id < 0 || static_cast<std::size_t>(id) >= pb.index_of.size() || pb.index_of[id] < 0)
      throw InputError("reallocate", "fixed node id " + std::to_string(id) + " not in the TST");
    const int i = pb.index_of[id];
    auto it = pid_of.find(f.platform);
    if (it == pid_of.end())
      throw InputError("reallocate",
                       "fixed node " + pb.name[i] + ": unknown platform '" + f.platform + "'");
    if (pb.primitive[i]) pb.fixed_pid[i] = it->second;
    if (!f.members.empty()) {
      // A coalition node kept by its members: fixed_pid is the first in fleet order (the leader).
      if (!pb.primitive[i] || pb.coal_slot[i] < 0)
        throw InputError("reallocate", "fixed node " + pb.name[i] +
                                           ": members given but it is not a coalition node");
      std::vector<int>& who = pb.fixed_members[i];
      for (const std::string& m : f.members) {
        auto w = pid_of.find(m);
        if (w == pid_of.end())
          throw InputError("reallocate",
                           "fixed node " + pb.name[i] + ": unknown member '" + m + "'");
        who.push_back(w->second);
      }
      std::sort(who.begin(), who.end());
      if (std::adjacent_find(who.begin(), who.end()) != who.end() ||
          !std::binary_search(who.begin(), who.end(), it->second))
        throw InputError("reallocate", "fixed node " + pb.name[i] +
                                           ": members must be distinct and include '" + f.platform +
                                           "'");
      pb.fixed_pid[i] = who.front();
    }
    if (!f.times) continue;  // a decision over its timeline position, not before t0 (below)
    pb.fixed_times[i] = 1;
    add({pb.var_ts(i), kOriginVar, -f.start_ns, i, -1});
    add({kOriginVar, pb.var_ts(i), f.start_ns, i, -1});
    add({pb.var_te(i), kOriginVar, -f.end_ns, i, -1});
    add({kOriginVar, pb.var_te(i), f.end_ns, i, -1});
  }
  // A coalition node pinned in time is held by its leader (its members are reported from
  // fixed_members); one pinned to a platform without members keeps that platform alone. One
  // pinned to its members only stays a coalition decision over that one cover.
  for (int i = 0; i < pb.n; ++i)
    if (pb.fixed_pid[i] >= 0 && (pb.fixed_times[i] || pb.fixed_members[i].empty()))
      pb.coal_slot[i] = -1;
  if (t0 > 0)
    for (int i = 0; i < pb.n; ++i)
      if (pb.decision(i)) add({pb.var_ts(i), kOriginVar, -t0, i, -1});
  return pb;
}

}  // namespace tstsim::delegation::detail
