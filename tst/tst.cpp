#include "tst/tst.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "common/error.h"
#include "tst/action_types.h"
#include "tst/time_text.h"
#include "tst/tst_network.h"

namespace tstsim::tst {
namespace {

Relation flipped(Relation r) {
  switch (r) {
    case Relation::kLessEq:
      return Relation::kGreaterEq;
    case Relation::kGreaterEq:
      return Relation::kLessEq;
    case Relation::kEqual:
      return Relation::kEqual;
  }
  return r;
}

const char* relation_text(Relation r) {
  switch (r) {
    case Relation::kLessEq:
      return "<=";
    case Relation::kGreaterEq:
      return ">=";
    case Relation::kEqual:
      return "==";
  }
  return "?";
}

std::string default_where(const Tst& t, NodeId n, std::string_view field, int index) {
  std::string w = "tst";
  if (n != kNoNode && t.contains(n)) w += " node " + t.node(n).name;
  if (!field.empty()) w += " " + std::string(field);
  if (index >= 0) w += "[" + std::to_string(index) + "]";
  return w;
}

}  // namespace

std::string_view to_string(NodeKind kind) {
  switch (kind) {
    case NodeKind::kSequence:
      return "sequence";
    case NodeKind::kConcurrent:
      return "concurrent";
    case NodeKind::kAction:
      return "action";
    case NodeKind::kGoal:
      return "goal";
  }
  return "?";
}

std::optional<NodeKind> node_kind_from_string(std::string_view text) {
  if (text == "sequence" || text == "S") return NodeKind::kSequence;
  if (text == "concurrent" || text == "C") return NodeKind::kConcurrent;
  if (text == "action") return NodeKind::kAction;
  if (text == "goal") return NodeKind::kGoal;
  return std::nullopt;
}

Param Param::of_number(double v) {
  Param p;
  p.kind = Kind::kNumber;
  p.number = v;
  return p;
}
Param Param::of_text(std::string v) {
  Param p;
  p.kind = Kind::kText;
  p.text = std::move(v);
  return p;
}
Param Param::of_point(std::vector<double> v) {
  Param p;
  p.kind = Kind::kPoint;
  p.point = std::move(v);
  return p;
}
Param Param::of_polygon(std::vector<Point2> v) {
  Param p;
  p.kind = Kind::kPolygon;
  p.polygon = std::move(v);
  return p;
}
Param Param::of_range(double lo, double hi) {
  Param p;
  p.kind = Kind::kRange;
  p.min = lo;
  p.max = hi;
  return p;
}

TemporalConstraint TemporalConstraint::precedence(TimeRef a, TimeRef b) {
  return normalized({a, b, Relation::kLessEq, 0});
}
TemporalConstraint TemporalConstraint::same_time(TimeRef a, TimeRef b) {
  return normalized({a, b, Relation::kEqual, 0});
}
TemporalConstraint TemporalConstraint::max_gap(TimeRef a, TimeRef b, std::int64_t gap_ns) {
  return normalized({b, a, Relation::kLessEq, gap_ns});
}

TemporalConstraint normalized(TemporalConstraint c) {
  if (c.plus.is_origin() && !c.minus.is_origin()) {
    std::swap(c.plus, c.minus);
    c.rel = flipped(c.rel);
    c.bound_ns = -c.bound_ns;
  }
  // A pure order between two time points reads "a <= b" ("b >= a" is swapped).
  if (!c.minus.is_origin() && c.rel == Relation::kGreaterEq && c.bound_ns == 0) {
    std::swap(c.plus, c.minus);
    c.rel = Relation::kLessEq;
    c.bound_ns = -c.bound_ns;
  }
  return c;
}

std::vector<std::string> default_capabilities(std::string_view action_type) {
  std::vector<std::string> out;
  if (const ActionType* a = find_action_type(action_type)) {
    for (std::string_view c : a->capabilities)
      if (!c.empty()) out.emplace_back(c);
  }
  return out;
}

bool is_valid_node_name(std::string_view name) {
  if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
  });
}

bool is_known_action_type(std::string_view action_type) {
  return find_action_type(action_type) != nullptr;
}

// ---- building and editing ----

NodeId Tst::new_id() { return static_cast<NodeId>(nodes_.size()); }

void Tst::check_name_free(const std::string& name, const std::string& where) const {
  if (!is_valid_node_name(name)) {
    throw InputError(where, "node name '" + name +
                                "' is not valid (expected letters, digits and '_', not starting "
                                "with a digit)");
  }
  if (by_name_.count(name) != 0) {
    throw InputError(where, "duplicate node name '" + name + "'");
  }
}

NodeId Tst::add_node_with_id(NodeId id, NodeId parent, NodeKind kind, std::string action,
                             std::string name) {
  const std::string where = "tst node " + (name.empty() ? "N" + std::to_string(id) : name);
  if (id < 0 || id > kMaxNodeId) {
    throw InputError(where, "node id " + std::to_string(id) + " out of range (expected 0.." +
                                std::to_string(kMaxNodeId) + ")");
  }
  if (contains(id)) throw InputError(where, "duplicate node id " + std::to_string(id));
  if (name.empty()) name = "N" + std::to_string(id);
  check_name_free(name, where);
  if (parent == kNoNode) {
    if (root_ != kNoNode) {
      throw InputError(where, "the tree already has a root (" + node(root_).name + ")");
    }
  } else {
    if (!contains(parent)) throw InputError(where, "parent node does not exist");
    if (!node(parent).is_composite()) {
      throw InputError(where, "parent " + node(parent).name +
                                  " is not a sequence or concurrent node (only they have "
                                  "children)");
    }
  }
  if (static_cast<std::size_t>(id) >= nodes_.size()) nodes_.resize(id + 1);
  Node n;
  n.id = id;
  n.name = name;
  n.kind = kind;
  n.action = std::move(action);
  n.parent = parent;
  nodes_[id] = std::move(n);
  by_name_[name] = id;
  ++count_;
  if (parent == kNoNode) {
    root_ = id;
  } else {
    node(parent).children.push_back(id);
  }
  return id;
}

NodeId Tst::add_root(NodeKind kind, std::string action, std::string name) {
  return add_node_with_id(new_id(), kNoNode, kind, std::move(action), std::move(name));
}

NodeId Tst::add_node(NodeId parent, NodeKind kind, std::string action, std::string name,
                     std::optional<std::size_t> position) {
  TSTSIM_DEMAND_MSG(parent != kNoNode, "use add_root for the root");
  const NodeId id = add_node_with_id(new_id(), parent, kind, std::move(action), std::move(name));
  if (position) {
    auto& ch = node(parent).children;
    const std::size_t pos = std::min(*position, ch.size() - 1);
    ch.pop_back();
    ch.insert(ch.begin() + static_cast<std::ptrdiff_t>(pos), id);
  }
  return id;
}

NodeId Tst::add_action(NodeId parent, std::string action_type, std::string name) {
  return add_node(parent, NodeKind::kAction, std::move(action_type), std::move(name));
}

void Tst::remove_subtree(NodeId n) {
  TSTSIM_DEMAND(contains(n));
  const std::vector<NodeId> doomed = subtree(n);
  const std::set<NodeId> gone(doomed.begin(), doomed.end());
  const NodeId parent = node(n).parent;
  if (parent != kNoNode) {
    auto& ch = node(parent).children;
    ch.erase(std::find(ch.begin(), ch.end(), n));
  } else {
    root_ = kNoNode;
  }
  for (auto it = tree_constraints_.begin(); it != tree_constraints_.end();) {
    const auto& c = it->second;
    const bool refers = (!c.plus.is_origin() && gone.count(c.plus.node)) ||
                        (!c.minus.is_origin() && gone.count(c.minus.node));
    it = refers ? tree_constraints_.erase(it) : std::next(it);
  }
  for (NodeId d : doomed) {
    by_name_.erase(nodes_[d]->name);
    nodes_[d].reset();
    --count_;
  }
}

NodeId Tst::replace_branch(NodeId old_root, const Tst& branch) {
  TSTSIM_DEMAND(contains(old_root));
  TSTSIM_DEMAND(!branch.empty());
  const NodeId parent = node(old_root).parent;
  std::size_t position = 0;
  if (parent != kNoNode) {
    const auto& ch = node(parent).children;
    position = static_cast<std::size_t>(std::find(ch.begin(), ch.end(), old_root) - ch.begin());
  }
  remove_subtree(old_root);

  std::map<NodeId, NodeId> remap;
  auto map_ref = [&](TimeRef r) {
    if (!r.is_origin()) r.node = remap.at(r.node);
    return r;
  };
  // Copy in pre-order so parents exist before their children.
  for (NodeId b : branch.preorder()) {
    const Node& src = branch.node(b);
    const NodeId new_parent = src.parent == kNoNode ? parent : remap.at(src.parent);
    const NodeId id = new_id();
    std::string name = src.name;
    if (by_name_.count(name)) {
      name = "N" + std::to_string(id);
      for (int k = 1; by_name_.count(name); ++k)
        name = "N" + std::to_string(id) + "_" + std::to_string(k);
    }
    add_node_with_id(id, new_parent, src.kind, src.action, name);
    remap[b] = id;
    Node& dst = node(id);
    dst.ts = src.ts;
    dst.te = src.te;
    dst.params = src.params;
    dst.capabilities = src.capabilities;
    dst.coalition = src.coalition;
    for (TemporalConstraint c : src.constraints) {
      c.plus = map_ref(c.plus);
      c.minus = map_ref(c.minus);
      dst.constraints.push_back(c);
    }
  }
  const NodeId new_root = remap.at(branch.root());
  if (parent != kNoNode) {
    auto& ch = node(parent).children;
    ch.pop_back();
    ch.insert(ch.begin() + static_cast<std::ptrdiff_t>(std::min(position, ch.size())), new_root);
  }
  for (const auto& [id, c] : branch.tree_constraints()) {
    add_tree_constraint({map_ref(c.plus), map_ref(c.minus), c.rel, c.bound_ns});
  }
  return new_root;
}

bool Tst::contains(NodeId n) const {
  return n >= 0 && static_cast<std::size_t>(n) < nodes_.size() && nodes_[n].has_value();
}

const Node& Tst::node(NodeId n) const {
  TSTSIM_DEMAND_MSG(contains(n), "no such TST node");
  return *nodes_[n];
}

Node& Tst::node(NodeId n) {
  TSTSIM_DEMAND_MSG(contains(n), "no such TST node");
  return *nodes_[n];
}

std::optional<NodeId> Tst::find(std::string_view name) const {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

std::vector<NodeId> Tst::node_ids() const {
  std::vector<NodeId> ids;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i]) ids.push_back(static_cast<NodeId>(i));
  }
  return ids;
}

std::vector<NodeId> Tst::subtree(NodeId n) const {
  std::vector<NodeId> out;
  std::vector<NodeId> stack{n};
  while (!stack.empty()) {
    const NodeId x = stack.back();
    stack.pop_back();
    out.push_back(x);
    const auto& ch = node(x).children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
  }
  return out;
}

std::vector<NodeId> Tst::preorder() const {
  return root_ == kNoNode ? std::vector<NodeId>{} : subtree(root_);
}

bool Tst::is_ancestor(NodeId a, NodeId b) const {
  for (NodeId x = node(b).parent; x != kNoNode; x = node(x).parent) {
    if (x == a) return true;
  }
  return false;
}

bool Tst::fully_expanded() const {
  for (const auto& n : nodes_) {
    if (n && n->kind == NodeKind::kGoal) return false;
  }
  return true;
}

std::vector<std::string> Tst::required_capabilities(NodeId n) const {
  const Node& x = node(n);
  if (!x.capabilities.empty()) return x.capabilities;
  if (x.kind != NodeKind::kAction) return {};
  return default_capabilities(x.action);
}

void Tst::set_param(NodeId n, std::string name, Param value) {
  node(n).params[std::move(name)] = std::move(value);
}

void Tst::set_time_bounds(NodeId n, TimePoint point, TimeBounds bounds) {
  (point == TimePoint::kStart ? node(n).ts : node(n).te) = bounds;
}

void Tst::rename(NodeId n, std::string name) {
  if (node(n).name == name) return;
  check_name_free(name, "tst node " + node(n).name);
  by_name_.erase(node(n).name);
  by_name_[name] = n;
  node(n).name = std::move(name);
}

void Tst::add_node_constraint(NodeId n, TemporalConstraint c) {
  c = normalized(c);
  auto own = [n](const TimeRef& r) { return r.is_origin() || r.node == n; };
  if (!own(c.plus) || !own(c.minus)) {
    throw InputError("tst node " + node(n).name,
                     "a node constraint may refer only to the node's own ts/te (use a tree "
                     "constraint between nodes)");
  }
  node(n).constraints.push_back(c);
}

void Tst::remove_node_constraint(NodeId n, std::size_t index) {
  auto& cs = node(n).constraints;
  TSTSIM_DEMAND(index < cs.size());
  cs.erase(cs.begin() + static_cast<std::ptrdiff_t>(index));
}

TreeConstraintId Tst::add_tree_constraint(TemporalConstraint c) {
  c = normalized(c);
  for (const TimeRef* r : {&c.plus, &c.minus}) {
    TSTSIM_DEMAND_MSG(r->is_origin() || contains(r->node), "tree constraint names a missing node");
  }
  const TreeConstraintId id = next_tree_constraint_++;
  tree_constraints_[id] = c;
  return id;
}

bool Tst::remove_tree_constraint(TreeConstraintId id) { return tree_constraints_.erase(id) > 0; }

TreeConstraintId Tst::add_deadline(std::int64_t deadline_ns) {
  TSTSIM_DEMAND(root_ != kNoNode);
  return add_tree_constraint(
      {TimeRef::te(root_), TimeRef::origin(), Relation::kLessEq, deadline_ns});
}

bool Tst::operator==(const Tst& other) const {
  if (root_ != other.root_ || count_ != other.count_) return false;
  if (tree_constraints_.size() != other.tree_constraints_.size()) return false;
  // Tree constraints compare by content in id order (ids are renumbered on save/load).
  auto a = tree_constraints_.begin();
  for (auto b = other.tree_constraints_.begin(); b != other.tree_constraints_.end(); ++a, ++b) {
    if (!(a->second == b->second)) return false;
  }
  const std::size_t n = std::max(nodes_.size(), other.nodes_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const bool ha = i < nodes_.size() && nodes_[i];
    const bool hb = i < other.nodes_.size() && other.nodes_[i];
    if (ha != hb) return false;
    if (ha && !(*nodes_[i] == *other.nodes_[i])) return false;
  }
  return true;
}

// ---- constraint text ----

std::string Tst::format_ref(const TimeRef& r) const {
  if (r.is_origin()) return "origin";
  return node(r.node).name + (r.point == TimePoint::kStart ? ".ts" : ".te");
}

std::string Tst::format_constraint(const TemporalConstraint& in, NodeId context) const {
  const TemporalConstraint c = normalized(in);
  auto ref = [&](const TimeRef& r) {
    if (!r.is_origin() && r.node == context)
      return std::string(r.point == TimePoint::kStart ? "ts" : "te");
    return format_ref(r);
  };
  const std::string rel = relation_text(c.rel);
  if (c.minus.is_origin()) {
    if (c.plus.is_origin()) return "origin " + rel + " " + format_duration(c.bound_ns);
    return ref(c.plus) + " " + rel + " " + format_duration(c.bound_ns);
  }
  if (c.bound_ns == 0) return ref(c.plus) + " " + rel + " " + ref(c.minus);
  return ref(c.plus) + " - " + ref(c.minus) + " " + rel + " " + format_duration(c.bound_ns);
}

TemporalConstraint Tst::parse_constraint(std::string_view text, NodeId context,
                                         const std::string& where) const {
  // Linear form: sum of coef * time point + constant on each side.
  struct Linear {
    std::map<std::pair<NodeId, int>, int> coef;  // (node, point) -> coefficient
    __int128 constant = 0;
  };
  const std::string expected =
      " (expected e.g. \"N2.te <= N4.ts\", \"te - ts <= 30min\", \"N1.ts == N2.ts\")";
  std::size_t i = 0;
  auto skip = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  };
  auto fail = [&](const std::string& why) -> InputError {
    return InputError(where, why + " in constraint \"" + std::string(text) + "\"" + expected);
  };
  auto parse_side = [&](Linear& side) {
    int sign = 1;
    bool first = true;
    for (;;) {
      skip();
      if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
        sign = text[i] == '-' ? -1 : 1;
        ++i;
        skip();
      } else if (!first) {
        return;
      }
      first = false;
      if (i >= text.size()) throw fail("missing term");
      const std::size_t start = i;
      if (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.') {
        while (i < text.size() &&
               (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '.'))
          ++i;
        const auto d = parse_duration_text(text.substr(start, i - start));
        if (!d) throw fail("bad duration '" + std::string(text.substr(start, i - start)) + "'");
        side.constant += sign * static_cast<__int128>(*d);
      } else if (std::isalpha(static_cast<unsigned char>(text[i])) || text[i] == '_') {
        while (i < text.size() && (std::isalnum(static_cast<unsigned char>(text[i])) ||
                                   text[i] == '_' || text[i] == '.'))
          ++i;
        const std::string_view tok = text.substr(start, i - start);
        std::string_view name;
        std::string_view point = tok;
        if (const auto dot = tok.rfind('.'); dot != std::string_view::npos) {
          name = tok.substr(0, dot);
          point = tok.substr(dot + 1);
        }
        if (name.empty() && point == "origin") {
          continue;  // the origin is 0
        }
        if (point != "ts" && point != "te") {
          throw fail("bad time point '" + std::string(tok) + "' (expected NAME.ts or NAME.te)");
        }
        NodeId n = context;
        if (!name.empty()) {
          const auto found = find(name);
          if (!found) throw fail("unknown node '" + std::string(name) + "'");
          n = *found;
        } else if (context == kNoNode) {
          throw fail("'" + std::string(tok) + "' needs a node name here");
        }
        side.coef[{n, point == "ts" ? 0 : 1}] += sign;
      } else {
        throw fail(std::string("unexpected '") + text[i] + "'");
      }
    }
  };
  Linear lhs, rhs;
  parse_side(lhs);
  skip();
  Relation rel;
  const std::string_view op = text.substr(i, 2);
  if (op == "<=") {
    rel = Relation::kLessEq;
  } else if (op == ">=") {
    rel = Relation::kGreaterEq;
  } else if (op == "==") {
    rel = Relation::kEqual;
  } else {
    throw fail("missing relation <=, >= or ==");
  }
  i += 2;
  parse_side(rhs);
  skip();
  if (i != text.size()) throw fail("trailing text '" + std::string(text.substr(i)) + "'");
  // lhs - rhs REL 0  =>  vars(lhs) - vars(rhs) REL rhs.const - lhs.const
  std::map<std::pair<NodeId, int>, int> coef = lhs.coef;
  for (const auto& [k, v] : rhs.coef) coef[k] -= v;
  const __int128 bound = rhs.constant - lhs.constant;
  std::vector<std::pair<std::pair<NodeId, int>, int>> terms;
  for (const auto& [k, v] : coef) {
    if (v != 0) terms.push_back({k, v});
  }
  auto to_ref = [](const std::pair<NodeId, int>& k) {
    return TimeRef{k.first, k.second == 0 ? TimePoint::kStart : TimePoint::kEnd};
  };
  if (bound > kMaxTimeNs || bound < -kMaxTimeNs) throw fail("bound out of range");
  TemporalConstraint c;
  c.rel = rel;
  c.bound_ns = static_cast<std::int64_t>(bound);
  if (terms.size() == 2 && terms[0].second * terms[1].second == -1) {
    const auto& pos = terms[0].second == 1 ? terms[0] : terms[1];
    const auto& neg = terms[0].second == 1 ? terms[1] : terms[0];
    c.plus = to_ref(pos.first);
    c.minus = to_ref(neg.first);
  } else if (terms.size() == 1 && (terms[0].second == 1 || terms[0].second == -1)) {
    c.plus = to_ref(terms[0].first);
    c.minus = TimeRef::origin();
    if (terms[0].second == -1) {
      c.rel = flipped(c.rel);
      c.bound_ns = -c.bound_ns;
    }
  } else {
    throw fail("not a difference constraint between at most two time points");
  }
  return normalized(c);
}

// ---- validation ----

namespace {

/// The coalition rules of validate(): on an action node, covers non-empty and distinct, size
/// 1 <= min and (max 0 or min <= max). `where(field, index)` locates the error.
template <class Where>
void validate_coalition(const Node& n, const Where& where) {
  const Coalition& c = *n.coalition;
  if (n.kind != NodeKind::kAction) {
    throw InputError(where("coalition", -1),
                     std::string("a coalition is only for action nodes (this is a ") +
                         std::string(to_string(n.kind)) + " node)");
  }
  if (c.covers.empty()) {
    throw InputError(where("coalition/covers", -1),
                     "expected at least one capability for the members to cover");
  }
  for (std::size_t k = 0; k < c.covers.size(); ++k) {
    if (c.covers[k].empty()) {
      throw InputError(where("coalition/covers", static_cast<int>(k)),
                       "expected a capability name, got an empty string");
    }
    for (std::size_t e = 0; e < k; ++e) {
      if (c.covers[e] == c.covers[k]) {
        throw InputError(
            where("coalition/covers", static_cast<int>(k)),
            "duplicate capability '" + c.covers[k] + "' (also at index " + std::to_string(e) + ")");
      }
    }
  }
  if (c.min_size < 1) {
    throw InputError(where("coalition/size/min", -1),
                     "expected at least 1 member, got " + std::to_string(c.min_size));
  }
  if (c.max_size < 0) {
    throw InputError(
        where("coalition/size/max", -1),
        "expected a maximum >= 1 (or 0: no maximum), got " + std::to_string(c.max_size));
  }
  if (c.max_size != 0 && c.max_size < c.min_size) {
    throw InputError(
        where("coalition/size/max", -1),
        "max " + std::to_string(c.max_size) + " is less than min " + std::to_string(c.min_size));
  }
}

}  // namespace

void Tst::validate() const {
  validate([this](NodeId n, std::string_view field, int index) {
    return default_where(*this, n, field, index);
  });
}

void Tst::validate(const Locator& where) const {
  if (root_ == kNoNode) throw InputError(where(kNoNode, "nodes", -1), "expected a root node");
  for (NodeId id : node_ids()) {
    const Node& n = node(id);
    if (n.is_composite()) {
      if (n.children.empty()) {
        throw InputError(
            where(id, "children", -1),
            std::string("a ") + std::string(to_string(n.kind)) + " node needs at least one child");
      }
      if (!n.action.empty()) {
        throw InputError(where(id, "action", -1), "only action and goal nodes have an action type");
      }
    } else {
      if (!n.children.empty()) {
        throw InputError(where(id, "children", -1), std::string("a ") +
                                                        std::string(to_string(n.kind)) +
                                                        " node is a leaf (expected no children)");
      }
      if (n.kind == NodeKind::kAction) {
        if (n.action.empty()) {
          throw InputError(where(id, "action", -1), "an action node needs an action type");
        }
        if (!is_known_action_type(n.action) && n.capabilities.empty()) {
          throw InputError(where(id, "action", -1),
                           "unknown action type '" + n.action +
                               "' (expected fly-to, scan-area, load-box, fly-carrier, "
                               "unload-deliver, deliver-box, or give \"capabilities\")");
        }
      }
    }
    if (n.coalition)
      validate_coalition(
          n, [&](std::string_view field, int index) { return where(id, field, index); });
    for (const auto& [b, field] : {std::pair{&n.ts, "ts"}, std::pair{&n.te, "te"}}) {
      if ((b->min && *b->min < 0) || (b->max && *b->max < 0)) {
        throw InputError(where(id, field, -1),
                         "times are counted from mission start (expected >= 0)");
      }
      if (b->min && b->max && *b->min > *b->max) {
        throw InputError(where(id, field, -1), "min is greater than max");
      }
    }
    if (n.ts.min && n.te.max && *n.te.max < *n.ts.min) {
      throw InputError(where(id, "te", -1), "negative duration: te max " +
                                                format_duration(*n.te.max) + " is before ts min " +
                                                format_duration(*n.ts.min));
    }
    for (std::size_t k = 0; k < n.constraints.size(); ++k) {
      const TemporalConstraint c = normalized(n.constraints[k]);
      const bool own =
          (c.plus.is_origin() || c.plus.node == id) && (c.minus.is_origin() || c.minus.node == id);
      if (!own) {
        throw InputError(where(id, "constraints", static_cast<int>(k)),
                         "a node constraint may refer only to the node's own ts/te");
      }
      // te - ts <= c < 0 (or ts - te >= c > 0): the node would end before it starts.
      const bool dur = !c.minus.is_origin() && c.plus.point != c.minus.point;
      if (dur) {
        const std::int64_t upper_te_minus_ts =
            c.plus.point == TimePoint::kEnd
                ? (c.rel == Relation::kGreaterEq ? kMaxTimeNs : c.bound_ns)
                : (c.rel == Relation::kLessEq ? kMaxTimeNs : -c.bound_ns);
        if (upper_te_minus_ts < 0) {
          throw InputError(where(id, "constraints", static_cast<int>(k)),
                           "negative duration: te - ts would be at most " +
                               format_duration(upper_te_minus_ts) + " (expected >= 0)");
        }
      }
    }
  }
  if (const auto cycle = find_precedence_cycle(*this)) {
    const ConstraintOrigin* pick = nullptr;
    for (const ConstraintOrigin& o : cycle->constraints) {
      if (o.kind == ConstraintOrigin::Kind::kTreeConstraint) {
        pick = &o;
        break;
      }
    }
    if (!pick) {
      for (const ConstraintOrigin& o : cycle->constraints) {
        if (o.kind == ConstraintOrigin::Kind::kNodeConstraint) {
          pick = &o;
          break;
        }
      }
    }
    std::string loc;
    if (pick && pick->kind == ConstraintOrigin::Kind::kTreeConstraint) {
      loc = where(kNoNode, "constraints", pick->index);
    } else if (pick) {
      loc = where(pick->node, "constraints", pick->index);
    } else {
      loc = where(root_, "children", -1);
    }
    throw InputError(loc, "precedence cycle through the structure: " + cycle->text);
  }
}

}  // namespace tstsim::tst
