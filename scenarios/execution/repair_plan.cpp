#include "scenarios/execution/repair_plan.h"

#include <algorithm>

#include "tst/action_types.h"
#include "vehicles/cost/cost_model.h"

namespace tstsim::scenarios {
namespace {

using tst::NodeId;
using tst::NodeStatus;

std::string text_of(const tst::Node& n, const char* key) {
  auto it = n.params.find(key);
  if (it == n.params.end() || it->second.kind != tst::Param::Kind::kText) return {};
  return it->second.text;
}

bool terminal(NodeStatus st) {
  return st == NodeStatus::kSucceeded || st == NodeStatus::kFailed || st == NodeStatus::kAborted;
}

}  // namespace

NodeStatus status_of(const NodeStatuses& s, NodeId n) {
  auto it = s.find(n);
  return it == s.end() ? NodeStatus::kPending : it->second;
}

std::map<NodeId, std::string> impossible_nodes(const tst::Tst& tst, const NodeStatuses& status,
                                               const RepairSituation& s) {
  std::map<NodeId, std::string> impossible;
  for (NodeId n : tst.preorder()) {
    const auto& nd = tst.node(n);
    const NodeStatus st = status_of(status, n);
    if (nd.is_composite() || st == NodeStatus::kSucceeded || st == NodeStatus::kRunning ||
        st == NodeStatus::kAborted)
      continue;
    const std::string box = text_of(nd, "box"), car = text_of(nd, "carrier");
    if (!box.empty()) {
      if (auto it = s.lost_boxes.find(box); it != s.lost_boxes.end()) {
        impossible[n] = "box " + box + " " + it->second;
        continue;
      }
    }
    if (!car.empty() && nd.action == vehicles::action::kFlyCarrier) {
      if (auto it = s.lost_carriers.find(car); it != s.lost_carriers.end()) {
        impossible[n] = "carrier " + car + " " + it->second;
        continue;
      }
    }
    if (s.cut_off.count(n)) continue;  // stays with its platform, which can do it
    bool capable = false;
    const auto caps = tst.required_capabilities(n);
    for (const vehicles::PlatformModel* p : s.contact) {
      bool ok = true;
      for (const auto& c : caps) ok = ok && p->has(c);
      capable = capable || ok;
    }
    if (!capable) {
      std::string need;
      for (const auto& c : caps) need += (need.empty() ? "" : ", ") + c;
      impossible[n] = std::string(s.some_out_of_contact ? "no live platform in radio contact"
                                                        : "no live platform") +
                      " can do " + nd.action + " (needs " + need + ")";
    }
  }
  // In a sequence, everything after a child that cannot be done cannot be done either.
  for (bool changed = true; changed;) {
    changed = false;
    for (NodeId p : tst.preorder()) {
      const auto& pn = tst.node(p);
      if (pn.kind != tst::NodeKind::kSequence) continue;
      std::string blocker;
      for (NodeId c : pn.children) {
        if (!blocker.empty()) {
          for (NodeId d : tst.subtree(c)) {
            const NodeStatus st = status_of(status, d);
            if (tst.node(d).is_composite() || impossible.count(d) || terminal(st) ||
                st == NodeStatus::kRunning)
              continue;
            impossible[d] = "comes after " + blocker + ", which cannot be done";
            changed = true;
          }
          continue;
        }
        for (NodeId d : tst.subtree(c)) {
          if (impossible.count(d) || status_of(status, d) == NodeStatus::kAborted) {
            blocker = tst.node(d).name;
            break;
          }
        }
      }
    }
  }
  return impossible;
}

RepairPins pin_nodes(const tst::Tst& tst, const NodeStatuses& status,
                     const std::map<NodeId, ActualTimes>& actual,
                     const std::map<NodeId, std::string>& owner,
                     const std::map<NodeId, std::int64_t>& predicted_ns, std::int64_t now_ns,
                     const std::set<NodeId>& cut_off,
                     const std::map<NodeId, std::string>& impossible, const NodeMembers& members) {
  auto owner_of = [&](NodeId n) {
    auto it = owner.find(n);
    return it == owner.end() ? std::string() : it->second;
  };
  auto members_of = [&](NodeId n) {
    auto it = members.find(n);
    return it == members.end() ? std::vector<std::string>() : it->second;
  };
  RepairPins out;
  for (NodeId n : tst.preorder()) {
    if (tst.node(n).is_composite()) continue;
    const NodeStatus st = status_of(status, n);
    const auto a = actual.find(n);
    const bool started = a != actual.end() && a->second.start_ns;
    if (st == NodeStatus::kSucceeded && started && a->second.end_ns) {
      out.fixed[n] = {owner_of(n), *a->second.start_ns, *a->second.end_ns, true, members_of(n)};
    } else if (st == NodeStatus::kRunning && started) {
      const auto p = predicted_ns.find(n);
      const std::int64_t predicted = p == predicted_ns.end() ? 0 : p->second;
      const std::int64_t end = std::max(now_ns, *a->second.start_ns + predicted);
      out.fixed[n] = {owner_of(n), *a->second.start_ns, end, true, members_of(n)};
    } else if (st == NodeStatus::kAborted || impossible.count(n)) {
      out.dropped.push_back(n);
    } else if (cut_off.count(n)) {
      // Stays with its platform; when it will happen is for the new schedule to say (it may
      // be waiting, e.g. for news it cannot receive).
      // A coalition node keeps all its members (one of them is cut off and flies it with the
      // others): one decision over that cover, on every member's timeline.
      delegation::FixedNode f;
      f.platform = owner_of(n);
      f.times = false;
      f.members = members_of(n);
      out.fixed[n] = f;
    } else {
      out.todo.push_back(n);
    }
  }
  return out;
}

tst::Tst remaining_tst(const tst::Tst& tst, const std::vector<NodeId>& dropped) {
  tst::Tst rt = tst;
  for (NodeId n : dropped)
    if (rt.contains(n)) rt.remove_subtree(n);
  // Composites left without children go too.
  for (bool changed = true; changed;) {
    changed = false;
    for (NodeId n : rt.preorder()) {
      if (rt.node(n).is_composite() && rt.node(n).children.empty()) {
        if (n == rt.root()) break;
        rt.remove_subtree(n);
        changed = true;
        break;
      }
    }
  }
  return rt;
}

std::map<NodeId, delegation::FixedNode> in_place_pins(
    const std::map<NodeId, delegation::FixedNode>& fixed, const std::vector<NodeId>& todo,
    const std::map<NodeId, std::string>& owner, const std::vector<std::string>& contact,
    NodeId failed, const NodeMembers& members) {
  auto in_contact = [&](const std::string& p) {
    return std::find(contact.begin(), contact.end(), p) != contact.end();
  };
  std::map<NodeId, delegation::FixedNode> kept = fixed;
  for (NodeId n : todo) {
    auto it = owner.find(n);
    if (n == failed || it == owner.end() || !in_contact(it->second)) continue;
    delegation::FixedNode f;
    f.platform = it->second;
    f.times = false;
    if (auto m = members.find(n); m != members.end()) {
      if (!std::all_of(m->second.begin(), m->second.end(), in_contact)) continue;
      f.members = m->second;
    }
    kept[n] = f;
  }
  return kept;
}

}  // namespace tstsim::scenarios
