#pragma once
// The cost model interface: how long an action takes a platform, what it uses, where it ends.
// Implementations: PlannedPathCostModel (terrain paths + speed profiles,
// vehicles/cost/planned_path_cost_model.h) and TableCostModel (tables given in a scenario,
// vehicles/cost/table_cost_model.h).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tst/action_types.h"
#include "vehicles/cost/platform_model.h"
#include "world/geometry.h"

namespace tstsim::vehicles {

/// Action type names of the logistics domain: the one table's (tst/action_types.h).
namespace action = tst::action;

/// The action's parameters (a node's task parameters). Which fields matter per type:
///  fly-to:         to (place) or to_position
///  scan-area:      area (place of kind area) or polygon
///  load-box:       from (depot, where the box is), to (carrier location), box, carrier
///  fly-carrier:    from (carrier location), to (destination), carrier
///  unload-deliver: from (carrier location), to (survivor), box, carrier
///  deliver-box:    from (depot), to (survivor), box
struct ActionRequest {
  std::string type;                      ///< One of action::k*, or any name a table model prices.
  std::string from;                      ///< Start place name (empty = where the platform is).
  std::string to;                        ///< End/destination place name.
  std::optional<Vec3> to_position;       ///< Destination when not a named place (fly-to).
  std::string area;                      ///< Scan area place name.
  world::Polygon polygon;                ///< Scan polygon when not a named area.
  std::string box;                       ///< Box id.
  std::string carrier;                   ///< Carrier id.
  int boxes_in_carrier = 0;              ///< Boxes inside the carrier (fly-carrier payload).
  std::optional<double> speed_mps;       ///< Requested speed (capped by the model).
  std::optional<double> altitude_agl_m;  ///< Requested height above ground.
  /// Capabilities the action needs (a node's own list); empty: the action type's defaults
  /// (required_capabilities in action_models.h).
  std::vector<std::string> capabilities;
};

enum class EstimateStatus {
  kOk,
  kIncapable,      ///< Lacks a capability the action needs.
  kUnknownPlace,   ///< A place name the model does not know.
  kNoPath,         ///< No collision-free flight path.
  kOverPayload,    ///< Payload over capacity.
  kBadState,       ///< State does not allow it (e.g. unload without a carrier at hand).
  kOutOfEnergy,    ///< Would exceed the energy capacity.
  kUnknownAction,  ///< Action type not modelled.
};

[[nodiscard]] const char* to_string(EstimateStatus s);

/// Travel from a state to a place/position (repositioning between actions).
struct TravelEstimate {
  EstimateStatus status = EstimateStatus::kOk;
  std::int64_t duration_ns = 0;  ///< Flight time (ns), incl. take-off if landed.
  double distance_m = 0.0;       ///< Path length flown (m).
  double energy_j = 0.0;         ///< Energy used (J).
  PlatformState after;           ///< Hovering at the destination.
};

/// Estimate of one action (the parameterized constraints of paper Fig. 3).
struct ActionEstimate {
  EstimateStatus status = EstimateStatus::kOk;
  std::string reason;            ///< Human-readable detail when status != kOk.
  TravelEstimate travel;         ///< Reaching the action's start place from `before`.
  std::int64_t duration_ns = 0;  ///< Minimum duration te - ts of the action itself (ns).
  std::optional<std::int64_t> max_duration_ns;  ///< Upper bound on te - ts, if any (ns).
  double energy_j = 0.0;    ///< Energy used by the action itself (J), travel excluded.
  std::string start_place;  ///< Where the action starts (may be empty: here).
  std::string end_place;    ///< Where it ends (may be empty: a position).
  PlatformState after;      ///< State at te.
  double distance_m = 0.0;  ///< Distance flown during the action (m).

  [[nodiscard]] bool ok() const { return status == EstimateStatus::kOk; }
};

/// One travel entry the metric closure changed: the direct (given) time between two places was
/// longer than a route through other places the model knows, or there was none.
struct TravelClosureEntry {
  std::string platform_key;       ///< Table: the most specific table key in force ("P2", a
                                  ///< type, "*"); physics: the platform type.
  std::string table;              ///< "travel_s", "loaded_travel_s" (table) or "legs" (physics).
  std::string from, to;           ///< Place names.
  std::optional<double> given_s;  ///< Tabled cell / direct planned leg (s); nullopt: none.
  double closed_s = 0.0;          ///< The shortest route's time (s).
  std::vector<std::string> via;   ///< Places the route passes, in order.
};

class CostModel;

/// The cost questions one platform asks over and over about a fixed list of action requests
/// (the allocator's timelines): estimate() and return_home() by request index, with what the
/// model can resolve ahead of the state (places, tabled durations, capabilities) resolved once.
/// The answers are the CostModel's own estimate() / return_home() for (model, state,
/// requests[r]), exactly. Made by CostModel::for_platform; keeps references to the cost model,
/// the platform model and the requests, which must outlive it unchanged. One user at a time
/// (it may cache what it resolved).
class PlatformCosts {
 public:
  /// The generic one: forwards every question to `cost`.
  PlatformCosts(const CostModel& cost, const PlatformModel& model,
                const std::vector<ActionRequest>& requests)
      : cost_(cost), model_(model), requests_(requests) {}
  virtual ~PlatformCosts() = default;
  PlatformCosts(const PlatformCosts&) = delete;
  PlatformCosts& operator=(const PlatformCosts&) = delete;

  /// cost.estimate(model, before, requests[request]).
  [[nodiscard]] virtual ActionEstimate estimate(const PlatformState& before, std::size_t request);
  /// cost.return_home(model, from).
  [[nodiscard]] virtual TravelEstimate return_home(const PlatformState& from);
  /// Whether estimate() and return_home() read a state's energy_used_j only to add to it: every
  /// other field of their answers (times, statuses, places, positions) is the same for two
  /// states that differ in energy alone (same_but_energy). A timeline's estimates after an
  /// insertion whose state matches the old one are then the old ones (the allocator's trials
  /// use it). False unless a model says so.
  [[nodiscard]] virtual bool energy_blind() const { return false; }

  [[nodiscard]] const PlatformModel& model() const { return model_; }
  [[nodiscard]] const std::vector<ActionRequest>& requests() const { return requests_; }

 protected:
  const CostModel& cost_;
  const PlatformModel& model_;
  const std::vector<ActionRequest>& requests_;
};

/// Answers cost questions for any platform; implementations are thread-safe for concurrent
/// const calls (caches are internally synchronized).
class CostModel {
 public:
  virtual ~CostModel() = default;
  /// Travel from `from` to the named place (hovering there on arrival).
  [[nodiscard]] virtual TravelEstimate travel(const PlatformModel& model, const PlatformState& from,
                                              const std::string& place) const = 0;
  /// Travel from `from` to a position (hovering there on arrival).
  [[nodiscard]] virtual TravelEstimate travel_to(const PlatformModel& model,
                                                 const PlatformState& from,
                                                 const Vec3& position) const = 0;
  /// Estimate the action `req` taken by `model` in state `before` (travel to its start
  /// included in `travel`, not in `duration_ns`).
  [[nodiscard]] virtual ActionEstimate estimate(const PlatformModel& model,
                                                const PlatformState& before,
                                                const ActionRequest& req) const = 0;
  /// Where the named place is, if the model knows it (table models may not know positions).
  [[nodiscard]] virtual std::optional<Vec3> place_position(const std::string& place) const = 0;
  /// After the last action: fly to the model's home place and land (zero, state unchanged,
  /// when the model has no home place).
  [[nodiscard]] virtual TravelEstimate return_home(const PlatformModel& model,
                                                   const PlatformState& from) const;
  /// The entries of the travel metric closure (docs/world.md) that differ from the given
  /// travel, for the platform keys `fleet` uses, each key once, in fleet order. Empty for a
  /// model without place-to-place travel.
  [[nodiscard]] virtual std::vector<TravelClosureEntry> travel_closure(
      const std::vector<PlatformModel>& fleet) const;
  /// Why `model` in state `from` cannot reach `place`, in words a user can act on, or nullopt
  /// when it can. The default reports the travel estimate's status.
  [[nodiscard]] virtual std::optional<std::string> unreachable_reason(
      const PlatformModel& model, const PlatformState& from, const std::string& place) const;
  /// The questions of platform `model` about `requests` by index (PlatformCosts). The default
  /// forwards to estimate() / return_home(); TableCostModel resolves places and durations once.
  [[nodiscard]] virtual std::unique_ptr<PlatformCosts> for_platform(
      const PlatformModel& model, const std::vector<ActionRequest>& requests) const;
};

/// Seconds -> ns, rounded up (a duration lower bound stays a lower bound).
[[nodiscard]] std::int64_t seconds_to_ns_ceil(double seconds);

}  // namespace tstsim::vehicles
