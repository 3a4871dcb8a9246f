#pragma once
// The bridge between a run's answers and the independent verifier (delegation/verify/): the
// problem a scenario poses (with the operator constraints in force, derived from the mission
// operator's script, not from the operator agent), the agents' answer as the verifier reads
// it, the verdict and, for "no allocation", the explanation. Used by `tstsim allocate`,
// `tstsim run` and the repairs during execution.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "delegation/allocator.h"
#include "delegation/verify/explain.h"
#include "delegation/verify/verifier.h"
#include "scenarios/scenario.h"

namespace tstsim::scenarios {

/// The mission operator's constraints in force for the last problem it posed.
struct OperatorInForce {
  std::optional<std::int64_t> deadline_ns;
  std::vector<verify::AddedConstraint> added;
  /// Platforms of the team it formed (its own available ones, borrowed ones, minus withdrawn).
  std::set<std::string> team;
};

/// From the script alone: a proposal consumes steps up to and including an approve or a
/// reject, the first approve ends the run (as does a proposal that finds the script
/// exhausted), so the last problem posed holds what the steps before the last reject that
/// precedes the first approve added (a later deadline replaces an earlier one; a borrow
/// succeeds when the lender controls the platform and it is available).
[[nodiscard]] OperatorInForce operator_in_force(const std::vector<delegation::TeamMember>& team,
                                                const std::vector<delegation::OperatorSpec>& ops,
                                                const std::string& mission_operator);

/// The problem of the allocation stage of `s` as the verifier reads it. `team` is
/// make_team(s); the problem borrows `s`, so it must outlive the result.
[[nodiscard]] verify::Problem allocation_problem(const Scenario& s,
                                                 const std::vector<delegation::TeamMember>& team,
                                                 const OperatorInForce& in_force);

/// A repair's problem: `tst` as given to delegation::reallocate (a deadline is one of its tree
/// constraints), nodes pinned by `fixed`, nothing new before `now_ns`, the team with its
/// current states and availability, no operator constraint.
[[nodiscard]] verify::Problem repair_problem(
    const tst::Tst& tst, const std::map<tst::NodeId, delegation::FixedNode>& fixed,
    std::int64_t now_ns, const std::vector<delegation::TeamMember>& team,
    const vehicles::CostModel& cost);

/// The agents' answer as the verifier reads it.
[[nodiscard]] verify::Answer answer_of(const delegation::AllocationResult& r);

namespace detail {
[[maybe_unused]] inline tst::NodeId to_node(const tst::Tst&, tst::NodeId n) { return n; }
[[maybe_unused]] inline tst::NodeId to_node(const tst::Tst& t, const std::string& name) {
  const auto n = t.find(name);
  return n ? *n : tst::kNoNode;
}
template <typename T>
tst::NodeId to_node(const tst::Tst& t, const std::optional<T>& v) {
  return v ? to_node(t, *v) : tst::kNoNode;
}
}  // namespace detail

/// What a search result says about its failure: its `failed_node` and `failure_level` members
/// when it has them (a node id, an optional one, or a node name; AllocationResult gains them
/// with the agents' fix of issue 16), nothing otherwise. A level that is neither the failed node
/// nor one of its ancestors is dropped.
template <typename Result>
[[nodiscard]] verify::FailureHint failure_hint_of(const Result& r, const tst::Tst& t) {
  verify::FailureHint h;
  if constexpr (requires { detail::to_node(t, r.failed_node); })
    h.node = detail::to_node(t, r.failed_node);
  if constexpr (requires { detail::to_node(t, r.failure_level); })
    h.level = detail::to_node(t, r.failure_level);
  if (!t.contains(h.node)) h.node = tst::kNoNode;
  if (h.level != tst::kNoNode && (h.node == tst::kNoNode || !t.contains(h.level) ||
                                  (h.level != h.node && !t.is_ancestor(h.level, h.node))))
    h.level = tst::kNoNode;
  return h;
}

/// failure_hint_of for the allocator's result.
[[nodiscard]] verify::FailureHint failure_hint(const delegation::AllocationResult& r,
                                               const tst::Tst& tst);

/// The outcome of checking one allocation stage.
struct Verification {
  bool ran = false;                           ///< false with --no-verify
  verify::Verdict verdict;                    ///< of the returned allocation (ok when none)
  std::optional<verify::Explanation> reason;  ///< why no allocation exists (status no_allocation)

  [[nodiscard]] bool failed() const { return ran && !verdict.ok(); }
};

/// Verifies the allocation `r` of scenario `s` (when it holds one) and explains a "no
/// allocation" answer. `verify` false: nothing checked (ran = false), the reason still
/// explained.
[[nodiscard]] Verification check_allocation(const Scenario& s,
                                            const delegation::AllocationResult& r,
                                            bool verify = true);

/// Adds "verified" (true when checked and passed; false when it failed or --no-verify), the
/// verifier's text when it failed ("verification"), and "reason" (explained failures) to a
/// report.
void add_to_report(nlohmann::json& report, const Verification& v, const tst::Tst& tst);

}  // namespace tstsim::scenarios
