// run_mission: allocation + execution on one simulator, with the mission log.
#include "scenarios/execution/mission.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "common/error.h"
#include "common/mission_log_lines.h"
#include "des/random.h"
#include "scenarios/report/mission_text.h"
#include "scenarios/runner.h"

namespace tstsim::scenarios {
namespace {

using oj = nlohmann::ordered_json;

const char* category_name(std::string_view c) {
  if (c == "auction") return "auction";
  if (c == "delegation") return "delegation";
  if (c == "constraint") return "constraint";
  return nullptr;
}

const char* kind_of(world::PlaceKind k) {
  switch (k) {
    case world::PlaceKind::kDepot:
      return "depot";
    case world::PlaceKind::kCarrierStart:
      return "carrier";
    case world::PlaceKind::kSurvivor:
      return "survivor";
    case world::PlaceKind::kOperator:
      return "operator";
    case world::PlaceKind::kStart:
      return "start";
    default:
      return "other";
  }
}

oj header_fields(const Scenario& s, std::uint64_t seed, const std::string& log_dir) {
  oj h;
  h["format"] = "tstsim-mission/1";
  h["scenario"] = s.name;
  h["seed"] = seed;
  std::string hm = s.heightmap_path;
  if (!hm.empty() && !log_dir.empty()) {
    std::error_code ec;
    const auto r = std::filesystem::relative(std::filesystem::absolute(hm),
                                             std::filesystem::absolute(log_dir), ec);
    if (!ec && !r.empty()) hm = r.string();
  } else if (!hm.empty()) {
    hm = std::filesystem::absolute(hm).lexically_normal().string();
  }
  h["terrain"] = {{"heightmap", hm},
                  {"metres_per_pixel", s.heightmap_spec.metres_per_pixel},
                  {"height_scale", s.heightmap_spec.height_scale},
                  {"height_offset", s.heightmap_spec.height_offset},
                  {"origin", {s.heightmap_spec.origin.x, s.heightmap_spec.origin.y}}};
  oj places = oj::array(), areas = oj::array();
  for (const auto& p : s.places.all()) {
    if (p.kind == world::PlaceKind::kArea) {
      oj poly = oj::array();
      for (const auto& v : p.area) poly.push_back({v.x, v.y});
      areas.push_back({{"name", p.name}, {"polygon", poly}});
    } else {
      places.push_back({{"name", p.name},
                        {"kind", kind_of(p.kind)},
                        {"pos", {p.position.x, p.position.y, p.position.z}}});
    }
  }
  h["places"] = places;
  h["areas"] = areas;
  static const double kColors[][3] = {{0.90, 0.30, 0.20}, {0.20, 0.50, 0.90}, {0.20, 0.75, 0.30},
                                      {0.90, 0.70, 0.10}, {0.60, 0.30, 0.80}, {0.10, 0.70, 0.70}};
  oj plats = oj::array();
  int k = 0;
  for (const auto& f : s.fleet) {
    const auto* c = kColors[k++ % 6];
    oj caps = oj::array();
    for (const auto& cap : f.model.capabilities) caps.push_back(cap);
    plats.push_back({{"name", f.model.name},
                     {"operator", f.model.operator_name},
                     {"capabilities", caps},
                     {"color", {c[0], c[1], c[2]}}});
  }
  h["platforms"] = plats;
  std::vector<std::string> boxes, carriers;
  for (tst::NodeId n : s.tst.preorder()) {
    const auto& nd = s.tst.node(n);
    for (const char* key : {"box", "carrier"}) {
      auto it = nd.params.find(key);
      if (it == nd.params.end() || it->second.kind != tst::Param::Kind::kText) continue;
      auto& v = std::string(key) == "box" ? boxes : carriers;
      if (std::find(v.begin(), v.end(), it->second.text) == v.end()) v.push_back(it->second.text);
    }
  }
  oj bj = oj::array(), cj = oj::array();
  for (const auto& b : boxes) bj.push_back({{"name", b}});
  for (const auto& c : carriers) cj.push_back({{"name", c}, {"slots", 4}});
  h["boxes"] = bj;
  h["carriers"] = cj;
  h["pose_rate_hz"] = s.execution.pose_rate_hz;
  return h;
}

std::string fixed1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace

RunOutput run_mission(const Scenario& s, const RunOptions& options) {
  if (!s.cost_model) throw InputError(s.path, "the scenario has no cost model");
  RunOutput out;
  AllocateOverrides ov;
  ov.seed = options.seed;
  delegation::AllocationConfig config = make_config(s, ov);
  const std::uint64_t seed = config.seed;
  des::Simulator sim;
  des::Network net(sim, des::RandomStream::derive(seed, "network"), config.link);
  const LogLevel level = options.log_level.value_or(s.execution.log_level);
  MissionLogWriter log(level);
  out.log_level = level;
  log.line(0, "header", header_fields(s, seed, options.log_dir));

  // Every message: the allocation's are buffered to take their performative from the
  // protocol's record (by network message id).
  struct Msg {
    std::int64_t t;
    std::string from, to, category, event;
    std::size_t bytes;
    std::uint64_t id;
  };
  std::vector<Msg> msgs;
  bool buffering = true;
  auto write_msg = [&](const Msg& m, const std::string& perf) {
    log.line(m.t, "message",
             {{"from", m.from},
              {"to", m.to},
              {"category", m.category},
              {"performative", perf},
              {"bytes", m.bytes},
              {"event", m.event}});
  };
  des::TraceFn trace = [&](const des::TraceEvent& e) {
    Msg m;
    m.t = e.time.count_ns();
    m.from = e.from >= 0 ? net.endpoint_name(e.from) : "";
    m.to = e.to >= 0 ? net.endpoint_name(e.to) : "";
    const char* c = category_name(e.category);
    m.category = c ? c : (e.category == "execution" ? "execution" : "other");
    m.event = e.kind == des::TraceEvent::Kind::kSend      ? "send"
              : e.kind == des::TraceEvent::Kind::kDeliver ? "deliver"
                                                          : "drop";
    m.bytes = e.size;
    m.id = e.message_id;
    if (buffering) {
      msgs.push_back(std::move(m));
    } else {
      std::string perf;
      if (m.category == "execution") perf = "inform";
      write_msg(m, perf);
    }
  };
  net.set_trace(trace);
  out.allocation = delegation::allocate_mission(sim, net, s.tst, make_team(s), make_operators(s),
                                                *s.cost_model, config);
  const auto& r = out.allocation;
  {
    for (const auto& m : msgs) {
      auto it = r.performative_of_message.find(m.id);
      write_msg(m, it != r.performative_of_message.end() ? it->second : std::string());
    }
    msgs.clear();
    buffering = false;
  }
  const std::string root = s.tst.empty() ? std::string() : s.tst.node(s.tst.root()).name;
  for (const auto& p : r.proposals) {
    const std::int64_t t = p.received.count_ns();
    log.line(t, "allocation",
             {{"step", "proposal"},
              {"node", root},
              {"platform", ""},
              {"text", p.found ? "proposal " + std::to_string(p.index) + ": makespan " +
                                     fixed1(static_cast<double>(p.makespan_ns) * 1e-9) + " s"
                               : "proposal " + std::to_string(p.index) + ": no allocation"}});
    log.line(t, "allocation",
             {{"step", p.approved ? "approve" : "reject"},
              {"node", root},
              {"platform", ""},
              {"text", p.reason}});
  }
  const std::int64_t tp = std::max(r.protocol_time.count_ns(), sim.now().count_ns());
  for (const auto& [n, platform] : r.allocation) {
    if (!s.tst.contains(n)) continue;
    log.line(
        tp, "allocation",
        {{"step", "allocate"}, {"node", s.tst.node(n).name}, {"platform", platform}, {"text", ""}});
  }
  const delegation::Guarantee guarantee = answer_guarantee(s, r);
  log.line(tp, "allocation_summary", {{"text", allocation_summary(s, r, nullptr, &guarantee)}});
  out.report = allocation_report(s, r, &guarantee);
  if (r.status == delegation::AllocationStatus::kAllocated) {
    ExecutionOptions eo;
    eo.seed = seed;
    eo.config = config;
    eo.config.record_trace = false;
    eo.faults = options.faults;
    eo.check_custody_every_step = options.check_custody_every_step;
    eo.on_step = options.on_step;
    eo.verify = options.verify;
    eo.repair = options.repair;
    eo.reallocate = options.reallocate;
    eo.trace = trace;
    out.execution = execute_mission(s, r, sim, net, &log, eo);
    log.line(std::max(log.max_t_ns(), sim.now().count_ns()), "summary",
             out.execution.to_json(false));
    out.report["execution"] = out.execution.to_json(true);
  } else {
    log.line(std::max(log.max_t_ns(), tp), "summary",
             {{"status", "not-executed"},
              {"text", "no allocation: " + std::string(delegation::to_string(r.status))}});
    out.report["execution"] = {{"status", "not-executed"}};
  }
  // The printed text reads no pose samples: it is made from the event lines alone.
  out.printed = mission_text(parse_mission_log_lines(log.text(false), "mission.jsonl"));
  if (level != LogLevel::kNone) out.mission_log = log.text();
  return out;
}

}  // namespace tstsim::scenarios
