#include "scenarios/scenario_rules.h"

#include <algorithm>
#include <set>

#include "common/error.h"
#include "common/json_input.h"

namespace tstsim::scenarios {
namespace {

using Kind = delegation::OperatorScriptStep::Kind;

std::string script_at(const std::string& where, std::size_t op, std::size_t step) {
  return where + "/operators/" + std::to_string(op) + "/script/" + std::to_string(step);
}

// The operators holding each platform at the start.
std::map<std::string, std::vector<std::string>> holders(const Scenario& s) {
  std::map<std::string, std::vector<std::string>> h;
  for (const auto& op : s.operators)
    for (const auto& p : op.platforms) h[p].push_back(op.name);
  return h;
}

std::string list(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
  return out;
}

}  // namespace

TstLocator::TstLocator(const nlohmann::json& tst_json, std::string nodes_at)
    : nodes_at_(std::move(nodes_at)) {
  const auto it = tst_json.find("nodes");
  if (it == tst_json.end() || !it->is_array()) return;
  for (std::size_t i = 0; i < it->size(); ++i) {
    const auto& n = (*it)[i];
    if (n.is_object() && n.contains("id") && n["id"].is_number_integer())
      index_[static_cast<tst::NodeId>(n["id"].get<std::int64_t>())] = i;
  }
}

std::string TstLocator::node(tst::NodeId n) const {
  const auto it = index_.find(n);
  return it == index_.end() ? nodes_at_ : nodes_at_ + "/" + std::to_string(it->second);
}

std::string TstLocator::param(tst::NodeId n, const std::string& key) const {
  return node(n) + "/params/" + key;
}

void check_node_speed_altitude(const tst::Tst& t, const TstLocator& at) {
  struct Bound {
    const char* key;
    double lo, hi;
    const char* unit;
  };
  // The same bounds as the platform fields they stand for (docs/world.md).
  static constexpr Bound kBounds[] = {{"speed", 0.1, 100, "m/s"}, {"altitude", 0, 10'000, "m"}};
  for (tst::NodeId id : t.node_ids()) {
    const auto& n = t.node(id);
    for (const Bound& b : kBounds) {
      const auto it = n.params.find(b.key);
      if (it == n.params.end()) continue;
      const tst::Param& p = it->second;
      const std::string w = at.param(id, b.key);
      const std::string range =
          "[" + format_bound(b.lo) + ", " + format_bound(b.hi) + "] " + b.unit;
      if (p.kind == tst::Param::Kind::kNumber) {
        if (!(p.number >= b.lo && p.number <= b.hi))
          throw InputError(w, "expected a number in " + range + ", got " + format_bound(p.number));
      } else if (p.kind == tst::Param::Kind::kRange) {
        if (!(p.min >= b.lo && p.max <= b.hi))
          throw InputError(w, "expected bounds within " + range + ", got {min " +
                                  format_bound(p.min) + ", max " + format_bound(p.max) + "}");
      } else if (p.kind != tst::Param::Kind::kOpen) {
        throw InputError(
            w, std::string("expected a number, {\"min\", \"max\"} or null (") + b.unit + ")");
      }
    }
  }
}

void check_boxes(const tst::Tst& t, const TstLocator& at) {
  struct Use {
    tst::NodeId node;
    std::string carrier;
  };
  std::map<std::string, Use> loaded, delivered;
  // Pre-order, so "the second one" is the later in the tree as written.
  for (tst::NodeId id : t.preorder()) {
    const auto& n = t.node(id);
    const bool load = n.action == "load-box", unload = n.action == "unload-deliver",
               direct = n.action == "deliver-box", fly = n.action == "fly-carrier";
    if (!load && !unload && !direct && !fly) continue;
    auto name_of = [&](const char* key) -> std::string {
      const auto it = n.params.find(key);
      if (it == n.params.end() || it->second.is_open()) return {};
      if (it->second.kind != tst::Param::Kind::kText)
        throw InputError(at.param(id, key), std::string("expected the ") + key +
                                                "'s name (a string) for " + n.action + " node " +
                                                n.name);
      return it->second.text;
    };
    const std::string carrier = name_of("carrier");
    if (fly) continue;
    const std::string box = name_of("box");
    if (box.empty()) continue;
    const std::string w = at.param(id, "box");
    if (load) {
      if (const auto it = loaded.find(box); it != loaded.end())
        throw InputError(w, "box '" + box + "' is loaded twice: also by " +
                                t.node(it->second.node).name + " (" + at.node(it->second.node) +
                                "); a box is loaded once");
      loaded[box] = {id, carrier};
    } else {
      if (const auto it = delivered.find(box); it != delivered.end())
        throw InputError(w, "box '" + box + "' is delivered twice: also by " +
                                t.node(it->second.node).name + " (" + at.node(it->second.node) +
                                "); a box is delivered once");
      delivered[box] = {id, carrier};
    }
  }
  for (const auto& [box, d] : delivered) {
    const auto& n = t.node(d.node);
    const auto l = loaded.find(box);
    const std::string w = at.param(d.node, "box");
    if (n.action == "unload-deliver") {
      if (l == loaded.end())
        throw InputError(w, "box '" + box + "' is unloaded by " + n.name +
                                " but never loaded: no load-box node loads it");
      if (!d.carrier.empty() && !l->second.carrier.empty() && d.carrier != l->second.carrier)
        throw InputError(at.param(d.node, "carrier"),
                         "box '" + box + "' is unloaded from carrier '" + d.carrier + "' by " +
                             n.name + " but loaded into carrier '" + l->second.carrier + "' by " +
                             t.node(l->second.node).name);
    } else if (l != loaded.end()) {
      throw InputError(w, "box '" + box + "' is delivered directly by " + n.name +
                              " (deliver-box) but also loaded into a carrier by " +
                              t.node(l->second.node).name + " (" + at.node(l->second.node) + ")");
    }
  }
}

void check_scripts(Scenario& s, const std::string& where) {
  const auto held = holders(s);
  for (std::size_t i = 0; i < s.operators.size(); ++i) {
    OperatorEntry& op = s.operators[i];
    std::set<std::string> team(op.platforms.begin(), op.platforms.end());
    for (std::size_t k = 0; k < op.script.size(); ++k) {
      auto& st = op.script[k];
      const std::string sw = script_at(where, i, k);
      if (st.kind == Kind::kBorrow) {
        if (team.count(st.platform))
          throw InputError(sw + "/platform", "platform '" + st.platform + "' is already in " +
                                                 op.name +
                                                 "'s team at this step (expected a "
                                                 "platform of another operator)");
        const auto h = held.find(st.platform);
        std::vector<std::string> others;
        if (h != held.end())
          for (const auto& o : h->second)
            if (o != op.name) others.push_back(o);
        if (st.from.empty()) {
          if (others.empty())
            throw InputError(sw + "/platform", "no other operator holds platform '" + st.platform +
                                                   "' (name the lender in \"from\")");
          st.from = others.front();
        } else if (st.from == op.name) {
          throw InputError(sw + "/from", "operator " + op.name +
                                             " cannot borrow from itself (expected the operator "
                                             "holding '" +
                                             st.platform + "')");
        } else if (std::find(others.begin(), others.end(), st.from) == others.end()) {
          throw InputError(sw + "/from", "operator " + st.from + " does not hold platform '" +
                                             st.platform + "' (" +
                                             (h == held.end() ? std::string("no operator holds it")
                                                              : "held by " + list(h->second)) +
                                             ")");
        }
        team.insert(st.platform);
      } else if (st.kind == Kind::kWithdraw) {
        if (!team.count(st.platform))
          throw InputError(sw + "/platform", "platform '" + st.platform + "' is not in " + op.name +
                                                 "'s team at this step (nothing to "
                                                 "withdraw)");
        team.erase(st.platform);
      }
    }
  }
}

void check_fault_targets(const Scenario& s, const std::string& where) {
  // The team a fault can hit: available platforms and those a script borrows.
  std::set<std::string> team;
  for (const auto& f : s.fleet)
    if (f.available) team.insert(f.model.name);
  for (const auto& op : s.operators)
    for (const auto& st : op.script)
      if (st.kind == Kind::kBorrow) team.insert(st.platform);
  auto platform = [&](const std::string& name, const std::string& w) {
    if (team.count(name)) return;
    if (s.find_platform(name))
      throw InputError(w, "platform '" + name +
                              "' is not in the team (available: false and "
                              "never borrowed): a fault cannot hit it");
    throw InputError(w, "unknown platform '" + name + "' (expected a platform of the fleet)");
  };
  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    const FaultSpec& f = s.faults[i];
    const std::string w = where + "/faults/" + std::to_string(i) + "/target";
    switch (info(f.kind).target) {
      case FaultTarget::kPlatform:
        platform(f.target, w);
        break;
      case FaultTarget::kPair: {
        const auto dash = f.target.find('-');
        if (dash == std::string::npos)
          throw InputError(w, "expected \"A-B\": the two platforms the partition separates, got '" +
                                  f.target + "'");
        const std::string a = f.target.substr(0, dash), b = f.target.substr(dash + 1);
        platform(a, w);
        platform(b, w);
        if (a == b) throw InputError(w, "a partition separates two different platforms");
        break;
      }
      case FaultTarget::kLinks:
        if (f.target != "*" && !s.find_platform(f.target) && !s.find_operator(f.target))
          throw InputError(w, "unknown " + std::string(to_string(f.kind)) + " target '" + f.target +
                                  "' (expected \"*\", a platform or an operator)");
        break;
      case FaultTarget::kEveryone:
        if (f.target != "*")
          throw InputError(w, "a " + std::string(to_string(f.kind)) +
                                  " hits everyone: expected no target (or \"*\")");
        break;
    }
  }
}

}  // namespace tstsim::scenarios
