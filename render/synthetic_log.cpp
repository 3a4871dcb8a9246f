#include "render/synthetic_log.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "render/height_grid.h"
#include "render/image_io.h"
#include "render/mission_log.h"
#include "tst/action_types.h"

#ifndef TSTSIM_RENDER_SOURCE_ROOT
#define TSTSIM_RENDER_SOURCE_ROOT ""
#endif

namespace tstsim::render {
namespace {

using Json = nlohmann::ordered_json;
// Action type names: the one table's (tst/action_types.h).
using tst::action::kDeliverBox;
using tst::action::kFlyCarrier;
using tst::action::kFlyTo;
using tst::action::kLoadBox;
using tst::action::kScanArea;
using tst::action::kUnloadDeliver;

constexpr double kRef = 1024.0;  // positions below are metres on a 1024 m reference square

struct Key {
  double t;     // mission time (s)
  double x, y;  // reference metres
  double agl;   // height above ground (m)
  std::string node;
};

struct Line {
  std::int64_t t_ns;
  int seq;
  Json json;
};

std::int64_t ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
double round_mm(double v) { return std::round(v * 1000.0) / 1000.0; }

Json vec(const Eigen::Vector3d& v) {
  return Json::array({round_mm(v.x()), round_mm(v.y()), round_mm(v.z())});
}

// Procedural rolling hills with a hill in the north-east, up to 150 m; raw = metres / scale.
Gray16Image procedural_heightmap(int n, double height_scale) {
  Gray16Image img;
  img.width = img.height = n;
  img.values.resize(static_cast<std::size_t>(n) * n);
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const double x = col * kRef / (n - 1);
      const double y = (n - 1 - row) * kRef / (n - 1);
      double h =
          0.25 + 0.12 * std::sin(x / 140.0) * std::cos(y / 190.0) +
          0.06 * std::sin((x + 2.0 * y) / 75.0) +
          0.5 * std::exp(-((x - 880) * (x - 880) + (y - 900) * (y - 900)) / (2 * 160.0 * 160.0)) +
          0.2 * std::exp(-((x - 150) * (x - 150) + (y - 850) * (y - 850)) / (2 * 120.0 * 120.0));
      const double raw = std::clamp(h, 0.0, 1.0) * 150.0 / height_scale;
      img.values[static_cast<std::size_t>(row) * n + col] =
          static_cast<std::uint16_t>(std::lround(std::min(raw, 65535.0)));
    }
  }
  return img;
}

// Flight plans as key frames; positions between keys are linear, heights follow the terrain.
class Plan {
 public:
  explicit Plan(Key start) { keys_.push_back(std::move(start)); }
  // Fly (or hover: same x, y) to the point, arriving at time t.
  Plan& to(double t, double x, double y, double agl, const std::string& node) {
    keys_.push_back({t, x, y, agl, node});
    return *this;
  }
  Plan& hold(double t, const std::string& node) {
    Key k = keys_.back();
    k.t = t;
    k.node = node;
    keys_.push_back(k);
    return *this;
  }
  [[nodiscard]] const std::vector<Key>& keys() const { return keys_; }
  // Reference-frame position, height above ground and node at time t.
  void at(double t, double& x, double& y, double& agl, std::string& node) const {
    if (t <= keys_.front().t) {
      x = keys_.front().x, y = keys_.front().y, agl = keys_.front().agl, node = "";
      return;
    }
    for (std::size_t i = 1; i < keys_.size(); ++i) {
      const Key& a = keys_[i - 1];
      const Key& b = keys_[i];
      if (t <= b.t) {
        const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
        x = a.x + u * (b.x - a.x);
        y = a.y + u * (b.y - a.y);
        agl = a.agl + u * (b.agl - a.agl);
        node = b.node;
        return;
      }
    }
    x = keys_.back().x, y = keys_.back().y, agl = keys_.back().agl, node = "";
  }

 private:
  std::vector<Key> keys_;
};

}  // namespace

std::string case_study_heightmap_path() {
  const std::filesystem::path p =
      std::filesystem::path(TSTSIM_RENDER_SOURCE_ROOT) / "scenarios/data/case-study-terrain.png";
  std::error_code ec;
  return std::filesystem::exists(p, ec) ? p.string() : std::string();
}

void write_synthetic_log(const std::string& path, const SyntheticLogOptions& options) {
  namespace fs = std::filesystem;
  const fs::path log_path(path);
  const fs::path dir = log_path.parent_path();
  TerrainRef terrain;
  terrain.metres_per_pixel = options.metres_per_pixel;
  terrain.height_scale = options.height_scale;
  std::string header_heightmap;
  if (options.heightmap.empty()) {
    const fs::path hm = dir / (log_path.stem().string() + "-terrain.png");
    write_png_gray16(hm.string(), procedural_heightmap(257, options.height_scale));
    terrain.heightmap = hm.string();
    terrain.metres_per_pixel = kRef / 256.0;
    header_heightmap = hm.filename().string();
  } else {
    terrain.heightmap = options.heightmap;
    header_heightmap = fs::absolute(options.heightmap).lexically_normal().string();
  }
  const HeightGrid grid = load_height_grid(terrain);
  const double scale = std::min(grid.width_m(), grid.depth_m()) / kRef;
  auto world = [&](double x, double y, double agl) {
    const double wx = grid.origin.x() + x * scale;
    const double wy = grid.origin.y() + y * scale;
    return Eigen::Vector3d(wx, wy, grid.height_at(wx, wy) + agl);
  };

  struct PlaceDef {
    const char* name;
    const char* kind;
    double x, y;
  };
  const std::vector<PlaceDef> places = {
      {"depot", "depot", 200, 220},   {"LZ", "other", 600, 560},
      {"S1", "survivor", 700, 650},   {"S2", "survivor", 540, 700},
      {"S3", "survivor", 760, 500},   {"S4", "survivor", 640, 470},
      {"S5", "survivor", 900, 160},   {"operator", "operator", 110, 120},
      {"P1-home", "start", 160, 260}, {"P2-home", "start", 175, 300},
      {"P3-home", "start", 215, 290},
  };
  auto place_xy = [&](const std::string& name) {
    for (const auto& p : places)
      if (name == p.name) return Eigen::Vector2d(p.x, p.y);
    TSTSIM_DEMAND_MSG(false, "unknown synthetic place");
    return Eigen::Vector2d(0, 0);
  };

  constexpr double kCruise = 40.0;  // m above ground
  const Eigen::Vector2d depot = place_xy("depot"), lz = place_xy("LZ");
  const Eigen::Vector2d h1 = place_xy("P1-home"), h2 = place_xy("P2-home"),
                        h3 = place_xy("P3-home");

  // P1: load 4 boxes at the depot, fly the carrier slung to LZ, deliver the boxes, fly home.
  Plan p1({0, h1.x(), h1.y(), 0, ""});
  p1.hold(8, "").to(14, h1.x(), h1.y(), 15, "N2").to(26, depot.x(), depot.y(), 15, "N2");
  p1.to(30, depot.x(), depot.y(), 3, "N2").hold(96, "N3");
  p1.to(104, depot.x(), depot.y(), kCruise, "N7").to(236, lz.x(), lz.y(), kCruise, "N7");
  p1.to(250, lz.x(), lz.y(), 14, "N7").hold(262, "N7");
  double t = 262;
  const char* deliver_nodes[] = {"N9", "N10", "N11", "N12"};
  const char* survivors[] = {"S1", "S2", "S3", "S4"};
  std::vector<double> pick_t, drop_t;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d s = place_xy(survivors[k]);
    const double leg = (s - lz).norm() / 9.0 + 6.0;
    p1.to(t + 6, lz.x(), lz.y(), 4, deliver_nodes[k]);
    pick_t.push_back(t + 10);
    p1.hold(t + 12, deliver_nodes[k]).to(t + 16, lz.x(), lz.y(), 25, deliver_nodes[k]);
    p1.to(t + 16 + leg, s.x(), s.y(), 25, deliver_nodes[k])
        .to(t + 22 + leg, s.x(), s.y(), 3, deliver_nodes[k]);
    drop_t.push_back(t + 24 + leg);
    p1.hold(t + 26 + leg, deliver_nodes[k]).to(t + 30 + leg, s.x(), s.y(), 25, deliver_nodes[k]);
    p1.to(t + 30 + 2 * leg - 6, lz.x(), lz.y(), 25, deliver_nodes[k]);
    t += 30 + 2 * leg - 6;
  }
  p1.to(t + 4, lz.x(), lz.y(), kCruise, "").to(t + 64, h1.x(), h1.y(), kCruise, "");
  p1.to(t + 76, h1.x(), h1.y(), 0, "").hold(640, "");

  // P2: scan the area with a lawnmower pattern, then return.
  const std::vector<Eigen::Vector2d> area = {{340, 760}, {560, 760}, {560, 940}, {340, 940}};
  Plan p2({0, h2.x(), h2.y(), 0, ""});
  p2.hold(5, "").to(12, h2.x(), h2.y(), 30, "N4").to(60, 350, 770, 30, "N4");
  double t2 = 60;
  for (int pass = 0; pass < 5; ++pass) {
    const double y = 770 + pass * 40.0;
    const double x_end = pass % 2 == 0 ? 550 : 350;
    t2 += 200 / 8.0;
    p2.to(t2, x_end, y, 30, "N5");
    if (pass < 4) {
      t2 += 6;
      p2.to(t2, x_end, y + 40, 30, "N5");
    }
  }
  p2.to(t2 + 55, h2.x(), h2.y(), 30, "").to(t2 + 65, h2.x(), h2.y(), 0, "").hold(640, "");

  // P3: deliver box B5 from the depot straight to S5 far away.
  const Eigen::Vector2d s5 = place_xy("S5");
  Plan p3({0, h3.x(), h3.y(), 0, ""});
  p3.hold(15, "").to(20, h3.x(), h3.y(), 15, "N8").to(32, depot.x(), depot.y(), 15, "N8");
  p3.to(36, depot.x(), depot.y(), 3, "N8")
      .hold(44, "N8")
      .to(50, depot.x(), depot.y(), kCruise, "N8");
  p3.to(120, s5.x(), s5.y(), kCruise, "N8").to(128, s5.x(), s5.y(), 3, "N8").hold(136, "N8");
  p3.to(142, s5.x(), s5.y(), kCruise, "")
      .to(212, h3.x(), h3.y(), kCruise, "")
      .to(222, h3.x(), h3.y(), 0, "");
  p3.hold(640, "");

  const std::vector<std::pair<std::string, const Plan*>> plans = {
      {"P1", &p1}, {"P2", &p2}, {"P3", &p3}};
  const double duration = 640.0;

  std::vector<Line> lines;
  int seq = 0;
  auto emit = [&](double t_s, Json j) {
    Json line;
    line["t_ns"] = ns(t_s);
    for (auto& [k, v] : j.items()) line[k] = v;
    lines.push_back({ns(t_s), seq++, std::move(line)});
  };

  // Header.
  Json header;
  header["type"] = "header";
  header["format"] = "tstsim-mission/1";
  header["scenario"] = options.scenario;
  header["seed"] = 1;
  header["terrain"] = {{"heightmap", header_heightmap},
                       {"metres_per_pixel", terrain.metres_per_pixel},
                       {"height_scale", terrain.height_scale},
                       {"origin", Json::array({grid.origin.x(), grid.origin.y()})}};
  Json jplaces = Json::array();
  for (const auto& p : places)
    jplaces.push_back({{"name", p.name}, {"kind", p.kind}, {"pos", vec(world(p.x, p.y, 0))}});
  header["places"] = jplaces;
  Json poly = Json::array();
  for (const auto& q : area) {
    const Eigen::Vector3d w = world(q.x(), q.y(), 0);
    poly.push_back(Json::array({round_mm(w.x()), round_mm(w.y())}));
  }
  header["areas"] = Json::array({{{"name", "A1"}, {"polygon", poly}}});
  header["platforms"] = Json::array({{{"name", "P1"},
                                      {"operator", "OP1"},
                                      {"capabilities", {kFlyCarrier, kLoadBox, kUnloadDeliver}},
                                      {"color", {0.90, 0.20, 0.15}}},
                                     {{"name", "P2"},
                                      {"operator", "OP1"},
                                      {"capabilities", {kScanArea, kFlyTo}},
                                      {"color", {0.15, 0.45, 0.95}}},
                                     {{"name", "P3"},
                                      {"operator", "OP1"},
                                      {"capabilities", {kDeliverBox, kFlyTo}},
                                      {"color", {0.95, 0.80, 0.10}}}});
  header["boxes"] = Json::array();
  for (int b = 1; b <= 5; ++b) header["boxes"].push_back({{"name", "B" + std::to_string(b)}});
  header["carriers"] = Json::array({{{"name", "C1"}, {"slots", 4}}});
  header["pose_rate_hz"] = options.pose_rate_hz;
  emit(0, header);

  // The approved plan and allocation events.
  struct NodeDef {
    const char* id;
    const char* name;
    const char* platform;
    std::string_view action;
  };
  const std::vector<NodeDef> nodes = {{"N2", "to-depot", "P1", kFlyTo},
                                      {"N3", "load-boxes", "P1", kLoadBox},
                                      {"N4", "to-area", "P2", kFlyTo},
                                      {"N5", "scan-A1", "P2", kScanArea},
                                      {"N7", "carrier-to-LZ", "P1", kFlyCarrier},
                                      {"N8", "B5-to-S5", "P3", kDeliverBox},
                                      {"N9", "B1-to-S1", "P1", kUnloadDeliver},
                                      {"N10", "B2-to-S2", "P1", kUnloadDeliver},
                                      {"N11", "B3-to-S3", "P1", kUnloadDeliver},
                                      {"N12", "B4-to-S4", "P1", kUnloadDeliver}};
  Json sched = Json::array();
  for (const auto& n : nodes) {
    sched.push_back(
        {{"node", n.id}, {"name", n.name}, {"platform", n.platform}, {"action", n.action}});
    emit(0, {{"type", "event"},
             {"kind", "allocation"},
             {"text",
              std::string(n.id) + " " + std::string(n.action) + " allocated to " + n.platform}});
  }
  emit(0, {{"type", "schedule"}, {"nodes", sched}});

  // Node starts/ends: segment i (keys i-1 -> i) belongs to keys[i].node; a span is a run of
  // segments with the same node.
  for (const auto& [name, plan] : plans) {
    const auto& keys = plan->keys();
    for (std::size_t i = 1; i < keys.size(); ++i) {
      const std::string& node = keys[i].node;
      if (node.empty()) continue;
      if (keys[i - 1].node != node || i == 1)
        emit(keys[i - 1].t, {{"type", "node_start"}, {"node", node}, {"platform", name}});
      if (i + 1 == keys.size() || keys[i + 1].node != node)
        emit(keys[i].t,
             {{"type", "node_end"}, {"node", node}, {"platform", name}, {"status", "succeeded"}});
    }
  }
  // Planned paths.
  emit(0, {{"type", "path"},
           {"platform", "P3"},
           {"node", "N8"},
           {"kind", "planned"},
           {"points", Json::array({vec(world(depot.x(), depot.y(), kCruise)),
                                   vec(world(s5.x(), s5.y(), kCruise))})}});
  emit(0, {{"type", "path"},
           {"platform", "P1"},
           {"node", "N7"},
           {"kind", "planned"},
           {"points", Json::array({vec(world(depot.x(), depot.y(), kCruise)),
                                   vec(world(lz.x(), lz.y(), kCruise))})}});

  // Poses, sampled on a common clock.
  const double dt = 1.0 / options.pose_rate_hz;
  const auto samples = static_cast<int>(std::floor(duration * options.pose_rate_hz + 1e-9));
  std::map<std::string, double> yaw, rotor;
  for (int i = 0; i <= samples; ++i) {
    const double ts = i * dt;
    for (const auto& [name, plan] : plans) {
      double x, y, agl, x2, y2, agl2;
      std::string node, node2;
      plan->at(ts, x, y, agl, node);
      plan->at(ts + dt, x2, y2, agl2, node2);
      const Eigen::Vector3d p = world(x, y, agl);
      const Eigen::Vector3d v = (world(x2, y2, agl2) - p) / dt;
      const double speed = std::hypot(v.x(), v.y());
      if (!yaw.count(name)) yaw[name] = std::numbers::pi / 4;
      if (speed > 0.5) yaw[name] = std::atan2(v.y(), v.x());
      const double pitch = 0.12 * std::min(speed / 12.0, 1.0);  // nose down in forward flight
      const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw[name], Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY());
      const bool powered = agl > 0.05 || speed > 0.05;
      rotor[name] = std::fmod(rotor[name] + (powered ? 40.0 * dt : 0.0), 2 * std::numbers::pi);
      emit(ts, {{"type", "pose"},
                {"platform", name},
                {"pos", vec(p)},
                {"quat",
                 Json::array({round_mm(q.w()), round_mm(q.x()), round_mm(q.y()), round_mm(q.z())})},
                {"vel", vec(v)},
                {"rotor", round_mm(rotor[name])},
                {"node", node.empty() ? Json(nullptr) : Json(node)}});
    }
    // The carrier: on the ground at the depot, slung 12 m under P1 from 100 s to 256 s, then at LZ.
    double x, y, agl;
    std::string node;
    Eigen::Vector3d cpos;
    Json attached = nullptr;
    if (ts < 100) {
      cpos = world(depot.x() + 14, depot.y(), 0.6);
    } else if (ts < 256) {
      p1.at(ts, x, y, agl, node);
      const Eigen::Vector3d hp = world(x, y, agl);
      const double ground = world(x, y, 0).z();
      cpos = Eigen::Vector3d(hp.x(), hp.y(), std::max(hp.z() - 12.0, ground + 0.6));
      attached = "P1";
    } else {
      cpos = world(lz.x(), lz.y(), 0.6);
    }
    emit(ts, {{"type", "carrier_pose"},
              {"carrier", "C1"},
              {"pos", vec(cpos)},
              {"quat", Json::array({1.0, 0.0, 0.0, 0.0})},
              {"attached_to", attached}});
  }

  // Box custody.
  for (int b = 1; b <= 4; ++b)
    emit(0, {{"type", "custody"},
             {"box", "B" + std::to_string(b)},
             {"kind", "place"},
             {"where", "depot"},
             {"pos", nullptr}});
  emit(0, {{"type", "custody"},
           {"box", "B5"},
           {"kind", "place"},
           {"where", "depot"},
           {"pos", nullptr}});
  for (int b = 1; b <= 4; ++b)
    emit(30 + 15.0 * b, {{"type", "custody"},
                         {"box", "B" + std::to_string(b)},
                         {"kind", "slot"},
                         {"where", "C1:" + std::to_string(b - 1)},
                         {"pos", nullptr}});
  emit(40, {{"type", "custody"},
            {"box", "B5"},
            {"kind", "platform"},
            {"where", "P3"},
            {"pos", nullptr}});
  emit(132, {{"type", "custody"},
             {"box", "B5"},
             {"kind", "place"},
             {"where", "S5"},
             {"pos", vec(world(s5.x(), s5.y(), 0))}});
  emit(133, {{"type", "event"}, {"kind", "info"}, {"text", "B5 delivered to S5 by P3"}});
  for (int k = 0; k < 4; ++k) {
    const std::string box = "B" + std::to_string(k + 1);
    emit(pick_t[k], {{"type", "custody"},
                     {"box", box},
                     {"kind", "platform"},
                     {"where", "P1"},
                     {"pos", nullptr}});
    const Eigen::Vector2d s = place_xy(survivors[k]);
    emit(drop_t[k], {{"type", "custody"},
                     {"box", box},
                     {"kind", "place"},
                     {"where", survivors[k]},
                     {"pos", vec(world(s.x(), s.y(), 0))}});
    emit(drop_t[k] + 0.5, {{"type", "event"},
                           {"kind", "info"},
                           {"text", box + " delivered to " + survivors[k] + " by P1"}});
  }
  // A gust slows P2 during the scan, a repair keeps the schedule.
  emit(150, {{"type", "fault"}, {"kind", "gust"}, {"target", "P2"}, {"text", "gust 12 m/s"}});
  emit(150, {{"type", "event"}, {"kind", "failure"}, {"text", "gust hits P2 during N5 scan-A1"}});
  emit(158, {{"type", "repair"},
             {"failed_node", "N5"},
             {"reallocated", Json::array()},
             {"lost_boxes", Json::array()},
             {"text", "N5 delayed 8 s, schedule still consistent"}});
  emit(158, {{"type", "event"},
             {"kind", "repair"},
             {"text", "N5 delayed 8 s; schedule still consistent"}});
  emit(duration, {{"type", "summary"}, {"boxes_delivered", 5}, {"success", true}});

  std::stable_sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) {
    if (a.t_ns != b.t_ns) return a.t_ns < b.t_ns;
    return a.seq < b.seq;
  });
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot open for writing");
  for (const Line& l : lines) out << l.json.dump() << '\n';
  if (!out) throw InputError(path, "write failed");
}

}  // namespace tstsim::render
