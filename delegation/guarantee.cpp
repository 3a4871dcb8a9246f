#include "delegation/guarantee.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

namespace tstsim::delegation {
namespace {

using vehicles::ActionEstimate;
using vehicles::PlatformState;

std::string secs(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", static_cast<double>(ns) * 1e-9);
  return buf;
}

// What a platform carries between actions: "" (nothing, as after every action of the real
// models), else the box and / or the carrier, so a loaded state is never taken for an empty one.
std::string load_key(const PlatformState& s) {
  std::string k;
  if (s.box) k += "|box " + *s.box;
  if (s.carrier) k += "|carrier " + *s.carrier;
  return k;
}

// Between-action states are grouped by where the platform is, whether it flies and what it
// carries; energy is normalised to the start's (it is checked separately, as a sum).
std::string state_key(const PlatformState& s) {
  char buf[96];
  if (s.place) return *s.place + (s.airborne ? "|air" : "|landed") + load_key(s);
  std::snprintf(buf, sizeof buf, "(%.2f,%.2f,%.2f)%s", s.position.x, s.position.y, s.position.z,
                s.airborne ? "|air" : "|landed");
  return buf + load_key(s);
}

std::string where_is(const PlatformState& s) {
  std::string carrying;
  if (s.box) carrying += " carrying box " + *s.box;
  if (s.carrier) carrying += std::string(s.box ? " and" : "") + " flying carrier " + *s.carrier;
  if (s.place) return "at " + *s.place + carrying;
  char buf[64];
  std::snprintf(buf, sizeof buf, "at (%.0f, %.0f)", s.position.x, s.position.y);
  return buf + carrying;
}

struct State {
  PlatformState s;
  std::string what;  // "its start (at A)", "after N3 (at C)"
  bool start = false;
  std::vector<std::size_t> producers;  // the nodes this state can follow
};

// The analysis of one platform; returns the first violation, if any.
class PlatformCheck {
 public:
  PlatformCheck(const tst::Tst& tst, const TeamMember& member, const vehicles::CostModel& cost,
                std::vector<tst::NodeId> nodes)
      : tst_(tst), m_(member.model), cost_(cost), nodes_(std::move(nodes)) {
    for (tst::NodeId id : nodes_) req_.push_back(action_request(tst_.node(id)));
    State start{member.start, "its start (" + where_is(member.start) + ")", true, {}};
    energy0_ = member.start.energy_used_j;
    add_state(start);
  }

  [[nodiscard]] std::uint64_t estimates() const { return estimates_; }
  [[nodiscard]] std::uint64_t comparisons() const { return comparisons_; }
  [[nodiscard]] std::size_t num_states() const { return states_.size(); }

  std::optional<std::string> run() {
    // Every state reachable between actions, and every action estimated from each.
    for (std::size_t a = 0; a < states_.size(); ++a) {
      est_.emplace_back();
      after_.emplace_back();
      for (std::size_t x = 0; x < nodes_.size(); ++x) {
        ++estimates_;
        est_[a].push_back(cost_.estimate(m_, states_[a].s, req_[x]));
        after_[a].push_back(-1);
        const ActionEstimate& e = est_[a][x];
        if (!e.ok()) continue;
        PlatformState next = e.after;
        next.energy_used_j = energy0_;
        const auto it = index_.find(state_key(next));
        if (it != index_.end()) {
          after_[a][x] = it->second;
        } else if (states_.size() <= 2 * nodes_.size() + 1) {
          after_[a][x] =
              add_state({next, "after " + label(x) + " (" + where_is(next) + ")", false, {}});
        } else {
          capped_ = true;  // more end states than nodes: some end depends on the start
        }
        if (after_[a][x] >= 0) {
          auto& prod = states_[after_[a][x]].producers;
          if (std::find(prod.begin(), prod.end(), x) == prod.end()) prod.push_back(x);
        }
      }
      ++estimates_;
      home_.push_back(cost_.return_home(m_, states_[a].s));
    }
    if (auto v = position_independent()) return v;
    if (auto v = reachability_monotone()) return v;
    if (auto v = triangle()) return v;
    if (auto v = durations_cover_travel()) return v;
    if (capped_)
      return prefix() + "where its actions end depends on where it comes from (more than " +
             std::to_string(2 * nodes_.size() + 2) + " distinct states between actions)";
    return std::nullopt;
  }

 private:
  int add_state(State st) {
    st.s.energy_used_j = energy0_;
    const int i = static_cast<int>(states_.size());
    index_[state_key(st.s)] = i;
    states_.push_back(std::move(st));
    return i;
  }

  std::string label(std::size_t x) const {
    const tst::Node& n = tst_.node(nodes_[x]);
    return n.name + " (" + n.action + ")";
  }

  std::string prefix() const { return m_.name + ": "; }

  // Whether a timeline can hold state a right before node x and then b (node indices; kNone:
  // no b): a is the start, or follows some node other than x and b.
  bool can_precede(std::size_t a, std::size_t x, std::size_t b = kNone) const {
    if (states_[a].start) return true;
    for (std::size_t p : states_[a].producers)
      if (p != x && p != b) return true;
    return false;
  }
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  // Duration, maximum duration and end state of each action, whatever the state before.
  std::optional<std::string> position_independent() {
    for (std::size_t x = 0; x < nodes_.size(); ++x) {
      int first = -1;
      for (std::size_t a = 0; a < states_.size(); ++a) {
        const ActionEstimate& e = est_[a][x];
        if (!e.ok() || !can_precede(a, x)) continue;
        if (first < 0) {
          first = static_cast<int>(a);
          continue;
        }
        const ActionEstimate& f = est_[first][x];
        ++comparisons_;
        if (e.duration_ns != f.duration_ns || e.max_duration_ns != f.max_duration_ns) {
          return prefix() + "the duration of " + label(x) + " depends on where " + m_.name +
                 " comes from: " + secs(f.duration_ns) + " from " + states_[first].what + ", " +
                 secs(e.duration_ns) + " from " + states_[a].what;
        }
        if (after_[a][x] != after_[first][x]) {
          return prefix() + "where " + label(x) + " ends depends on where " + m_.name +
                 " comes from: " + where_is(f.after) + " from " + states_[first].what + ", " +
                 where_is(e.after) + " from " + states_[a].what;
        }
      }
    }
    return std::nullopt;
  }

  // b reachable from a whenever it is reachable after some x taken from a.
  std::optional<std::string> reachability_monotone() {
    for (std::size_t a = 0; a < states_.size(); ++a)
      for (std::size_t x = 0; x < nodes_.size(); ++x) {
        const int t = after_[a][x];
        if (t < 0 || !can_precede(a, x)) continue;
        for (std::size_t b = 0; b < nodes_.size(); ++b) {
          if (b == x || !can_precede(a, x, b)) continue;
          ++comparisons_;
          if (est_[a][b].ok() || !est_[t][b].ok()) continue;
          return prefix() + label(b) + " cannot be taken from " + states_[a].what + " (" +
                 est_[a][b].reason + ") but can after " + label(x) + " taken from there";
        }
        ++comparisons_;
        if (home_[a].status != vehicles::EstimateStatus::kOk &&
            home_[t].status == vehicles::EstimateStatus::kOk)
          return prefix() + "cannot fly home from " + states_[a].what + " but can after " +
                 label(x) + " taken from there";
      }
    return std::nullopt;
  }

  // travel(a -> b) <= travel(a -> x) + duration(x) + travel(after x -> b), time and energy.
  std::optional<std::string> triangle() {
    for (std::size_t a = 0; a < states_.size(); ++a)
      for (std::size_t x = 0; x < nodes_.size(); ++x) {
        const int t = after_[a][x];
        if (t < 0 || !can_precede(a, x)) continue;
        const ActionEstimate& ex = est_[a][x];
        const std::int64_t via_x = ex.travel.duration_ns + ex.duration_ns;
        const double via_x_j = ex.travel.energy_j + ex.energy_j;
        auto violation = [&](const std::string& next, std::int64_t direct, std::int64_t after) {
          return prefix() + "the way from " + states_[a].what + " to " + next + " takes " +
                 secs(direct) + " directly but " + secs(via_x + after) + " through " + label(x) +
                 " (" + secs(ex.travel.duration_ns) + " to its start + " + secs(ex.duration_ns) +
                 " + " + secs(after) + " after it)";
        };
        for (std::size_t b = 0; b < nodes_.size(); ++b) {
          if (b == x || !can_precede(a, x, b)) continue;
          const ActionEstimate& direct = est_[a][b];
          const ActionEstimate& after = est_[t][b];
          if (!direct.ok() || !after.ok()) continue;
          ++comparisons_;
          if (direct.travel.duration_ns > via_x + after.travel.duration_ns)
            return violation("the start of " + label(b), direct.travel.duration_ns,
                             after.travel.duration_ns);
          if (direct.travel.energy_j > (via_x_j + after.travel.energy_j) * (1.0 + 1e-9) + 1e-6)
            return prefix() + "the energy from " + states_[a].what + " to the start of " +
                   label(b) + " is larger directly than through " + label(x);
        }
        const auto& hd = home_[a];
        const auto& ht = home_[t];
        if (hd.status != vehicles::EstimateStatus::kOk ||
            ht.status != vehicles::EstimateStatus::kOk)
          continue;
        ++comparisons_;
        if (hd.duration_ns > via_x + ht.duration_ns)
          return violation("home", hd.duration_ns, ht.duration_ns);
        if (hd.energy_j > (via_x_j + ht.energy_j) * (1.0 + 1e-9) + 1e-6)
          return prefix() + "the energy to fly home from " + states_[a].what +
                 " is larger directly than through " + label(x);
      }
    return std::nullopt;
  }

  // An action between two named places lasts at least the travel between them.
  std::optional<std::string> durations_cover_travel() {
    for (std::size_t x = 0; x < nodes_.size(); ++x)
      for (std::size_t a = 0; a < states_.size(); ++a) {
        const ActionEstimate& e = est_[a][x];
        if (!e.ok() || !can_precede(a, x)) continue;
        if (!e.start_place.empty() && !e.end_place.empty() && e.start_place != e.end_place) {
          PlatformState at_start = e.travel.after;
          at_start.energy_used_j = energy0_;
          ++estimates_;
          ++comparisons_;
          const vehicles::TravelEstimate t = cost_.travel(m_, at_start, e.end_place);
          if (t.status == vehicles::EstimateStatus::kOk && e.duration_ns < t.duration_ns)
            return prefix() + label(x) + " lasts " + secs(e.duration_ns) + ", less than the " +
                   secs(t.duration_ns) + " of travel from " + e.start_place + " to " + e.end_place;
        }
        break;  // position independence makes one state enough
      }
    return std::nullopt;
  }

  const tst::Tst& tst_;
  const vehicles::PlatformModel& m_;
  const vehicles::CostModel& cost_;
  std::vector<tst::NodeId> nodes_;
  std::vector<vehicles::ActionRequest> req_;
  double energy0_ = 0.0;
  std::vector<State> states_;
  std::map<std::string, int> index_;
  std::vector<std::vector<ActionEstimate>> est_;  // [state][node]
  std::vector<std::vector<int>> after_;           // [state][node] -> state, -1: none
  std::vector<vehicles::TravelEstimate> home_;    // [state]
  std::uint64_t estimates_ = 0;
  std::uint64_t comparisons_ = 0;
  bool capped_ = false;
};

}  // namespace

Guarantee analyze_guarantee(const tst::Tst& tst, const std::vector<TeamMember>& team,
                            const vehicles::CostModel& cost, const GuaranteeOptions& options) {
  Guarantee g;
  std::vector<tst::NodeId> prims;
  for (tst::NodeId id : tst.preorder())
    if (tst.node(id).kind == tst::NodeKind::kAction) prims.push_back(id);
  // The nodes each platform could take, and the work that means (states <= 2 |X| + 2).
  std::vector<std::vector<tst::NodeId>> nodes_of(team.size());
  std::uint64_t est_bound = 0, cmp_bound = 0;
  for (std::size_t p = 0; p < team.size(); ++p) {
    if (!team[p].available) continue;
    for (tst::NodeId id : prims) {
      bool ok = true;
      for (const auto& c : tst.required_capabilities(id)) ok = ok && team[p].model.has(c);
      if (ok) nodes_of[p].push_back(id);
    }
    const std::uint64_t x = nodes_of[p].size(), s = 2 * x + 2;
    est_bound += s * (x + 1) + x;
    cmp_bound += s * x * (x + 3);
  }
  if (est_bound > options.max_estimates || cmp_bound > options.max_comparisons) {
    g.level = Guarantee::Level::kSound;
    g.checked = false;
    g.reason = "not checked: the instance could need " + std::to_string(est_bound) +
               " cost estimates and " + std::to_string(cmp_bound) + " comparisons (bounds " +
               std::to_string(options.max_estimates) + " and " +
               std::to_string(options.max_comparisons) + ")";
    return g;
  }
  for (std::size_t p = 0; p < team.size(); ++p) {
    if (!team[p].available || nodes_of[p].empty()) continue;
    PlatformCheck check(tst, team[p], cost, nodes_of[p]);
    const auto violation = check.run();
    g.estimates += check.estimates();
    g.comparisons += check.comparisons();
    g.states += check.num_states();
    if (violation) {
      g.level = Guarantee::Level::kSound;
      g.reason = *violation +
                 "; inserting a node can then loosen the network, so the search may miss "
                 "allocations (every allocation it returns is still checked)";
      return g;
    }
  }
  return g;
}

nlohmann::json to_json(const Guarantee& g) {
  if (g.level == Guarantee::Level::kComplete) return "complete";
  return {{"level", "sound"}, {"reason", g.reason}};
}

}  // namespace tstsim::delegation
