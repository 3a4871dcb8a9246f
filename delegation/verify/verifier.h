#pragma once
// The independent verifier: given only the problem (verify::Problem: TST, team, cost model,
// operator constraints in force, pinned nodes and `now` of a repair) and an answer (node ->
// platform, timelines, schedule times, completions, makespan), it rebuilds every constraint with
// its own code (verify::Network) and checks, in this order:
//  1. every node has a platform; a primitive node's platform is in the team, available (or the
//     one it is pinned to) and has the node's capabilities; a composite's owner is in the team;
//     a coalition node's members (Answer::members_of) are distinct, in fleet order, the leader
//     first, each in the team, available and holding the node's own capabilities, together
//     they cover the coalition's `covers`, the cover is minimal and its size within bounds,
//     and they are exactly the members of a pin that names them (Pinned::members);
//     each timeline holds exactly the primitive nodes allocated to that platform (a coalition
//     node on every member's timeline and on no other; pinned-in-time nodes on none);
//  2. the cost model prices every action of every timeline and every return home;
//  3. every constraint holds at the reported times (the first violated one is named): with
//     every member's travel to and from a coalition node and its duration bound on the node's
//     one ts/te;
//  4. the reported times are the earliest solution of the rebuilt network (tst::oracle_check);
//  5. each reported completion is the rebuilt one, and the makespan is max(completion of every
//     platform with an action, te(root)).
// The result is a status value naming the first failed check. See docs/delegation.md,
// "Verification".

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "delegation/verify/network.h"

namespace tstsim::verify {

/// An allocation to check.
struct Answer {
  /// Node -> platform (composites: the platform in charge; coalition nodes: the leader, the
  /// first member in fleet order).
  std::map<tst::NodeId, std::string> platform_of;
  /// Coalition nodes only: every member in fleet (team) order, the leader included.
  std::map<tst::NodeId, std::vector<std::string>> members_of;
  /// Platform -> its primitive actions in execution order.
  std::map<std::string, std::vector<tst::NodeId>> timelines;
  /// Node -> (ts, te) as reported (ns since mission start).
  std::map<tst::NodeId, std::pair<std::int64_t, std::int64_t>> times;
  /// Platform -> completion time (ns), for platforms with at least one action.
  std::map<std::string, std::int64_t> completion_ns;
  std::int64_t makespan_ns = 0;
};

/// The verifier's verdict.
struct Verdict {
  enum class Kind {
    kVerified,       ///< every check passed
    kBadAllocation,  ///< a node without a platform, an unknown/unavailable/incapable platform
    kBadCoalition,   ///< a coalition's members do not cover, are not minimal, size out of bounds
    kBadTimeline,    ///< timelines do not match the allocation
    kCostFailed,     ///< the cost model refuses an action or a return home
    kViolated,       ///< a constraint does not hold at the reported times
    kNotEarliest,    ///< the reported times are not the earliest solution
    kCompletion,     ///< a reported completion differs from the rebuilt one
    kMakespan,       ///< the reported makespan differs
  };
  Kind kind = Kind::kVerified;
  std::string text;  ///< what failed, in words ("verified" when ok)
  tst::NodeId node = tst::kNoNode;
  std::string platform;

  [[nodiscard]] bool ok() const { return kind == Kind::kVerified; }
};

[[nodiscard]] const char* to_string(Verdict::Kind k);

/// Checks `answer` against `problem` (see the file comment). Never throws on a wrong answer.
[[nodiscard]] Verdict verify(const Problem& problem, const Answer& answer);

/// The earliest solution of a complete allocation given as timelines (platform -> actions in
/// order, composites need no owner here): the rebuilt network checked with tst::oracle_check.
struct Evaluation {
  bool consistent = false;
  std::string failure;  ///< the cost model refused (empty when it priced everything)
  std::map<tst::NodeId, std::pair<std::int64_t, std::int64_t>> times;  ///< earliest, per node
  std::map<std::string, std::int64_t> completion_ns;
  std::int64_t makespan_ns = 0;
};
[[nodiscard]] Evaluation evaluate(const Problem& problem,
                                  const std::map<std::string, std::vector<tst::NodeId>>& timelines);

}  // namespace tstsim::verify
