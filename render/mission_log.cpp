#include "render/mission_log.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <istream>
#include <numbers>

#include "common/error.h"
#include "common/json_input.h"
#include "common/mission_log_lines.h"

namespace tstsim::render {
namespace {

using nlohmann::json;

// Field accessors: each throws InputError("<where>", "field 'x': expected ...").
const json& field(const json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) throw InputError(where, std::string("missing field '") + key + "'");
  return *it;
}

[[noreturn]] void bad_field(const char* key, const char* expected, const std::string& where) {
  throw InputError(where, std::string("field '") + key + "': expected " + expected);
}

std::string get_string(const json& obj, const char* key, const std::string& where,
                       bool required = true) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) {
    if (required) throw InputError(where, std::string("missing field '") + key + "'");
    return {};
  }
  if (!it->is_string()) bad_field(key, "a string", where);
  return it->get<std::string>();
}

// A node reference: a string name or an integer id (kept as its decimal text).
std::string get_id(const json& obj, const char* key, const std::string& where,
                   bool required = true) {
  auto it = obj.find(key);
  if (it != obj.end() && it->is_number_integer()) return std::to_string(it->get<std::int64_t>());
  return get_string(obj, key, where, required);
}

double get_number(const json& obj, const char* key, const std::string& where,
                  std::optional<double> fallback = std::nullopt) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) {
    if (fallback) return *fallback;
    throw InputError(where, std::string("missing field '") + key + "'");
  }
  if (!it->is_number()) bad_field(key, "a number", where);
  const double v = it->get<double>();
  if (!std::isfinite(v)) bad_field(key, "a finite number", where);
  return v;
}

// An optional integer field (0 when absent or null).
std::int64_t get_int(const json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return 0;
  if (!it->is_number_integer()) bad_field(key, "an integer", where);
  return it->get<std::int64_t>();
}

template <int N>
Eigen::Matrix<double, N, 1> get_vec(const json& v, const char* key, const std::string& where) {
  static constexpr const char* kExpected[] = {"", "", "an array of 2 numbers",
                                              "an array of 3 numbers", "an array of 4 numbers"};
  if (!v.is_array() || v.size() != N) bad_field(key, kExpected[N], where);
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    if (!v[i].is_number()) bad_field(key, kExpected[N], where);
    out[i] = v[i].get<double>();
    if (!std::isfinite(out[i])) bad_field(key, kExpected[N], where);
  }
  return out;
}

std::optional<Eigen::Vector3d> get_opt_vec3(const json& obj, const char* key,
                                            const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  return get_vec<3>(*it, key, where);
}

Eigen::Quaterniond get_quat(const json& obj, const std::string& where) {
  auto it = obj.find("quat");
  if (it == obj.end() || it->is_null()) return Eigen::Quaterniond::Identity();
  const Eigen::Vector4d q = get_vec<4>(*it, "quat", where);
  const double n = q.norm();
  if (n < 1e-9) bad_field("quat", "a non-zero quaternion [w, x, y, z]", where);
  return Eigen::Quaterniond(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
}

const json* get_array(const json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return nullptr;
  if (!it->is_array()) bad_field(key, "an array", where);
  return &*it;
}

// A colour palette for platforms whose header entry has no colour.
Eigen::Vector3f default_color(std::size_t i) {
  static const Eigen::Vector3f kPalette[] = {{0.90f, 0.20f, 0.15f}, {0.15f, 0.45f, 0.95f},
                                             {0.95f, 0.75f, 0.10f}, {0.60f, 0.25f, 0.85f},
                                             {0.10f, 0.80f, 0.75f}, {0.95f, 0.45f, 0.70f}};
  return kPalette[i % std::size(kPalette)];
}

LogHeader parse_header(const json& line, const std::string& where, const std::string& base_dir) {
  LogHeader h;
  h.format = get_string(line, "format", where, false);
  if (!h.format.empty() && h.format.rfind("tstsim-mission/", 0) != 0)
    bad_field("format", "\"tstsim-mission/1\"", where);
  h.scenario = get_string(line, "scenario", where, false);
  if (auto it = line.find("seed"); it != line.end() && !it->is_null()) {
    if (!it->is_number_integer()) bad_field("seed", "an integer", where);
    h.seed = it->get<std::uint64_t>();
  }
  if (auto it = line.find("terrain"); it != line.end() && !it->is_null()) {
    const json& t = *it;
    const std::string w = where + " (terrain)";
    if (!t.is_object()) bad_field("terrain", "an object", where);
    std::string hm = get_string(t, "heightmap", w, false);
    if (!hm.empty()) {
      std::filesystem::path p(hm);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      h.terrain.heightmap = p.lexically_normal().string();
    }
    h.terrain.metres_per_pixel = get_number(t, "metres_per_pixel", w, 4.0);
    h.terrain.height_scale = get_number(t, "height_scale", w, 0.01);
    h.terrain.height_offset = get_number(t, "height_offset", w, 0.0);
    if (h.terrain.metres_per_pixel <= 0) bad_field("metres_per_pixel", "a positive number", w);
    if (auto o = t.find("origin"); o != t.end() && !o->is_null())
      h.terrain.origin = get_vec<2>(*o, "origin", w);
  }
  if (const json* places = get_array(line, "places", where)) {
    for (const json& p : *places) {
      PlaceInfo info;
      info.name = get_string(p, "name", where + " (places)");
      info.kind = get_string(p, "kind", where + " (places)", false);
      info.pos = get_vec<3>(field(p, "pos", where), "pos", where + " (place " + info.name + ")");
      h.places.push_back(std::move(info));
    }
  }
  if (const json* areas = get_array(line, "areas", where)) {
    for (const json& a : *areas) {
      AreaInfo info;
      info.name = get_string(a, "name", where + " (areas)");
      const json& poly = field(a, "polygon", where);
      if (!poly.is_array() || poly.size() < 3)
        bad_field("polygon", "an array of at least 3 [x, y] points", where);
      for (const json& pt : poly) info.polygon.push_back(get_vec<2>(pt, "polygon", where));
      h.areas.push_back(std::move(info));
    }
  }
  if (const json* platforms = get_array(line, "platforms", where)) {
    for (const json& p : *platforms) {
      PlatformInfo info;
      info.name = get_string(p, "name", where + " (platforms)");
      info.operator_name = get_string(p, "operator", where, false);
      if (const json* caps = get_array(p, "capabilities", where))
        for (const json& c : *caps)
          if (c.is_string()) info.capabilities.push_back(c.get<std::string>());
      if (auto c = p.find("color"); c != p.end() && !c->is_null())
        info.color = get_vec<3>(*c, "color", where).cast<float>().cwiseMax(0.f).cwiseMin(1.f);
      else
        info.color = default_color(h.platforms.size());
      h.platforms.push_back(std::move(info));
    }
  }
  if (const json* boxes = get_array(line, "boxes", where))
    for (const json& b : *boxes) h.boxes.push_back(get_string(b, "name", where + " (boxes)"));
  if (const json* carriers = get_array(line, "carriers", where)) {
    for (const json& c : *carriers) {
      CarrierInfo info;
      info.name = get_string(c, "name", where + " (carriers)");
      info.slots = static_cast<int>(get_number(c, "slots", where, 0.0));
      h.carriers.push_back(std::move(info));
    }
  }
  h.pose_rate_hz = get_number(line, "pose_rate_hz", where, 10.0);
  return h;
}

double wrap_pi(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - std::numbers::pi;
}

// Index of the last sample with t_ns <= t (or -1).
template <typename Sample>
std::ptrdiff_t last_at_or_before(const std::vector<Sample>& v, std::int64_t t) {
  auto it = std::upper_bound(v.begin(), v.end(), t,
                             [](std::int64_t tt, const Sample& s) { return tt < s.t_ns; });
  return (it - v.begin()) - 1;
}

}  // namespace

PoseSample interpolate(const PoseSample& a, const PoseSample& b, std::int64_t t_ns) {
  if (b.t_ns <= a.t_ns) return b;
  const double u = std::clamp(
      static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns), 0.0, 1.0);
  PoseSample out;
  out.t_ns = t_ns;
  out.pos = a.pos + u * (b.pos - a.pos);
  out.vel = a.vel + u * (b.vel - a.vel);
  out.quat = a.quat.slerp(u, b.quat).normalized();  // Eigen's slerp takes the short arc.
  out.rotor = a.rotor + u * wrap_pi(b.rotor - a.rotor);
  out.node = a.node;
  return out;
}

void Timeline::append(const json& line, const std::string& where, const std::string& base_dir,
                      int line_no) {
  const std::string type = framing_.check(line, where);
  const std::int64_t t = line.at("t_ns").get<std::int64_t>();
  if (!has_header_) {
    header_ = parse_header(line, where, base_dir);
    has_header_ = true;
  }
  if (!any_line_) start_ns_ = t;
  any_line_ = true;
  end_ns_ = t;
  ++line_counts_[type];

  if (type == "pose") {
    PoseSample s;
    s.t_ns = t;
    const std::string platform = get_string(line, "platform", where);
    s.pos = get_vec<3>(field(line, "pos", where), "pos", where);
    s.quat = get_quat(line, where);
    if (auto v = get_opt_vec3(line, "vel", where)) s.vel = *v;
    s.rotor = get_number(line, "rotor", where, 0.0);
    s.node = get_id(line, "node", where, false);
    poses_[platform].push_back(std::move(s));
  } else if (type == "carrier_pose") {
    CarrierSample s;
    s.t_ns = t;
    const std::string carrier = get_string(line, "carrier", where);
    s.pos = get_vec<3>(field(line, "pos", where), "pos", where);
    s.quat = get_quat(line, where);
    s.attached_to = get_string(line, "attached_to", where, false);
    carrier_poses_[carrier].push_back(std::move(s));
  } else if (type == "custody") {
    CustodyChange c;
    c.t_ns = t;
    c.box = get_string(line, "box", where);
    c.kind = get_string(line, "kind", where);
    if (c.kind != "place" && c.kind != "slot" && c.kind != "platform" && c.kind != "lost")
      bad_field("kind", "one of place, slot, platform, lost", where);
    c.where = get_string(line, "where", where, false);
    c.pos = get_opt_vec3(line, "pos", where);
    c.reason = get_string(line, "reason", where, false);
    c.line = line_no;
    custody_.push_back(std::move(c));
  } else if (type == "node_start" || type == "node_end") {
    NodeTransition n;
    n.t_ns = t;
    n.start = type == "node_start";
    n.node = get_id(line, "node", where);
    n.platform = get_string(line, "platform", where, false);
    n.status = get_string(line, "status", where, false);
    n.action = get_string(line, "action", where, false);
    n.text = get_string(line, "text", where, false);
    n.line = line_no;
    transitions_.push_back(std::move(n));
  } else if (type == "event") {
    events_.push_back(
        {t, get_string(line, "kind", where, false), get_string(line, "text", where), line_no});
  } else if (type == "path") {
    PathRecord p;
    p.t_ns = t;
    p.platform = get_string(line, "platform", where, false);
    p.node = get_id(line, "node", where, false);
    p.kind = get_string(line, "kind", where, false);
    const json* pts = get_array(line, "points", where);
    if (pts == nullptr) throw InputError(where, "missing field 'points'");
    for (const json& pt : *pts) p.points.push_back(get_vec<3>(pt, "points", where));
    p.line = line_no;
    paths_.push_back(std::move(p));
  } else if (type == "schedule") {
    ScheduleRecord rec;
    rec.t_ns = t;
    rec.line = line_no;
    if (const json* nodes = get_array(line, "nodes", where)) {
      for (const json& n : *nodes) {
        if (!n.is_object()) bad_field("nodes", "an array of objects", where);
        ScheduledNode sn;
        sn.node = get_id(n, "node", where + " (schedule)");
        sn.name = get_string(n, "name", where, false);
        sn.platform = get_string(n, "platform", where, false);
        sn.action = get_string(n, "action", where, false);
        sn.ts_ns = get_int(n, "ts_ns", where);
        sn.te_ns = get_int(n, "te_ns", where);
        std::string label = sn.name;
        if (!sn.action.empty()) label += (label.empty() ? "" : " ") + sn.action;
        node_labels_[sn.node] = label;
        rec.nodes.push_back(std::move(sn));
      }
    }
    schedules_.push_back(std::move(rec));
  } else if (type == "message") {
    MessageRecord m;
    m.t_ns = t;
    m.from = get_string(line, "from", where, false);
    m.to = get_string(line, "to", where, false);
    m.category = get_string(line, "category", where, false);
    m.performative = get_string(line, "performative", where, false);
    m.bytes = get_int(line, "bytes", where);
    m.event = get_string(line, "event", where, false);
    m.line = line_no;
    messages_.push_back(std::move(m));
  } else if (type == "allocation" || type == "allocation_summary") {
    AllocationRecord a;
    a.t_ns = t;
    a.step = type == "allocation" ? get_string(line, "step", where, false) : "summary";
    a.node = get_id(line, "node", where, false);
    a.platform = get_string(line, "platform", where, false);
    a.text = get_string(line, "text", where, false);
    a.line = line_no;
    allocation_steps_.push_back(std::move(a));
  } else if (type == "fault") {
    faults_.push_back({t, get_string(line, "kind", where, false),
                       get_string(line, "target", where, false),
                       get_string(line, "text", where, false), line_no});
  } else if (type == "repair") {
    RepairRecord r;
    r.t_ns = t;
    r.failed_node = get_id(line, "failed_node", where, false);
    r.status = get_string(line, "status", where, false);
    r.text = get_string(line, "text", where, false);
    r.line = line_no;
    if (const json* re = get_array(line, "reallocated", where))
      for (const json& e : *re)
        r.reallocated.emplace_back(get_id(e, "node", where + " (reallocated)"),
                                   get_string(e, "platform", where, false));
    if (const json* lost = get_array(line, "lost_boxes", where))
      for (const json& b : *lost)
        if (b.is_string()) r.lost_boxes.push_back(b.get<std::string>());
    if (const json* imp = get_array(line, "impossible", where))
      for (const json& e : *imp)
        r.impossible.emplace_back(get_id(e, "node", where + " (impossible)"),
                                  get_string(e, "reason", where, false));
    repairs_.push_back(std::move(r));
  }
  // header handled above; summary and unknown types carry nothing the renderer or the
  // exporters use.
}

std::optional<PoseSample> Timeline::platform_pose(const std::string& platform,
                                                  std::int64_t t_ns) const {
  auto it = poses_.find(platform);
  if (it == poses_.end() || it->second.empty()) return std::nullopt;
  const auto& v = it->second;
  const std::ptrdiff_t i = last_at_or_before(v, t_ns);
  if (i < 0) return v.front();
  if (static_cast<std::size_t>(i) + 1 >= v.size()) return v.back();
  return interpolate(v[i], v[i + 1], t_ns);
}

std::optional<CarrierSample> Timeline::carrier_pose(const std::string& carrier,
                                                    std::int64_t t_ns) const {
  auto it = carrier_poses_.find(carrier);
  if (it == carrier_poses_.end() || it->second.empty()) return std::nullopt;
  const auto& v = it->second;
  const std::ptrdiff_t i = last_at_or_before(v, t_ns);
  if (i < 0) return v.front();
  if (static_cast<std::size_t>(i) + 1 >= v.size()) return v.back();
  const CarrierSample& a = v[i];
  const CarrierSample& b = v[i + 1];
  CarrierSample out = a;
  out.t_ns = t_ns;
  if (b.t_ns > a.t_ns) {
    const double u = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    out.pos = a.pos + u * (b.pos - a.pos);
    out.quat = a.quat.slerp(u, b.quat).normalized();
  }
  return out;
}

std::optional<CustodyChange> Timeline::box_custody(const std::string& box,
                                                   std::int64_t t_ns) const {
  const CustodyChange* best = nullptr;
  for (const CustodyChange& c : custody_) {
    if (c.t_ns > t_ns) break;
    if (c.box == box) best = &c;
  }
  if (best == nullptr) return std::nullopt;
  return *best;
}

std::string Timeline::current_node(const std::string& platform, std::int64_t t_ns) const {
  std::vector<std::string> open;  // nodes started and not ended, in start order
  for (const NodeTransition& n : transitions_) {
    if (n.t_ns > t_ns) break;
    if (n.platform != platform) continue;
    if (n.start) {
      open.push_back(n.node);
    } else {
      auto it = std::find(open.begin(), open.end(), n.node);
      if (it != open.end()) open.erase(it);
    }
  }
  if (!open.empty()) return open.back();
  if (auto p = platform_pose(platform, t_ns)) return p->node;
  return {};
}

int Timeline::boxes_delivered(std::int64_t t_ns) const {
  int n = 0;
  for (const std::string& box : header_.boxes) {
    auto c = box_custody(box, t_ns);
    if (!c || c->kind != "place") continue;
    const PlaceInfo* place = find_place(c->where);
    if (place != nullptr && place->kind == "survivor") ++n;
  }
  return n;
}

std::vector<LogEvent> Timeline::events_between(std::int64_t t0, std::int64_t t1) const {
  std::vector<LogEvent> out;
  for (const LogEvent& e : events_)
    if (e.t_ns > t0 && e.t_ns <= t1) out.push_back(e);
  return out;
}

std::string Timeline::node_label(const std::string& node) const {
  auto it = node_labels_.find(node);
  return it == node_labels_.end() ? std::string() : it->second;
}

const PlaceInfo* Timeline::find_place(const std::string& name) const {
  for (const PlaceInfo& p : header_.places)
    if (p.name == name) return &p;
  return nullptr;
}

const PlatformInfo* Timeline::find_platform(const std::string& name) const {
  for (const PlatformInfo& p : header_.platforms)
    if (p.name == name) return &p;
  return nullptr;
}

Timeline parse_mission_log(std::istream& in, const std::string& name, const std::string& base_dir) {
  Timeline timeline;
  for_each_mission_log_line(in, name, [&](const json& line, const std::string& where, int no) {
    timeline.append(line, where, base_dir, no);
  });
  return timeline;
}

Timeline read_mission_log(const std::string& path) {
  std::ifstream in = open_mission_log(path);
  const std::string base = std::filesystem::path(path).parent_path().string();
  return parse_mission_log(in, path, base);
}

}  // namespace tstsim::render
