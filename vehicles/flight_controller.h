#pragma once
// Flight controller of a single-rotor helicopter modelled as one rigid body with a thrust along
// its body z axis and a body torque (no ODE in here: a pure function of state and reference, so
// it is testable on its own).
//
// Reference: a polyline path flown along its 3-D arc length with a trapezoidal speed law
// (accelerate at `accel_mps2` to `cruise_speed_mps`, cruise, decelerate to rest at the end), the
// same law the cost model assumes, so flown leg times match the predicted ones. See
// `trapezoid_time_s` for the formula.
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

/// The speed law of a flight (shared with the cost model). SI units.
struct SpeedProfile {
  double cruise_speed_mps = 10.0;  ///< Top speed along the path (m/s).
  double accel_mps2 = 2.0;         ///< Acceleration and deceleration along the path (m/s^2).
  double climb_speed_mps = 3.0;    ///< Vertical speed of take-off and landing (m/s).
};

/// Time (s) to cover `distance_m` from rest to rest with top speed `v_mps` and acceleration
/// `a_mps2`: if d >= v^2/a, t = d/v + v/a (accelerate, cruise, decelerate); otherwise the speed
/// peaks below v and t = 2 sqrt(d/a). Zero for d <= 0. Requires v > 0 and a > 0.
[[nodiscard]] double trapezoid_time_s(double distance_m, double v_mps, double a_mps2);

/// Time (s) of a leg as this controller flies it: the path of length `path_length_m` at
/// trapezoid(cruise_speed, accel), plus a separate vertical climb or descent of `climb_m`
/// (take-off / landing, either sign) at trapezoid(climb_speed, accel). Matches the cost model's
/// predicted_leg_time_s when both use this formula.
[[nodiscard]] double profile_leg_time_s(double path_length_m, double climb_m,
                                        const SpeedProfile& profile);

/// One sample of a reference trajectory (world frame, SI).
struct ReferencePoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  double arc_length_m = 0.0;  ///< Distance along the path so far.
  bool done = false;          ///< True once the time law has reached the end of the path.
};

/// A polyline flown along its arc length with the trapezoidal time law. A single waypoint (or
/// repeated identical ones) is a zero-length path: a hover reference at that point.
class TrapezoidPath final {
 public:
  TrapezoidPath() = default;
  /// `waypoints` must be non-empty and finite; v, a > 0 (checked with TSTSIM_DEMAND: the caller
  /// validates user input). Consecutive duplicate waypoints are dropped.
  TrapezoidPath(std::vector<Eigen::Vector3d> waypoints, double v_mps, double a_mps2);

  /// Reference at `t_s` seconds after the start (t < 0 is the start, t > duration the end).
  [[nodiscard]] ReferencePoint sample(double t_s) const;
  [[nodiscard]] double length_m() const noexcept { return length_m_; }
  [[nodiscard]] double duration_s() const noexcept { return duration_s_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& waypoints() const noexcept { return points_; }
  [[nodiscard]] const Eigen::Vector3d& goal() const { return points_.back(); }
  [[nodiscard]] bool empty() const noexcept { return points_.empty(); }

 private:
  /// Position and unit tangent at arc length s.
  void at_arc(double s_m, Eigen::Vector3d& p, Eigen::Vector3d& tangent) const;

  std::vector<Eigen::Vector3d> points_;
  std::vector<double> cum_m_;  // arc length at each waypoint
  double length_m_ = 0.0;
  double v_ = 1.0, a_ = 1.0;   // effective peak speed and acceleration
  double t_acc_ = 0.0;         // duration of the acceleration (and deceleration) phase
  double duration_s_ = 0.0;
};

/// Gains and limits of the controller. Defaults suit an RMAX-class helicopter (about 95 kg).
struct ControllerParams {
  double kp_per_s2 = 1.44;     ///< Position gain (1/s^2): omega_n = 1.2 rad/s.
  double kd_per_s = 2.4;       ///< Velocity gain (1/s): zeta = 1.
  double ki_per_s3 = 0.15;     ///< Integral gain on position error (1/s^3), rejects wind.
  double integral_limit_m_s = 20.0;  ///< Anti-windup bound of the integrated error (m s).
  double k_att_per_s2 = 64.0;  ///< Attitude gain (1/s^2, multiplied by inertia): omega_n 8 rad/s.
  double k_rate_per_s = 12.8;  ///< Angular-rate gain (1/s, multiplied by inertia).
  double max_tilt_rad = 0.44;  ///< Largest commanded tilt of the thrust axis (about 25 deg).
  double max_horizontal_accel_mps2 = 4.0;  ///< Bound on commanded horizontal acceleration.
  double max_up_accel_mps2 = 4.0;          ///< Bound on commanded upward acceleration.
  double max_down_accel_mps2 = 4.0;        ///< Bound on commanded downward acceleration.
  double max_yaw_rate_radps = 0.6;         ///< Rate at which the yaw set-point turns.
  double drag_ff_coeff_kg_per_m = 0.6;     ///< Expected quadratic drag (N per (m/s)^2).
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
  double thrust_n = 0.0;                                        ///< Along body +z.
  Eigen::Vector3d torque_body_nm = Eigen::Vector3d::Zero();     ///< In body axes.
};

/// Follows a TrapezoidPath (or holds a point) with the geometric controller described above.
/// Time is relative to the start of the current reference (set_path / hold resets it to 0).
class FlightController final {
 public:
  explicit FlightController(ControllerParams params = {});

  /// Starts following `waypoints` with the cruise speed and acceleration of `profile`; t = 0 is
  /// now. Requires a non-empty list of finite points.
  void set_path(std::vector<Eigen::Vector3d> waypoints, const SpeedProfile& profile);
  /// Same with an explicit top speed and acceleration (take-off and landing use climb speed).
  void set_path(std::vector<Eigen::Vector3d> waypoints, double v_mps, double a_mps2);
  /// Holds `position_m` (a zero-length path) with yaw set-point `yaw_rad`.
  void hold(const Eigen::Vector3d& position_m, double yaw_rad);
  /// Sets the yaw set-point directly (it still turns at most at max_yaw_rate_radps).
  void set_yaw(double yaw_rad) { yaw_sp_ = yaw_rad; }
  /// Clears the integrated position error (call when starting from the ground).
  void reset_integral() { integral_.setZero(); }
  /// When true the yaw set-point turns towards the direction of travel (default true).
  void set_heading_follows_path(bool on) { heading_follows_path_ = on; }

  /// One control step at `t_s` seconds after the reference started, `dt_s` after the previous
  /// call. Returns the wrench to apply during the coming step.
  [[nodiscard]] Wrench compute(const RigidBodyState& state, const MassProperties& mass,
                               double t_s, double dt_s);

  [[nodiscard]] const TrapezoidPath& path() const noexcept { return path_; }
  [[nodiscard]] const ControllerParams& params() const noexcept { return params_; }
  /// The reference sampled at the last compute() call.
  [[nodiscard]] const ReferencePoint& last_reference() const noexcept { return ref_; }
  /// Distance from the vehicle to the reference point at the last compute() call (m).
  [[nodiscard]] double tracking_error_m() const noexcept { return tracking_error_m_; }
  /// Fraction of the path's arc length the reference has covered, in [0, 1] (1 for a hold).
  [[nodiscard]] double progress() const noexcept;
  /// Current yaw set-point (rad).
  [[nodiscard]] double yaw_setpoint() const noexcept { return yaw_sp_; }

 private:
  ControllerParams params_;
  TrapezoidPath path_;
  ReferencePoint ref_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  double yaw_sp_ = 0.0;
  bool heading_follows_path_ = true;
  double tracking_error_m_ = 0.0;
};

/// Yaw (rad, about world z) of an orientation, for logging.
[[nodiscard]] double yaw_of(const Eigen::Quaterniond& q);
/// Tilt (rad) of the body z axis from world z.
[[nodiscard]] double tilt_of(const Eigen::Quaterniond& q);

}  // namespace tstsim::vehicles
