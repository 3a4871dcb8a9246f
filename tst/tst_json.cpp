#include "tst/tst_json.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/json_fields.h"
#include "common/json_input.h"
#include "tst/time_text.h"

namespace tstsim::tst {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "tstsim-tst/1";

TimeBounds bounds_from_json(const json& j, const std::string& where) {
  TimeBounds b;
  if (j.is_null()) return b;
  if (j.is_object()) {
    only_keys(j, where, {"min", "max"});
    if (j.contains("min")) b.min = duration_from_json(j["min"], where + "/min");
    if (j.contains("max")) b.max = duration_from_json(j["max"], where + "/max");
    return b;
  }
  const std::int64_t v = duration_from_json(j, where);
  b.min = b.max = v;
  return b;
}

json bounds_to_json(const TimeBounds& b) {
  if (b.min && b.max && *b.min == *b.max) return format_duration(*b.min);
  json j = json::object();
  if (b.min) j["min"] = format_duration(*b.min);
  if (b.max) j["max"] = format_duration(*b.max);
  return j;
}

Param param_from_json(const json& j, const std::string& where) {
  if (j.is_null()) return Param::open();
  if (j.is_number()) return Param::of_number(number_at(j, where));
  if (j.is_string()) return Param::of_text(j.get<std::string>());
  if (j.is_object()) {
    only_keys(j, where, {"min", "max"});
    const double lo = number_at(require_key(j, "min", where), where + "/min");
    const double hi = number_at(require_key(j, "max", where), where + "/max");
    if (lo > hi) throw InputError(where, "min is greater than max");
    return Param::of_range(lo, hi);
  }
  if (j.is_array() && !j.empty()) {
    if (j[0].is_number()) {
      std::vector<double> p;
      for (std::size_t i = 0; i < j.size(); ++i) {
        p.push_back(number_at(j[i], where + "/" + std::to_string(i)));
      }
      if (p.size() != 2 && p.size() != 3) {
        throw InputError(where, "expected a point [x, y] or [x, y, z] (m)");
      }
      return Param::of_point(std::move(p));
    }
    std::vector<Point2> poly;
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string w = where + "/" + std::to_string(i);
      if (!j[i].is_array() || j[i].size() != 2) throw InputError(w, "expected a vertex [x, y] (m)");
      poly.push_back({number_at(j[i][0], w + "/0"), number_at(j[i][1], w + "/1")});
    }
    if (poly.size() < 3) throw InputError(where, "a polygon needs at least 3 vertices");
    return Param::of_polygon(std::move(poly));
  }
  throw InputError(where,
                   "expected null (open), a number, a string, a point [x, y(, z)], a polygon "
                   "[[x, y], ...] or {\"min\": a, \"max\": b}; got " +
                       json_type_phrase(j));
}

json param_to_json(const Param& p) {
  switch (p.kind) {
    case Param::Kind::kOpen:
      return nullptr;
    case Param::Kind::kNumber:
      return p.number;
    case Param::Kind::kText:
      return p.text;
    case Param::Kind::kPoint:
      return p.point;
    case Param::Kind::kPolygon: {
      json a = json::array();
      for (const Point2& v : p.polygon) a.push_back({v.x, v.y});
      return a;
    }
    case Param::Kind::kRange:
      return {{"min", p.min}, {"max", p.max}};
  }
  return nullptr;
}

/// Largest coalition size accepted in a file.
constexpr std::int64_t kMaxCoalitionSize = 1000;

Coalition coalition_from_json(const json& j, const std::string& where) {
  (void)object_at(j, where, "a coalition object {\"covers\": [...], \"size\": {...}}");
  only_keys(j, where, {"covers", "size"});
  Coalition c;
  const std::string wc = where + "/covers";
  const json& covers = require_key(j, "covers", where);
  (void)array_at(covers, wc, "an array of capability names");
  if (covers.empty())
    throw InputError(wc, "expected at least one capability for the members to cover");
  for (std::size_t k = 0; k < covers.size(); ++k) {
    const std::string wk = wc + "/" + std::to_string(k);
    std::string cap = string_at(covers[k], wk);
    if (cap.empty()) throw InputError(wk, "expected a capability name, got an empty string");
    for (std::size_t e = 0; e < c.covers.size(); ++e) {
      if (c.covers[e] == cap) {
        throw InputError(wk, "duplicate capability '" + cap + "' (also at " + wc + "/" +
                                 std::to_string(e) + ")");
      }
    }
    c.covers.push_back(std::move(cap));
  }
  if (const json* size = present_key(j, "size")) {
    const std::string ws = where + "/size";
    (void)object_at(*size, ws, "a size object {\"min\": m, \"max\": n}");
    only_keys(*size, ws, {"min", "max"});
    if (const json* lo = present_key(*size, "min")) {
      c.min_size =
          static_cast<int>(integer_at(*lo, ws + "/min", 1, kMaxCoalitionSize, "a member count"));
    }
    if (const json* hi = present_key(*size, "max")) {
      c.max_size =
          static_cast<int>(integer_at(*hi, ws + "/max", 1, kMaxCoalitionSize, "a member count"));
      if (c.max_size < c.min_size) {
        throw InputError(ws + "/max", "max " + std::to_string(c.max_size) + " is less than min " +
                                          std::to_string(c.min_size));
      }
    }
  }
  return c;
}

json coalition_to_json(const Coalition& c) {
  json j;
  j["covers"] = c.covers;
  if (c.min_size != 1 || c.max_size != 0) {
    json size = json::object();
    if (c.min_size != 1) size["min"] = c.min_size;
    if (c.max_size != 0) size["max"] = c.max_size;
    j["size"] = size;
  }
  return j;
}

}  // namespace

std::int64_t duration_from_json(const json& j, const std::string& where) {
  const std::string expected =
      "expected a time: seconds as a number, or a string with a unit such as \"90s\", "
      "\"30min\", \"1.5h\"";
  if (j.is_number_integer()) {
    const auto s = j.get<std::int64_t>();
    if (s > kMaxTimeNs / 1'000'000'000 || s < -kMaxTimeNs / 1'000'000'000) {
      throw InputError(where, "time out of range (at most 10^6 s)");
    }
    return s * 1'000'000'000;
  }
  if (j.is_number()) {
    const double s = j.get<double>();
    if (!std::isfinite(s) || std::fabs(s) > 1e6) {
      throw InputError(where, "time out of range (at most 10^6 s)");
    }
    return std::llround(s * 1e9);
  }
  if (j.is_string()) {
    const auto v = parse_duration_text(j.get<std::string>());
    if (!v) throw InputError(where, "bad time \"" + j.get<std::string>() + "\" (" + expected + ")");
    return *v;
  }
  throw InputError(where, expected + "; got " + json_type_phrase(j));
}

Tst tst_from_json(const json& j, const std::string& where) {
  (void)object_at(j, where, "a TST object");
  only_keys(j, where, {"format", "nodes", "constraints"});
  if (j.contains("format") && string_at(j["format"], where + "/format") != kFormat) {
    throw InputError(where + "/format",
                     std::string("unsupported format (expected \"") + kFormat + "\")");
  }
  const json& nodes = require_key(j, "nodes", where);
  const std::string wn = where + "/nodes";
  if (!nodes.is_array() || nodes.empty()) {
    throw InputError(wn, "expected a non-empty array of nodes");
  }

  // Pass 1: identity and kind of every node.
  struct Raw {
    NodeId id;
    std::string name;
    NodeKind kind;
    std::vector<std::size_t> children;  // indices into `nodes`
    std::optional<std::size_t> parent;
  };
  std::vector<Raw> raw(nodes.size());
  std::map<NodeId, std::size_t> by_id;
  std::map<std::string, std::size_t> by_name;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const json& n = nodes[i];
    const std::string w = wn + "/" + std::to_string(i);
    (void)object_at(n, w, "a node object");
    only_keys(n, w,
              {"id", "name", "kind", "action", "children", "ts", "te", "params", "capabilities",
               "constraints", "coalition"});
    const auto idv = integer_at(require_key(n, "id", w), w + "/id", 0, kMaxNodeId, "a node id");
    raw[i].id = static_cast<NodeId>(idv);
    if (by_id.count(raw[i].id)) {
      throw InputError(w + "/id", "duplicate node id " + std::to_string(idv) + " (also at " + wn +
                                      "/" + std::to_string(by_id[raw[i].id]) + ")");
    }
    by_id[raw[i].id] = i;
    raw[i].name =
        n.contains("name") ? string_at(n["name"], w + "/name") : "N" + std::to_string(raw[i].id);
    if (!is_valid_node_name(raw[i].name)) {
      throw InputError(w + "/name", "node name '" + raw[i].name +
                                        "' is not valid (expected letters, digits and '_', not "
                                        "empty, not starting with a digit)");
    }
    if (by_name.count(raw[i].name)) {
      throw InputError(w + "/name", "duplicate node name '" + raw[i].name + "' (also at " + wn +
                                        "/" + std::to_string(by_name[raw[i].name]) + ")");
    }
    by_name[raw[i].name] = i;
    const std::string kind = string_at(require_key(n, "kind", w), w + "/kind");
    const auto k = node_kind_from_string(kind);
    if (!k) {
      throw InputError(w + "/kind", "unknown node kind '" + kind +
                                        "' (expected sequence, concurrent, action or goal)");
    }
    raw[i].kind = *k;
  }

  // Pass 2: the tree shape.
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string w = wn + "/" + std::to_string(i) + "/children";
    auto it = nodes[i].find("children");
    if (it == nodes[i].end()) continue;
    (void)array_at(*it, w, "an array of node names");
    if (!it->empty() && raw[i].kind != NodeKind::kSequence &&
        raw[i].kind != NodeKind::kConcurrent) {
      throw InputError(w, std::string("a ") + std::string(to_string(raw[i].kind)) +
                              " node is a leaf (expected no children)");
    }
    for (std::size_t c = 0; c < it->size(); ++c) {
      const std::string wc = w + "/" + std::to_string(c);
      const std::string name = string_at((*it)[c], wc);
      auto f = by_name.find(name);
      if (f == by_name.end()) throw InputError(wc, "unknown node '" + name + "'");
      if (f->second == i) throw InputError(wc, "a node cannot be its own child");
      if (raw[f->second].parent) {
        throw InputError(wc, "node '" + name + "' already has parent '" +
                                 raw[*raw[f->second].parent].name +
                                 "' (expected a tree: one parent per node)");
      }
      raw[f->second].parent = i;
      raw[i].children.push_back(f->second);
    }
  }
  std::optional<std::size_t> root;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i].parent) continue;
    if (root) {
      throw InputError(wn + "/" + std::to_string(i),
                       "node '" + raw[i].name + "' is nobody's child but '" + raw[*root].name +
                           "' is already the root (expected exactly one root)");
    }
    root = i;
  }
  if (!root) throw InputError(wn, "no root: every node is some node's child (a cycle)");

  Tst tst;
  std::vector<std::size_t> order;  // pre-order indices
  {
    std::vector<std::size_t> stack{*root};
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      order.push_back(i);
      for (auto it = raw[i].children.rbegin(); it != raw[i].children.rend(); ++it)
        stack.push_back(*it);
    }
  }
  if (order.size() != raw.size()) {
    std::vector<char> seen(raw.size(), 0);
    for (std::size_t i : order) seen[i] = 1;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (!seen[i]) {
        throw InputError(wn + "/" + std::to_string(i),
                         "node '" + raw[i].name + "' is not reachable from the root '" +
                             raw[*root].name + "' (a cycle of children)");
      }
    }
  }
  std::map<NodeId, std::size_t> index_of;  // NodeId -> index in `nodes`
  for (std::size_t i : order) {
    const json& n = nodes[i];
    const std::string w = wn + "/" + std::to_string(i);
    std::string action;
    if (n.contains("action")) action = string_at(n["action"], w + "/action");
    const NodeId parent = raw[i].parent ? raw[*raw[i].parent].id : kNoNode;
    try {
      tst.add_node_with_id(raw[i].id, parent, raw[i].kind, action, raw[i].name);
    } catch (const InputError& e) {
      throw InputError(w + "/name", e.detail());
    }
    index_of[raw[i].id] = i;
    Node& node = tst.node(raw[i].id);
    if (n.contains("ts")) node.ts = bounds_from_json(n["ts"], w + "/ts");
    if (n.contains("te")) node.te = bounds_from_json(n["te"], w + "/te");
    if (n.contains("params")) {
      const json& ps = n["params"];
      (void)object_at(ps, w + "/params", "an object of parameters");
      for (const auto& [key, value] : ps.items()) {
        const std::string wp = json_pointer_child(w + "/params", key);
        if (key == "ts" || key == "te")
          throw InputError(wp, "ts and te are node fields, not params");
        node.params[key] = param_from_json(value, wp);
      }
    }
    if (n.contains("capabilities")) {
      const json& cs = n["capabilities"];
      (void)array_at(cs, w + "/capabilities", "an array of strings");
      for (std::size_t k = 0; k < cs.size(); ++k) {
        node.capabilities.push_back(string_at(cs[k], w + "/capabilities/" + std::to_string(k)));
      }
    }
    if (n.contains("coalition")) {
      if (raw[i].kind != NodeKind::kAction) {
        throw InputError(w + "/coalition",
                         std::string("a coalition is only for action nodes (this is a ") +
                             std::string(to_string(raw[i].kind)) + " node)");
      }
      node.coalition = coalition_from_json(n["coalition"], w + "/coalition");
    }
  }
  // Constraints after all nodes exist (they name other nodes).
  for (std::size_t i : order) {
    const json& n = nodes[i];
    if (!n.contains("constraints")) continue;
    const std::string w = wn + "/" + std::to_string(i) + "/constraints";
    const json& cs = n["constraints"];
    (void)array_at(cs, w, "an array of constraint strings");
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::string wk = w + "/" + std::to_string(k);
      const TemporalConstraint c = tst.parse_constraint(string_at(cs[k], wk), raw[i].id, wk);
      tst.node(raw[i].id).constraints.push_back(normalized(c));
    }
  }
  if (j.contains("constraints")) {
    const std::string w = where + "/constraints";
    const json& cs = j["constraints"];
    (void)array_at(cs, w, "an array of constraint strings");
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::string wk = w + "/" + std::to_string(k);
      tst.add_tree_constraint(tst.parse_constraint(string_at(cs[k], wk), kNoNode, wk));
    }
  }
  // Tree constraint ids are 0..k-1 in file order here.
  tst.validate([&](NodeId node, std::string_view field, int index) {
    std::string w = node == kNoNode ? where : wn + "/" + std::to_string(index_of.at(node));
    if (!field.empty()) w += "/" + std::string(field);
    if (index >= 0) w += "/" + std::to_string(index);
    return w;
  });
  return tst;
}

json tst_to_json(const Tst& tst) {
  json j;
  j["format"] = kFormat;
  json nodes = json::array();
  for (NodeId id : tst.node_ids()) {
    const Node& n = tst.node(id);
    json o;
    o["id"] = n.id;
    o["name"] = n.name;
    o["kind"] = std::string(to_string(n.kind));
    if (!n.action.empty()) o["action"] = n.action;
    if (!n.children.empty()) {
      json ch = json::array();
      for (NodeId c : n.children) ch.push_back(tst.node(c).name);
      o["children"] = ch;
    }
    if (!n.ts.is_open()) o["ts"] = bounds_to_json(n.ts);
    if (!n.te.is_open()) o["te"] = bounds_to_json(n.te);
    if (!n.params.empty()) {
      json ps = json::object();
      for (const auto& [k, p] : n.params) ps[k] = param_to_json(p);
      o["params"] = ps;
    }
    if (!n.capabilities.empty()) o["capabilities"] = n.capabilities;
    if (n.coalition) o["coalition"] = coalition_to_json(*n.coalition);
    if (!n.constraints.empty()) {
      json cs = json::array();
      for (const auto& c : n.constraints) cs.push_back(tst.format_constraint(c, id));
      o["constraints"] = cs;
    }
    nodes.push_back(o);
  }
  j["nodes"] = nodes;
  if (!tst.tree_constraints().empty()) {
    json cs = json::array();
    for (const auto& [id, c] : tst.tree_constraints()) cs.push_back(tst.format_constraint(c));
    j["constraints"] = cs;
  }
  return j;
}

Tst load_tst_file(const std::string& path) {
  return tst_from_json(read_json_file(path, "a TST file (docs/tst-format.md)"), path + "#");
}

std::string tst_to_string(const Tst& tst) { return tst_to_json(tst).dump(2) + "\n"; }

void save_tst_file(const Tst& tst, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path, "cannot write file");
  out << tst_to_string(tst);
  if (!out) throw InputError(path, "write failed");
}

}  // namespace tstsim::tst
