#include "scenarios/table_instance.h"

#include <cmath>
#include <string>
#include <vector>

namespace tstsim::scenarios {
using nlohmann::json;

json make_table_cost_model(const json& places, const json& /*fleet*/) {
  struct P {
    std::string name, kind;
    double x, y;
  };
  std::vector<P> ps;
  for (const auto& p : places)
    ps.push_back({p["name"].get<std::string>(), p["kind"].get<std::string>(),
                  p["at"][0].get<double>(), p["at"][1].get<double>()});
  auto dist = [](const P& a, const P& b) { return std::hypot(a.x - b.x, a.y - b.y); };
  json names = json::array();
  json matrix = json::array();
  for (const auto& a : ps) {
    names.push_back(a.name);
    json row = json::array();
    for (const auto& b : ps)
      row.push_back(a.name == b.name ? 0.0 : std::round(dist(a, b) / 10.0 + 20.0));
    matrix.push_back(row);
  }
  json durations = json::object();
  auto is = [](const P& p, const char* kind) { return p.kind == kind; };
  auto is_drop = [](const P& p) {
    return p.name.size() > 5 && p.name.substr(p.name.size() - 5) == "-drop";
  };
  for (const auto& a : ps) {
    for (const auto& b : ps) {
      if (a.name == b.name) continue;
      const double d = dist(a, b);
      const std::string pair = "@" + a.name + ">" + b.name;
      if (is(a, "depot") && is(b, "carrier-start"))
        durations["load-box" + pair] = std::round(d / 8.0 + 50.0);
      if (is(a, "carrier-start") && is_drop(b))
        durations["fly-carrier" + pair] = std::round(d / 5.0 + 100.0);
      if (is_drop(a) && is(b, "survivor"))
        durations["unload-deliver" + pair] = std::round(d / 8.0 + 50.0);
      if (is(a, "depot") && is(b, "survivor"))
        durations["deliver-box" + pair] = std::round(d / 8.0 + 50.0);
    }
  }
  return {{"kind", "table"},
          {"places", names},
          {"travel_s", {{"*", matrix}}},
          {"durations_s", {{"*", durations}}}};
}

}  // namespace tstsim::scenarios
