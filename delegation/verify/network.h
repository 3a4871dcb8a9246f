#pragma once
// The allocation problem as the independent verifier reads it, and its constraint network
// rebuilt from scratch: the TST's structure (containment, sequence order), node time bounds and
// node constraints, tree constraints, the operator's constraints in force (deadline, added
// constraints), pinned nodes and `now` of a repair, and each platform's timeline (travel from its
// start state, repositioning, each action's duration and maximum duration, return home), every
// cost taken from CostModel::estimate / return_home with the state chained through the timeline.
//
// Shares no code with delegation/ (nor with tst::build_tst_network): it reads only the TST
// model, the platform models and the cost model. Each edge carries what it stands for (Item), so
// a violated or contradictory constraint can be named in words.

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tst/stn.h"
#include "tst/tst.h"
#include "vehicles/cost/cost_model.h"
#include "vehicles/cost/platform_model.h"

namespace tstsim::verify {

/// One platform of the team.
struct Member {
  vehicles::PlatformModel model;  ///< name, capabilities, home place
  vehicles::PlatformState start;  ///< state at time `now` (time 0 for a first allocation)
  /// May take nodes not pinned to it (false: busy elsewhere, out of radio contact, or not in
  /// the team the operator formed).
  bool available = true;
};

/// A node pinned to a platform by a repair during execution.
struct Pinned {
  std::string platform;
  /// True: done or running, its times are given (start_ns, end_ns) and it is on no timeline.
  /// False: only the platform is pinned; it is on that platform's timeline, not before `now`.
  bool times = true;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  /// A coalition node kept by its members (`platform` among them): the answer's members must be
  /// exactly these. Empty: `platform` alone (for a coalition node, among its members).
  std::vector<std::string> members;

  /// True when `name` is the platform or one of the members it is pinned to.
  [[nodiscard]] bool holds(const std::string& name) const {
    return name == platform || std::find(members.begin(), members.end(), name) != members.end();
  }
};

/// An operator constraint in force between node time points.
struct AddedConstraint {
  tst::TemporalConstraint constraint;
  std::string text;  ///< as the operator wrote it, e.g. "N2.te <= N4.ts"
};

/// The problem an answer must solve. Pointers are borrowed: they must outlive every use.
struct Problem {
  const tst::Tst* tst = nullptr;              ///< fully expanded, with its tree constraints
  std::vector<Member> team;                   ///< every platform that may appear in the answer
  const vehicles::CostModel* cost = nullptr;  ///< durations and travel
  std::optional<std::int64_t> deadline_ns;    ///< operator deadline: te(root) and completions
  std::vector<AddedConstraint> added;         ///< operator constraints in force
  std::map<tst::NodeId, Pinned> pinned;       ///< repairs: nodes kept by their platform
  std::int64_t now_ns = 0;                    ///< repairs: nothing new starts before this (ns)

  /// Index of the member called `name` in `team`, or -1.
  [[nodiscard]] int member_index(const std::string& name) const;
};

/// A constraint a user could relax (the rest is physics and structure).
struct Force {
  enum class Kind {
    kTimeBound,       ///< node, index 0 ts >= min, 1 ts <= max, 2 te >= min, 3 te <= max
    kNodeConstraint,  ///< node, index into Node::constraints
    kTreeConstraint,  ///< index = tree constraint id
    kAdded,           ///< index into Problem::added
    kDeadline,        ///< the operator deadline (te(root) and every completion)
  };
  Kind kind = Kind::kDeadline;
  tst::NodeId node = tst::kNoNode;
  int index = -1;
  auto operator<=>(const Force&) const = default;
};

/// What one edge of the network stands for.
struct Item {
  enum class Kind {
    kStartsAfterOrigin,  ///< node.ts >= 0
    kNonNegative,        ///< node.te >= node.ts
    kContainsStart,      ///< parent.ts <= node.ts (other = parent)
    kContainsEnd,        ///< node.te <= parent.te (other = parent)
    kSequence,           ///< other.te <= node.ts (other = previous sibling)
    kForce,              ///< a Force (time bound, node/tree/operator constraint, deadline)
    kPinned,             ///< a done/running node keeps its times (index 0 ts, 1 te)
    kNotBeforeNow,       ///< node.ts >= now
    kTravelFromStart,    ///< member flies from its start state to node's start place
    kReposition,         ///< member flies from other's end place to node's start place
    kDuration,           ///< node.te - node.ts >= the action's duration on member
    kMaxDuration,        ///< node.te - node.ts <= the action's maximum duration on member
    kReturnHome,         ///< member's completion >= node.te + return home
    kDone,               ///< member's completion >= node.te (no home)
  };
  Kind kind = Kind::kStartsAfterOrigin;
  tst::NodeId node = tst::kNoNode;
  tst::NodeId other = tst::kNoNode;
  int member = -1;
  Force force;                 ///< kForce
  int index = -1;              ///< kPinned: 0 ts, 1 te
  std::int64_t amount_ns = 0;  ///< travel, duration, return home (ns)
  std::string from_place;      ///< travel / duration / home: where from ("" = a position)
  std::string to_place;        ///< where to
};

/// A difference constraint `to - from <= weight` (ns) and what it stands for.
struct Edge {
  tst::VarId from = tst::kOrigin;
  tst::VarId to = tst::kOrigin;
  std::int64_t weight = 0;
  Item item;
};

/// What part of the problem to build: every node (empty `nodes`), or only the given primitive
/// nodes and their ancestors; minus the constraints in `dropped`. The explainer shrinks both.
struct Scope {
  std::set<tst::NodeId> nodes;
  std::set<Force> dropped;
};

/// One step of a platform's timeline (append an action, or close the timeline).
struct StepResult {
  bool ok = true;
  std::string failure;  ///< the cost model refused: who, what, on which leg
  std::string why;      ///< the same without the platform's name ("no flight path from X to Y")
  std::vector<Edge> edges;
};

/// A platform's timeline being built: its state after the actions appended so far.
struct Chain {
  int member = -1;
  vehicles::PlatformState state;
  tst::NodeId last = tst::kNoNode;
  std::string place;  ///< where it is ("" = a position without a name)
};

/// The variables and constraints of a Problem, from scratch. Variables: 0 the origin, then ts
/// and te of every node in scope, then one completion variable per team member.
class Network final {
 public:
  /// Throws nothing; a malformed problem (no TST, no cost model) is an invariant failure.
  explicit Network(const Problem& problem, Scope scope = {});

  [[nodiscard]] const Problem& problem() const { return *p_; }
  [[nodiscard]] const tst::Tst& tst() const { return *p_->tst; }
  /// Nodes in scope, TST pre-order.
  [[nodiscard]] const std::vector<tst::NodeId>& nodes() const { return nodes_; }
  [[nodiscard]] bool in_scope(tst::NodeId n) const;
  /// Primitive nodes in scope that go on a timeline (not pinned in time), pre-order.
  [[nodiscard]] const std::vector<tst::NodeId>& timeline_nodes() const { return timeline_nodes_; }
  /// True when the node is pinned with its times (done or running).
  [[nodiscard]] bool pinned_in_time(tst::NodeId n) const;

  [[nodiscard]] std::size_t num_vars() const { return num_vars_; }
  [[nodiscard]] tst::VarId ts(tst::NodeId n) const;
  [[nodiscard]] tst::VarId te(tst::NodeId n) const;
  [[nodiscard]] tst::VarId done(int member) const;
  /// "N3.ts", "P1 completion", "origin".
  [[nodiscard]] std::string var_name(tst::VarId v) const;

  /// Every constraint that does not depend on the timelines.
  [[nodiscard]] const std::vector<Edge>& problem_edges() const { return problem_edges_; }

  /// A fresh timeline for `member` at its start state.
  [[nodiscard]] Chain start_chain(int member) const;
  /// Appends node `n` to the timeline: travel to its start, its duration (and maximum); the
  /// chain's state moves on only when ok.
  [[nodiscard]] StepResult append(Chain& chain, tst::NodeId n) const;
  /// Closes a timeline with at least one action: return home (if any), completion, deadline.
  [[nodiscard]] StepResult close(const Chain& chain) const;

  /// The edge in words, e.g. "N2.te <= N4.ts (tree constraint)", "P1 flies depot→S1 (58.0 s)
  /// before N3".
  [[nodiscard]] std::string describe(const Edge& e) const;
  /// The constraint a user could relax in words (e.g. "mission deadline 30.0 min").
  [[nodiscard]] std::string describe(const Force& f) const;
  /// "N13 (deliver-box)".
  [[nodiscard]] std::string node_label(tst::NodeId n) const;

 private:
  void add(tst::VarId from, tst::VarId to, std::int64_t w, Item item);
  void add_temporal(const tst::TemporalConstraint& c, const Force& f);
  [[nodiscard]] tst::VarId var_of(const tst::TimeRef& r) const;
  [[nodiscard]] bool ref_in_scope(const tst::TimeRef& r) const;

  const Problem* p_;
  Scope scope_;
  std::vector<tst::NodeId> nodes_, timeline_nodes_;
  std::vector<tst::VarId> ts_, te_;                          // index = NodeId, -1 outside scope
  std::map<tst::NodeId, vehicles::ActionRequest> requests_;  // read once per primitive node
  tst::VarId first_done_ = 0;
  std::size_t num_vars_ = 0;
  std::vector<Edge> problem_edges_;
};

/// The verifier's own reading of a primitive node's cost-model request from its parameters
/// (docs/tst-format.md): text "from", "to", "place" (= to), "area", "box", "carrier"; a point
/// "to" (position); a polygon "area"; "speed" / "altitude" as numbers or ranges (speed: the
/// range's max, altitude: its min).
[[nodiscard]] vehicles::ActionRequest read_request(const tst::Node& node);

/// Duration text for messages: "58.0 s" below two minutes, "22.8 min" above.
[[nodiscard]] std::string duration_text(std::int64_t ns);

/// Whether `model` has every capability `tst.required_capabilities(n)` lists; `missing`
/// (optional) receives the ones it lacks.
[[nodiscard]] bool has_capabilities(const tst::Tst& tst, tst::NodeId n,
                                    const vehicles::PlatformModel& model,
                                    std::vector<std::string>* missing = nullptr);

}  // namespace tstsim::verify
