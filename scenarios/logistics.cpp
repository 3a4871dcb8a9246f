#include "scenarios/logistics.h"

#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "des/random.h"
#include "scenarios/table_instance.h"
#include "tst/tst.h"
#include "tst/tst_json.h"

namespace tstsim::scenarios {
using nlohmann::json;

namespace {
struct Groups {
  int carrier_groups = 0;
  int direct = 0;
};
Groups groups_of(int boxes) {
  Groups g;
  g.carrier_groups = (boxes - 1) / 4;
  g.direct = boxes - 4 * g.carrier_groups;
  return g;
}

json at(double x, double y) { return json::array({std::round(x), std::round(y)}); }
}  // namespace

int logistics_node_count(int boxes) {
  const Groups g = groups_of(boxes);
  return 1 + 12 * g.carrier_groups + g.direct;
}

json make_logistics_scenario(const LogisticsSpec& spec) {
  if (spec.boxes < 1 || spec.boxes > 400)
    throw InputError("--boxes", "expected a number of boxes in [1, 400]");
  if (spec.platforms < 1 || spec.platforms > 100)
    throw InputError("--platforms", "expected a number of platforms in [1, 100]");
  if (spec.cost != "table" && spec.cost != "physics")
    throw InputError("--cost", "expected table or physics");
  const Groups g = groups_of(spec.boxes);
  auto rng = des::RandomStream::derive(spec.seed, "logistics-generator");
  const double L = spec.world_size_m;

  // Places: the depot and the carriers' start in the south-west, each carrier group's drop
  // point and its survivors spread over the middle, direct-delivery survivors far north-east.
  json places = json::array();
  const double depot_x = 0.18 * L, depot_y = 0.15 * L;
  places.push_back({{"name", "depot"}, {"kind", "depot"}, {"at", at(depot_x, depot_y)}});
  for (int c = 1; c <= g.carrier_groups; ++c) {
    places.push_back({{"name", "C" + std::to_string(c) + "-start"},
                      {"kind", "carrier-start"},
                      {"at", at(depot_x + 60.0 * c, depot_y - 40.0)}});
  }
  int survivor = 0;
  for (int c = 1; c <= g.carrier_groups; ++c) {
    const double cx = rng.uniform(0.35 * L, 0.7 * L), cy = rng.uniform(0.3 * L, 0.65 * L);
    places.push_back(
        {{"name", "C" + std::to_string(c) + "-drop"}, {"kind", "other"}, {"at", at(cx, cy)}});
    for (int b = 0; b < 4; ++b) {
      const double ang = rng.uniform(0.0, 2.0 * M_PI), r = rng.uniform(0.06 * L, 0.18 * L);
      places.push_back({{"name", "S" + std::to_string(++survivor)},
                        {"kind", "survivor"},
                        {"at", at(std::clamp(cx + r * std::cos(ang), 0.05 * L, 0.95 * L),
                                  std::clamp(cy + r * std::sin(ang), 0.05 * L, 0.95 * L))}});
    }
  }
  for (int d = 0; d < g.direct; ++d) {
    places.push_back({{"name", "S" + std::to_string(++survivor)},
                      {"kind", "survivor"},
                      {"at", at(rng.uniform(0.7 * L, 0.92 * L), rng.uniform(0.7 * L, 0.92 * L))}});
  }
  // Platform bases near the depot, a little apart.
  json fleet = json::array();
  for (int p = 1; p <= spec.platforms; ++p) {
    const std::string name = "P" + std::to_string(p);
    const double ang = 2.0 * M_PI * (p - 1) / spec.platforms;
    places.push_back({{"name", name + "-base"},
                      {"kind", "start"},
                      {"at", at(depot_x + rng.uniform(150.0, 600.0) * std::cos(ang),
                                depot_y + 300.0 + rng.uniform(150.0, 600.0) * std::sin(ang))}});
    json caps = json::array({"fly", "carry-box"});
    if (p % 2 == 1) caps.push_back("fly-carrier");
    if (rng.bernoulli(0.5)) caps.push_back("scan");
    fleet.push_back({{"name", name},
                     {"type", "rmax"},
                     {"operator", "OP1"},
                     {"capabilities", caps},
                     {"start_place", name + "-base"}});
  }

  // The TST.
  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent);
  int box = 0;
  for (int c = 1; c <= g.carrier_groups; ++c) {
    const std::string carrier = "C" + std::to_string(c);
    const tst::NodeId seq = t.add_node(root, tst::NodeKind::kSequence);
    const tst::NodeId load = t.add_node(seq, tst::NodeKind::kConcurrent);
    std::vector<int> group_boxes;
    for (int b = 0; b < 4; ++b) {
      const int id = ++box;
      group_boxes.push_back(id);
      const tst::NodeId n = t.add_action(load, "load-box");
      t.set_param(n, "from", tst::Param::of_text("depot"));
      t.set_param(n, "to", tst::Param::of_text(carrier + "-start"));
      t.set_param(n, "box", tst::Param::of_text("B" + std::to_string(id)));
      t.set_param(n, "carrier", tst::Param::of_text(carrier));
    }
    const tst::NodeId fly = t.add_action(seq, "fly-carrier");
    t.set_param(fly, "from", tst::Param::of_text(carrier + "-start"));
    t.set_param(fly, "to", tst::Param::of_text(carrier + "-drop"));
    t.set_param(fly, "carrier", tst::Param::of_text(carrier));
    const tst::NodeId unload = t.add_node(seq, tst::NodeKind::kConcurrent);
    for (int id : group_boxes) {
      const tst::NodeId n = t.add_action(unload, "unload-deliver");
      t.set_param(n, "from", tst::Param::of_text(carrier + "-drop"));
      t.set_param(n, "to", tst::Param::of_text("S" + std::to_string(id)));
      t.set_param(n, "box", tst::Param::of_text("B" + std::to_string(id)));
      t.set_param(n, "carrier", tst::Param::of_text(carrier));
    }
  }
  for (int d = 0; d < g.direct; ++d) {
    const int id = ++box;
    const tst::NodeId n = t.add_action(root, "deliver-box");
    t.set_param(n, "from", tst::Param::of_text("depot"));
    t.set_param(n, "to", tst::Param::of_text("S" + std::to_string(id)));
    t.set_param(n, "box", tst::Param::of_text("B" + std::to_string(id)));
  }
  t.validate();

  const std::string name =
      "Log" + std::to_string(spec.boxes) + "-" + std::to_string(spec.platforms) + "P";
  json s = {
      {"format", "tstsim-scenario/1"},
      {"name", name},
      {"description", "LogK-nP logistics instance shaped like the case study (generated, seed " +
                          std::to_string(spec.seed) + ")"},
      {"seed", spec.seed},
      {"platform_types", {{"rmax", json::object()}}},
      {"fleet", fleet},
      {"operators",
       json::array({{{"name", "OP1"}, {"script", json::array({{{"do", "approve"}}})}}})},
      {"mission_operator", "OP1"},
      {"network", {{"base_latency", "20ms"}, {"bandwidth_bytes_per_s", 250000}, {"jitter", "2ms"}}},
      {"tst", tst::tst_to_json(t)}};
  json world = {{"places", places}};
  if (spec.cost == "physics") {
    world["heightmap"] = spec.heightmap;
    world["metres_per_pixel"] = 4.0;
    world["height_scale"] = 0.01;
    world["voxel_m"] = 4.0;
    s["cost_model"] = {{"kind", "physics"}};
  } else {
    s["cost_model"] = make_table_cost_model(places, fleet);
  }
  s["world"] = world;
  return s;
}

}  // namespace tstsim::scenarios
