#include "scenarios/mrta/mrta_scenario.h"

#include <cmath>
#include <sstream>

#include "tst/tst.h"
#include "tst/tst_json.h"

namespace tstsim::mrta {
using nlohmann::json;

std::string skill_capability(int s) { return "skill" + std::to_string(s); }

namespace {

// "T3", "R1": appended rather than `"T" + std::to_string(i)`, which trips GCC 12's
// -Wstringop-overflow false positive.
std::string numbered(char prefix, int i) {
  std::string out(1, prefix);
  out += std::to_string(i);
  return out;
}

std::string task_place(const MrtaInstance& in, int i) {
  if (i == 0) return "start";
  if (i == in.tasks + 1) return "end";
  return numbered('T', i);
}

std::string join(const std::vector<int>& v, const char* prefix) {
  std::string out;
  for (int x : v) out += (out.empty() ? "" : ", ") + std::string(prefix) + std::to_string(x);
  return out;
}

}  // namespace

MrtaMapping mrta_scenario(const MrtaInstance& in, const std::string& name,
                          const std::string& origin, MultiSkill mapping) {
  const bool coalition = mapping == MultiSkill::kCoalition;
  MrtaMapping m;
  const int n = in.tasks + 2;

  // Places and the table cost model.
  json places = json::array();
  json names = json::array();
  json travel = json::array();
  json durations = json::object();
  for (int i = 0; i < n; ++i) {
    const auto [x, y] = in.locations[static_cast<std::size_t>(i)];
    places.push_back({{"name", task_place(in, i)},
                      {"kind", i == 0 ? "start" : "other"},
                      {"at", json::array({x, y})}});
    names.push_back(task_place(in, i));
    json row = json::array();
    for (int k = 0; k < n; ++k)
      row.push_back(i == k ? 0.0
                           : in.travel_s[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)]);
    travel.push_back(row);
    if (i >= 1 && i <= in.tasks)
      durations["mrta-task@" + task_place(in, i)] = in.exec_s[static_cast<std::size_t>(i)];
  }
  for (int i : {0, n - 1})
    if (in.exec_s[static_cast<std::size_t>(i)] != 0.0)
      m.notes.push_back("T_e[" + std::to_string(i) +
                        "] = " + json(in.exec_s[static_cast<std::size_t>(i)]).dump() +
                        " s of a dummy depot task is not counted");

  // Fleet.
  json fleet = json::array();
  for (int r = 0; r < in.robots; ++r) {
    json caps = json::array();
    for (int s : in.skills_of_robot(r)) caps.push_back(skill_capability(s));
    if (coalition) caps.push_back(kRobotCapability);
    fleet.push_back({{"name", numbered('R', r + 1)},
                     {"type", "robot"},
                     {"operator", "OP1"},
                     {"capabilities", caps},
                     {"start_place", "start"},
                     {"home_place", "end"}});
  }
  for (int s = 0; s < in.skills; ++s) {
    bool held = false;
    for (int r = 0; r < in.robots; ++r)
      held = held || in.robot_skills[static_cast<std::size_t>(r)][static_cast<std::size_t>(s)];
    bool needed = false;
    for (int i = 1; i <= in.tasks; ++i)
      needed = needed || in.task_skills[static_cast<std::size_t>(i)][static_cast<std::size_t>(s)];
    if (needed && !held)
      m.notes.push_back("skill " + std::to_string(s) + " is needed but no robot holds it");
  }

  // The TST.
  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent, {}, "mission");
  std::vector<tst::NodeId> first_action(static_cast<std::size_t>(n), tst::kNoNode);
  auto add_work = [&](tst::NodeId parent, int i, int s, const std::string& node_name) {
    const tst::NodeId a = t.add_action(parent, "mrta-task", node_name);
    t.set_param(a, "from", tst::Param::of_text(task_place(in, i)));
    t.set_param(a, "to", tst::Param::of_text(task_place(in, i)));
    t.node(a).capabilities = {skill_capability(s)};
    return a;
  };
  for (int i = 1; i <= in.tasks; ++i) {
    const std::vector<int> need = in.skills_of_task(i);
    const std::string tname = numbered('T', i);
    if (need.size() == 1) {
      first_action[static_cast<std::size_t>(i)] = add_work(root, i, need[0], tname);
      continue;
    }
    if (coalition) {
      // One node done by robots covering its skills together (minimal covers: a robot holding
      // two of them may do it alone, as the benchmark allows).
      const tst::NodeId a = add_work(root, i, need[0], tname);
      t.node(a).capabilities = {kRobotCapability};
      tst::Coalition co;
      for (int s : need) co.covers.push_back(skill_capability(s));
      t.node(a).coalition = co;
      first_action[static_cast<std::size_t>(i)] = a;
      continue;
    }
    const tst::NodeId c = t.add_node(root, tst::NodeKind::kConcurrent, {}, tname);
    std::vector<tst::NodeId> parts;
    for (int s : need) parts.push_back(add_work(c, i, s, tname + "_s" + std::to_string(s)));
    for (std::size_t k = 1; k < parts.size(); ++k) {
      t.add_tree_constraint(tst::TemporalConstraint::same_time(tst::TimeRef::ts(parts[0]),
                                                               tst::TimeRef::ts(parts[k])));
      t.add_tree_constraint(tst::TemporalConstraint::same_time(tst::TimeRef::te(parts[0]),
                                                               tst::TimeRef::te(parts[k])));
    }
    first_action[static_cast<std::size_t>(i)] = parts[0];
    for (int r = 0; r < in.robots; ++r) {
      std::vector<int> both;
      for (int s : need)
        if (in.robot_skills[static_cast<std::size_t>(r)][static_cast<std::size_t>(s)])
          both.push_back(s);
      if (both.size() >= 2)
        m.restrictions.push_back("task " + std::to_string(i) + " needs skills " + join(need, "") +
                                 "; robot R" + std::to_string(r + 1) + " holds " + join(both, "") +
                                 " of them but does one action at a time, so it cannot cover "
                                 "them alone as the benchmark allows");
    }
  }
  for (auto [a, b] : in.precedence)
    t.add_tree_constraint(tst::TemporalConstraint::precedence(
        tst::TimeRef::te(first_action[static_cast<std::size_t>(a)]),
        tst::TimeRef::ts(first_action[static_cast<std::size_t>(b)])));
  t.validate();

  std::ostringstream desc;
  desc << "MRTA instance (" << origin << "): " << in.tasks << " tasks, " << in.robots << " robots, "
       << in.skills << " skills, " << in.precedence.size()
       << " precedence pairs; table cost model, robots start at 'start' and end at 'end'";
  if (coalition) desc << "; multi-skill tasks are coalition nodes covering their skills";
  if (m.restrictions.empty()) {
    desc << "; the mapping is exact";
  } else {
    desc << "; the split of multi-skill tasks is a restriction:";
    for (const auto& r : m.restrictions) desc << ' ' << r << ';';
  }
  for (const auto& note : m.notes) desc << "; note: " << note;

  m.scenario = {
      {"format", "tstsim-scenario/1"},
      {"name", name},
      {"description", desc.str()},
      {"seed", 1},
      {"platform_types", {{"robot", json::object()}}},
      {"fleet", fleet},
      {"operators",
       json::array({{{"name", "OP1"}, {"script", json::array({{{"do", "approve"}}})}}})},
      {"mission_operator", "OP1"},
      {"network", {{"base_latency", "20ms"}, {"bandwidth_bytes_per_s", 250000}, {"jitter", "2ms"}}},
      {"cost_model",
       {{"kind", "table"},
        {"places", names},
        {"travel_s", {{"*", travel}}},
        {"durations_s", {{"*", durations}}}}},
      {"world", {{"places", places}}},
      {"tst", tst::tst_to_json(t)}};
  return m;
}

}  // namespace tstsim::mrta
