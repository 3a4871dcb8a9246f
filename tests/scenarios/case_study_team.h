// The case-study scenario cut to a few platforms, as the execution, verification and coalition
// tests of scenarios_tests build their missions from it.
#pragma once

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios::testing {

/// scenarios/data/case-study.json with no operator steps and no faults, its fleet cut to
/// `platforms` (in the file's order), every one of them operator OP1's (OP2 keeps none);
/// renamed `name` unless empty. `edit`, when given, may change each kept platform's JSON (add a
/// capability, say) before it joins the fleet.
inline nlohmann::json case_study_team(const std::vector<std::string>& platforms,
                                      const std::string& name = "",
                                      const std::function<void(nlohmann::json&)>& edit = {}) {
  std::ifstream f(std::string(TSTSIM_SOURCE_DIR) + "/scenarios/data/case-study.json");
  nlohmann::json j = nlohmann::json::parse(f);
  if (!name.empty()) j["name"] = name;
  for (auto& op : j["operators"]) op["script"] = nlohmann::json::array();
  nlohmann::json fleet = nlohmann::json::array();
  for (nlohmann::json p : j["fleet"]) {
    if (std::find(platforms.begin(), platforms.end(), p["name"].get<std::string>()) ==
        platforms.end())
      continue;
    p["operator"] = "OP1";
    if (edit) edit(p);
    fleet.push_back(p);
  }
  j["fleet"] = fleet;
  j["operators"][0]["platforms"] = platforms;
  j["operators"][1]["platforms"] = nlohmann::json::array();
  j["faults"] = nlohmann::json::array();
  return j;
}

}  // namespace tstsim::scenarios::testing
