#include "tst/tst_network.h"

#include <algorithm>
#include <set>

#include "common/error.h"
#include "tst/time_text.h"

namespace tstsim::tst {
namespace {

using OKind = ConstraintOrigin::Kind;

struct Builder {
  const Tst& tst;
  Stn& stn;
  TstNetwork& net;
  NetworkOptions options;
  bool ordering_only = false;  // precedence-cycle search: only order-forcing relations

  void add(VarId from, VarId to, std::int64_t w, NodeId owner_node, std::string label,
           ConstraintOrigin origin) {
    net.constraints.push_back(
        stn.add_constraint(from, to, w, Owner::tst(owner_node), std::move(label)));
    net.origins.push_back(origin);
  }

  void ensure_vars(NodeId n) {
    if (static_cast<std::size_t>(n) >= net.vars.size()) net.vars.resize(n + 1);
    if (net.vars[n].ts >= 0) return;
    const std::string& name = tst.node(n).name;
    net.vars[n].ts = stn.add_variable(name + ".ts");
    net.vars[n].te = stn.add_variable(name + ".te");
  }

  // plus - minus REL bound as STN edges.
  void add_temporal(const TemporalConstraint& c, NodeId owner, const std::string& label,
                    ConstraintOrigin origin) {
    const VarId a = net.var(c.plus);
    const VarId b = net.var(c.minus);
    bool le = c.rel != Relation::kGreaterEq;
    bool ge = c.rel != Relation::kLessEq;
    std::int64_t bound = c.bound_ns;
    if (ordering_only) {
      // Keep only what forces an order, weakened to a pure order (bound 0).
      le = le && bound <= 0;
      ge = ge && bound >= 0;
      bound = 0;
    }
    if (le) add(b, a, bound, owner, label, origin);   // a - b <= bound
    if (ge) add(a, b, -bound, owner, label, origin);  // b - a <= -bound
  }

  void emit_node(NodeId n, bool with_next_sibling) {
    const Node& x = tst.node(n);
    ensure_vars(n);
    const NodeVars v = net.vars[n];
    const ConstraintOrigin structure{OKind::kStructure, n, -1};
    add(v.ts, kOrigin, 0, n, x.name + " starts at or after mission start", structure);
    const std::int64_t min_dur = x.is_leaf() ? options.min_leaf_duration_ns : 0;
    add(v.te, v.ts, -min_dur, n, x.name + " ends at or after it starts", structure);
    if (x.parent != kNoNode) {
      const Node& p = tst.node(x.parent);
      ensure_vars(p.id);
      const NodeVars pv = net.vars[p.id];
      add(v.ts, pv.ts, 0, n, p.name + " contains " + x.name + " (start)", structure);
      add(pv.te, v.te, 0, n, p.name + " contains " + x.name + " (end)", structure);
      if (p.kind == NodeKind::kSequence) {
        const auto& ch = p.children;
        const auto k = static_cast<std::size_t>(std::find(ch.begin(), ch.end(), n) - ch.begin());
        if (k > 0) {
          ensure_vars(ch[k - 1]);
          add(v.ts, net.vars[ch[k - 1]].te, 0, n,
              "sequence " + p.name + ": " + tst.node(ch[k - 1]).name + " before " + x.name,
              structure);
        }
        if (with_next_sibling && k + 1 < ch.size()) {
          ensure_vars(ch[k + 1]);
          add(net.vars[ch[k + 1]].ts, v.te, 0, n,
              "sequence " + p.name + ": " + x.name + " before " + tst.node(ch[k + 1]).name,
              structure);
        }
      }
    }
    if (!options.include_bounds || ordering_only) return;
    const std::pair<const TimeBounds*, VarId> bounds[] = {{&x.ts, v.ts}, {&x.te, v.te}};
    for (int i = 0; i < 2; ++i) {
      const auto& [b, var] = bounds[i];
      const ConstraintOrigin origin{OKind::kTimeBounds, n, i};
      const std::string what = x.name + (i == 0 ? ".ts" : ".te");
      if (b->min) add(var, kOrigin, -*b->min, n, what + " >= " + format_duration(*b->min), origin);
      if (b->max) add(kOrigin, var, *b->max, n, what + " <= " + format_duration(*b->max), origin);
    }
    for (std::size_t k = 0; k < x.constraints.size(); ++k) {
      add_temporal(x.constraints[k], n, x.name + ": " + tst.format_constraint(x.constraints[k], n),
                   {OKind::kNodeConstraint, n, static_cast<int>(k)});
    }
  }

  void emit_tree_constraint(TreeConstraintId id, const TemporalConstraint& c) {
    if (!options.include_bounds && !ordering_only) return;
    const NodeId owner = c.plus.is_origin() ? c.minus.node : c.plus.node;
    add_temporal(c, owner, "constraint #" + std::to_string(id) + ": " + tst.format_constraint(c),
                 {OKind::kTreeConstraint, owner, id});
  }
};

}  // namespace

const ConstraintOrigin* TstNetwork::origin_of(ConstraintId id) const {
  // Ids are issued in increasing order by the Stn, so `constraints` is sorted.
  const auto it = std::lower_bound(constraints.begin(), constraints.end(), id);
  if (it == constraints.end() || *it != id) return nullptr;
  return &origins[static_cast<std::size_t>(it - constraints.begin())];
}

TstNetwork build_tst_network(const Tst& tst, Stn& stn, const NetworkOptions& options) {
  TstNetwork net;
  Builder b{tst, stn, net, options};
  const std::vector<NodeId> order = tst.preorder();
  for (NodeId n : order) b.ensure_vars(n);
  for (NodeId n : order) b.emit_node(n, false);
  for (const auto& [id, c] : tst.tree_constraints()) b.emit_tree_constraint(id, c);
  return net;
}

std::size_t remove_branch_constraints(const TstNetwork& net, const std::vector<NodeId>& nodes,
                                      Stn& stn) {
  std::set<VarId> vars;
  for (NodeId n : nodes) {
    if (n >= 0 && static_cast<std::size_t>(n) < net.vars.size() && net.vars[n].ts >= 0) {
      vars.insert(net.vars[n].ts);
      vars.insert(net.vars[n].te);
    }
  }
  return stn.remove_if([&vars](const Constraint& c) {
    return c.owner.kind == Owner::Kind::kTst && (vars.count(c.from) || vars.count(c.to));
  });
}

void add_branch_constraints(const Tst& tst, NodeId branch, Stn& stn, TstNetwork& net) {
  Builder b{tst, stn, net, NetworkOptions{}};
  const std::vector<NodeId> nodes = tst.subtree(branch);
  const std::set<NodeId> inside(nodes.begin(), nodes.end());
  for (NodeId n : nodes) b.ensure_vars(n);
  for (NodeId n : nodes) b.emit_node(n, n == branch);
  for (const auto& [id, c] : tst.tree_constraints()) {
    if ((!c.plus.is_origin() && inside.count(c.plus.node)) ||
        (!c.minus.is_origin() && inside.count(c.minus.node))) {
      b.emit_tree_constraint(id, c);
    }
  }
}

std::optional<PrecedenceCycle> find_precedence_cycle(const Tst& tst) {
  if (tst.empty()) return std::nullopt;
  Stn stn;
  TstNetwork net;
  Builder b{tst, stn, net, NetworkOptions{false, 1}, true};
  const std::vector<NodeId> order = tst.preorder();
  for (NodeId n : order) b.ensure_vars(n);
  for (NodeId n : order) b.emit_node(n, false);
  for (const auto& [id, c] : tst.tree_constraints()) b.emit_tree_constraint(id, c);
  const StnResult r = stn.check();
  if (r.consistent) return std::nullopt;
  PrecedenceCycle cycle;
  for (ConstraintId id : r.witness) {
    const ConstraintOrigin* o = net.origin_of(id);
    TSTSIM_DEMAND(o != nullptr);
    cycle.constraints.push_back(*o);
    const std::string& label = stn.constraint(id).label;
    if (label.find("starts at or after mission start") != std::string::npos) continue;
    if (!cycle.text.empty()) cycle.text += "; ";
    cycle.text += label;
  }
  return cycle;
}

TstSummary summarize(const Tst& tst) {
  TstSummary s;
  s.nodes = tst.size();
  s.fully_expanded = tst.fully_expanded();
  Stn stn;
  build_tst_network(tst, stn);
  s.constraints = stn.num_constraints();
  const StnResult r = stn.check();
  s.consistent = r.consistent;
  if (!r.consistent) s.witness = stn.describe_witness(r.witness);
  return s;
}

}  // namespace tstsim::tst
