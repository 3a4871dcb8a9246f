#include "scenarios/mrta/mrta_instance.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "des/random.h"

namespace tstsim::mrta {
using nlohmann::json;

std::vector<int> MrtaInstance::skills_of_task(int i) const {
  std::vector<int> out;
  for (int s = 0; s < skills; ++s)
    if (task_skills[static_cast<std::size_t>(i)][static_cast<std::size_t>(s)]) out.push_back(s);
  return out;
}

std::vector<int> MrtaInstance::skills_of_robot(int r) const {
  std::vector<int> out;
  for (int s = 0; s < skills; ++s)
    if (robot_skills[static_cast<std::size_t>(r)][static_cast<std::size_t>(s)]) out.push_back(s);
  return out;
}

namespace {

const json& member(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key))
    throw InputError(where, std::string("missing key \"") + key +
                                "\" (an MRTA instance has Q, R, "
                                "T_e, T_t, task_locations, precedence_constraints)");
  return j.at(key);
}

const json& array_of(const json& j, const std::string& where, std::size_t n, const char* what) {
  if (!j.is_array()) throw InputError(where, std::string("expected an array (") + what + ")");
  if (n != 0 && j.size() != n)
    throw InputError(where, std::string("expected ") + std::to_string(n) + " entries (" + what +
                                "), got " + std::to_string(j.size()));
  return j;
}

bool flag(const json& j, const std::string& where) {
  if (j.is_boolean()) return j.get<bool>();
  if (j.is_number() && (j.get<double>() == 0.0 || j.get<double>() == 1.0))
    return j.get<double>() == 1.0;
  throw InputError(where, "expected 0 or 1, got " + j.dump());
}

double seconds(const json& j, const std::string& where) {
  if (!j.is_number() || !std::isfinite(j.get<double>()) || j.get<double>() < 0.0 ||
      j.get<double>() > 1e9)
    throw InputError(where, "expected a time in [0, 1e9] s, got " + j.dump());
  return j.get<double>();
}

std::vector<std::vector<bool>> flag_matrix(const json& j, const std::string& where,
                                           std::size_t rows, std::size_t cols, const char* what) {
  array_of(j, where, rows, what);
  if (j.empty()) throw InputError(where, std::string("expected at least one row (") + what + ")");
  const std::size_t width = cols != 0 ? cols : (j[0].is_array() ? j[0].size() : 0);
  if (width == 0) throw InputError(where + "/0", "expected a non-empty array of 0/1 (skills)");
  std::vector<std::vector<bool>> out;
  for (std::size_t r = 0; r < j.size(); ++r) {
    const std::string w = where + "/" + std::to_string(r);
    array_of(j[r], w, width, "one 0/1 per skill");
    std::vector<bool> row;
    for (std::size_t c = 0; c < width; ++c)
      row.push_back(flag(j[r][c], w + "/" + std::to_string(c)));
    out.push_back(std::move(row));
  }
  return out;
}

// True when the precedence pairs (1-based tasks) have a cycle.
bool has_cycle(int tasks, const std::vector<std::pair<int, int>>& pairs) {
  std::vector<std::vector<int>> next(static_cast<std::size_t>(tasks + 2));
  std::vector<int> indeg(static_cast<std::size_t>(tasks + 2), 0);
  for (auto [a, b] : pairs) {
    next[static_cast<std::size_t>(a)].push_back(b);
    ++indeg[static_cast<std::size_t>(b)];
  }
  std::vector<int> ready;
  for (int i = 1; i <= tasks; ++i)
    if (indeg[static_cast<std::size_t>(i)] == 0) ready.push_back(i);
  int seen = 0;
  while (!ready.empty()) {
    const int i = ready.back();
    ready.pop_back();
    ++seen;
    for (int k : next[static_cast<std::size_t>(i)])
      if (--indeg[static_cast<std::size_t>(k)] == 0) ready.push_back(k);
  }
  return seen != tasks;
}

}  // namespace

MrtaInstance mrta_from_json(const json& j, const std::string& where) {
  if (!j.is_object())
    throw InputError(where, "expected an MRTA instance object with Q, R, T_e, T_t, ...");
  MrtaInstance in;
  in.robot_skills = flag_matrix(member(j, "Q", where), where + "/Q", 0, 0, "one row per robot");
  in.robots = static_cast<int>(in.robot_skills.size());
  in.skills = static_cast<int>(in.robot_skills[0].size());
  const json& r = member(j, "R", where);
  array_of(r, where + "/R", 0, "one row per task, dummy start and end included");
  if (r.size() < 3)
    throw InputError(where + "/R",
                     "expected at least 3 rows (start depot, a task, end depot), got " +
                         std::to_string(r.size()));
  const std::size_t n = r.size();  // M + 2
  in.tasks = static_cast<int>(n) - 2;
  in.task_skills =
      flag_matrix(r, where + "/R", n, static_cast<std::size_t>(in.skills), "one row per task");
  for (int i = 1; i <= in.tasks; ++i)
    if (in.skills_of_task(i).empty())
      throw InputError(where + "/R/" + std::to_string(i),
                       "expected a task that needs at least one skill");
  const json& te = array_of(member(j, "T_e", where), where + "/T_e", n, "one time per task");
  for (std::size_t i = 0; i < n; ++i)
    in.exec_s.push_back(seconds(te[i], where + "/T_e/" + std::to_string(i)));
  const json& tt = array_of(member(j, "T_t", where), where + "/T_t", n, "one row per task");
  for (std::size_t a = 0; a < n; ++a) {
    const std::string w = where + "/T_t/" + std::to_string(a);
    array_of(tt[a], w, n, "one travel time per task");
    std::vector<double> row;
    for (std::size_t b = 0; b < n; ++b)
      row.push_back(seconds(tt[a][b], w + "/" + std::to_string(b)));
    in.travel_s.push_back(std::move(row));
  }
  const json& loc = array_of(member(j, "task_locations", where), where + "/task_locations", n,
                             "one [x, y] per task");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string w = where + "/task_locations/" + std::to_string(i);
    if (!loc[i].is_array() || loc[i].size() < 2 || !loc[i][0].is_number() ||
        !loc[i][1].is_number() || !std::isfinite(loc[i][0].get<double>()) ||
        !std::isfinite(loc[i][1].get<double>()) || std::abs(loc[i][0].get<double>()) > 1e7 ||
        std::abs(loc[i][1].get<double>()) > 1e7)
      throw InputError(
          w, "expected a point [x, y] with coordinates within 1e7 m, got " + loc[i].dump());
    in.locations.emplace_back(loc[i][0].get<double>(), loc[i][1].get<double>());
  }
  if (j.contains("precedence_constraints")) {
    const std::string wp = where + "/precedence_constraints";
    const json& pc = array_of(j.at("precedence_constraints"), wp, 0, "pairs [i, j]");
    const int last = in.tasks + 1;
    std::set<std::pair<int, int>> seen;
    for (std::size_t k = 0; k < pc.size(); ++k) {
      const std::string w = wp + "/" + std::to_string(k);
      if (!pc[k].is_array() || pc[k].size() != 2 || !pc[k][0].is_number_integer() ||
          !pc[k][1].is_number_integer())
        throw InputError(w, "expected a pair of task indices [i, j], got " + pc[k].dump());
      const auto a = pc[k][0].get<std::int64_t>(), b = pc[k][1].get<std::int64_t>();
      for (std::int64_t v : {a, b})
        if (v < 0 || v > last)
          throw InputError(
              w, "expected task indices in [0, " + std::to_string(last) + "], got " + pc[k].dump());
      if (a == b) throw InputError(w, "a task cannot precede itself: " + pc[k].dump());
      if (a == 0 || b == last) continue;  // always holds
      if (a == last || b == 0)
        throw InputError(
            w, "the end depot cannot precede a task, nor a task the start depot: " + pc[k].dump());
      if (seen.insert({static_cast<int>(a), static_cast<int>(b)}).second)
        in.precedence.emplace_back(static_cast<int>(a), static_cast<int>(b));
    }
    if (has_cycle(in.tasks, in.precedence))
      throw InputError(wp, "the precedence pairs form a cycle (no schedule can meet them)");
  }
  return in;
}

json mrta_to_json(const MrtaInstance& in) {
  auto flags = [](const std::vector<std::vector<bool>>& m) {
    json out = json::array();
    for (const auto& row : m) {
      json r = json::array();
      for (bool b : row) r.push_back(b ? 1 : 0);
      out.push_back(r);
    }
    return out;
  };
  json loc = json::array();
  for (auto [x, y] : in.locations) loc.push_back({x, y});
  json pc = json::array();
  for (auto [a, b] : in.precedence) pc.push_back({a, b});
  return {
      {"Q", flags(in.robot_skills)}, {"R", flags(in.task_skills)}, {"T_e", in.exec_s},
      {"T_t", in.travel_s},          {"task_locations", loc},      {"precedence_constraints", pc}};
}

MrtaSolution mrta_solution_from_json(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("makespan"))
    throw InputError(where, "expected a solution object with \"makespan\"");
  MrtaSolution s;
  s.makespan_s = seconds(j.at("makespan"), where + "/makespan");
  return s;
}

MrtaInstance generate_mrta(const MrtaGeneratorSpec& spec) {
  auto in_range = [](int v, int lo, int hi, const char* opt, const char* what) {
    if (v < lo || v > hi)
      throw InputError(opt, std::string("expected ") + what + " in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(v));
  };
  in_range(spec.tasks, 1, 200, "--tasks", "a number of tasks");
  in_range(spec.robots, 1, 50, "--robots", "a number of robots");
  in_range(spec.skills, 1, 20, "--skills", "a number of skills");
  if (!(spec.multi_skill >= 0.0 && spec.multi_skill <= 1.0))
    throw InputError("--multi-skill", "expected a probability in [0, 1]");
  const int max_pairs = spec.tasks * (spec.tasks - 1) / 2;
  in_range(spec.precedence, 0, max_pairs, "--precedence",
           "a number of precedence pairs (at most M (M - 1) / 2)");
  if (spec.one_skill_per_robot && spec.robots < spec.skills)
    throw InputError("--robots", "one skill per robot needs at least as many robots as skills");
  in_range(spec.max_robot_skills, 0, 20, "--robot-skills",
           "a largest number of skills per robot (0: no limit)");
  if (spec.max_robot_skills > 0 && spec.robots * spec.max_robot_skills < spec.skills)
    throw InputError("--robot-skills",
                     "every skill needs a robot: N x MAX must be at least S, got " +
                         std::to_string(spec.robots) + " x " +
                         std::to_string(spec.max_robot_skills) + " < " +
                         std::to_string(spec.skills));
  TSTSIM_DEMAND(spec.exec_min_s >= 0 && spec.exec_min_s <= spec.exec_max_s);

  auto rng = des::RandomStream::derive(spec.seed, "mrta-generator");
  MrtaInstance in;
  in.tasks = spec.tasks;
  in.robots = spec.robots;
  in.skills = spec.skills;
  const int n = spec.tasks + 2;
  for (int i = 0; i < n; ++i)
    in.locations.emplace_back(std::round(rng.uniform(0.0, spec.square_m)),
                              std::round(rng.uniform(0.0, spec.square_m)));
  for (int a = 0; a < n; ++a) {
    std::vector<double> row;
    for (int b = 0; b < n; ++b) {
      const auto& pa = in.locations[static_cast<std::size_t>(a)];
      const auto& pb = in.locations[static_cast<std::size_t>(b)];
      row.push_back(
          std::round(std::hypot(pa.first - pb.first, pa.second - pb.second) / spec.speed_mps));
    }
    in.travel_s.push_back(std::move(row));
  }
  // Rounding can break the triangle inequality by a second: close the matrix, so the travel is
  // metric and tstsim's travel closure leaves it as it is.
  for (int k = 0; k < n; ++k)
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        auto& ab = in.travel_s[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
        ab =
            std::min(ab, in.travel_s[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] +
                             in.travel_s[static_cast<std::size_t>(k)][static_cast<std::size_t>(b)]);
      }
  const auto S = static_cast<std::size_t>(spec.skills);
  in.task_skills.assign(static_cast<std::size_t>(n), std::vector<bool>(S, false));
  in.exec_s.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 1; i <= spec.tasks; ++i) {
    auto& row = in.task_skills[static_cast<std::size_t>(i)];
    if (spec.skills >= 2 && rng.bernoulli(spec.multi_skill)) {
      std::vector<int> order(S);
      for (std::size_t s = 0; s < S; ++s) order[s] = static_cast<int>(s);
      for (std::size_t s = S - 1; s > 0; --s)
        std::swap(
            order[s],
            order[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(s)))]);
      const auto k = rng.uniform_int(2, spec.skills);
      for (std::int64_t t = 0; t < k; ++t)
        row[static_cast<std::size_t>(order[static_cast<std::size_t>(t)])] = true;
    } else {
      row[static_cast<std::size_t>(rng.uniform_int(0, spec.skills - 1))] = true;
    }
    in.exec_s[static_cast<std::size_t>(i)] =
        static_cast<double>(rng.uniform_int(spec.exec_min_s, spec.exec_max_s));
  }
  in.robot_skills.assign(static_cast<std::size_t>(spec.robots), std::vector<bool>(S, false));
  if (spec.one_skill_per_robot) {
    // Robot r < S holds skill r (every skill covered), the others a uniform one.
    for (int r = 0; r < spec.robots; ++r)
      in.robot_skills[static_cast<std::size_t>(r)][static_cast<std::size_t>(
          r < spec.skills ? r : rng.uniform_int(0, spec.skills - 1))] = true;
  } else {
    const int cap = spec.max_robot_skills;
    auto count = [](const std::vector<bool>& row) {
      return static_cast<int>(std::count(row.begin(), row.end(), true));
    };
    // A uniform held skill of `row` (its index among the held ones drawn uniformly).
    auto drop_one = [&](std::vector<bool>& row, const std::function<bool(std::size_t)>& may) {
      std::vector<std::size_t> held;
      for (std::size_t s = 0; s < S; ++s)
        if (row[s] && may(s)) held.push_back(s);
      TSTSIM_DEMAND(!held.empty());
      row[held[static_cast<std::size_t>(
          rng.uniform_int(0, static_cast<std::int64_t>(held.size()) - 1))]] = false;
    };
    for (auto& row : in.robot_skills) {
      for (std::size_t s = 0; s < S; ++s) row[s] = rng.bernoulli(0.5);
      if (std::find(row.begin(), row.end(), true) == row.end())
        row[static_cast<std::size_t>(rng.uniform_int(0, spec.skills - 1))] = true;
      while (cap > 0 && count(row) > cap) drop_one(row, [](std::size_t) { return true; });
    }
    for (std::size_t s = 0; s < S; ++s) {
      bool held = false;
      for (const auto& row : in.robot_skills) held = held || row[s];
      if (held) continue;
      if (cap == 0) {
        in.robot_skills[static_cast<std::size_t>(rng.uniform_int(0, spec.robots - 1))][s] = true;
        continue;
      }
      // A robot with room, else one giving up a skill another robot also holds (one exists:
      // N x MAX >= S and skill s is held by nobody).
      std::vector<std::size_t> room;
      for (std::size_t r = 0; r < in.robot_skills.size(); ++r)
        if (count(in.robot_skills[r]) < cap) room.push_back(r);
      if (room.empty()) {
        auto shared = [&](std::size_t k) {
          int holders = 0;
          for (const auto& row : in.robot_skills) holders += row[k] ? 1 : 0;
          return holders > 1;
        };
        std::vector<std::size_t> can;
        for (std::size_t r = 0; r < in.robot_skills.size(); ++r)
          for (std::size_t k = 0; k < S; ++k)
            if (in.robot_skills[r][k] && shared(k)) {
              can.push_back(r);
              break;
            }
        TSTSIM_DEMAND(!can.empty());
        const std::size_t r = can[static_cast<std::size_t>(
            rng.uniform_int(0, static_cast<std::int64_t>(can.size()) - 1))];
        drop_one(in.robot_skills[r], shared);
        room.push_back(r);
      }
      in.robot_skills[room[static_cast<std::size_t>(
          rng.uniform_int(0, static_cast<std::int64_t>(room.size()) - 1))]][s] = true;
    }
  }
  // K distinct pairs (a before b in a random order of the tasks): acyclic by construction.
  std::vector<int> order;
  for (int i = 1; i <= spec.tasks; ++i) order.push_back(i);
  for (std::size_t s = order.size() - 1; s > 0; --s)
    std::swap(order[s],
              order[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(s)))]);
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size(); ++b) pairs.emplace_back(order[a], order[b]);
  for (int k = 0; k < spec.precedence; ++k) {
    const auto pick = rng.uniform_int(k, static_cast<std::int64_t>(pairs.size()) - 1);
    std::swap(pairs[static_cast<std::size_t>(k)], pairs[static_cast<std::size_t>(pick)]);
    in.precedence.push_back(pairs[static_cast<std::size_t>(k)]);
  }
  return in;
}

}  // namespace tstsim::mrta
