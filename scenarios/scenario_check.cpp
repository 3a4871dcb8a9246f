#include "scenarios/scenario_check.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "common/error.h"
#include "delegation/allocator.h"
#include "scenarios/runner.h"
#include "tst/tst_network.h"
#include "vehicles/cost/cost_model.h"

namespace tstsim::scenarios {
namespace {

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// "P1, P2: why; P3: other" from (platform, reason) pairs, equal reasons grouped.
std::string by_reason(const std::vector<std::pair<std::string, std::string>>& why) {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  for (const auto& [p, r] : why) {
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == r; });
    if (it == groups.end())
      groups.push_back({r, {p}});
    else
      it->second.push_back(p);
  }
  std::vector<std::string> parts;
  for (const auto& [r, ps] : groups) parts.push_back(join(ps) + ": " + r);
  return join(parts, "; ");
}

// The sizes of the minimal covers of `covers` by platforms with the capability sets `held`
// (each projected on `covers`; docs/tst-format.md, "Coalition nodes"). A minimal cover has at
// most |covers| members with distinct, non-empty projections, so the search runs over the
// distinct projections. Returns nullopt when the search exceeds its budget.
std::optional<std::set<int>> minimal_cover_sizes(const std::vector<std::string>& covers,
                                                 const std::vector<std::set<std::string>>& held) {
  if (covers.size() > 20) return std::nullopt;
  std::set<std::uint32_t> masks;
  for (const auto& h : held) {
    std::uint32_t m = 0;
    for (std::size_t k = 0; k < covers.size(); ++k)
      if (h.count(covers[k])) m |= 1u << k;
    if (m != 0) masks.insert(m);
  }
  const std::vector<std::uint32_t> profiles(masks.begin(), masks.end());
  const std::uint32_t all = covers.size() == 32 ? ~0u : (1u << covers.size()) - 1;
  std::set<int> sizes;
  std::vector<std::uint32_t> chosen;
  long budget = 1'000'000;
  bool exhausted = false;
  // Chooses profiles in index order; a new one must add a capability not yet held.
  auto search = [&](auto& self, std::size_t from, std::uint32_t held_mask) -> void {
    if (--budget < 0) {
      exhausted = true;
      return;
    }
    if (held_mask == all) {
      bool minimal = true;
      for (std::size_t a = 0; a < chosen.size() && minimal; ++a) {
        std::uint32_t others = 0;
        for (std::size_t b = 0; b < chosen.size(); ++b)
          if (b != a) others |= chosen[b];
        minimal = others != all;
      }
      if (minimal) sizes.insert(static_cast<int>(chosen.size()));
      return;
    }
    for (std::size_t i = from; i < profiles.size() && !exhausted; ++i) {
      if ((profiles[i] & ~held_mask) == 0) continue;
      chosen.push_back(profiles[i]);
      self(self, i + 1, held_mask | profiles[i]);
      chosen.pop_back();
    }
  };
  search(search, 0, 0);
  if (exhausted) return std::nullopt;
  return sizes;
}

// Findings for a coalition node whose capable platforms (`capable`, indices into `team`)
// cannot form a cover: the capabilities of `covers` none of them holds, or no minimal cover
// within the size bounds. Appends to `findings` / `notes`.
void check_coalition(const tst::Node& node, const std::string& label,
                     const std::vector<delegation::TeamMember>& team,
                     const std::vector<std::size_t>& capable, std::vector<std::string>& findings,
                     std::vector<std::string>& notes) {
  const tst::Coalition& co = *node.coalition;
  std::vector<std::set<std::string>> held;
  std::set<std::string> any;
  for (std::size_t p : capable) {
    const auto& caps = team[p].model.capabilities;
    held.emplace_back(caps.begin(), caps.end());
    any.insert(caps.begin(), caps.end());
  }
  std::vector<std::string> uncovered;
  for (const auto& cap : co.covers)
    if (!any.count(cap)) uncovered.push_back(cap);
  if (!uncovered.empty()) {
    findings.push_back(label + ": coalition covering " + join(co.covers) +
                       ": no set of the available platforms holding the node's own capabilities "
                       "covers " +
                       join(uncovered));
    return;
  }
  const auto sizes = minimal_cover_sizes(co.covers, held);
  if (!sizes) {
    notes.push_back(label + ": coalition size bounds not checked (too many capabilities)");
    return;
  }
  const bool fits = std::any_of(sizes->begin(), sizes->end(), [&](int k) {
    return k >= co.min_size && (co.max_size == 0 || k <= co.max_size);
  });
  if (!fits) {
    std::vector<std::string> ks;
    for (int k : *sizes) ks.push_back(std::to_string(k));
    findings.push_back(label + ": coalition size " + std::to_string(co.min_size) + ".." +
                       (co.max_size == 0 ? std::string("any") : std::to_string(co.max_size)) +
                       ": no minimal cover of " + join(co.covers) +
                       " by the available platforms has that size (minimal covers have " +
                       join(ks, " or ") + (*sizes == std::set<int>{1} ? " member)" : " members)"));
  }
}

}  // namespace

ScenarioCheck check_scenario(const Scenario& s) {
  TSTSIM_DEMAND(s.cost_model != nullptr);
  ScenarioCheck c;
  const vehicles::CostModel& cost = *s.cost_model;
  const tst::TstSummary sum = tst::summarize(s.tst);
  c.tst_consistent = sum.consistent;
  c.tst_witness = sum.witness;
  if (!sum.consistent)
    c.findings.push_back(
        "the TST's temporal network is inconsistent on its own (`tstsim "
        "validate -v` prints the negative cycle)");

  std::vector<delegation::TeamMember> team;
  for (auto& m : make_team(s))
    if (m.available) team.push_back(std::move(m));
  for (const auto& m : team) c.platforms.push_back(m.model.name);
  if (team.empty()) c.findings.push_back("no platform of the fleet is available");

  // Every primitive node: a platform with its capabilities whose cost model prices it (from
  // the platform's start). Which platforms could go to each place it names.
  std::map<std::string, std::set<std::size_t>> users;  // place -> capable platforms
  std::vector<std::string> place_order;
  std::size_t nodes_ok = 0;
  std::vector<std::string> node_findings;  // reported after the places they may explain
  for (tst::NodeId id : s.tst.preorder()) {
    const tst::Node& node = s.tst.node(id);
    if (node.kind != tst::NodeKind::kAction) continue;
    ++c.nodes_checked;
    const std::string label = node.name + " (" + node.action + ")";
    const std::vector<std::string> caps = s.tst.required_capabilities(id);
    std::vector<std::size_t> capable;
    for (std::size_t p = 0; p < team.size(); ++p) {
      bool all = true;
      for (const auto& cap : caps) all = all && team[p].model.has(cap);
      if (all) capable.push_back(p);
    }
    for (const char* key : {"from", "to", "area", "place"}) {
      const auto it = node.params.find(key);
      if (it == node.params.end() || it->second.kind != tst::Param::Kind::kText) continue;
      const std::string& name = it->second.text;
      // A scan area is flown from its first scan point, which pricing the node checks.
      const world::Place* place = s.places.find(name);
      if (place != nullptr && place->kind == world::PlaceKind::kArea &&
          s.cost_model_kind == "physics")
        continue;
      if (!users.count(name)) place_order.push_back(name);
      users[name].insert(capable.begin(), capable.end());
    }
    if (capable.empty()) {
      node_findings.push_back(label + " needs " + join(caps) + ": no available platform has " +
                              (caps.size() == 1 ? "it" : "them all"));
      continue;
    }
    if (node.coalition) {
      const std::size_t before = node_findings.size();
      check_coalition(node, label, team, capable, node_findings, c.notes);
      if (node_findings.size() != before) continue;
    }
    const vehicles::ActionRequest req = delegation::action_request(node);
    std::vector<std::pair<std::string, std::string>> why;
    bool doable = false;
    for (std::size_t p : capable) {
      const vehicles::ActionEstimate e = cost.estimate(team[p].model, team[p].start, req);
      if (e.ok()) {
        doable = true;
        break;
      }
      why.emplace_back(team[p].model.name,
                       e.reason.empty() ? std::string(vehicles::to_string(e.status)) : e.reason);
    }
    if (doable) {
      ++nodes_ok;
    } else {
      node_findings.push_back(label + ": no capable platform can price or do it (" +
                              by_reason(why) + ")");
    }
  }

  // Every place the TST names, from the start of every platform capable of a node there.
  std::size_t reachable_by_all = 0;
  for (const std::string& name : place_order) {
    const auto& ps = users[name];
    if (ps.empty()) continue;
    ++c.places_checked;
    std::vector<std::pair<std::string, std::string>> why;
    for (std::size_t p : ps) {
      if (auto r = cost.unreachable_reason(team[p].model, team[p].start, name))
        why.emplace_back(team[p].model.name, *r);
    }
    if (why.empty()) {
      ++reachable_by_all;
    } else if (why.size() == ps.size()) {
      c.findings.push_back("place " + name +
                           " is not reachable by any platform capable of a node there (" +
                           by_reason(why) + ")");
    } else {
      c.notes.push_back("place " + name + " is not reachable by " + by_reason(why));
    }
  }

  c.findings.insert(c.findings.end(), node_findings.begin(), node_findings.end());

  std::string v = c.tst_consistent ? "TST consistent" : "TST inconsistent";
  v += " (temporal network alone); ";
  v += nodes_ok == c.nodes_checked
           ? std::string("every node priceable and doable by some platform")
           : std::to_string(nodes_ok) + " of " + std::to_string(c.nodes_checked) +
                 " nodes priceable and doable by some platform";
  v += "; ";
  if (reachable_by_all == c.places_checked) {
    v += "all " + std::to_string(c.places_checked) +
         " places reachable from the start of every capable platform (" + join(c.platforms) + ")";
  } else {
    v += std::to_string(reachable_by_all) + " of " + std::to_string(c.places_checked) +
         " places reachable by every capable platform";
  }
  v += "; allocation not attempted (run `tstsim allocate`)";
  c.verdict = v;
  return c;
}

}  // namespace tstsim::scenarios
