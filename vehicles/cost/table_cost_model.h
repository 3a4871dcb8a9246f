#pragma once
// Cost model from tables given in a scenario: travel times between named places and action
// durations per platform (for abstract benchmark instances).
//
// JSON (see docs/world.md, "Table cost model"):
//   {
//     "places": ["depot", "S1", ...],
//     "travel_s": {"*": [[0, 60, ...], ...], "P2": [[...]]},  // row = from, column = to
//     "loaded_travel_s": {"*": [[...]]},                        // optional: carrying a load
//     "symmetric": false,                                       // optional: mirror given cells
//     "durations_s": {"*": {"load-box": 60}, "P1": {"scan-area@A1": 300, "inspect": 90}}
//   }
// Keys of the tables are platform names, platform types, or "*" (any), looked up in that order
// (a null cell is "not given here": a less specific table may answer). A duration key is
// "TYPE@FROM>TO", "TYPE@PLACE" (PLACE = the request's area, else its `to`) or "TYPE", most
// specific first; TYPE may be any action type name (a type the model does not know is priced
// by these durations alone).
//
// Travel is the metric closure of the given cells: the time between two places is the
// shortest route through the tabled places (Floyd-Warshall per platform key, computed once on
// first use), so it obeys the triangle inequality; a missing cell becomes a route when one
// exists. travel_closure() lists the entries the closure changed.
//
// for_platform() answers one platform's estimates by request index: the request's places,
// tabled duration and capability check are resolved once per (platform, request) and the
// platform's closed matrices once, and the duration of a request with a fixed start and end
// once, so an estimate looks up the state's place and reads the travel to the start (strings
// only at the edge; docs/world.md, "What for_platform remembers"). Both paths run the same code
// after the resolution (estimate_prepared), so they agree exactly, bit for bit;
// tests/vehicles/cost/table_platform_costs_test.cpp compares them.

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "vehicles/cost/cost_model.h"

namespace tstsim::vehicles {

class TableCostModel final : public CostModel {
 public:
  /// Parse the JSON above; InputError with where = `where` + JSON pointer on bad input.
  [[nodiscard]] static TableCostModel parse(const nlohmann::json& j, const std::string& where);

  TableCostModel();
  /// Copies the tables; the closure cache is rebuilt on first use.
  TableCostModel(const TableCostModel& other);
  TableCostModel& operator=(const TableCostModel& other);
  TableCostModel(TableCostModel&& other) noexcept;
  TableCostModel& operator=(TableCostModel&& other) noexcept;
  ~TableCostModel() override;

  /// Set a given travel time (s) for `platform` ("*", a name or a type).
  void set_travel(const std::string& platform, const std::string& from, const std::string& to,
                  double seconds);
  /// Set a given travel time (s) while carrying a load (the loaded part of load-box,
  /// deliver-box, unload-deliver and fly-carrier when they have no tabled duration).
  void set_loaded_travel(const std::string& platform, const std::string& from,
                         const std::string& to, double seconds);
  /// Set an action duration (s) under a key as described above.
  void set_duration(const std::string& platform, const std::string& key, double seconds);

  /// Closed travel time (ns) from `from` to `to` for the model: the shortest route through
  /// the tabled places; 0 for from == to; nullopt when no route exists.
  [[nodiscard]] std::optional<std::int64_t> travel_ns(const PlatformModel& m,
                                                      const std::string& from,
                                                      const std::string& to) const;
  /// Same in seconds (the sum of the given cells along the route).
  [[nodiscard]] std::optional<double> travel_s(const PlatformModel& m, const std::string& from,
                                               const std::string& to) const;
  /// Closed loaded travel (ns) over the loaded table alone; nullopt when the model has no
  /// loaded route between the places.
  [[nodiscard]] std::optional<std::int64_t> loaded_travel_ns(const PlatformModel& m,
                                                             const std::string& from,
                                                             const std::string& to) const;

  [[nodiscard]] TravelEstimate travel(const PlatformModel& model, const PlatformState& from,
                                      const std::string& place) const override;
  /// Positions are unknown to a table: kUnknownPlace unless `position` is exactly where the
  /// state already is.
  [[nodiscard]] TravelEstimate travel_to(const PlatformModel& model, const PlatformState& from,
                                         const Vec3& position) const override;
  /// Travel = closed travel (state's place -> start place); duration = the tabled duration if
  /// any, else (moving actions of a known type) the closed loaded travel from start to end for
  /// the four load-carrying types when a loaded table has a route, else the closed travel;
  /// state after at the end place. Unknown types need a tabled duration (else kUnknownAction).
  [[nodiscard]] ActionEstimate estimate(const PlatformModel& model, const PlatformState& before,
                                        const ActionRequest& req) const override;
  [[nodiscard]] std::optional<Vec3> place_position(const std::string& place) const override;
  /// True when `place` is one of the tabled places (the "places" list or a cell's name).
  [[nodiscard]] bool has_place(const std::string& place) const { return place_index(place) >= 0; }
  [[nodiscard]] TravelEstimate return_home(const PlatformModel& model,
                                           const PlatformState& from) const override;
  [[nodiscard]] std::vector<TravelClosureEntry> travel_closure(
      const std::vector<PlatformModel>& fleet) const override;
  [[nodiscard]] std::optional<std::string> unreachable_reason(
      const PlatformModel& model, const PlatformState& from,
      const std::string& place) const override;
  /// Estimates by request index with the strings resolved once (above); valid while this
  /// model is not changed (set_*) and outlives it.
  [[nodiscard]] std::unique_ptr<PlatformCosts> for_platform(
      const PlatformModel& model, const std::vector<ActionRequest>& requests) const override;

 private:
  // platform key -> (from, to) -> seconds
  using Cells = std::map<std::pair<std::string, std::string>, double>;
  using Tables = std::map<std::string, Cells, std::less<>>;
  struct Closure;   // one platform key chain's closed matrix
  struct Prepared;  // what an estimate of one request by one platform needs besides the state
  class Costs;      // for_platform's answer
  // The closed matrices of one platform, looked up on first use (nullptr: not yet), and the
  // last place whose index was looked up or known (an estimate's state is mostly where the
  // previous estimate ended: a short string compare instead of a hash lookup).
  struct ClosureCache {
    const Closure* travel = nullptr;
    const Closure* loaded = nullptr;
    std::string last_place;
    int last_place_i = -1;  // -1: none yet
  };

  [[nodiscard]] std::optional<double> duration_s(const PlatformModel& m,
                                                 const std::vector<std::string>& keys) const;
  [[nodiscard]] const Closure* closure(const Tables& tables, const std::string& table_name,
                                       const PlatformModel& m) const;
  [[nodiscard]] const Closure* travel_closure(const PlatformModel& m, ClosureCache& cc) const;
  [[nodiscard]] const Closure* loaded_closure(const PlatformModel& m, ClosureCache& cc) const;
  /// Closed travel (ns, and the seconds along the route) between places `from` (index i) and
  /// `to` (index j; -1: not tabled); 0 for from == to; nullopt when no route exists.
  [[nodiscard]] std::optional<std::pair<std::int64_t, double>> closed_travel(
      const PlatformModel& m, const std::string& from, int i, const std::string& to, int j,
      ClosureCache& cc) const;
  /// loaded_travel_ns with the places' indices given.
  [[nodiscard]] std::optional<std::int64_t> closed_loaded(const PlatformModel& m,
                                                          const std::string& from, int i,
                                                          const std::string& to, int j,
                                                          ClosureCache& cc) const;
  /// travel() with the place's index given (-1: not tabled).
  [[nodiscard]] TravelEstimate travel_at(const PlatformModel& model, const PlatformState& from,
                                         const std::string& place, int place_i,
                                         ClosureCache& cc) const;
  /// travel_at() into `*out` (default-constructed).
  void travel_into(const PlatformModel& model, const PlatformState& from, const std::string& place,
                   int place_i, ClosureCache& cc, TravelEstimate* out) const;
  [[nodiscard]] Prepared prepare(const PlatformModel& model, const ActionRequest& req) const;
  /// Resolve `p`'s duration once when it does not depend on the state (a fixed start and end):
  /// for_platform's estimates then skip duration() (Prepared::fixed).
  void fix_duration(const PlatformModel& model, Prepared& p, ClosureCache& cc) const;
  /// The duration (ns; nullopt: none) of prepared `p` from `start` to `end` (indices given),
  /// its seconds in `*seconds`: tabled, else the (loaded) closed travel of a moving action.
  [[nodiscard]] std::optional<std::int64_t> duration(const PlatformModel& model, const Prepared& p,
                                                     const std::string& start, int start_i,
                                                     const std::string& end, int end_i,
                                                     ClosureCache& cc,
                                                     std::optional<double>* seconds) const;
  /// estimate() once `req` is prepared for `model`.
  [[nodiscard]] ActionEstimate estimate_prepared(const PlatformModel& model,
                                                 const PlatformState& before,
                                                 const ActionRequest& req, const Prepared& p,
                                                 ClosureCache& cc) const;
  [[nodiscard]] int place_index(const std::string& name) const;
  /// place_index() through cc's last place.
  [[nodiscard]] int place_index(const std::string& name, ClosureCache& cc) const;
  void add_place(const std::string& name);
  void clear_closures();

  Tables travel_;
  Tables loaded_;
  // platform key -> duration key -> seconds
  std::map<std::string, std::map<std::string, double, std::less<>>, std::less<>> durations_;
  std::vector<std::string> places_;  // every place a cell names, "places" order first
  std::unordered_map<std::string, int> place_index_;

  // Closures by (table, key chain), built on first use; logically const (guarded).
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::unique_ptr<const Closure>> closures_;
};

}  // namespace tstsim::vehicles
