#pragma once
// An RMAX-class unmanned helicopter as one ODE rigid body flown by a FlightController, plus the
// wind it flies in.
//
// Flight model: every step the controller's thrust (along body +z) and torque are applied with
// dBodyAddRelForce / dBodyAddRelTorque, and aerodynamic drag -c |v - w| (v - w) (w = wind) with
// dBodyAddForce; ODE integrates with dWorldStep. There is no collision geometry: the terrain is a
// ground-height callback and contact is detected by checking the skids and the rotor tips against
// it every step.
//
// Actions and their status: take-off, fly a path, land (and hover, which is what the helicopter
// does between actions). The current action's FlightStatus is kInProgress until it succeeds
// (arrived, landed) or fails. Failures (terrain contact, loss of control, NaN, divergence from
// the path, an injected crash) are statuses, never exceptions or aborts; a failed helicopter
// stops its rotor and falls (no thrust) until it reaches the ground, where it is frozen (its body
// disabled) so logs and renders show where it came down.
//
// Payloads (the carrier, a box on the hook) are rigidly merged into the body's mass with
// dMassAdd: their inertia about the combined centre of mass is exact (parallel-axis), but the
// combined centre of mass is kept at the airframe origin (ODE requires the centre of mass at the
// body origin), i.e. the small downward shift of the centre of mass is neglected. Thrust acts
// through the centre of mass, so this only affects the drawn position of the load.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vehicles/flight/flight_controller.h"
#include "vehicles/flight/physics_world.h"

namespace tstsim::vehicles {

/// Wind: a constant mean plus optional gusts (a first-order Gauss-Markov process per axis,
/// sampled every `sample_interval_s` and linearly interpolated) plus scheduled gust windows (for
/// injected faults). Uniform in space. Deterministic for a given seed or sampler.
struct WindParams {
  Eigen::Vector3d mean_mps = Eigen::Vector3d::Zero();
  double gust_sd_mps = 0.0;           ///< Stationary standard deviation of the gust, per axis.
  double gust_time_constant_s = 5.0;  ///< Correlation time of the gust process.
  double vertical_gust_scale = 0.3;   ///< Vertical gusts are this fraction of horizontal ones.
  double sample_interval_s = 0.1;
};

class WindField final {
 public:
  /// Gusts drawn from a standard-normal sampler, e.g.
  /// `[&rs] { return rs.normal(0.0, 1.0); }` with a des::RandomStream. The sampler must outlive
  /// the field. An empty sampler is allowed when gust_sd_mps is 0.
  WindField(WindParams params, std::function<double()> standard_normal);
  /// Gusts from a small built-in generator (SplitMix64 + Box-Muller) seeded with `seed`.
  WindField(WindParams params, std::uint64_t seed);

  /// Adds `extra_mps` to the wind during [t0_ns, t1_ns) (an injected gust fault).
  void add_gust(std::int64_t t0_ns, std::int64_t t1_ns, const Eigen::Vector3d& extra_mps);

  /// Wind velocity (m/s, world frame) at time `t_ns`. Calls must come in non-decreasing time
  /// order across all users (the gust process is generated lazily, once).
  [[nodiscard]] Eigen::Vector3d at(std::int64_t t_ns);

  [[nodiscard]] const WindParams& params() const noexcept { return params_; }

 private:
  struct Window {
    std::int64_t t0_ns, t1_ns;
    Eigen::Vector3d extra;
  };
  void init();
  double normal();
  Eigen::Vector3d draw_after(const Eigen::Vector3d& x);

  WindParams params_;
  std::function<double()> normal_;
  std::uint64_t state_ = 0;
  Eigen::Vector3d prev_ = Eigen::Vector3d::Zero(), next_ = Eigen::Vector3d::Zero();
  std::int64_t next_index_ = 1;  // `next_` is the sample at next_index_ * interval
  std::int64_t last_query_ns_ = 0;
  std::vector<Window> windows_;
};

/// Description of one helicopter (const after construction). SI units.
struct HelicopterParams {
  std::string name = "heli";
  /// Airframe (without payload) mass, inertia and actuator limits. RMAX-class defaults: 95 kg,
  /// estimated inertia diag(12, 30, 28) kg m^2, 1800 N peak thrust.
  MassProperties airframe;
  ControllerParams controller;
  double skid_height_m = 0.8;              ///< Body origin above the skid bottoms.
  double rotor_radius_m = 1.55;            ///< Main rotor radius (terrain check at the tips).
  double rotor_height_m = 0.6;             ///< Rotor plane above the body origin.
  double drag_coeff_kg_per_m = 0.6;        ///< Quadratic drag coefficient 0.5 rho Cd A (N/(m/s)^2).
  double loss_of_control_tilt_rad = 1.05;  ///< Tilt beyond this (about 60 deg) is a failure.
  double max_path_deviation_m = 30.0;      ///< Tracking error beyond this is a failure.
  double arrival_tolerance_m = 1.0;        ///< Arrived when this close to the goal ...
  double arrival_speed_mps = 0.5;          ///< ... and slower than this, with the reference done.
  double max_touchdown_speed_mps = 1.5;    ///< Faster vertical touchdown is terrain contact.
  double terrain_tolerance_m = 0.05;       ///< Slack of the terrain-contact test.
  /// The rotor tips are checked against the terrain only when the skids are closer than this to
  /// the ground below (a rise of this much within a rotor radius would be a wall).
  double tip_check_clearance_m = 10.0;
};

/// What the helicopter is doing.
enum class FlightMode { kLanded, kTakeoff, kHover, kFollowPath, kLanding, kFailed };

/// Status of the current action (take-off, path, landing) — or of the platform, once failed.
enum class FlightStatus {
  kIdle,              ///< No action given yet.
  kInProgress,        ///< The action is under way.
  kSucceeded,         ///< Arrived at the goal / at altitude / landed.
  kTerrainContact,    ///< Skids or rotor touched the ground outside a landing (or landed hard).
  kLossOfControl,     ///< Tilt beyond the limit.
  kNumericalFailure,  ///< NaN or infinity in the state.
  kPathDivergence,    ///< Tracking error beyond max_path_deviation_m.
  kCrashed,           ///< Crash injected by a fault.
};

/// True for the failure statuses (everything except idle, in progress and succeeded).
[[nodiscard]] bool is_failure(FlightStatus s) noexcept;
[[nodiscard]] const char* to_string(FlightStatus s) noexcept;
[[nodiscard]] const char* to_string(FlightMode m) noexcept;

/// Answer to a command. Rejected commands change nothing.
enum class CommandResult {
  kAccepted,
  kRejectedNotLanded,  ///< take-off while flying.
  kRejectedNotFlying,  ///< path / land / hover while landed.
  kRejectedFailed,     ///< the helicopter has failed.
  kRejectedBadInput,   ///< empty path, non-finite point, non-positive speed.
};
[[nodiscard]] const char* to_string(CommandResult r) noexcept;

/// One helicopter. Registers itself with the PhysicsWorld (which must outlive it); not copyable
/// or movable (the world holds its address).
class Helicopter final : public StepParticipant {
 public:
  /// A landed helicopter with its skids on the ground at horizontal position (x, y), heading
  /// `yaw_rad`. `ground` gives the terrain height; it is also used for the contact checks.
  Helicopter(PhysicsWorld& world, HelicopterParams params, GroundHeightFn ground,
             const Eigen::Vector2d& start_xy_m, double yaw_rad = 0.0);
  ~Helicopter() override;
  Helicopter(const Helicopter&) = delete;
  Helicopter& operator=(const Helicopter&) = delete;
  Helicopter(Helicopter&&) = delete;
  Helicopter& operator=(Helicopter&&) = delete;

  /// Flies in `wind` (not owned; null = still air).
  void set_wind(WindField* wind) noexcept { wind_ = wind; }

  // --- commands (take effect from the next step; the action's clock starts now) ---
  /// Vertical climb from the ground to `altitude_agl_m` above the terrain at the current (x, y),
  /// at profile.climb_speed_mps (accel_mps2 / decel_mps2). Succeeds at altitude, then hovers.
  CommandResult takeoff(double altitude_agl_m, const SpeedProfile& profile);
  /// Flies the polyline `waypoints` (world frame) with the speed law of `profile` (see
  /// flight_controller.h; the same as the cost model's path_time_s), starting
  /// from the current position: if the first waypoint is within 2 m of it, it is replaced by the
  /// current position, otherwise the current position is prepended. Succeeds on arrival at the
  /// last waypoint (reference done, within arrival tolerance, slow), then hovers there.
  CommandResult fly_path(std::vector<Eigen::Vector3d> waypoints, const SpeedProfile& profile);
  /// Holds the current position (stops a path). The status becomes kSucceeded at once.
  CommandResult hover();
  /// Vertical descent to the terrain at the current (x, y) at profile.descent_speed_mps. Succeeds
  /// on touchdown slower than max_touchdown_speed_mps; faster is kTerrainContact.
  CommandResult land(const SpeedProfile& profile);
  /// Fault injection: the helicopter fails now with kCrashed and falls to the ground.
  void inject_crash();
  /// Extra external force (world frame, N) and torque (body frame, N m) applied every step until
  /// changed (disturbance tests, faults).
  void set_disturbance(const Eigen::Vector3d& force_world_n, const Eigen::Vector3d& torque_body_nm);

  // --- payload (rigid merge) ---
  /// Rigidly attaches a payload identified by `key`: mass `mass_kg` centred at `offset_body_m`
  /// with inertia `inertia_kgm2` about its own centre. Re-attaching an existing key replaces it.
  void attach_payload(int key, double mass_kg, const Eigen::Vector3d& offset_body_m,
                      const Eigen::Matrix3d& inertia_kgm2);
  /// Removes payload `key`; returns false if it was not attached.
  bool detach_payload(int key);
  [[nodiscard]] bool has_payload(int key) const;
  /// Airframe plus payload mass (kg).
  [[nodiscard]] double total_mass_kg() const noexcept { return mass_.mass_kg; }

  // --- state, for the executor and logging ---
  [[nodiscard]] const std::string& name() const noexcept { return params_.name; }
  [[nodiscard]] FlightMode mode() const noexcept { return mode_; }
  [[nodiscard]] FlightStatus status() const noexcept { return status_; }
  /// True when the current action has succeeded.
  [[nodiscard]] bool arrived() const noexcept { return status_ == FlightStatus::kSucceeded; }
  [[nodiscard]] bool failed() const noexcept { return mode_ == FlightMode::kFailed; }
  /// Fraction of the current path's length the reference has covered, [0, 1].
  [[nodiscard]] double progress() const noexcept { return controller_.progress(); }
  /// Airframe position (m), velocity (m/s), orientation (body -> world), body rates (rad/s).
  [[nodiscard]] Eigen::Vector3d position() const { return body_.position(); }
  [[nodiscard]] Eigen::Vector3d velocity() const { return body_.linear_velocity(); }
  [[nodiscard]] Eigen::Quaterniond orientation() const { return body_.orientation(); }
  [[nodiscard]] Eigen::Vector3d angular_velocity_body() const;
  /// Height of the skids above the terrain below (m), as of the last step or command (cached:
  /// no terrain lookup).
  [[nodiscard]] double ground_clearance_m() const noexcept { return clearance_m_; }
  /// Distance to the reference point at the last step (m).
  [[nodiscard]] double tracking_error_m() const noexcept { return controller_.tracking_error_m(); }
  /// Wrench applied at the last step.
  [[nodiscard]] const Wrench& last_wrench() const noexcept { return wrench_; }
  /// World time (ns) the current action started, and when its status last changed.
  [[nodiscard]] std::int64_t action_start_ns() const noexcept { return action_start_ns_; }
  [[nodiscard]] std::int64_t status_time_ns() const noexcept { return status_time_ns_; }
  [[nodiscard]] const FlightController& controller() const noexcept { return controller_; }
  [[nodiscard]] const HelicopterParams& params() const noexcept { return params_; }
  [[nodiscard]] const Body& body() const noexcept { return body_; }
  [[nodiscard]] double ground_height(double x_m, double y_m) const { return ground_(x_m, y_m); }

  // StepParticipant
  void before_step(std::int64_t t_ns, double dt_s) override;
  bool after_step(std::int64_t t_ns, double dt_s) override;

 private:
  struct Payload {
    int key;
    double mass_kg;
    Eigen::Vector3d offset;
    Eigen::Matrix3d inertia;
  };
  void rebuild_mass();
  void start_action(FlightMode mode);
  /// Ends the current action; returns true (an event) if the status changed.
  bool finish(FlightStatus s, std::int64_t t_ns);
  void fail(FlightStatus s, std::int64_t t_ns);
  void settle_on_ground();
  [[nodiscard]] RigidBodyState airframe_state() const;

  PhysicsWorld& world_;
  HelicopterParams params_;
  GroundHeightFn ground_;
  Body body_;
  FlightController controller_;
  MassProperties mass_;
  std::vector<Payload> payloads_;
  WindField* wind_ = nullptr;
  Eigen::Vector3d disturbance_force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_torque_ = Eigen::Vector3d::Zero();
  FlightMode mode_ = FlightMode::kLanded;
  FlightStatus status_ = FlightStatus::kIdle;
  std::int64_t action_start_ns_ = 0;
  std::int64_t status_time_ns_ = 0;
  Wrench wrench_;
  Eigen::Vector3d last_good_position_ = Eigen::Vector3d::Zero();
  double clearance_m_ = 0.0;
  bool event_pending_ = false;       // a status change in before_step, reported by after_step
  bool falling_ = false;             // failed, rotor stopped, not yet on the ground
  double cos_loss_of_control_tilt_;  // cos(params_.loss_of_control_tilt_rad), checked every step
};

}  // namespace tstsim::vehicles
