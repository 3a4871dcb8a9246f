#include "scenarios/scenario.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "common/error.h"
#include "common/json_fields.h"
#include "common/json_input.h"
#include "delegation/bid_rules.h"
#include "delegation/improve.h"
#include "scenarios/report/output_files.h"
#include "scenarios/scenario_rules.h"
#include "scenarios/world_limits.h"
#include "tst/time_text.h"
#include "tst/tst_json.h"
#include "vehicles/cost/planned_path_cost_model.h"
#include "vehicles/cost/table_cost_model.h"

namespace tstsim::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

const FleetEntry* Scenario::find_platform(const std::string& name) const {
  for (const auto& f : fleet)
    if (f.model.name == name) return &f;
  return nullptr;
}

const OperatorEntry* Scenario::find_operator(const std::string& name) const {
  for (const auto& o : operators)
    if (o.name == name) return &o;
  return nullptr;
}

bool is_scenario_json(const json& j) { return j.is_object() && j.contains("fleet"); }

json read_json_file(const std::string& path) { return tstsim::read_json_file(path); }

void write_file_atomic(const std::string& path, const std::string& text) {
  write_files_atomic({{path, text}}, "");
}

namespace {

// The scenario's own kinds of value, on the shared located accessors (common/json_fields.h).
struct Reader {
  static double probability(const json& j, const std::string& where) {
    return number_in_range(j, where, 0, 1, "(probability)");
  }
  static std::uint64_t seed(const json& j, const std::string& where) {
    if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<std::int64_t>() >= 0))
      throw InputError(where, "expected a non-negative integer seed, got " +
                                  (j.is_number() ? j.dump() : json_type_phrase(j)));
    return j.get<std::uint64_t>();
  }
  static std::int64_t duration(const json& j, const std::string& where) {
    const std::int64_t d = tst::duration_from_json(j, where);
    if (d < 0) throw InputError(where, "expected a non-negative duration, got " + j.dump());
    return d;
  }
  // A duration in [lo, hi] (ns); `range` says it in the message ("0 to 60 s").
  static std::int64_t duration_in(const json& j, const std::string& where, std::int64_t lo_ns,
                                  std::int64_t hi_ns, const std::string& range) {
    const std::int64_t d = tst::duration_from_json(j, where);
    if (d < lo_ns || d > hi_ns)
      throw InputError(where, "expected a duration of " + range + ", got " + j.dump());
    return d;
  }
  // A name: 1..kMaxName characters, no control characters (and, for platforms, none of the
  // characters targets and wildcards use).
  static std::string name(const json& j, const std::string& where, bool platform = false) {
    const std::string v = string_at(j, where, "a name");
    if (v.empty()) throw InputError(where, "expected a name, got an empty string");
    if (v.size() > kMaxName)
      throw InputError(where, "the name has " + std::to_string(v.size()) +
                                  " characters, above the limit of " + std::to_string(kMaxName));
    for (unsigned char c : v)
      if (c < 0x20 || c == 0x7f)
        throw InputError(where, "expected a name without control characters");
    if (platform && (v.find('-') != std::string::npos || v == "*"))
      throw InputError(where,
                       "a platform name may not contain '-' or be \"*\" (fault targets "
                       "use them: \"P1-P2\", \"*\"), got '" +
                           v + "'");
    return v;
  }
  static constexpr std::size_t kMaxName = 64;
};

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute() || base_dir.empty()) return p;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

// A script step; add-constraint texts are kept raw and parsed once the TST is loaded.
delegation::OperatorScriptStep parse_step(const json& j, const std::string& where) {
  (void)object_at(j, where);
  if (!j.contains("do")) throw InputError(where, "missing key \"do\" (the step's action)");
  const std::string what = string_at(j["do"], where + "/do");
  delegation::OperatorScriptStep s;
  using Kind = delegation::OperatorScriptStep::Kind;
  if (what == "approve") {
    s.kind = Kind::kApprove;
    only_keys(j, where, {"do"});
  } else if (what == "reject") {
    s.kind = Kind::kReject;
    only_keys(j, where, {"do"});
  } else if (what == "add-deadline") {
    s.kind = Kind::kAddDeadline;
    only_keys(j, where, {"do", "deadline"});
    if (!j.contains("deadline")) throw InputError(where, "missing key \"deadline\"");
    s.deadline_ns = Reader::duration_in(j["deadline"], where + "/deadline", 1, tst::kMaxTimeNs,
                                        "more than 0 and at most 10^6 s");
  } else if (what == "add-constraint") {
    s.kind = Kind::kAddConstraint;
    only_keys(j, where, {"do", "constraint"});
    if (!j.contains("constraint")) throw InputError(where, "missing key \"constraint\"");
    s.text = string_at(j["constraint"], where + "/constraint");
  } else if (what == "borrow") {
    s.kind = Kind::kBorrow;
    only_keys(j, where, {"do", "platform", "from"});
    if (!j.contains("platform")) throw InputError(where, "missing key \"platform\"");
    s.platform = string_at(j["platform"], where + "/platform");
    if (j.contains("from")) s.from = string_at(j["from"], where + "/from");
    if (s.from.empty() && j.contains("from"))
      throw InputError(where + "/from", "expected the lending operator's name");
  } else if (what == "withdraw") {
    s.kind = Kind::kWithdraw;
    only_keys(j, where, {"do", "platform"});
    if (!j.contains("platform")) throw InputError(where, "missing key \"platform\"");
    s.platform = string_at(j["platform"], where + "/platform");
  } else {
    throw InputError(where + "/do",
                     "unknown step '" + what +
                         "' (expected approve, reject, add-deadline, add-constraint, borrow, "
                         "withdraw)");
  }
  return s;
}

des::LinkModel parse_link(const json& j, const std::string& where) {
  (void)object_at(j, where);
  only_keys(j, where,
            {"base_latency", "bandwidth_bytes_per_s", "jitter", "loss", "duplication", "reorder",
             "fifo"});
  des::LinkModel m;
  m.base_latency = des::Time::ms(20);
  m.bandwidth_bytes_per_s = 250'000.0;  // ~2 Mbit/s radio
  m.jitter = des::Time::ms(2);
  // A radio link: a latency or jitter beyond a minute, or under 100 bytes/s, is a typo (and a
  // run whose every message takes hours cannot finish within the simulation cap).
  constexpr std::int64_t kMinute = 60'000'000'000;
  if (j.contains("base_latency"))
    m.base_latency = des::Time::ns(
        Reader::duration_in(j["base_latency"], where + "/base_latency", 0, kMinute, "0 to 60 s"));
  if (j.contains("bandwidth_bytes_per_s"))
    m.bandwidth_bytes_per_s = number_in_range(
        j["bandwidth_bytes_per_s"], where + "/bandwidth_bytes_per_s", 100, 1e12, "bytes/s");
  if (j.contains("jitter"))
    m.jitter =
        des::Time::ns(Reader::duration_in(j["jitter"], where + "/jitter", 0, kMinute, "0 to 60 s"));
  if (j.contains("loss")) m.loss = Reader::probability(j["loss"], where + "/loss");
  if (j.contains("duplication"))
    m.duplication = Reader::probability(j["duplication"], where + "/duplication");
  if (j.contains("reorder")) m.reorder = Reader::probability(j["reorder"], where + "/reorder");
  if (j.contains("fifo")) m.fifo = bool_at(j["fifo"], where + "/fifo");
  return m;
}

FaultSpec parse_fault(const json& j, const std::string& where) {
  (void)object_at(j, where);
  only_keys(j, where, {"time", "kind", "target", "duration", "factor", "text"});
  FaultSpec f;
  const json& time = require_key(j, "time", where);
  const json& kind_text = require_key(j, "kind", where);
  f.time_ns = Reader::duration(time, where + "/time");
  // The kinds and the fields each takes: the one table (fault_kind.h).
  const std::string name = string_at(kind_text, where + "/kind");
  const auto kind = fault_kind_from_string(name);
  if (!kind)
    throw InputError(where + "/kind",
                     "unknown fault kind '" + name + "' (expected " + fault_kind_names() + ")");
  f.kind = *kind;
  f.target = j.contains("target") ? string_at(j["target"], where + "/target") : "*";
  if (j.contains("duration")) f.duration_ns = Reader::duration(j["duration"], where + "/duration");
  const std::string fw = where + "/factor";
  const FaultFactor factor = info(f.kind).factor;
  if (factor == FaultFactor::kNone) {
    if (j.contains("factor"))
      throw InputError(fw,
                       "a " + name + " fault has no factor (only " + fault_kind_names(true) + ")");
    return f;
  }
  if (!j.contains("factor"))
    throw InputError(
        where,
        "missing key \"factor\" (" +
            std::string(factor == FaultFactor::kSpeedFactor ? "the speed factor, (0, 1]"
                        : factor == FaultFactor::kWindSpeed ? "the wind speed, m/s"
                                                            : "the loss probability, [0, 1]") +
            ")");
  switch (factor) {
    case FaultFactor::kSpeedFactor:
      f.factor = number_in_range(j["factor"], fw, 0, 1, "(speed factor)", true);
      break;
    case FaultFactor::kProbability:
      f.factor = number_in_range(j["factor"], fw, 0, 1, "(probability)");
      break;
    case FaultFactor::kWindSpeed:
      // The same bound as execution.wind_mps: a hurricane is 70 m/s.
      f.factor = number_in_range(j["factor"], fw, -100, 100, "m/s");
      break;
    case FaultFactor::kNone:
      break;
  }
  return f;
}

// What a document is when it is not a scenario, for the error that says so.
std::string other_kind(const json& j) {
  if (j.contains("nodes"))
    return "a TST file (it has \"nodes\" and no \"fleet\"): expected a scenario file "
           "(docs/scenario-format.md); a TST goes into a scenario's \"tst\" or \"tst_file\"";
  if (j.contains("factors") || j.contains("mode"))
    return "a study file (it has \"factors\"/\"mode\" and no \"fleet\"): expected a scenario file "
           "(docs/scenario-format.md); run a study with `tstsim study`";
  if (j.contains("type") && j.contains("t_ns"))
    return "a line of a mission log (it has \"t_ns\" and \"type\"): expected a scenario file "
           "(docs/scenario-format.md)";
  return "missing key \"fleet\" (expected a scenario file, docs/scenario-format.md)";
}

// The distinct flight profiles of the fleet (what the physics cost model plans legs for).
std::size_t flight_profiles(const std::vector<FleetEntry>& fleet, double world_ceiling_m) {
  std::set<std::tuple<double, double, double>> keys;
  for (const auto& f : fleet)
    keys.insert({f.model.clearance_m, std::min(f.model.max_altitude_m, world_ceiling_m),
                 f.model.cruise_agl_m});
  return keys.size();
}

// Reads the heightmap and builds the terrain, refusing what is out of the limits before it is
// allocated. `ww` is the world's pointer.
std::unique_ptr<world::Terrain> build_terrain(Scenario& s, const std::string& octree_path,
                                              const std::string& ww) {
  std::optional<world::Heightmap> hm;
  if (!s.heightmap_path.empty()) {
    const std::string at = ww + "/heightmap";
    try {
      const std::string bytes = read_input_file(s.heightmap_path, "a heightmap (PNG or PGM)");
      const auto [w, h] = world::Heightmap::image_size(bytes, s.heightmap_path);
      check_heightmap_size(w, h, s.heightmap_spec, s.limits, at, ww + "/metres_per_pixel");
      hm = world::Heightmap::decode(bytes, s.heightmap_path, s.heightmap_spec,
                                    s.limits.max_heightmap_pixels);
    } catch (const InputError& e) {
      if (e.where() != s.heightmap_path) throw;
      throw InputError(at, s.heightmap_path + ": " + e.detail());
    }
  }
  if (!octree_path.empty()) {
    try {
      return std::make_unique<world::Terrain>(world::Terrain::load(octree_path, std::move(hm)));
    } catch (const InputError& e) {
      if (e.where() != octree_path) throw;
      throw InputError(ww + "/octree", octree_path + ": " + e.detail());
    }
  }
  std::vector<double> clearances;
  for (const auto& f : s.fleet)
    if (std::find(clearances.begin(), clearances.end(), f.model.clearance_m) == clearances.end())
      clearances.push_back(f.model.clearance_m);
  check_terrain_build(*hm, s.voxel_m, clearances, s.limits, ww + "/voxel_m");
  return std::make_unique<world::Terrain>(
      world::Terrain::from_heightmap(std::move(*hm), s.voxel_m));
}

// The flight ceilings and margins against the terrain built: a planning box that is empty
// (ceiling under the ground, margins wider than the map) would only fail later, unlocated.
void check_planning_box(const Scenario& s, const std::string& where) {
  const world::Box3 b = s.terrain->bounds();
  const double ground = s.terrain->heightmap() ? s.terrain->heightmap()->min_height() : b.min.z;
  const std::string pw = where + "/world/planner";
  const double m = s.planner.margin_xy_m;
  if (2 * m >= b.max.x - b.min.x || 2 * m >= b.max.y - b.min.y)
    throw InputError(pw + "/margin_xy_m",
                     "a margin of " + format_bound(m) + " m on every side leaves nothing of the " +
                         format_bound(b.max.x - b.min.x) + " x " + format_bound(b.max.y - b.min.y) +
                         " m terrain (expected less than half its shorter side)");
  if (s.planner.world_max_altitude_m <= ground)
    throw InputError(pw + "/max_altitude_m",
                     "the ceiling " + format_bound(s.planner.world_max_altitude_m) +
                         " m is not above the lowest ground of the terrain (" +
                         format_bound(ground) +
                         " m): nothing could fly (expected metres above "
                         "the height datum, above the ground)");
  for (std::size_t i = 0; i < s.fleet.size(); ++i)
    if (s.fleet[i].model.max_altitude_m <= ground)
      throw InputError(where + "/fleet/" + std::to_string(i) + "/max_altitude_m",
                       "the ceiling " + format_bound(s.fleet[i].model.max_altitude_m) +
                           " m is not above the lowest ground of the terrain (" +
                           format_bound(ground) + " m)");
}

}  // namespace

const char* to_string(RepairMode m) {
  return m == RepairMode::kInPlace ? "in-place" : "from-scratch";
}

std::unique_ptr<Scenario> scenario_from_json(const json& j, const std::string& where,
                                             const std::string& base_dir,
                                             const LoadOptions& options) {
  (void)object_at(j, where.empty() ? "scenario" : where);
  if (!j.contains("fleet")) throw InputError(where, other_kind(j));
  only_keys(j, where,
            {"format", "name", "description", "seed", "world", "platform_types", "fleet",
             "operators", "mission_operator", "network", "cost_model", "allocation", "execution",
             "tst", "tst_file", "faults"});
  auto owned = std::make_unique<Scenario>();
  Scenario& s = *owned;
  if (j.contains("format")) {
    const std::string f = string_at(j["format"], where + "/format");
    if (f != "tstsim-scenario/1")
      throw InputError(where + "/format",
                       "unknown format '" + f + "' (expected tstsim-scenario/1)");
  }
  if (!j.contains("name")) throw InputError(where, "missing key \"name\"");
  s.name = string_at(j["name"], where + "/name");
  if (j.contains("description"))
    s.description = string_at(j["description"], where + "/description");
  if (j.contains("seed")) s.seed = Reader::seed(j["seed"], where + "/seed");

  // Every place name the scenario uses, resolved once the places are known (world.places, or
  // the table cost model's places): (pointer, name).
  std::vector<std::pair<std::string, std::string>> place_refs;

  // World settings and places; the terrain is built last, once everything it depends on (the
  // fleet's clearances) is known and checked.
  const json empty_object = json::object();
  const json& w = j.contains("world") ? j["world"] : empty_object;
  const std::string ww = where + "/world";
  (void)object_at(w, ww);
  only_keys(w, ww,
            {"heightmap", "metres_per_pixel", "height_scale", "height_offset", "origin", "voxel_m",
             "octree", "places", "planner", "limits"});
  if (w.contains("limits")) s.limits = parse_world_limits(w["limits"], ww + "/limits");
  if (w.contains("metres_per_pixel"))
    s.heightmap_spec.metres_per_pixel =
        number_in_range(w["metres_per_pixel"], ww + "/metres_per_pixel", 0.01, 1000, "m");
  if (w.contains("height_scale"))
    s.heightmap_spec.height_scale =
        number_in_range(w["height_scale"], ww + "/height_scale", 1e-6, 100, "m per raw unit");
  if (w.contains("height_offset"))
    s.heightmap_spec.height_offset =
        number_in_range(w["height_offset"], ww + "/height_offset", -1e4, 1e4, "m");
  if (w.contains("origin")) {
    const json& o = w["origin"];
    if (!o.is_array() || o.size() != 2)
      throw InputError(ww + "/origin", "expected [x, y] in metres, got " + o.dump());
    s.heightmap_spec.origin = {number_in_range(o[0], ww + "/origin/0", -1e7, 1e7, "m"),
                               number_in_range(o[1], ww + "/origin/1", -1e7, 1e7, "m")};
  }
  if (w.contains("voxel_m"))
    s.voxel_m = number_in_range(w["voxel_m"], ww + "/voxel_m", 0.01, 1000, "m");
  if (w.contains("planner")) {
    const json& p = w["planner"];
    const std::string pw = ww + "/planner";
    (void)object_at(p, pw);
    only_keys(p, pw, {"max_altitude_m", "margin_xy_m", "max_iterations"});
    if (p.contains("max_altitude_m"))
      s.planner.world_max_altitude_m =
          number_in_range(p["max_altitude_m"], pw + "/max_altitude_m", -1e4, 1e9, "m");
    if (p.contains("margin_xy_m"))
      s.planner.margin_xy_m = number_in_range(p["margin_xy_m"], pw + "/margin_xy_m", 0, 1e6, "m");
    if (p.contains("max_iterations"))
      s.planner.max_iterations = static_cast<unsigned>(integer_in_range(
          p["max_iterations"], pw + "/max_iterations", 1, 10'000'000, "iterations"));
  }
  s.planner.seed = static_cast<std::uint32_t>(s.seed & 0xffffffffu);
  if (w.contains("heightmap"))
    s.heightmap_path = resolve(base_dir, string_at(w["heightmap"], ww + "/heightmap"));
  std::string octree_path;
  if (w.contains("octree")) octree_path = resolve(base_dir, string_at(w["octree"], ww + "/octree"));
  if (options.check_files) {
    for (const auto& [path, key] :
         {std::pair{s.heightmap_path, "heightmap"}, std::pair{octree_path, "octree"}}) {
      if (path.empty()) continue;
      std::error_code ec;
      const auto st = fs::status(path, ec);
      if (!fs::exists(st)) throw InputError(ww + "/" + key, "file not found: " + path);
      if (!fs::is_regular_file(st))
        throw InputError(ww + "/" + key,
                         "'" + path + "' is " +
                             (fs::is_directory(st) ? "a folder" : "not a regular file") +
                             " (expected " +
                             (std::string(key) == "heightmap" ? "a 16-bit PNG or PGM heightmap"
                                                              : "an OctoMap .bt/.ot file") +
                             ")");
    }
  }
  const bool has_places = w.contains("places");
  if (has_places) s.places = world::parse_places(w["places"], ww + "/places", nullptr);

  // Fleet: entries may name a platform type (a template merged under the entry's own keys).
  std::map<std::string, json> types;
  if (j.contains("platform_types")) {
    (void)object_at(j["platform_types"], where + "/platform_types");
    for (auto it = j["platform_types"].begin(); it != j["platform_types"].end(); ++it) {
      (void)object_at(it.value(), json_pointer_child(where + "/platform_types", it.key()));
      types[it.key()] = it.value();
    }
  }
  (void)array_at(j["fleet"], where + "/fleet");
  std::set<std::string> platform_names;
  for (std::size_t i = 0; i < j["fleet"].size(); ++i) {
    const std::string fw = where + "/fleet/" + std::to_string(i);
    json entry = j["fleet"][i];
    (void)object_at(entry, fw);
    const json own = entry;  // the entry's own keys, before its type is merged in
    std::string type_name;
    bool available = true;
    if (entry.contains("available")) {
      available = bool_at(entry["available"], fw + "/available");
      entry.erase("available");
    }
    if (entry.contains("type") && entry["type"].is_string()) {
      const std::string t = entry["type"].get<std::string>();
      const auto it = types.find(t);
      if (it != types.end()) {
        type_name = t;
        json merged = it->second;
        merged.merge_patch(entry);
        entry = merged;
      } else if (!types.empty()) {
        throw InputError(fw + "/type", "unknown platform type '" + t + "' (not in platform_types)");
      }
    }
    if (entry.contains("name")) (void)Reader::name(entry["name"], fw + "/name", true);
    FleetEntry fe;
    try {
      fe.model = vehicles::parse_platform_model(entry, fw);
    } catch (const InputError& e) {
      // A bad value the entry took from its platform type is located in the type, not at the
      // first entry that uses it.
      const std::string& at = e.where();
      if (!type_name.empty() && at.size() > fw.size() + 1 &&
          at.compare(0, fw.size() + 1, fw + "/") == 0) {
        const std::string rest = at.substr(fw.size());
        const std::string key = rest.substr(1, rest.find('/', 1) - 1);
        if (!own.contains(key) && types[type_name].contains(key))
          throw InputError(json_pointer_child(where + "/platform_types", type_name) + rest,
                           e.detail() + " (platform type '" + type_name + "', used by " +
                               fw.substr(where.size()) + ")");
      }
      throw;
    }
    fe.available = available;
    if (!platform_names.insert(fe.model.name).second)
      throw InputError(fw + "/name", "duplicate platform name '" + fe.model.name + "'");
    if (!fe.model.start_place.empty())
      place_refs.emplace_back(fw + "/start_place", fe.model.start_place);
    if (fe.model.home_place) place_refs.emplace_back(fw + "/home_place", *fe.model.home_place);
    s.fleet.push_back(std::move(fe));
  }
  if (s.fleet.empty()) throw InputError(where + "/fleet", "expected at least one platform");

  // Operators.
  if (j.contains("operators")) {
    (void)array_at(j["operators"], where + "/operators");
    std::set<std::string> names;
    std::map<std::string, std::string> held_by;  // platform -> the operator listing it
    for (std::size_t i = 0; i < j["operators"].size(); ++i) {
      const std::string ow = where + "/operators/" + std::to_string(i);
      const json& o = j["operators"][i];
      (void)object_at(o, ow);
      only_keys(o, ow, {"name", "place", "platforms", "script"});
      OperatorEntry op;
      if (!o.contains("name")) throw InputError(ow, "missing key \"name\"");
      op.name = Reader::name(o["name"], ow + "/name");
      if (!names.insert(op.name).second)
        throw InputError(ow + "/name", "duplicate operator name '" + op.name + "'");
      if (o.contains("place")) {
        op.place = string_at(o["place"], ow + "/place");
        place_refs.emplace_back(ow + "/place", op.place);
      }
      if (o.contains("platforms")) {
        (void)array_at(o["platforms"], ow + "/platforms");
        for (std::size_t k = 0; k < o["platforms"].size(); ++k) {
          const std::string pw = ow + "/platforms/" + std::to_string(k);
          std::string p = string_at(o["platforms"][k], pw);
          if (!platform_names.count(p)) throw InputError(pw, "unknown platform '" + p + "'");
          if (std::find(op.platforms.begin(), op.platforms.end(), p) != op.platforms.end())
            throw InputError(pw, "platform '" + p + "' is listed twice");
          // A platform is held by one operator: the one that lists it, which must be the
          // operator its fleet entry names (if it names one).
          if (const auto h = held_by.find(p); h != held_by.end())
            throw InputError(
                pw, "platform '" + p + "' is already held by operator '" + h->second + "'");
          held_by[p] = op.name;
          for (const auto& fe : s.fleet)
            if (fe.model.name == p && !fe.model.operator_name.empty() &&
                fe.model.operator_name != op.name)
              throw InputError(pw, "platform '" + p + "' has operator '" + fe.model.operator_name +
                                       "' in the fleet, not '" + op.name + "'");
          op.platforms.push_back(std::move(p));
        }
      }
      if (o.contains("script")) {
        (void)array_at(o["script"], ow + "/script");
        for (std::size_t k = 0; k < o["script"].size(); ++k)
          op.script.push_back(parse_step(o["script"][k], ow + "/script/" + std::to_string(k)));
      }
      s.operators.push_back(std::move(op));
    }
  }
  // Platforms without an explicit operator list entry belong to their model's operator.
  {
    std::map<std::string, std::size_t> op_index;
    for (std::size_t i = 0; i < s.operators.size(); ++i) op_index[s.operators[i].name] = i;
    for (std::size_t i = 0; i < s.fleet.size(); ++i) {
      const auto& f = s.fleet[i];
      const std::string& opname = f.model.operator_name;
      if (opname.empty()) continue;
      (void)Reader::name(json(opname), where + "/fleet/" + std::to_string(i) + "/operator");
      auto it = op_index.find(opname);
      if (it == op_index.end()) {
        OperatorEntry op;
        op.name = opname;
        op.platforms.push_back(f.model.name);
        op_index[opname] = s.operators.size();
        s.operators.push_back(std::move(op));
      } else {
        auto& ps = s.operators[it->second].platforms;
        if (std::find(ps.begin(), ps.end(), f.model.name) == ps.end()) ps.push_back(f.model.name);
      }
    }
  }
  if (j.contains("mission_operator")) {
    s.mission_operator = string_at(j["mission_operator"], where + "/mission_operator");
    if (!s.find_operator(s.mission_operator))
      throw InputError(where + "/mission_operator",
                       "unknown operator '" + s.mission_operator + "'");
  } else if (!s.operators.empty()) {
    s.mission_operator = s.operators.front().name;
  } else {
    OperatorEntry op;
    op.name = "OP1";
    for (const auto& f : s.fleet) op.platforms.push_back(f.model.name);
    s.operators.push_back(op);
    s.mission_operator = "OP1";
  }
  // Script steps name real platforms and operators, and borrow from the right operator.
  for (std::size_t i = 0; i < s.operators.size(); ++i) {
    for (std::size_t k = 0; k < s.operators[i].script.size(); ++k) {
      const auto& st = s.operators[i].script[k];
      using Kind = delegation::OperatorScriptStep::Kind;
      const std::string sw =
          where + "/operators/" + std::to_string(i) + "/script/" + std::to_string(k);
      if ((st.kind == Kind::kBorrow || st.kind == Kind::kWithdraw) &&
          !platform_names.count(st.platform))
        throw InputError(sw + "/platform", "unknown platform '" + st.platform + "'");
      if (st.kind == Kind::kBorrow && !st.from.empty() && !s.find_operator(st.from))
        throw InputError(sw + "/from", "unknown operator '" + st.from + "'");
    }
  }
  check_scripts(s, where);

  s.link = parse_link(j.contains("network") ? j["network"] : empty_object, where + "/network");

  if (j.contains("allocation")) {
    const json& a = j["allocation"];
    const std::string aw = where + "/allocation";
    (void)object_at(a, aw);
    only_keys(a, aw, {"strategy", "backtracking", "bid", "improve", "lookahead"});
    if (a.contains("strategy")) {
      const std::string strategy = string_at(a["strategy"], aw + "/strategy");
      if (strategy != "auction" && strategy != "random" && strategy != "exhaustive")
        throw InputError(aw + "/strategy", "expected auction, random or exhaustive");
      s.allocation.strategy = delegation::strategy_from_string(strategy, aw + "/strategy");
    }
    if (a.contains("backtracking")) {
      s.allocation.backtracking = string_at(a["backtracking"], aw + "/backtracking");
      if (s.allocation.backtracking != "backjump" && s.allocation.backtracking != "chronological")
        throw InputError(aw + "/backtracking", "expected backjump or chronological");
    }
    if (a.contains("bid")) {
      s.allocation.bid = string_at(a["bid"], aw + "/bid");
      (void)delegation::bid_rule_from_string(s.allocation.bid, aw + "/bid");
    }
    if (a.contains("improve")) {
      s.allocation.improve = string_at(a["improve"], aw + "/improve");
      (void)delegation::improve_budget_from_string(s.allocation.improve, aw + "/improve");
    }
    if (a.contains("lookahead"))
      s.allocation.lookahead = bool_at(a["lookahead"], aw + "/lookahead");
  }
  if (j.contains("execution")) {
    const json& e = j["execution"];
    const std::string ew = where + "/execution";
    (void)object_at(e, ew);
    only_keys(e, ew, {"pose_rate_hz", "physics_step_s", "wind_mps", "repair", "log_level"});
    // Bounded so a run's log and step count stay sensible over the 4-hour simulation cap.
    if (e.contains("pose_rate_hz"))
      s.execution.pose_rate_hz =
          number_in_range(e["pose_rate_hz"], ew + "/pose_rate_hz", 0.1, 50, "Hz");
    if (e.contains("physics_step_s"))
      s.execution.physics_step_s =
          number_in_range(e["physics_step_s"], ew + "/physics_step_s", 0.0005, 0.01, "s");
    if (e.contains("wind_mps"))
      s.execution.wind_mps = number_in_range(e["wind_mps"], ew + "/wind_mps", -100, 100, "m/s");
    if (e.contains("repair")) {
      const std::string m = string_at(e["repair"], ew + "/repair");
      if (m == "in-place")
        s.execution.repair = RepairMode::kInPlace;
      else if (m != "from-scratch")
        throw InputError(ew + "/repair",
                         "expected \"from-scratch\" or \"in-place\", not \"" + m + "\"");
    }
    if (e.contains("log_level")) {
      const std::string l = string_at(e["log_level"], ew + "/log_level");
      const auto level = parse_log_level(l);
      if (!level)
        throw InputError(ew + "/log_level",
                         "expected \"full\", \"events\" or \"none\", not \"" + l + "\"");
      s.execution.log_level = *level;
    }
  }

  // The TST: inline or in its own file (errors inside a TST file are located in it).
  if (j.contains("tst") == j.contains("tst_file"))
    throw InputError(where, "expected exactly one of \"tst\" (inline) or \"tst_file\"");
  json tst_doc;
  std::string tst_at;
  if (j.contains("tst")) {
    tst_doc = j["tst"];
    tst_at = where + "/tst";
  } else {
    const std::string p = resolve(base_dir, string_at(j["tst_file"], where + "/tst_file"));
    std::error_code ec;
    const auto st = fs::status(p, ec);
    if (!fs::exists(st)) throw InputError(where + "/tst_file", "file not found: " + p);
    if (!fs::is_regular_file(st))
      throw InputError(where + "/tst_file",
                       "'" + p + "' is " +
                           (fs::is_directory(st) ? "a folder" : "not a regular file") +
                           " (expected a TST file, docs/tst-format.md)");
    tst_doc = tstsim::read_json_file(p, "a TST file (docs/tst-format.md)");
    tst_at = p + "#";
  }
  s.tst = tst::tst_from_json(tst_doc, tst_at);
  const TstLocator tst_nodes(tst_doc, tst_at + "/nodes");
  // Operators' extra constraints name TST nodes: parse them now.
  for (std::size_t i = 0; i < s.operators.size(); ++i) {
    for (std::size_t k = 0; k < s.operators[i].script.size(); ++k) {
      auto& st = s.operators[i].script[k];
      if (st.kind != delegation::OperatorScriptStep::Kind::kAddConstraint) continue;
      st.constraint = s.tst.parse_constraint(st.text, tst::kNoNode,
                                             where + "/operators/" + std::to_string(i) +
                                                 "/script/" + std::to_string(k) + "/constraint");
    }
  }
  check_boxes(s.tst, tst_nodes);

  // Cost model.
  const json cm = j.contains("cost_model") ? j["cost_model"] : json{{"kind", "physics"}};
  const std::string cw = where + "/cost_model";
  (void)object_at(cm, cw);
  if (!cm.contains("kind")) throw InputError(cw, "missing key \"kind\" (physics or table)");
  s.cost_model_kind = string_at(cm["kind"], cw + "/kind");
  const vehicles::TableCostModel* table = nullptr;
  if (s.cost_model_kind == "table") {
    json tj = cm;
    tj.erase("kind");
    auto model =
        std::make_unique<vehicles::TableCostModel>(vehicles::TableCostModel::parse(tj, cw));
    table = model.get();
    s.cost_model = std::move(model);
  } else if (s.cost_model_kind == "physics") {
    only_keys(cm, cw, {"kind"});
    if (s.heightmap_path.empty() && octree_path.empty())
      throw InputError(cw + "/kind",
                       "the physics cost model needs a terrain (world.heightmap or world.octree)");
    if (!has_places) throw InputError(cw + "/kind", "the physics cost model needs world.places");
    check_leg_count(s.places.size(), flight_profiles(s.fleet, s.planner.world_max_altitude_m),
                    s.limits, ww + "/places");
  } else {
    throw InputError(cw + "/kind",
                     "unknown cost model '" + s.cost_model_kind + "' (expected physics or table)");
  }
  // Every place named anywhere exists: in world.places when the world lists places (even
  // none), else among the cost table's places.
  auto has_place = [&](const std::string& name) {
    if (has_places) return s.places.find(name) != nullptr;
    return table != nullptr && table->has_place(name);
  };
  for (const auto& [at, name] : place_refs)
    if (!has_place(name))
      throw InputError(at, "unknown place '" + name + "' (expected a place of " +
                               (has_places ? "world.places" : "the cost table") + ")");
  check_node_params(s.tst, tst_nodes, has_place);

  if (j.contains("faults")) {
    (void)array_at(j["faults"], where + "/faults");
    for (std::size_t i = 0; i < j["faults"].size(); ++i)
      s.faults.push_back(parse_fault(j["faults"][i], where + "/faults/" + std::to_string(i)));
  }
  check_fault_targets(s, where);

  // The world, last: estimated against the limits, then built.
  if (options.build_world && (!s.heightmap_path.empty() || !octree_path.empty())) {
    s.terrain = build_terrain(s, octree_path, ww);
    s.places.set_ground_heights(*s.terrain);
    check_planning_box(s, where);
  }
  if (s.cost_model_kind == "physics" && options.build_world)
    s.cost_model =
        std::make_unique<vehicles::PlannedPathCostModel>(*s.terrain, s.places, s.planner);
  return owned;
}

std::unique_ptr<Scenario> load_scenario(const std::string& path, const LoadOptions& options) {
  const json j = tstsim::read_json_file(path, "a scenario file (docs/scenario-format.md)");
  const std::string base = fs::path(path).parent_path().string();
  auto s = scenario_from_json(j, path + "#", base, options);
  s->path = path;
  return s;
}

}  // namespace tstsim::scenarios
