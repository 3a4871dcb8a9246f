#pragma once
// What a platform is (PlatformModel: capabilities, speeds, limits; const after load) and where
// it is / what it carries (PlatformState), the inputs of every cost estimate.

#include <optional>
#include <set>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "world/geometry.h"

namespace tstsim::vehicles {

using world::Vec3;

/// Capability names used by the logistics domain.
namespace capability {
inline constexpr std::string_view kFly = "fly";
inline constexpr std::string_view kScan = "scan";
inline constexpr std::string_view kCarryBox = "carry-box";
inline constexpr std::string_view kFlyCarrier = "fly-carrier";
}  // namespace capability

/// Immutable description of one platform (an unmanned helicopter). SI units.
struct PlatformModel {
  std::string name;           ///< Platform id, e.g. "P1".
  std::string type = "rmax";  ///< Model type; platforms of one type share leg costs.
  std::string operator_name;  ///< Owner, e.g. "OP1".
  std::set<std::string, std::less<>> capabilities{"fly", "scan", "carry-box"};

  double mass_kg = 95.0;              ///< Empty mass (kg).
  double cruise_speed_mps = 10.0;     ///< Horizontal cruise speed, no load (m/s).
  double loaded_speed_mps = 8.0;      ///< Cruise speed carrying a box (m/s).
  double carrier_speed_mps = 5.0;     ///< Cruise speed flying the carrier (m/s).
  double climb_speed_mps = 3.0;       ///< Vertical speed up (m/s).
  double descent_speed_mps = 2.0;     ///< Vertical speed down (m/s).
  double max_accel_mps2 = 1.5;        ///< Horizontal acceleration limit (m/s^2).
  double max_decel_mps2 = 1.5;        ///< Horizontal deceleration limit (m/s^2).
  double takeoff_s = 20.0;            ///< From landed to hovering at take-off height (s).
  double landing_s = 30.0;            ///< From hovering low to landed (s).
  double hover_settle_s = 5.0;        ///< Settling at a hover point after a leg (s).
  double box_pickup_s = 30.0;         ///< Pick one box from the ground/carrier (s).
  double box_drop_s = 20.0;           ///< Put one box down (s).
  double carrier_attach_s = 60.0;     ///< Hook the carrier (s).
  double carrier_detach_s = 40.0;     ///< Release the carrier (s).
  double payload_capacity_kg = 31.0;  ///< Maximum payload (kg), RMAX-class.
  double box_mass_kg = 5.0;           ///< Mass of one relief box (kg).
  double carrier_mass_kg = 10.0;      ///< Mass of the (empty) carrier container (kg).
  double cruise_agl_m = 40.0;         ///< Transit height above the ground at the endpoints (m).
  double max_altitude_m = 1e9;        ///< Absolute altitude ceiling (m above datum).
  double clearance_m = 10.0;          ///< Minimum distance to terrain while flying (m).
  double power_hover_w = 12000.0;     ///< Power while flying, no load (W).
  double power_per_kg_w = 150.0;      ///< Extra power per kg of payload (W/kg).
  double energy_capacity_j = 12000.0 * 3600.0;  ///< Usable energy (J); ~1 h of flight.
  double sensor_footprint_m = 60.0;             ///< Swath width of the scanning sensor (m).
  double scan_speed_mps = 6.0;                  ///< Speed along scan lines (m/s).
  double scan_agl_m = 50.0;                     ///< Scanning height above ground (m).
  double turn_s = 8.0;  ///< Time for one 180-degree turn between scan lines (s).

  std::string start_place;                ///< Where it is at mission start (landed).
  std::optional<std::string> home_place;  ///< Must fly here after its last action, if set.

  [[nodiscard]] bool has(std::string_view cap) const { return capabilities.count(cap) != 0; }
};

/// A Yamaha RMAX-class helicopter (about 95 kg, cruise 10 m/s) with the given name.
[[nodiscard]] PlatformModel rmax_model(std::string name);

/// Parse from JSON; every field optional except "name" (defaults from rmax_model). Unknown keys
/// and bad values throw InputError with where = `where` + JSON pointer. Keys are the member
/// names without unit suffix changes, e.g. "cruise_speed_mps", "capabilities": [...],
/// "home_place", "start_place", "operator", "type".
[[nodiscard]] PlatformModel parse_platform_model(const nlohmann::json& j, const std::string& where);
[[nodiscard]] nlohmann::json to_json(const PlatformModel& m);

/// Where a platform is and what it carries, before/after an action.
struct PlatformState {
  Vec3 position;                       ///< Current position (m); on the ground when landed.
  std::optional<std::string> place;    ///< Name of the place it is at (hovering or landed), if any.
  bool airborne = false;               ///< False = landed.
  std::optional<std::string> box;      ///< Id of the box it carries, if any.
  std::optional<std::string> carrier;  ///< Id of the carrier it flies, if any.
  double energy_used_j = 0.0;          ///< Energy consumed so far (J).

  /// Payload mass (kg) under `m`.
  [[nodiscard]] double payload_kg(const PlatformModel& m) const {
    return (box ? m.box_mass_kg : 0.0) + (carrier ? m.carrier_mass_kg : 0.0);
  }
};

/// Whether two states are equal in every field but energy_used_j.
[[nodiscard]] inline bool same_but_energy(const PlatformState& a, const PlatformState& b) {
  return a.position == b.position && a.airborne == b.airborne && a.place == b.place &&
         a.box == b.box && a.carrier == b.carrier;
}

/// Landed at `place` located at `ground` (mission start).
[[nodiscard]] PlatformState landed_at(std::string place, Vec3 ground);

}  // namespace tstsim::vehicles
