#pragma once
// The multi-robot task allocation (MRTA) instance of the published benchmark the issue names
// (heterogeneous skills, multi-skill tasks done by robots together in time, precedence pairs,
// travel times, a start and an end depot), its JSON reader and a seeded generator of random
// instances of the same shape. The mapping onto a tstsim scenario is mrta_scenario.h.
//
// Benchmark JSON: `Q` (robots x skills, 0/1), `R` ((M+2) x skills, 0/1; rows 0 and M+1 are the
// dummy start and end tasks), `T_e` (execution times, s, length M+2), `T_t` ((M+2) x (M+2)
// travel times, s, row = from), `task_locations` (M+2 points [x, y]), `precedence_constraints`
// (`[i, j]`: task i ends before task j starts). Robots start at task 0's place at time 0; the
// makespan is the latest arrival at task M+1's place over the robots that did a task.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace tstsim::mrta {

/// One MRTA instance (immutable after reading or generating). Tasks are numbered as in the
/// benchmark: 0 the start depot, 1..M the real tasks, M+1 the end depot.
struct MrtaInstance {
  int tasks = 0;   ///< M, the real tasks.
  int robots = 0;  ///< N.
  int skills = 0;  ///< S.
  /// robot_skills[r][s]: robot r has skill s (N x S).
  std::vector<std::vector<bool>> robot_skills;
  /// task_skills[i][s]: task i needs skill s ((M+2) x S; rows 0 and M+1 unused).
  std::vector<std::vector<bool>> task_skills;
  std::vector<double> exec_s;                        ///< T_e: execution time of each task (s), M+2.
  std::vector<std::vector<double>> travel_s;         ///< T_t: travel time (s), (M+2) x (M+2).
  std::vector<std::pair<double, double>> locations;  ///< task_locations (m), M+2.
  /// Precedence pairs (i, j), 1 <= i, j <= M: task i ends before task j starts.
  std::vector<std::pair<int, int>> precedence;

  /// The skills task `i` needs, ascending.
  [[nodiscard]] std::vector<int> skills_of_task(int i) const;
  /// The skills robot `r` has, ascending.
  [[nodiscard]] std::vector<int> skills_of_robot(int r) const;
};

/// Reads the benchmark's JSON. Every problem is one InputError at `where` + JSON pointer
/// (`where` is e.g. "inst.json#"): a missing key, a matrix of the wrong shape, an entry that is
/// not 0/1, a negative or non-finite time, a precedence index out of range, a precedence pair
/// on the dummy tasks that cannot hold (the end depot before a task, a task before the start
/// depot), or a precedence cycle. Pairs that always hold (from task 0, to task M+1) are dropped.
[[nodiscard]] MrtaInstance mrta_from_json(const nlohmann::json& j, const std::string& where);

/// The instance as benchmark JSON (the keys above); mrta_from_json reads it back equal.
[[nodiscard]] nlohmann::json mrta_to_json(const MrtaInstance& inst);

/// The benchmark's solution file, as far as tstsim reads it: the optimal `makespan` (s). The
/// per-robot schedules are not read.
struct MrtaSolution {
  double makespan_s = 0;
};
/// Reads a solution JSON (`makespan`, a finite number >= 0); InputError at `where` + pointer.
[[nodiscard]] MrtaSolution mrta_solution_from_json(const nlohmann::json& j,
                                                   const std::string& where);

/// Settings of the random instance generator (`tstsim generate mrta`).
struct MrtaGeneratorSpec {
  int tasks = 8;                     ///< M >= 1.
  int robots = 3;                    ///< N >= 1.
  int skills = 3;                    ///< S >= 1.
  double multi_skill = 0.0;          ///< P: probability that a task needs several skills.
  int precedence = 0;                ///< K precedence pairs (without cycles).
  bool one_skill_per_robot = false;  ///< Each robot exactly one skill (needs N >= S).
  /// At most this many skills per robot (0: no limit; needs N * MAX >= S).
  int max_robot_skills = 0;
  std::uint64_t seed = 1;
  double square_m = 100.0;  ///< Side of the square the places are drawn in (m).
  double speed_mps = 1.0;   ///< Travel speed: T_t = distance / speed, whole seconds.
  int exec_min_s = 5;       ///< Task execution times are uniform whole seconds in
  int exec_max_s = 30;      ///< [exec_min_s, exec_max_s].
};

/// A random instance: task, start and end places uniform in the square, Euclidean travel
/// (rounded to whole seconds, then closed under shortest routes so it is metric), each task one
/// uniform skill or with probability P a uniform subset of 2..S skills, each robot a random
/// non-empty skill set (or one skill; at most max_robot_skills when set), every skill held by some
/// robot, K distinct precedence pairs consistent with a random order of the tasks. Same spec =>
/// same instance. InputError (where = the option, e.g. "--tasks") on a spec out of range.
[[nodiscard]] MrtaInstance generate_mrta(const MrtaGeneratorSpec& spec);

}  // namespace tstsim::mrta
