#include "vehicles/cost/table_cost_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_fields.h"
#include "vehicles/cost/action_models.h"

namespace tstsim::vehicles {
namespace {

// Seconds >= 0 (a cell of a travel table, a duration).
double seconds_at(const nlohmann::json& v, const std::string& where) {
  const double s = number_at(v, where, "a time in seconds");
  if (s < 0.0) throw InputError(where, "expected seconds >= 0, got " + v.dump());
  return s;
}

const std::string kTravelTable = "travel_s";
const std::string kLoadedTable = "loaded_travel_s";

// The action types whose moving part carries a load (a box or the carrier).
bool carries_load(const std::string& type) {
  return type == action::kLoadBox || type == action::kDeliverBox ||
         type == action::kUnloadDeliver || type == action::kFlyCarrier;
}

// Whether Floyd-Warshall would change no cell of the n*n matrix w (a cell >= no_route: none):
// the same loop in doubles with a minimum in place of its test, which the compiler vectorizes,
// then a comparison with w. Exact when every sum the loop forms is below 2^53 (the caller's
// bound): a cell of the double matrix ends below w's exactly when some route through the
// pivots is strictly shorter, which is when the integer loop would have replaced a cell.
bool already_closed(const std::vector<std::int64_t>& w, int n, std::int64_t no_route) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(w.size());
  for (std::size_t q = 0; q < w.size(); ++q)
    d[q] = w[q] >= no_route ? inf : static_cast<double>(w[q]);
  const auto un = static_cast<std::size_t>(n);
  for (std::size_t k = 0; k < un; ++k) {
    const double* row_k = &d[k * un];
    for (std::size_t i = 0; i < un; ++i) {
      double* row_i = &d[i * un];
      const double ik = row_i[k];
      if (ik == inf || i == k) continue;
      for (std::size_t j = 0; j < un; ++j) row_i[j] = std::min(row_i[j], ik + row_k[j]);
    }
  }
  for (std::size_t q = 0; q < w.size(); ++q)
    if (d[q] != (w[q] >= no_route ? inf : static_cast<double>(w[q]))) return false;
  return true;
}

}  // namespace

// The closed matrix of one key chain (the table keys in force for a platform, most specific
// first) over every tabled place.
struct TableCostModel::Closure {
  std::string key;               // most specific key of the chain ("" when none)
  int n = 0;                     // places
  std::vector<std::int64_t> ns;  // n*n closed travel (ns); -1: no route
  std::vector<double> seconds;   // n*n: sum of the given seconds along the route
  std::vector<TravelClosureEntry> changed;
};

TableCostModel TableCostModel::parse(const nlohmann::json& j, const std::string& where) {
  (void)object_at(j, where, "a cost table object");
  only_keys(j, where, {"places", "travel_s", "loaded_travel_s", "symmetric", "durations_s"});
  TableCostModel t;
  std::vector<std::string> places;
  if (j.contains("places")) {
    const auto& p = j["places"];
    (void)array_at(p, where + "/places", "an array of place names");
    for (std::size_t i = 0; i < p.size(); ++i) {
      places.push_back(string_at(p[i], where + "/places/" + std::to_string(i), "a place name"));
      for (std::size_t q = 0; q + 1 < places.size(); ++q) {
        if (places[q] == places.back()) {
          throw InputError(where + "/places/" + std::to_string(i),
                           "duplicate place '" + places.back() + "'");
        }
      }
      t.add_place(places.back());
    }
  }
  bool symmetric = false;
  if (j.contains("symmetric")) {
    symmetric = bool_at(j["symmetric"], where + "/symmetric");
  }
  for (const std::string& name : {kTravelTable, kLoadedTable}) {
    if (!j.contains(name)) continue;
    const bool loaded = name == kLoadedTable;
    const auto& tr = j[name];
    (void)object_at(tr, where + "/" + name, "{platform: matrix}");
    if (places.empty()) throw InputError(where + "/places", name + " needs the \"places\" list");
    for (const auto& item : tr.items()) {
      // Not structured bindings: clang 14 (the fuzz build) cannot capture one in `set`.
      const std::string& plat = item.key();
      const nlohmann::json& mat = item.value();
      const std::string w = json_pointer_child(where + "/" + name, plat);
      if (!mat.is_array() || mat.size() != places.size()) {
        throw InputError(w, "expected a " + std::to_string(places.size()) + "x" +
                                std::to_string(places.size()) + " matrix (rows = from)");
      }
      for (std::size_t r = 0; r < places.size(); ++r) {
        const std::string wr = w + "/" + std::to_string(r);
        if (!mat[r].is_array() || mat[r].size() != places.size()) {
          throw InputError(wr, "expected a row of " + std::to_string(places.size()) + " entries");
        }
      }
      for (std::size_t r = 0; r < places.size(); ++r) {
        const std::string wr = w + "/" + std::to_string(r);
        for (std::size_t c = 0; c < places.size(); ++c) {
          if (mat[r][c].is_null()) continue;
          const double s = seconds_at(mat[r][c], wr + "/" + std::to_string(c));
          auto set = [&](const std::string& a, const std::string& b) {
            if (loaded)
              t.set_loaded_travel(plat, a, b, s);
            else
              t.set_travel(plat, a, b, s);
          };
          set(places[r], places[c]);
          if (symmetric && !mat[c][r].is_null() && mat[c][r] != mat[r][c]) {
            throw InputError(wr + "/" + std::to_string(c),
                             "symmetric table differs from its mirror cell");
          }
          if (symmetric) set(places[c], places[r]);
        }
      }
    }
  }
  if (j.contains("durations_s")) {
    const auto& du = j["durations_s"];
    (void)object_at(du, where + "/durations_s", "{platform: {key: s}}");
    for (const auto& [plat, table] : du.items()) {
      const std::string w = json_pointer_child(where + "/durations_s", plat);
      (void)object_at(table, w, "{\"TYPE[@PLACE]\": seconds}");
      for (const auto& [key, v] : table.items()) {
        // Any action type name: a type the model does not know is priced by its durations.
        if (key.empty() || key.front() == '@') {
          throw InputError(json_pointer_child(w, key),
                           "expected an action type name before '@' (TYPE, TYPE@PLACE or "
                           "TYPE@FROM>TO)");
        }
        t.set_duration(plat, key, seconds_at(v, json_pointer_child(w, key)));
      }
    }
  }
  return t;
}

TableCostModel::TableCostModel(const TableCostModel& other)
    : travel_(other.travel_),
      loaded_(other.loaded_),
      durations_(other.durations_),
      places_(other.places_),
      place_index_(other.place_index_) {}

TableCostModel& TableCostModel::operator=(const TableCostModel& other) {
  if (this == &other) return *this;
  travel_ = other.travel_;
  loaded_ = other.loaded_;
  durations_ = other.durations_;
  places_ = other.places_;
  place_index_ = other.place_index_;
  clear_closures();
  return *this;
}

TableCostModel::TableCostModel(TableCostModel&& other) noexcept
    : travel_(std::move(other.travel_)),
      loaded_(std::move(other.loaded_)),
      durations_(std::move(other.durations_)),
      places_(std::move(other.places_)),
      place_index_(std::move(other.place_index_)) {}

TableCostModel& TableCostModel::operator=(TableCostModel&& other) noexcept {
  if (this == &other) return *this;
  travel_ = std::move(other.travel_);
  loaded_ = std::move(other.loaded_);
  durations_ = std::move(other.durations_);
  places_ = std::move(other.places_);
  place_index_ = std::move(other.place_index_);
  clear_closures();
  return *this;
}

TableCostModel::TableCostModel() = default;
TableCostModel::~TableCostModel() = default;

void TableCostModel::clear_closures() {
  std::lock_guard<std::mutex> lock(mutex_);
  closures_.clear();
}

void TableCostModel::add_place(const std::string& name) {
  if (place_index_.count(name)) return;
  place_index_[name] = static_cast<int>(places_.size());
  places_.push_back(name);
}

int TableCostModel::place_index(const std::string& name) const {
  const auto it = place_index_.find(name);
  return it == place_index_.end() ? -1 : it->second;
}

int TableCostModel::place_index(const std::string& name, ClosureCache& cc) const {
  if (cc.last_place_i >= 0 && name == cc.last_place) return cc.last_place_i;
  const int i = place_index(name);
  if (i >= 0) {
    cc.last_place = name;
    cc.last_place_i = i;
  }
  return i;
}

void TableCostModel::set_travel(const std::string& platform, const std::string& from,
                                const std::string& to, double seconds) {
  add_place(from);
  add_place(to);
  travel_[platform][{from, to}] = seconds;
  clear_closures();
}

void TableCostModel::set_loaded_travel(const std::string& platform, const std::string& from,
                                       const std::string& to, double seconds) {
  add_place(from);
  add_place(to);
  loaded_[platform][{from, to}] = seconds;
  clear_closures();
}

void TableCostModel::set_duration(const std::string& platform, const std::string& key,
                                  double seconds) {
  durations_[platform][key] = seconds;
}

const TableCostModel::Closure* TableCostModel::closure(const Tables& tables,
                                                       const std::string& table_name,
                                                       const PlatformModel& m) const {
  // The keys in force for this platform, most specific first.
  std::vector<const Cells*> chain;
  std::string memo = table_name;
  std::string key;
  for (const std::string& k : {m.name, m.type, std::string("*")}) {
    const auto it = tables.find(k);
    if (it == tables.end()) continue;
    bool dup = false;
    for (const Cells* c : chain) dup = dup || c == &it->second;
    if (dup) continue;
    chain.push_back(&it->second);
    memo += '\x1f' + k;
    if (key.empty()) key = k;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = closures_.find(memo); it != closures_.end()) return it->second.get();

  auto c = std::make_unique<Closure>();
  c->key = key;
  const int n = static_cast<int>(places_.size());
  c->n = n;
  const auto nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  c->ns.assign(nn, -1);
  c->seconds.assign(nn, 0.0);
  std::vector<std::optional<double>> given(nn);
  std::vector<int> next(nn, -1);  // next place on the route from i to j
  auto at = [n](int i, int j) { return static_cast<std::size_t>(i) * n + j; };
  for (int i = 0; i < n; ++i) {
    c->ns[at(i, i)] = 0;
    next[at(i, i)] = i;
  }
  // Each cell from the most specific table that gives it (every cell names tabled places).
  for (const Cells* cells : chain)
    for (const auto& [from_to, s] : *cells) {
      const int i = place_index(from_to.first), j = place_index(from_to.second);
      TSTSIM_DEMAND(i >= 0 && j >= 0);
      if (i == j || given[at(i, j)]) continue;
      given[at(i, j)] = s;
      c->ns[at(i, j)] = seconds_to_ns_ceil(s);
      c->seconds[at(i, j)] = s;
      next[at(i, j)] = j;
    }
  // Floyd-Warshall in integer nanoseconds (exact); a route replaces a cell only when strictly
  // shorter, so ties keep the given cell.
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  // When no sum the loop forms can reach kInf (it adds two routes of at most n - 1 cells each,
  // every cell below kInf / 2n), "no route" is kInf in a working copy: a route through k
  // replaces a cell exactly when the general loop below would (a missing leg sums to kInf or
  // more and is never shorter; i == k and j == k give the cell itself, never shorter), in the
  // same order, without its tests. tests/vehicles/cost/table_cost_model_test.cpp checks both
  // against a plain Floyd-Warshall.
  constexpr std::int64_t kInf = std::int64_t{1} << 61;
  std::int64_t longest = 0;
  for (const std::int64_t v : c->ns) longest = std::max(longest, v);
  const bool fast = n > 0 && longest < kInf / (2 * static_cast<std::int64_t>(n));
  // A table that is already closed (a metric one, typically) is common and costs the loop
  // n^3 tests for nothing: a vectorized pass in doubles says so first, when its sums are exact.
  const bool exact_in_doubles =
      n > 0 && longest < (std::int64_t{1} << 53) / (2 * static_cast<std::int64_t>(n));
  if (fast) {
    std::vector<std::int64_t> w(c->ns);
    for (std::int64_t& v : w)
      if (v < 0) v = kInf;
    const bool closed = exact_in_doubles && already_closed(w, n, kInf);
    for (int k = 0; k < n && !closed; ++k) {
      const std::int64_t* row_k = &w[at(k, 0)];
      for (int i = 0; i < n; ++i) {
        std::int64_t* row_i = &w[at(i, 0)];
        const std::int64_t ik = row_i[k];
        if (ik >= kInf) continue;
        for (int j = 0; j < n; ++j) {
          const std::int64_t cand = ik + row_k[j];
          if (cand >= row_i[j]) continue;
          row_i[j] = cand;
          c->seconds[at(i, j)] = c->seconds[at(i, k)] + c->seconds[at(k, j)];
          next[at(i, j)] = next[at(i, k)];
        }
      }
    }
    for (std::size_t q = 0; q < nn; ++q) c->ns[q] = w[q] >= kInf ? -1 : w[q];
  }
  for (int k = 0; k < n && !(fast); ++k)
    for (int i = 0; i < n; ++i) {
      const std::int64_t ik = c->ns[at(i, k)];
      if (ik < 0 || i == k) continue;
      for (int j = 0; j < n; ++j) {
        const std::int64_t kj = c->ns[at(k, j)];
        if (kj < 0 || j == k || ik > kMax - kj) continue;
        std::int64_t& ij = c->ns[at(i, j)];
        if (ij >= 0 && ik + kj >= ij) continue;
        ij = ik + kj;
        c->seconds[at(i, j)] = c->seconds[at(i, k)] + c->seconds[at(k, j)];
        next[at(i, j)] = next[at(i, k)];
      }
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j || c->ns[at(i, j)] < 0) continue;
      const auto& g = given[at(i, j)];
      if (g && seconds_to_ns_ceil(*g) == c->ns[at(i, j)]) continue;
      TravelClosureEntry e;
      e.platform_key = key;
      e.table = table_name;
      e.from = places_[i];
      e.to = places_[j];
      e.given_s = g;
      e.closed_s = c->seconds[at(i, j)];
      for (int v = next[at(i, j)]; v != j; v = next[at(v, j)]) e.via.push_back(places_[v]);
      c->changed.push_back(std::move(e));
    }
  const Closure* out = c.get();
  closures_[memo] = std::move(c);
  return out;
}

const TableCostModel::Closure* TableCostModel::travel_closure(const PlatformModel& m,
                                                              ClosureCache& cc) const {
  if (cc.travel == nullptr) cc.travel = closure(travel_, kTravelTable, m);
  return cc.travel;
}

const TableCostModel::Closure* TableCostModel::loaded_closure(const PlatformModel& m,
                                                              ClosureCache& cc) const {
  if (cc.loaded == nullptr) cc.loaded = closure(loaded_, kLoadedTable, m);
  return cc.loaded;
}

std::optional<std::pair<std::int64_t, double>> TableCostModel::closed_travel(
    const PlatformModel& m, const std::string& from, int i, const std::string& to, int j,
    ClosureCache& cc) const {
  if (from == to) return std::pair<std::int64_t, double>{0, 0.0};
  if (i < 0 || j < 0) return std::nullopt;
  const Closure* c = travel_closure(m, cc);
  const std::size_t k = static_cast<std::size_t>(i) * c->n + j;
  if (c->ns[k] < 0) return std::nullopt;
  return std::pair<std::int64_t, double>{c->ns[k], c->seconds[k]};
}

std::optional<std::int64_t> TableCostModel::closed_loaded(const PlatformModel& m,
                                                          const std::string& from, int i,
                                                          const std::string& to, int j,
                                                          ClosureCache& cc) const {
  if (loaded_.empty()) return std::nullopt;
  if (from == to) return 0;
  if (i < 0 || j < 0) return std::nullopt;
  const Closure* c = loaded_closure(m, cc);
  if (c->key.empty()) return std::nullopt;  // no loaded table for this platform
  const std::int64_t v = c->ns[static_cast<std::size_t>(i) * c->n + j];
  if (v < 0) return std::nullopt;
  return v;
}

std::optional<std::int64_t> TableCostModel::travel_ns(const PlatformModel& m,
                                                      const std::string& from,
                                                      const std::string& to) const {
  ClosureCache cc;
  const auto t = closed_travel(m, from, place_index(from), to, place_index(to), cc);
  if (!t) return std::nullopt;
  return t->first;
}

std::optional<double> TableCostModel::travel_s(const PlatformModel& m, const std::string& from,
                                               const std::string& to) const {
  ClosureCache cc;
  const auto t = closed_travel(m, from, place_index(from), to, place_index(to), cc);
  if (!t) return std::nullopt;
  return t->second;
}

std::optional<std::int64_t> TableCostModel::loaded_travel_ns(const PlatformModel& m,
                                                             const std::string& from,
                                                             const std::string& to) const {
  ClosureCache cc;
  return closed_loaded(m, from, place_index(from), to, place_index(to), cc);
}

std::vector<TravelClosureEntry> TableCostModel::travel_closure(
    const std::vector<PlatformModel>& fleet) const {
  std::vector<TravelClosureEntry> out;
  std::vector<const Closure*> seen;
  for (const PlatformModel& m : fleet) {
    for (const Tables* t : {&travel_, &loaded_}) {
      if (t->empty()) continue;
      const Closure* c = closure(*t, t == &travel_ ? kTravelTable : kLoadedTable, m);
      if (std::find(seen.begin(), seen.end(), c) != seen.end()) continue;
      seen.push_back(c);
      out.insert(out.end(), c->changed.begin(), c->changed.end());
    }
  }
  return out;
}

std::optional<std::string> TableCostModel::unreachable_reason(const PlatformModel& model,
                                                              const PlatformState& from,
                                                              const std::string& place) const {
  if (!from.place) return "the table model needs the platform at a named place";
  if (*from.place == place) return std::nullopt;
  for (const std::string* p : {&*from.place, &place}) {
    if (place_index(*p) < 0) return "the travel table does not name '" + *p + "'";
  }
  if (travel_ns(model, *from.place, place)) return std::nullopt;
  return "no tabled travel from '" + *from.place + "' to '" + place + "' for " + model.name +
         " (table keys " + model.name + ", " + model.type +
         ", *), nor a route through the other tabled places";
}

std::optional<double> TableCostModel::duration_s(const PlatformModel& m,
                                                 const std::vector<std::string>& keys) const {
  for (const auto& key : keys) {
    for (const std::string& k : {m.name, m.type, std::string("*")}) {
      auto it = durations_.find(k);
      if (it == durations_.end()) continue;
      auto c = it->second.find(key);
      if (c != it->second.end()) return c->second;
    }
  }
  return std::nullopt;
}

TravelEstimate TableCostModel::travel(const PlatformModel& model, const PlatformState& from,
                                      const std::string& place) const {
  ClosureCache cc;
  return travel_at(model, from, place, place_index(place), cc);
}

TravelEstimate TableCostModel::travel_at(const PlatformModel& model, const PlatformState& from,
                                         const std::string& place, int place_i,
                                         ClosureCache& cc) const {
  TravelEstimate t;
  travel_into(model, from, place, place_i, cc, &t);
  return t;
}

void TableCostModel::travel_into(const PlatformModel& model, const PlatformState& from,
                                 const std::string& place, int place_i, ClosureCache& cc,
                                 TravelEstimate* out) const {
  TravelEstimate& t = *out;
  t.after = from;
  if (!from.place) {
    t.status = EstimateStatus::kBadState;
    return;
  }
  std::int64_t ns = 0;
  double s = 0.0;
  const bool moves = *from.place != place;
  if (moves) {
    const int i = place_index(*from.place, cc), j = place_i;
    const Closure* c = i >= 0 && j >= 0 ? travel_closure(model, cc) : nullptr;
    const std::size_t k = c ? static_cast<std::size_t>(i) * c->n + j : 0;
    if (c == nullptr || c->ns[k] < 0) {
      t.status = EstimateStatus::kUnknownPlace;
      return;
    }
    ns = c->ns[k];
    s = c->seconds[k];
    t.after.place = place;
  }
  t.duration_ns = ns;
  t.energy_j = s * model.power_hover_w;
  t.after.airborne = moves || from.airborne;
  t.after.energy_used_j += t.energy_j;
}

TravelEstimate TableCostModel::travel_to(const PlatformModel&, const PlatformState& from,
                                         const Vec3& position) const {
  TravelEstimate t;
  t.after = from;
  if (!(world::distance(from.position, position) < 1e-9)) t.status = EstimateStatus::kUnknownPlace;
  return t;
}

std::optional<Vec3> TableCostModel::place_position(const std::string&) const {
  return std::nullopt;
}

TravelEstimate TableCostModel::return_home(const PlatformModel& model,
                                           const PlatformState& from) const {
  if (!model.home_place) {
    TravelEstimate t;
    t.after = from;
    return t;
  }
  return travel(model, from, *model.home_place);
}

// What an estimate of one request by one platform needs besides the state: the capability
// check, the start and end places (fixed, or where the platform is) with their indices, and the
// tabled duration.
struct TableCostModel::Prepared {
  std::optional<std::string> missing;  // a capability the platform lacks
  bool known = false;                  // one of the modelled action types
  bool fly_to = false, scan = false, carries = false;
  bool start_here = false;    // starts where the platform is (start: "")
  bool end_at_start = false;  // ends where it starts (end: "")
  std::string start, end;
  int start_i = -1, end_i = -1;    // place indices of the fixed start and end (-1: none)
  std::vector<std::string> keys;   // the duration keys, most specific first
  std::optional<double> tabled_s;  // the tabled duration under them
  // fix_duration(): when the start and end are fixed, the duration does not depend on the
  // state; resolved once (duration_ns nullopt: none, kUnknownAction). Else per estimate.
  bool fixed = false;
  std::optional<std::int64_t> duration_ns;
  double duration_s = 0.0;
};

TableCostModel::Prepared TableCostModel::prepare(const PlatformModel& model,
                                                 const ActionRequest& req) const {
  Prepared p;
  // A node's own capabilities replace its type's defaults.
  p.missing = missing_capability(model, req);
  p.known = is_known_action(req.type);
  p.fly_to = req.type == action::kFlyTo;
  p.scan = req.type == action::kScanArea;
  p.carries = carries_load(req.type);
  // Start and end places of the action. Known types: fly-to starts here, scan-area covers its
  // area, the others go from `from` (or here) to `to`. Other types start at `from`, else their
  // area, else `to`, else here, and end at `to`, else their area, else where they started.
  if (p.fly_to) {
    p.start_here = true;
    p.end = req.to;
  } else if (p.scan) {
    p.start = p.end = req.area;
  } else if (p.known) {
    p.start = req.from;
    p.end = req.to;
  } else {
    p.start = !req.from.empty() ? req.from : !req.area.empty() ? req.area : req.to;
    p.end = !req.to.empty() ? req.to : req.area;
  }
  if (p.start.empty()) p.start_here = true;
  if (p.start_here) p.start.clear();
  if (p.end.empty() && !p.known) p.end_at_start = true;
  if (!p.start_here) p.start_i = place_index(p.start);
  if (!p.end_at_start) p.end_i = place_index(p.end);
  if (!req.from.empty() && !req.to.empty())
    p.keys.push_back(req.type + "@" + req.from + ">" + req.to);
  if (!req.area.empty()) p.keys.push_back(req.type + "@" + req.area);
  if (!req.to.empty()) p.keys.push_back(req.type + "@" + req.to);
  p.keys.push_back(req.type);
  p.tabled_s = duration_s(model, p.keys);
  return p;
}

void TableCostModel::fix_duration(const PlatformModel& model, Prepared& p, ClosureCache& cc) const {
  if (p.start_here || p.end_at_start || p.end.empty()) return;  // the state's place matters
  std::optional<double> d;
  p.duration_ns = duration(model, p, p.start, p.start_i, p.end, p.end_i, cc, &d);
  if (d) p.duration_s = *d;
  p.fixed = true;
}

std::optional<std::int64_t> TableCostModel::duration(const PlatformModel& model, const Prepared& p,
                                                     const std::string& start, int start_i,
                                                     const std::string& end, int end_i,
                                                     ClosureCache& cc,
                                                     std::optional<double>* seconds) const {
  std::optional<double>& d = *seconds;
  d = p.tabled_s;
  std::optional<std::int64_t> d_ns;
  if (d) d_ns = seconds_to_ns_ceil(*d);
  if (!d && p.known && !p.scan) {
    // A moving action without a tabled duration lasts its (loaded) closed travel.
    if (p.carries) {
      d_ns = closed_loaded(model, start, start_i, end, end_i, cc);
      if (d_ns) d = static_cast<double>(*d_ns) * 1e-9;
    }
    if (!d_ns) {
      if (const auto t = closed_travel(model, start, start_i, end, end_i, cc)) {
        d_ns = t->first;
        d = t->second;
      }
    }
  }
  return d_ns;
}

ActionEstimate TableCostModel::estimate(const PlatformModel& model, const PlatformState& before,
                                        const ActionRequest& req) const {
  ClosureCache cc;
  return estimate_prepared(model, before, req, prepare(model, req), cc);
}

ActionEstimate TableCostModel::estimate_prepared(const PlatformModel& model,
                                                 const PlatformState& before,
                                                 const ActionRequest& req, const Prepared& p,
                                                 ClosureCache& cc) const {
  // One object returned on every path (no copy or move of the answer); a refusal carries its
  // status and reason alone.
  ActionEstimate e;
  auto refuse = [&e](EstimateStatus s, std::string why) {
    e = ActionEstimate{};
    e.status = s;
    e.reason = std::move(why);
  };
  if (p.missing) {
    refuse(EstimateStatus::kIncapable,
           model.name + " lacks capability '" + *p.missing + "' for " + req.type);
    return e;
  }
  if (!before.place) {
    refuse(EstimateStatus::kBadState, "table model: platform not at a named place");
    return e;
  }
  const std::string& start = p.start_here ? *before.place : p.start;
  const std::string& end = p.end_at_start ? start : p.end;
  if (end.empty()) {
    refuse(EstimateStatus::kUnknownPlace, req.type + ": needs a destination");
    return e;
  }
  const int start_i = p.start_here ? place_index(start, cc) : p.start_i;
  const int end_i = p.end_at_start ? start_i : p.end_i;
  if (p.fly_to) {
    e.travel.after = before;
  } else {
    travel_into(model, before, start, start_i, cc, &e.travel);
    if (e.travel.status != EstimateStatus::kOk) {
      refuse(e.travel.status, req.type + ": no tabled travel (nor a route) from '" + *before.place +
                                  "' to '" + start + "'");
      return e;
    }
  }
  std::optional<double> d;
  std::optional<std::int64_t> d_ns;
  if (p.fixed) {
    d_ns = p.duration_ns;
    if (d_ns) d = p.duration_s;
  } else {
    d_ns = duration(model, p, start, start_i, end, end_i, cc, &d);
  }
  if (!d_ns) {
    std::string looked;
    for (const auto& k : p.keys) looked += (looked.empty() ? "" : ", ") + k;
    refuse(EstimateStatus::kUnknownAction,
           "no tabled duration of action type '" + req.type + "' for " + model.name +
               " (looked up " + looked + " under " + model.name + ", " + model.type + ", *" +
               (p.known && !p.scan ? "; no travel either" : "") + ")");
    return e;
  }
  e.start_place = start;
  e.end_place = end;
  e.duration_ns = *d_ns;
  e.energy_j = *d * model.power_hover_w;
  e.after = e.travel.after;
  e.after.place = end;
  e.after.airborne = true;
  e.after.box.reset();
  e.after.carrier.reset();
  e.after.energy_used_j = before.energy_used_j + e.travel.energy_j + e.energy_j;
  if (end_i >= 0) {  // the next estimate's state is most likely here
    cc.last_place = end;
    cc.last_place_i = end_i;
  }
  return e;
}

// for_platform's answer: each request prepared on first use, the closed matrices looked up once.
class TableCostModel::Costs final : public PlatformCosts {
 public:
  Costs(const TableCostModel& table, const PlatformModel& model,
        const std::vector<ActionRequest>& requests)
      : PlatformCosts(table, model, requests), table_(table), prepared_(requests.size()) {
    if (model.home_place) home_i_ = table.place_index(*model.home_place);
  }

  ActionEstimate estimate(const PlatformState& before, std::size_t request) override {
    TSTSIM_DEMAND(request < requests_.size());
    std::optional<Prepared>& p = prepared_[request];
    if (!p) {
      p = table_.prepare(model_, requests_[request]);
      table_.fix_duration(model_, *p, cc_);
    }
    return table_.estimate_prepared(model_, before, requests_[request], *p, cc_);
  }

  // estimate_prepared and travel_at read before.energy_used_j only to add the energy used.
  [[nodiscard]] bool energy_blind() const override { return true; }

  TravelEstimate return_home(const PlatformState& from) override {
    if (!model_.home_place) {
      TravelEstimate t;
      t.after = from;
      return t;
    }
    return table_.travel_at(model_, from, *model_.home_place, home_i_, cc_);
  }

 private:
  const TableCostModel& table_;
  std::vector<std::optional<Prepared>> prepared_;  // by request
  ClosureCache cc_;
  int home_i_ = -1;
};

std::unique_ptr<PlatformCosts> TableCostModel::for_platform(
    const PlatformModel& model, const std::vector<ActionRequest>& requests) const {
  return std::make_unique<Costs>(*this, model, requests);
}

}  // namespace tstsim::vehicles
