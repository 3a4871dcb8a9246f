#include "render/mission_log.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <istream>
#include <numbers>

#include "common/error.h"
#include "common/json_fields.h"
#include "common/json_input.h"
#include "common/mission_log_lines.h"

namespace tstsim::render {
namespace {

using nlohmann::json;

// A location in a mission-log line: the line's object is "<file>:<line>", a value inside it
// "<file>:<line>#<JSON pointer>" (common/json_fields.h builds the pointer and words the errors).
struct At {
  const std::string& line;
  std::string pointer;  // empty: the line's object itself
  [[nodiscard]] std::string str() const { return pointer.empty() ? line : line + "#" + pointer; }
  [[nodiscard]] At key(std::string_view k) const { return {line, json_pointer_child(pointer, k)}; }
  [[nodiscard]] At index(std::size_t i) const { return {line, json_pointer_child(pointer, i)}; }
};

const json& field(const json& obj, const char* key, const At& at) {
  return require_key(obj, key, at.str());
}

// A string field; absent or null is "" unless `required`.
std::string get_string(const json& obj, const char* key, const At& at, bool required = true) {
  const json* v = present_key(obj, key);
  if (v == nullptr) {
    if (required) throw missing_key_error(at.str(), key);
    return {};
  }
  return string_at(*v, at.key(key).str());
}

// A node reference: a string name or an integer id (kept as its decimal text).
std::string get_id(const json& obj, const char* key, const At& at, bool required = true) {
  auto it = obj.find(key);
  if (it != obj.end() && it->is_number_integer()) return std::to_string(it->get<std::int64_t>());
  return get_string(obj, key, at, required);
}

// A finite number field; absent or null is `fallback` when given.
double get_number(const json& obj, const char* key, const At& at,
                  std::optional<double> fallback = std::nullopt) {
  const json* v = present_key(obj, key);
  if (v == nullptr) {
    if (fallback) return *fallback;
    throw missing_key_error(at.str(), key);
  }
  return number_at(*v, at.key(key).str());
}

// An optional integer field (0 when absent or null).
std::int64_t get_int(const json& obj, const char* key, const At& at) {
  const json* v = present_key(obj, key);
  return v == nullptr ? 0 : integer_at(*v, at.key(key).str());
}

// An array of N finite numbers at `at`.
template <int N>
Eigen::Matrix<double, N, 1> get_vec(const json& v, const At& at) {
  static constexpr const char* kExpected[] = {"", "", "an array of 2 numbers",
                                              "an array of 3 numbers", "an array of 4 numbers"};
  (void)array_at(v, at.str(), kExpected[N]);
  if (v.size() != N)
    throw InputError(at.str(), std::string("expected ") + kExpected[N] + ", got an array of " +
                                   std::to_string(v.size()));
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = number_at(v[i], at.index(i).str());
  return out;
}

std::optional<Eigen::Vector3d> get_opt_vec3(const json& obj, const char* key, const At& at) {
  const json* v = present_key(obj, key);
  if (v == nullptr) return std::nullopt;
  return get_vec<3>(*v, at.key(key));
}

Eigen::Quaterniond get_quat(const json& obj, const At& at) {
  const json* v = present_key(obj, "quat");
  if (v == nullptr) return Eigen::Quaterniond::Identity();
  const Eigen::Vector4d q = get_vec<4>(*v, at.key("quat"));
  const double n = q.norm();
  if (n < 1e-9)
    throw InputError(at.key("quat").str(),
                     "expected a non-zero quaternion [w, x, y, z], got " + v->dump());
  return Eigen::Quaterniond(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
}

// An optional array field (nullptr when absent or null).
const json* get_array(const json& obj, const char* key, const At& at) {
  const json* v = present_key(obj, key);
  return v == nullptr ? nullptr : &array_at(*v, at.key(key).str());
}

// A colour palette for platforms whose header entry has no colour.
Eigen::Vector3f default_color(std::size_t i) {
  static const Eigen::Vector3f kPalette[] = {{0.90f, 0.20f, 0.15f}, {0.15f, 0.45f, 0.95f},
                                             {0.95f, 0.75f, 0.10f}, {0.60f, 0.25f, 0.85f},
                                             {0.10f, 0.80f, 0.75f}, {0.95f, 0.45f, 0.70f}};
  return kPalette[i % std::size(kPalette)];
}

LogHeader parse_header(const json& line, const At& at, const std::string& base_dir) {
  LogHeader h;
  h.format = get_string(line, "format", at, false);
  if (!h.format.empty() && h.format.rfind("tstsim-mission/", 0) != 0)
    throw InputError(at.key("format").str(),
                     "expected \"tstsim-mission/1\", got \"" + h.format + "\"");
  h.scenario = get_string(line, "scenario", at, false);
  if (const json* seed = present_key(line, "seed"))
    h.seed = static_cast<std::uint64_t>(integer_at(*seed, at.key("seed").str()));
  if (const json* t = present_key(line, "terrain")) {
    const At w = at.key("terrain");
    (void)object_at(*t, w.str());
    std::string hm = get_string(*t, "heightmap", w, false);
    if (!hm.empty()) {
      std::filesystem::path p(hm);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      h.terrain.heightmap = p.lexically_normal().string();
    }
    h.terrain.metres_per_pixel = get_number(*t, "metres_per_pixel", w, 4.0);
    h.terrain.height_scale = get_number(*t, "height_scale", w, 0.01);
    h.terrain.height_offset = get_number(*t, "height_offset", w, 0.0);
    if (h.terrain.metres_per_pixel <= 0)
      throw InputError(
          w.key("metres_per_pixel").str(),
          "expected a positive number, got " + format_bound(h.terrain.metres_per_pixel));
    if (const json* o = present_key(*t, "origin"))
      h.terrain.origin = get_vec<2>(*o, w.key("origin"));
  }
  if (const json* places = get_array(line, "places", at)) {
    for (std::size_t i = 0; i < places->size(); ++i) {
      const json& p = (*places)[i];
      const At w = at.key("places").index(i);
      PlaceInfo info;
      info.name = get_string(p, "name", w);
      info.kind = get_string(p, "kind", w, false);
      info.pos = get_vec<3>(field(p, "pos", w), w.key("pos"));
      h.places.push_back(std::move(info));
    }
  }
  if (const json* areas = get_array(line, "areas", at)) {
    for (std::size_t i = 0; i < areas->size(); ++i) {
      const json& a = (*areas)[i];
      const At w = at.key("areas").index(i);
      AreaInfo info;
      info.name = get_string(a, "name", w);
      const json& poly = field(a, "polygon", w);
      const At pw = w.key("polygon");
      (void)array_at(poly, pw.str(), "an array of at least 3 [x, y] points");
      if (poly.size() < 3)
        throw InputError(pw.str(), "expected an array of at least 3 [x, y] points, got " +
                                       std::to_string(poly.size()));
      for (std::size_t k = 0; k < poly.size(); ++k)
        info.polygon.push_back(get_vec<2>(poly[k], pw.index(k)));
      h.areas.push_back(std::move(info));
    }
  }
  if (const json* platforms = get_array(line, "platforms", at)) {
    for (std::size_t i = 0; i < platforms->size(); ++i) {
      const json& p = (*platforms)[i];
      const At w = at.key("platforms").index(i);
      PlatformInfo info;
      info.name = get_string(p, "name", w);
      info.operator_name = get_string(p, "operator", w, false);
      if (const json* caps = get_array(p, "capabilities", w))
        for (const json& c : *caps)
          if (c.is_string()) info.capabilities.push_back(c.get<std::string>());
      if (const json* c = present_key(p, "color"))
        info.color = get_vec<3>(*c, w.key("color")).cast<float>().cwiseMax(0.f).cwiseMin(1.f);
      else
        info.color = default_color(h.platforms.size());
      h.platforms.push_back(std::move(info));
    }
  }
  if (const json* boxes = get_array(line, "boxes", at))
    for (std::size_t i = 0; i < boxes->size(); ++i)
      h.boxes.push_back(get_string((*boxes)[i], "name", at.key("boxes").index(i)));
  if (const json* carriers = get_array(line, "carriers", at)) {
    for (std::size_t i = 0; i < carriers->size(); ++i) {
      const At w = at.key("carriers").index(i);
      CarrierInfo info;
      info.name = get_string((*carriers)[i], "name", w);
      info.slots = static_cast<int>(get_number((*carriers)[i], "slots", w, 0.0));
      h.carriers.push_back(std::move(info));
    }
  }
  h.pose_rate_hz = get_number(line, "pose_rate_hz", at, 10.0);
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
  const At at{where, ""};
  const std::int64_t t = line.at("t_ns").get<std::int64_t>();
  if (!has_header_) {
    header_ = parse_header(line, at, base_dir);
    has_header_ = true;
  }
  if (!any_line_) start_ns_ = t;
  any_line_ = true;
  end_ns_ = t;
  ++line_counts_[type];

  if (type == "pose") {
    PoseSample s;
    s.t_ns = t;
    const std::string platform = get_string(line, "platform", at);
    s.pos = get_vec<3>(field(line, "pos", at), at.key("pos"));
    s.quat = get_quat(line, at);
    if (auto v = get_opt_vec3(line, "vel", at)) s.vel = *v;
    s.rotor = get_number(line, "rotor", at, 0.0);
    s.node = get_id(line, "node", at, false);
    poses_[platform].push_back(std::move(s));
  } else if (type == "carrier_pose") {
    CarrierSample s;
    s.t_ns = t;
    const std::string carrier = get_string(line, "carrier", at);
    s.pos = get_vec<3>(field(line, "pos", at), at.key("pos"));
    s.quat = get_quat(line, at);
    s.attached_to = get_string(line, "attached_to", at, false);
    carrier_poses_[carrier].push_back(std::move(s));
  } else if (type == "custody") {
    CustodyChange c;
    c.t_ns = t;
    c.box = get_string(line, "box", at);
    c.kind = get_string(line, "kind", at);
    if (c.kind != "place" && c.kind != "slot" && c.kind != "platform" && c.kind != "lost")
      throw InputError(at.key("kind").str(),
                       "expected one of place, slot, platform, lost, got \"" + c.kind + "\"");
    c.where = get_string(line, "where", at, false);
    c.pos = get_opt_vec3(line, "pos", at);
    c.reason = get_string(line, "reason", at, false);
    c.line = line_no;
    custody_.push_back(std::move(c));
  } else if (type == "node_start" || type == "node_end") {
    NodeTransition n;
    n.t_ns = t;
    n.start = type == "node_start";
    n.node = get_id(line, "node", at);
    n.platform = get_string(line, "platform", at, false);
    if (const json* who = get_array(line, "members", at))
      for (std::size_t i = 0; i < who->size(); ++i) {
        if (!(*who)[i].is_string())
          throw InputError(at.key("members").index(i).str(), "expected a platform name");
        n.members.push_back((*who)[i].get<std::string>());
      }
    n.status = get_string(line, "status", at, false);
    n.action = get_string(line, "action", at, false);
    n.text = get_string(line, "text", at, false);
    n.line = line_no;
    transitions_.push_back(std::move(n));
  } else if (type == "event") {
    events_.push_back(
        {t, get_string(line, "kind", at, false), get_string(line, "text", at), line_no});
  } else if (type == "path") {
    PathRecord p;
    p.t_ns = t;
    p.platform = get_string(line, "platform", at, false);
    p.node = get_id(line, "node", at, false);
    p.kind = get_string(line, "kind", at, false);
    const json* pts = get_array(line, "points", at);
    if (pts == nullptr) throw missing_key_error(at.str(), "points");
    for (std::size_t i = 0; i < pts->size(); ++i)
      p.points.push_back(get_vec<3>((*pts)[i], at.key("points").index(i)));
    p.line = line_no;
    paths_.push_back(std::move(p));
  } else if (type == "schedule") {
    ScheduleRecord rec;
    rec.t_ns = t;
    rec.line = line_no;
    if (const json* nodes = get_array(line, "nodes", at)) {
      for (std::size_t i = 0; i < nodes->size(); ++i) {
        const At w = at.key("nodes").index(i);
        const json& n = object_at((*nodes)[i], w.str());
        ScheduledNode sn;
        sn.node = get_id(n, "node", w);
        sn.name = get_string(n, "name", w, false);
        sn.platform = get_string(n, "platform", w, false);
        sn.action = get_string(n, "action", w, false);
        sn.ts_ns = get_int(n, "ts_ns", w);
        sn.te_ns = get_int(n, "te_ns", w);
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
    m.from = get_string(line, "from", at, false);
    m.to = get_string(line, "to", at, false);
    m.category = get_string(line, "category", at, false);
    m.performative = get_string(line, "performative", at, false);
    m.bytes = get_int(line, "bytes", at);
    m.event = get_string(line, "event", at, false);
    m.line = line_no;
    messages_.push_back(std::move(m));
  } else if (type == "allocation" || type == "allocation_summary") {
    AllocationRecord a;
    a.t_ns = t;
    a.step = type == "allocation" ? get_string(line, "step", at, false) : "summary";
    a.node = get_id(line, "node", at, false);
    a.platform = get_string(line, "platform", at, false);
    a.text = get_string(line, "text", at, false);
    a.line = line_no;
    allocation_steps_.push_back(std::move(a));
  } else if (type == "fault") {
    faults_.push_back({t, get_string(line, "kind", at, false),
                       get_string(line, "target", at, false), get_string(line, "text", at, false),
                       line_no});
  } else if (type == "repair") {
    RepairRecord r;
    r.t_ns = t;
    r.failed_node = get_id(line, "failed_node", at, false);
    r.status = get_string(line, "status", at, false);
    r.text = get_string(line, "text", at, false);
    r.line = line_no;
    if (const json* re = get_array(line, "reallocated", at))
      for (std::size_t i = 0; i < re->size(); ++i)
        r.reallocated.emplace_back(
            get_id((*re)[i], "node", at.key("reallocated").index(i)),
            get_string((*re)[i], "platform", at.key("reallocated").index(i), false));
    if (const json* lost = get_array(line, "lost_boxes", at))
      for (const json& b : *lost)
        if (b.is_string()) r.lost_boxes.push_back(b.get<std::string>());
    if (const json* imp = get_array(line, "impossible", at))
      for (std::size_t i = 0; i < imp->size(); ++i)
        r.impossible.emplace_back(
            get_id((*imp)[i], "node", at.key("impossible").index(i)),
            get_string((*imp)[i], "reason", at.key("impossible").index(i), false));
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
    if (n.platform != platform &&
        std::find(n.members.begin(), n.members.end(), platform) == n.members.end())
      continue;  // neither its platform nor a member of its coalition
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
