#pragma once
// Flight controller of a single-rotor helicopter modelled as one rigid body with a thrust along
// its body z axis and a body torque (no ODE in here: a pure function of state and reference, so
// it is testable on its own).
//
// Reference: a polyline path flown along its 3-D arc length with the speed law the cost model
// assumes (vehicles/cost/action_models.h, path_time_s): each segment at most at the speed that
// keeps its horizontal part at `cruise_speed_mps` and its vertical part at the climb or descent
// speed; accelerate at `accel_mps2`, decelerate at `decel_mps2`, from rest to rest; at a vertex
// where the path turns, the speed is also capped so the velocity vector jumps by at most
// `corner_dv_mps` (a 90-degree corner is taken at about 2.8 m/s by default). The result is the
// time-optimal profile under those caps (forward/backward pass), so flown leg times match the
// cost model's to within the corner slow-downs it does not count. If the vehicle falls behind
// the reference (tracking error above `governor_start_m`), the reference clock slows down, and
// it stops at `governor_stop_m`: a hard corner costs time instead of a divergence.
//
// Control law (geometric, Lee et al. 2010 style, with limits):
//   a_cmd = a_ref + Kp (p_ref - p) + Kd (v_ref - v) + Ki ∫(p_ref - p) + drag feed-forward,
//   horizontal |a_cmd| and the tilt of the thrust vector clamped (max_tilt_rad), vertical
//   acceleration clamped; thrust f = m (a_cmd + g e3) · (R e3), clamped to [0, max_thrust];
//   desired attitude from the thrust direction and a yaw that turns (rate-limited) towards the
//   direction of travel; torque M = J (-kR e_R - kW e_W) + W x J W, clamped per axis.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tstsim::vehicles {

/// The speed law of a flight (mirrors vehicles::FlightSpeeds of the cost model: fill it with
/// {horizontal_mps, accel_mps2, climb_mps, descent_mps, decel_mps2}). SI units.
struct SpeedProfile {
  double cruise_speed_mps = 10.0;  ///< Horizontal cruise speed (m/s).
  double accel_mps2 = 1.5;         ///< Acceleration along the path (m/s^2).
  double climb_speed_mps = 3.0;    ///< Vertical speed up (m/s); take-off uses it.
  double descent_speed_mps = 2.0;  ///< Vertical speed down (m/s); landing uses it.
  double decel_mps2 = 1.5;         ///< Deceleration along the path (m/s^2).
  double corner_dv_mps = 4.0;      ///< Largest velocity jump allowed at a path vertex (m/s).
};

/// True if every field is finite and positive.
[[nodiscard]] bool is_valid(const SpeedProfile& p) noexcept;

/// Time (s) to cover `distance_m` from rest to rest with top speed `v_mps` and acceleration and
/// deceleration `a_mps2`: if d >= v^2/a, t = d/v + v/a (accelerate, cruise, decelerate);
/// otherwise the speed peaks below v and t = 2 sqrt(d/a). Zero for d <= 0. Requires v, a > 0.
[[nodiscard]] double trapezoid_time_s(double distance_m, double v_mps, double a_mps2);

/// Duration (s) of the reference for flying `waypoints` with `profile` (ProfiledPath), i.e. the
/// flown time of a perfectly tracking vehicle.
[[nodiscard]] double reference_time_s(const std::vector<Eigen::Vector3d>& waypoints,
                                      const SpeedProfile& profile);

/// One sample of a reference trajectory (world frame, SI).
struct ReferencePoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  double arc_length_m = 0.0;  ///< Distance along the path so far.
  bool done = false;          ///< True once the time law has reached the end of the path.
};

/// A polyline flown along its arc length with the time-optimal speed law under the caps of a
/// SpeedProfile (see the top of this file). A single waypoint (or repeated identical ones) is a
/// zero-length path: a hover reference at that point.
class ProfiledPath final {
 public:
  ProfiledPath() = default;
  /// `waypoints` must be non-empty and finite and `profile` valid (TSTSIM_DEMAND: callers
  /// validate user input). Consecutive duplicate waypoints are dropped.
  ProfiledPath(std::vector<Eigen::Vector3d> waypoints, const SpeedProfile& profile);

  /// Reference at `t_s` seconds after the start (t < 0 is the start, t > duration the end).
  [[nodiscard]] ReferencePoint sample(double t_s) const;
  [[nodiscard]] double length_m() const noexcept { return length_m_; }
  [[nodiscard]] double duration_s() const noexcept { return duration_s_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& waypoints() const noexcept { return points_; }
  [[nodiscard]] const Eigen::Vector3d& goal() const { return points_.back(); }
  [[nodiscard]] bool empty() const noexcept { return points_.empty(); }
  /// Speed cap of segment i (between waypoints i and i+1) and the planned speed at vertex j.
  [[nodiscard]] double segment_cap_mps(std::size_t i) const { return seg_[i].cap; }
  [[nodiscard]] double vertex_speed_mps(std::size_t j) const {
    return j < seg_.size() ? seg_[j].u0 : 0.0;
  }

 private:
  struct Segment {
    Eigen::Vector3d start, tangent;
    double length = 0, cap = 0;       // m, m/s
    double u0 = 0, u1 = 0, peak = 0;  // speeds at start, end, and the cruise (peak) speed
    double t0 = 0;                    // start time of the segment
    double t_acc = 0, t_cruise = 0, t_dec = 0;
    double s0 = 0;  // arc length at the start
  };

  std::vector<Eigen::Vector3d> points_;
  std::vector<Segment> seg_;
  double accel_ = 1, decel_ = 1;
  double length_m_ = 0.0;
  double duration_s_ = 0.0;
};

/// Gains and limits of the controller. Defaults suit an RMAX-class helicopter (about 95 kg).
struct ControllerParams {
  double kp_per_s2 = 1.44;           ///< Position gain (1/s^2): omega_n = 1.2 rad/s.
  double kd_per_s = 2.4;             ///< Velocity gain (1/s): zeta = 1.
  double ki_per_s3 = 0.15;           ///< Integral gain on position error (1/s^3), rejects wind.
  double integral_limit_m_s = 20.0;  ///< Anti-windup bound of the integrated error (m s).
  double k_att_per_s2 = 64.0;  ///< Attitude gain (1/s^2, multiplied by inertia): omega_n 8 rad/s.
  double k_rate_per_s = 12.8;  ///< Angular-rate gain (1/s, multiplied by inertia).
  double max_tilt_rad = 0.44;  ///< Largest commanded tilt of the thrust axis (about 25 deg).
  double max_horizontal_accel_mps2 = 4.0;  ///< Bound on commanded horizontal acceleration.
  double max_up_accel_mps2 = 4.0;          ///< Bound on commanded upward acceleration.
  double max_down_accel_mps2 = 4.0;        ///< Bound on commanded downward acceleration.
  double max_yaw_rate_radps = 0.6;         ///< Rate at which the yaw set-point turns.
  double drag_ff_coeff_kg_per_m = 0.6;     ///< Expected quadratic drag (N per (m/s)^2).
  double governor_start_m = 5.0;  ///< Tracking error where the reference clock starts slowing.
  double governor_stop_m = 15.0;  ///< Tracking error where the reference clock stops.
};

/// State of the airframe as the controller sees it (world frame unless noted).
struct RigidBodyState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< Body -> world.
  Eigen::Vector3d angular_velocity_body_radps = Eigen::Vector3d::Zero();
};

/// Mass properties and actuator limits of the flying body (airframe plus attached payload).
struct MassProperties {
  double mass_kg = 95.0;
  Eigen::Matrix3d inertia_body_kgm2 = Eigen::Vector3d(12.0, 30.0, 28.0).asDiagonal();
  double max_thrust_n = 1800.0;
  Eigen::Vector3d max_torque_nm = Eigen::Vector3d(500.0, 500.0, 300.0);
};

/// The wrench the rotor applies this step.
struct Wrench {
  double thrust_n = 0.0;                                     ///< Along body +z.
  Eigen::Vector3d torque_body_nm = Eigen::Vector3d::Zero();  ///< In body axes.
};

/// Follows a ProfiledPath (or holds a point) with the geometric controller described above.
/// The reference has its own clock, started at 0 by set_path / hold and advanced by compute()
/// (at the governor's rate).
class FlightController final {
 public:
  explicit FlightController(ControllerParams params = {});

  /// Starts following `waypoints` with `profile`; the reference clock restarts at 0. Requires a
  /// non-empty list of finite points and a valid profile.
  void set_path(std::vector<Eigen::Vector3d> waypoints, const SpeedProfile& profile);
  /// Holds `position_m` (a zero-length path) with yaw set-point `yaw_rad`.
  void hold(const Eigen::Vector3d& position_m, double yaw_rad);
  /// Sets the yaw set-point directly (it still turns at most at max_yaw_rate_radps).
  void set_yaw(double yaw_rad) { yaw_sp_ = yaw_rad; }
  /// Clears the integrated position error (call when starting from the ground).
  void reset_integral() { integral_.setZero(); }
  /// When true the yaw set-point turns towards the direction of travel (default true).
  void set_heading_follows_path(bool on) { heading_follows_path_ = on; }

  /// One control step of length `dt_s`: samples the reference at its clock, computes the wrench
  /// to apply during the coming step, then advances the reference clock.
  [[nodiscard]] Wrench compute(const RigidBodyState& state, const MassProperties& mass,
                               double dt_s);

  [[nodiscard]] const ProfiledPath& path() const noexcept { return path_; }
  [[nodiscard]] const ControllerParams& params() const noexcept { return params_; }
  /// The reference sampled at the last compute() call.
  [[nodiscard]] const ReferencePoint& last_reference() const noexcept { return ref_; }
  /// Reference clock (s since set_path / hold); lags real time when the governor slowed it.
  [[nodiscard]] double reference_time_s() const noexcept { return ref_time_s_; }
  /// Distance from the vehicle to the reference point at the last compute() call (m).
  [[nodiscard]] double tracking_error_m() const noexcept { return tracking_error_m_; }
  /// Fraction of the path's arc length the reference has covered, in [0, 1] (1 for a hold).
  [[nodiscard]] double progress() const noexcept;
  /// Current yaw set-point (rad).
  [[nodiscard]] double yaw_setpoint() const noexcept { return yaw_sp_; }

 private:
  ControllerParams params_;
  double tan_max_tilt_;
  ProfiledPath path_;
  ReferencePoint ref_;
  double ref_time_s_ = 0.0;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  double yaw_sp_ = 0.0;
  // cos and sin of yaw_sp_ for the last set-point they were computed for (the set-point only
  // moves while turning: most steps reuse them).
  double trig_yaw_ = 0.0, cos_yaw_ = 1.0, sin_yaw_ = 0.0;
  bool heading_follows_path_ = true;
  double tracking_error_m_ = 0.0;
};

/// Yaw (rad, about world z) of an orientation, for logging.
[[nodiscard]] double yaw_of(const Eigen::Quaterniond& q);
/// Tilt (rad) of the body z axis from world z.
[[nodiscard]] double tilt_of(const Eigen::Quaterniond& q);

}  // namespace tstsim::vehicles
