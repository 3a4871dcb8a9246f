#include "scenarios/study/study_spec.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/json_fields.h"
#include "scenarios/logistics.h"
#include "scenarios/scenario.h"
#include "scenarios/study/study_metrics.h"
#include "tst/tst_json.h"

namespace tstsim::study {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

const char* const kGeneratorArgs[] = {"boxes", "platforms", "world_size_m", "cost"};

bool is_generator_arg(const std::string& k) {
  return std::any_of(std::begin(kGeneratorArgs), std::end(kGeneratorArgs),
                     [&](const char* g) { return k == g; });
}

// "2min", "90s", "1.5h", "20ms": a duration string tst::duration_from_json accepts.
bool looks_like_duration(const std::string& s) {
  std::size_t i = 0;
  bool digit = false;
  while (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.')) {
    digit = digit || s[i] != '.';
    ++i;
  }
  const std::string unit = s.substr(i);
  return digit && (unit == "ns" || unit == "us" || unit == "ms" || unit == "s" || unit == "min" ||
                   unit == "h");
}

FactorValue make_value(const json& v, std::string label) {
  FactorValue fv;
  fv.value = v;
  if (v.is_number()) {
    fv.numeric = v.get<double>();
  } else if (v.is_string() && looks_like_duration(v.get<std::string>())) {
    fv.numeric = static_cast<double>(tst::duration_from_json(v, "")) / 1e9;
  }
  if (label.empty()) label = v.is_string() ? v.get<std::string>() : v.dump();
  fv.label = std::move(label);
  return fv;
}

// Values of a factor: a list, or an object of label -> value.
std::vector<FactorValue> parse_values(const ordered_json& j, const std::string& where) {
  std::vector<FactorValue> out;
  if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) {
      out.push_back(make_value(json(j[k]), ""));
      out.back().where = where + "/" + std::to_string(k);
    }
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      out.push_back(make_value(json(it.value()), it.key()));
      out.back().where = json_pointer_child(where, it.key());
    }
  } else {
    throw InputError(where, "expected a list of values (or an object of label: value), got " +
                                json_type_phrase(j));
  }
  if (out.empty()) throw InputError(where, "empty list of values: the grid would have no runs");
  std::set<std::string> labels;
  for (const auto& v : out)
    if (!labels.insert(v.label).second)
      throw InputError(where, "value '" + v.label + "' appears twice");
  return out;
}

std::string default_unit(const std::string& name, const std::vector<FactorValue>& values) {
  auto ends = [&](const char* suffix) {
    const std::string s(suffix);
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  const bool durations = std::any_of(values.begin(), values.end(), [](const FactorValue& v) {
    return v.value.is_string() && v.numeric;
  });
  if (durations || ends("_s") || ends(".time") || ends(".duration") || ends("latency") ||
      ends("jitter"))
    return "s";
  if (ends("_mps")) return "m/s";
  if (ends("_m")) return "m";
  if (ends("_hz")) return "Hz";
  if (ends("bytes_per_s")) return "B/s";
  if (ends("/loss") || ends("/duplication") || ends("/reorder")) return "probability";
  return "";
}

// Make relative file paths of a scenario document absolute (the per-run copy lives elsewhere).
void absolutize_paths(json& doc, const std::string& dir) {
  auto fix = [&](json& v) {
    if (!v.is_string()) return;
    const fs::path p(v.get<std::string>());
    if (p.empty() || p.is_absolute()) return;
    v = fs::absolute(fs::path(dir) / p).lexically_normal().string();
  };
  if (doc.is_object() && doc.contains("world") && doc["world"].is_object()) {
    if (doc["world"].contains("heightmap")) fix(doc["world"]["heightmap"]);
    if (doc["world"].contains("octree")) fix(doc["world"]["octree"]);
  }
  if (doc.is_object() && doc.contains("tst_file")) fix(doc["tst_file"]);
}

scenarios::LogisticsSpec generator_spec(const json& args) {
  scenarios::LogisticsSpec g;
  if (args.contains("boxes")) g.boxes = args["boxes"].get<int>();
  if (args.contains("platforms")) g.platforms = args["platforms"].get<int>();
  if (args.contains("seed")) g.seed = args["seed"].get<std::uint64_t>();
  if (args.contains("cost")) g.cost = args["cost"].get<std::string>();
  if (args.contains("world_size_m")) g.world_size_m = args["world_size_m"].get<double>();
  if (args.contains("heightmap")) g.heightmap = args["heightmap"].get<std::string>();
  return g;
}

// Check a generator argument's type before it reaches generator_spec (whose get<> would throw
// nlohmann's exception instead of a located error).
void check_generator_arg(const std::string& key, const json& v, const std::string& where) {
  const bool ok = key == "boxes" || key == "platforms" ? v.is_number_integer()
                  : key == "seed"         ? v.is_number_integer() && v.get<long long>() >= 0
                  : key == "world_size_m" ? v.is_number() && v.get<double>() > 0
                                          : v.is_string();
  if (!ok) {
    const char* expected = key == "boxes" || key == "platforms" ? "an integer"
                           : key == "seed"                      ? "a non-negative integer"
                           : key == "world_size_m"              ? "a positive number (m)"
                                                                : "a string";
    throw InputError(where, std::string("expected ") + expected + ", found " + v.dump());
  }
}

// The document of a (partial) grid assignment: choice[f] = index of factor f's value, or
// nullopt for "not applied" (pointer factors: the base's own value; generator arguments: the
// base's; fault fields: the sweep's first value, and a sweep none of whose fields is applied
// is not added).
json build_document(const StudySpec& s, const std::vector<std::optional<std::size_t>>& choice) {
  json doc;
  if (s.generator) {
    json args = s.base;
    for (std::size_t f = 0; f < s.factors.size(); ++f)
      if (s.factors[f].kind == FactorKind::kGenerator && choice[f])
        args[s.factors[f].path] = s.factors[f].values[*choice[f]].value;
    for (std::size_t f = 0; f < s.factors.size(); ++f)
      if (s.factors[f].kind == FactorKind::kGenerator && choice[f])
        check_generator_arg(s.factors[f].path, args[s.factors[f].path],
                            "generator argument " + s.factors[f].path);
    doc = scenarios::make_logistics_scenario(generator_spec(args));
  } else {
    doc = s.base;
  }
  for (std::size_t f = 0; f < s.factors.size(); ++f) {
    const Factor& fac = s.factors[f];
    if (fac.kind != FactorKind::kPointer || !choice[f]) continue;
    try {
      doc[json::json_pointer(fac.path)] = fac.values[*choice[f]].value;
    } catch (const json::exception& e) {
      throw InputError("path " + fac.path,
                       std::string("cannot be set in the scenario (") + e.what() + ")");
    }
  }
  for (std::size_t w = 0; w < s.fault_sweeps.size(); ++w) {
    bool applied = false;
    json fault = s.fault_sweeps[w].fixed;
    for (std::size_t f = 0; f < s.factors.size(); ++f) {
      const Factor& fac = s.factors[f];
      if (fac.kind != FactorKind::kFault || fac.fault_sweep != w) continue;
      applied = applied || choice[f].has_value();
      fault[fac.path] = fac.values[choice[f].value_or(0)].value;
    }
    if (!applied) continue;
    if (!doc.contains("faults")) doc["faults"] = json::array();
    if (!doc["faults"].is_array())
      throw InputError("/faults", "the base scenario's faults are not a list");
    doc["faults"].push_back(fault);
  }
  return doc;
}

// Validate a document with the scenario loader (no world built: fast).
void validate_document(const json& doc) {
  (void)scenarios::scenario_from_json(doc, "scenario#", "", {.build_world = false});
}

std::string labels_of(const StudySpec& s, const RunPoint& p) {
  std::string out;
  for (std::size_t f = 0; f < s.factors.size(); ++f)
    out += (out.empty() ? "" : ", ") + s.factors[f].name + "=" +
           s.factors[f].values[p.value_index[f]].label;
  return out;
}

void parse_factor(StudySpec& s, const std::string& key, const ordered_json& v,
                  const std::string& fw) {
  auto add = [&](Factor f) {
    if (f.unit.empty()) f.unit = default_unit(f.name, f.values);
    s.factors.push_back(std::move(f));
  };
  if (v.is_object() && v.contains("fault")) {
    FaultSweep sweep;
    sweep.name = key;
    sweep.fixed["kind"] = string_at(v["fault"], fw + "/fault");
    only_keys(v, fw, {"fault", "time", "target", "duration", "factor", "text"});
    const std::size_t first = s.factors.size();
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (it.key() == "fault") continue;
      if (it.value().is_array()) {
        Factor f;
        f.name = key + "." + it.key();
        f.where = fw + "/" + it.key();
        f.kind = FactorKind::kFault;
        f.path = it.key();
        f.fault_sweep = s.fault_sweeps.size();
        f.values = parse_values(it.value(), f.where);
        add(std::move(f));
      } else {
        sweep.fixed[it.key()] = it.value();
      }
    }
    if (s.factors.size() == first)
      throw InputError(fw, "a fault sweep needs at least one field with a list of values");
    s.fault_sweeps.push_back(std::move(sweep));
    return;
  }
  Factor f;
  f.name = key;
  f.where = fw;
  const ordered_json* values = &v;
  if (v.is_object()) {
    only_keys(v, fw, {"path", "values", "unit"});
    if (!v.contains("values")) throw InputError(fw, "missing key \"values\"");
    values = &v["values"];
    if (v.contains("path")) f.path = string_at(v["path"], fw + "/path");
    if (v.contains("unit")) f.unit = string_at(v["unit"], fw + "/unit");
  }
  if (f.path.empty()) {
    if (!key.empty() && key[0] == '/') {
      f.path = key;
    } else if (key == "strategy" || key == "backtracking") {
      f.path = "/allocation/" + key;
    } else if (is_generator_arg(key)) {
      if (!s.generator)
        throw InputError(fw, "'" + key + "' is a generator argument: the base must be a generator");
      f.kind = FactorKind::kGenerator;
      f.path = key;
    } else {
      throw InputError(fw,
                       "unknown factor '" + key +
                           "' (expected a JSON pointer such as /network/loss, strategy, "
                           "backtracking, a generator argument (boxes, platforms, world_size_m, "
                           "cost), an object with \"path\", or a fault sweep {\"fault\": KIND, "
                           "...})");
    }
  }
  if (f.kind == FactorKind::kPointer) {
    if (f.path.empty() || f.path[0] != '/')
      throw InputError(fw, "a factor path must be a JSON pointer starting with '/'");
    try {
      (void)json::json_pointer(f.path);
    } catch (const json::exception& e) {
      throw InputError(fw, std::string("invalid JSON pointer: ") + e.what());
    }
  }
  f.values = parse_values(*values, fw + (v.is_object() ? "/values" : ""));
  add(std::move(f));
}

void parse_base(StudySpec& s, const ordered_json& b, const std::string& where,
                std::string& base_text) {
  if (b.is_string()) {
    fs::path p(b.get<std::string>());
    if (p.is_relative() && !s.base_dir.empty()) p = fs::path(s.base_dir) / p;
    const std::string file = p.lexically_normal().string();
    if (!fs::exists(file)) throw InputError(where, "base scenario not found: " + file);
    json doc = scenarios::read_json_file(file);
    base_text = doc.dump();
    const std::string dir = fs::absolute(p).parent_path().string();
    absolutize_paths(doc, dir);
    (void)scenarios::scenario_from_json(doc, file + "#", dir, {.build_world = false});
    s.base = std::move(doc);
    return;
  }
  if (!b.is_object() || !b.contains("generate"))
    throw InputError(where,
                     "expected a scenario file name or a generator {\"generate\": \"logistics\", "
                     "\"boxes\": K, \"platforms\": N}");
  only_keys(b, where,
            {"generate", "boxes", "platforms", "seed", "cost", "world_size_m", "heightmap"});
  if (string_at(b["generate"], where + "/generate") != "logistics")
    throw InputError(where + "/generate", "unknown generator (expected logistics)");
  json args = json(b);
  args.erase("generate");
  for (auto it = args.begin(); it != args.end(); ++it)
    check_generator_arg(it.key(), it.value(), where + "/" + it.key());
  if (args.contains("heightmap")) {
    fs::path hp(args["heightmap"].get<std::string>());
    if (hp.is_relative()) hp = fs::absolute(fs::path(s.base_dir) / hp).lexically_normal();
    args["heightmap"] = hp.string();
  }
  base_text = json(b).dump();
  s.base = std::move(args);
  s.generator = true;
  try {
    validate_document(scenarios::make_logistics_scenario(generator_spec(s.base)));
  } catch (const InputError& e) {
    throw InputError(where, e.what());
  }
}

}  // namespace

bool Factor::numeric() const {
  return std::all_of(values.begin(), values.end(),
                     [](const FactorValue& v) { return v.numeric.has_value(); });
}

std::size_t StudySpec::grid_points() const {
  std::size_t n = 1;
  for (const auto& f : factors) n *= f.values.size();
  return n;
}

const char* to_string(StudyMode m) { return m == StudyMode::kRun ? "run" : "allocate"; }

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

StudySpec study_from_json(const ordered_json& doc, const std::string& where,
                          const std::string& base_dir) {
  StudySpec s;
  s.base_dir = base_dir;
  (void)object_at(doc, where, "a study object");
  only_keys(doc, where,
            {"format", "name", "description", "base", "mode", "factors", "repeat", "seed", "seeds",
             "timeout_s", "keep_logs", "metrics", "plots"});
  if (doc.contains("format") && string_at(doc["format"], where + "/format") != "tstsim-study/1")
    throw InputError(where + "/format", "unknown format (expected tstsim-study/1)");
  s.name = doc.contains("name") ? string_at(doc["name"], where + "/name") : "study";
  if (doc.contains("description"))
    s.description = string_at(doc["description"], where + "/description");
  if (doc.contains("mode")) {
    const std::string m = string_at(doc["mode"], where + "/mode");
    if (m != "allocate" && m != "run")
      throw InputError(where + "/mode", "expected allocate or run, found '" + m + "'");
    s.mode = m == "run" ? StudyMode::kRun : StudyMode::kAllocate;
  }
  if (!doc.contains("base")) throw InputError(where, "missing key \"base\" (the scenario)");
  std::string base_text;
  parse_base(s, doc["base"], where + "/base", base_text);
  if (doc.contains("repeat")) {
    s.repeat = static_cast<int>(
        integer_at(doc["repeat"], where + "/repeat", 1, 100000, "a whole number of seeds"));
  }
  if (doc.contains("seed")) {
    if (!doc["seed"].is_number_integer() || doc["seed"].get<long long>() < 0)
      throw InputError(where + "/seed", "expected a non-negative integer");
    s.seed = doc["seed"].get<std::uint64_t>();
  }
  if (doc.contains("seeds")) {
    const std::string m = string_at(doc["seeds"], where + "/seeds");
    if (m != "run" && m != "repetition")
      throw InputError(where + "/seeds", "expected run or repetition, found '" + m + "'");
    s.seeds = m == "run" ? SeedMode::kRun : SeedMode::kRepetition;
  }
  if (doc.contains("timeout_s")) {
    const double t = doc["timeout_s"].is_number()
                         ? doc["timeout_s"].get<double>()
                         : static_cast<double>(tst::duration_from_json(json(doc["timeout_s"]),
                                                                       where + "/timeout_s")) *
                               1e-9;
    if (!(t > 0)) throw InputError(where + "/timeout_s", "expected a positive time limit (s)");
    s.timeout_s = t;
  }
  if (doc.contains("keep_logs")) {
    s.keep_logs = bool_at(doc["keep_logs"], where + "/keep_logs");
  }
  if (doc.contains("factors")) {
    const auto& fs_ = doc["factors"];
    (void)object_at(fs_, where + "/factors", "an object of factor name: values");
    for (auto it = fs_.begin(); it != fs_.end(); ++it)
      parse_factor(s, it.key(), it.value(), json_pointer_child(where + "/factors", it.key()));
  }
  std::set<std::string> names;
  for (const auto& f : s.factors)
    if (!names.insert(f.name).second)
      throw InputError(f.where, "factor '" + f.name + "' is given twice");
  if (s.grid_points() * static_cast<std::size_t>(s.repeat) > 10'000'000)
    throw InputError(where + "/factors", "more than 10 million runs");

  // Metrics and plots name known metrics and factors.
  if (doc.contains("metrics")) {
    const auto& m = doc["metrics"];
    (void)array_at(m, where + "/metrics", "a list of metric names");
    for (std::size_t i = 0; i < m.size(); ++i) {
      const std::string name = string_at(m[i], where + "/metrics/" + std::to_string(i));
      if (!find_metric(name))
        throw InputError(where + "/metrics/" + std::to_string(i),
                         "unknown metric '" + name + "' (see docs/study-format.md)");
      s.metrics.push_back(name);
    }
  } else if (s.mode == StudyMode::kRun) {
    s.metrics = {"success",         "exec_makespan_s", "deadline_met",
                 "boxes_delivered", "repairs",         "time_to_repair_s"};
  } else {
    s.metrics = {"success", "alloc_makespan_s", "msgs_total", "bytes", "protocol_time_s"};
  }
  if (doc.contains("plots")) {
    const auto& p = doc["plots"];
    (void)array_at(p, where + "/plots", "a list of {metric, x}");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::string pw = where + "/plots/" + std::to_string(i);
      if (!p[i].is_object()) throw InputError(pw, "expected {\"metric\": M, \"x\": FACTOR}");
      only_keys(p[i], pw, {"metric", "x"});
      if (!p[i].contains("metric") || !p[i].contains("x"))
        throw InputError(pw, "expected {\"metric\": M, \"x\": FACTOR}");
      PlotSpec ps{string_at(p[i]["metric"], pw + "/metric"), string_at(p[i]["x"], pw + "/x")};
      if (!find_metric(ps.metric))
        throw InputError(pw + "/metric", "unknown metric '" + ps.metric + "'");
      if (!names.count(ps.x)) throw InputError(pw + "/x", "no factor called '" + ps.x + "'");
      s.plots.push_back(ps);
    }
  }

  // Every factor value alone, then every grid point, through the scenario loader: a wrong path
  // or type is found here, located at the factor's value, before anything runs.
  const std::size_t nf = s.factors.size();
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::size_t k = 0; k < s.factors[f].values.size(); ++k) {
      std::vector<std::optional<std::size_t>> choice(nf);
      choice[f] = k;
      try {
        validate_document(build_document(s, choice));
      } catch (const InputError& e) {
        throw InputError(s.factors[f].values[k].where, "factor '" + s.factors[f].name +
                                                           "' = " + s.factors[f].values[k].label +
                                                           ": " + e.what());
      }
    }
  }
  for (std::size_t g = 0; g < s.grid_points(); ++g) {
    const RunPoint p = run_point(s, g * static_cast<std::size_t>(s.repeat));
    try {
      validate_document(run_scenario(s, p));
    } catch (const InputError& e) {
      throw InputError(where + "/factors", "grid point " + labels_of(s, p) + ": " + e.what());
    }
  }

  s.canonical = doc;
  s.hash = fnv1a_hex(doc.dump() + "\n" + base_text);
  return s;
}

StudySpec load_study(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the study file for reading");
  std::stringstream buf;
  buf << in.rdbuf();
  ordered_json doc;
  try {
    doc = ordered_json::parse(buf.str());
  } catch (const ordered_json::parse_error&) {
    (void)scenarios::read_json_file(path);  // throws the error located at line:column
    throw;
  }
  StudySpec s = study_from_json(doc, path + "#", fs::path(path).parent_path().string());
  s.path = path;
  return s;
}

RunPoint run_point(const StudySpec& s, std::size_t index) {
  TSTSIM_DEMAND(index < s.run_count());
  RunPoint p;
  p.index = index;
  p.repetition = static_cast<int>(index % static_cast<std::size_t>(s.repeat));
  p.grid_point = index / static_cast<std::size_t>(s.repeat);
  p.value_index.resize(s.factors.size());
  std::size_t rest = p.grid_point;
  for (std::size_t f = s.factors.size(); f-- > 0;) {
    p.value_index[f] = rest % s.factors[f].values.size();
    rest /= s.factors[f].values.size();
  }
  p.seed = s.seed + (s.seeds == SeedMode::kRun ? static_cast<std::uint64_t>(index)
                                               : static_cast<std::uint64_t>(p.repetition));
  return p;
}

json run_scenario(const StudySpec& s, const RunPoint& p) {
  std::vector<std::optional<std::size_t>> choice(p.value_index.begin(), p.value_index.end());
  return build_document(s, choice);
}

std::vector<std::size_t> parse_run_list(const std::string& text, std::size_t total,
                                        const std::string& where) {
  std::set<std::size_t> out;
  std::stringstream ss(text);
  std::string item;
  auto number = [&](const std::string& t) {
    if (t.empty() || !std::all_of(t.begin(), t.end(), [](char c) { return std::isdigit(c); }))
      throw InputError(where, "'" + text + "': expected run indices such as 3,7-9");
    const std::size_t v = std::stoull(t);
    if (v >= total)
      throw InputError(where, "run " + t + " is out of range (the study has " +
                                  std::to_string(total) + " runs: 0-" + std::to_string(total - 1) +
                                  ")");
    return v;
  };
  while (std::getline(ss, item, ',')) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      out.insert(number(item));
    } else {
      const std::size_t a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
      if (b < a) throw InputError(where, "'" + item + "': empty range");
      for (std::size_t i = a; i <= b; ++i) out.insert(i);
    }
  }
  if (out.empty()) throw InputError(where, "expected run indices such as 3,7-9");
  return {out.begin(), out.end()};
}

std::string Shard::text() const { return std::to_string(index) + "/" + std::to_string(count); }

Shard parse_shard(const std::string& text, const std::string& where) {
  const auto slash = text.find('/');
  auto digits = [](const std::string& t) {
    return !t.empty() && t.size() < 10 &&
           std::all_of(t.begin(), t.end(), [](char c) { return std::isdigit(c); });
  };
  if (slash == std::string::npos || !digits(text.substr(0, slash)) ||
      !digits(text.substr(slash + 1)))
    throw InputError(where, "'" + text + "': expected I/N (shard I of N, 0 <= I < N)");
  Shard sh;
  sh.index = std::stoull(text.substr(0, slash));
  sh.count = std::stoull(text.substr(slash + 1));
  if (sh.count < 1 || sh.index >= sh.count)
    throw InputError(where, "shard " + text + " is out of range (expected 0 <= I < N)");
  return sh;
}

}  // namespace tstsim::study
