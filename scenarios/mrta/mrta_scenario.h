#pragma once
// An MRTA instance (mrta_instance.h) as a tstsim scenario with the table cost model:
//   - places "start" (task 0), "T1".."TM", "end" (task M+1) at the task locations; the table's
//     travel is T_t (tstsim takes its metric closure: shortest routes through the places);
//   - skill s is the capability "skill<s>"; robot r is platform "R<r+1>" with its skills, start
//     place "start" and home place "end" (tstsim's makespan then counts the travel to the end
//     depot and ignores robots with no task: the benchmark's makespan exactly);
//   - a task needing one skill is the action node "T<i>" (type "mrta-task" at its place, duration
//     T_e[i]); a task needing several is, in the coalition mapping (MultiSkill::kCoalition, what
//     `tstsim import mrta` and `generate mrta` write), the action node "T<i>" with the coalition
//     requirement covers = its skills (docs/tst-format.md, "Coalition nodes"; every robot holds
//     the node's own capability "mrta-robot"): exact for every instance, a robot may cover
//     several of the task's skills alone; in the split mapping (MultiSkill::kSplit, `--split`),
//     the concurrent node "T<i>" over one action per skill ("T<i>_s<k>") with equal start and
//     equal end times (the robots work together in time);
//   - precedence (i, j) is the tree constraint "ti.te <= tj.ts" on the tasks' (first) actions;
//   - the root is a concurrent node over every task.
// The split of a multi-skill task into one action per skill needs a different robot per skill
// (a platform does one action at a time). It is exact when no robot holds two of the task's
// skills; otherwise it is a restriction (the benchmark lets that robot cover both alone), named
// in MrtaMapping::restrictions and the scenario's description.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenarios/mrta/mrta_instance.h"

namespace tstsim::mrta {

/// The scenario of an instance and what the mapping could not keep exact.
struct MrtaMapping {
  nlohmann::json scenario;  ///< a tstsim-scenario/1 document (loads with scenario_from_json)
  /// One line per multi-skill task a robot could cover with two or more of its skills (the
  /// split then forbids a schedule the benchmark allows: tstsim's optimum may be larger).
  std::vector<std::string> restrictions;
  /// Other notes: non-zero dummy execution times (not counted by tstsim), skills no robot holds.
  std::vector<std::string> notes;
  [[nodiscard]] bool exact() const { return restrictions.empty() && notes.empty(); }
};

/// How a task needing several skills is mapped (see the file comment).
enum class MultiSkill {
  kCoalition,  ///< one coalition node covering the task's skills (exact)
  kSplit,      ///< one action per skill, equal start and end times (may be a restriction)
};

/// The capability every robot holds in the coalition mapping, the coalition nodes' own one.
inline constexpr const char* kRobotCapability = "mrta-robot";

/// Builds the scenario named `name` (description: `origin` plus the restrictions). The default
/// is the split mapping, which the bench families of issue 12 are measured with; the commands
/// pass kCoalition unless `--split` is given.
[[nodiscard]] MrtaMapping mrta_scenario(const MrtaInstance& inst, const std::string& name,
                                        const std::string& origin,
                                        MultiSkill mapping = MultiSkill::kSplit);

/// The capability of skill `s` ("skill0", ...).
[[nodiscard]] std::string skill_capability(int s);

}  // namespace tstsim::mrta
