#pragma once
// Cost model from tables given in a scenario: travel times between named places and action
// durations per platform, reproduced exactly (for abstract benchmark instances).
//
// JSON (see docs/world.md):
//   {
//     "places": ["depot", "S1", ...],
//     "travel_s": {"*": [[0, 60, ...], ...], "P2": [[...]]},  // row = from, column = to
//     "symmetric": false,                                       // optional: mirror given cells
//     "durations_s": {"*": {"load-box": 60}, "P1": {"scan-area@A1": 300, "deliver-box": 90}}
//   }
// Keys of "travel_s"/"durations_s" are platform names, platform types, or "*" (any), looked up
// in that order (a null cell is "not given here": a less specific table may answer). A duration key
// is "TYPE@FROM>TO", "TYPE@PLACE" (PLACE = the request's area, else its `to`) or "TYPE", most
// specific first.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "vehicles/cost_model.h"

namespace tstsim::vehicles {

class TableCostModel final : public CostModel {
 public:
  /// Parse the JSON above; InputError with where = `where` + JSON pointer on bad input.
  [[nodiscard]] static TableCostModel parse(const nlohmann::json& j, const std::string& where);

  TableCostModel() = default;
  /// Set a travel time (s) for `platform` ("*", a name or a type).
  void set_travel(const std::string& platform, const std::string& from, const std::string& to,
                  double seconds);
  /// Set an action duration (s) under a key as described above.
  void set_duration(const std::string& platform, const std::string& key, double seconds);

  /// Travel time (s) from `from` to `to` for the model, if tabled (0 for from == to).
  [[nodiscard]] std::optional<double> travel_s(const PlatformModel& m, const std::string& from,
                                               const std::string& to) const;

  [[nodiscard]] TravelEstimate travel(const PlatformModel& model, const PlatformState& from,
                                      const std::string& place) const override;
  /// Positions are unknown to a table: kUnknownPlace unless `position` is exactly where the
  /// state already is.
  [[nodiscard]] TravelEstimate travel_to(const PlatformModel& model, const PlatformState& from,
                                         const Vec3& position) const override;
  /// Travel = table(state's place -> start place); duration = the tabled duration if any, else
  /// (moving actions) the tabled travel from start to end; state after at the end place.
  [[nodiscard]] ActionEstimate estimate(const PlatformModel& model, const PlatformState& before,
                                        const ActionRequest& req) const override;
  [[nodiscard]] std::optional<Vec3> place_position(const std::string& place) const override;
  [[nodiscard]] TravelEstimate return_home(const PlatformModel& model,
                                           const PlatformState& from) const override;

 private:
  [[nodiscard]] std::optional<double> duration_s(const PlatformModel& m,
                                                 const std::vector<std::string>& keys) const;
  // platform key -> (from, to) -> seconds
  std::map<std::string, std::map<std::pair<std::string, std::string>, double>, std::less<>> travel_;
  // platform key -> duration key -> seconds
  std::map<std::string, std::map<std::string, double, std::less<>>, std::less<>> durations_;
};

}  // namespace tstsim::vehicles
