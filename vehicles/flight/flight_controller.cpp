#include "vehicles/flight/flight_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace tstsim::vehicles {
namespace {

constexpr double kG = 9.81;

double wrap_pi(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

}  // namespace

double trapezoid_time_s(double distance_m, double v_mps, double a_mps2) {
  TSTSIM_DEMAND(v_mps > 0 && a_mps2 > 0);
  if (!(distance_m > 0)) return 0.0;
  if (distance_m >= v_mps * v_mps / a_mps2) return distance_m / v_mps + v_mps / a_mps2;
  return 2.0 * std::sqrt(distance_m / a_mps2);
}

bool is_valid(const SpeedProfile& p) noexcept {
  for (double v : {p.cruise_speed_mps, p.accel_mps2, p.climb_speed_mps, p.descent_speed_mps,
                   p.decel_mps2, p.corner_dv_mps}) {
    if (!std::isfinite(v) || !(v > 0)) return false;
  }
  return true;
}

double reference_time_s(const std::vector<Eigen::Vector3d>& waypoints,
                        const SpeedProfile& profile) {
  return ProfiledPath(waypoints, profile).duration_s();
}

// ---------------------------------------------------------------------------------------------
// ProfiledPath

ProfiledPath::ProfiledPath(std::vector<Eigen::Vector3d> waypoints, const SpeedProfile& p)
    : accel_(p.accel_mps2), decel_(p.decel_mps2) {
  TSTSIM_DEMAND(!waypoints.empty());
  TSTSIM_DEMAND(is_valid(p));
  for (const auto& w : waypoints) {
    TSTSIM_DEMAND(w.allFinite());
    if (points_.empty() || (w - points_.back()).norm() > 1e-9) points_.push_back(w);
  }
  const std::size_t n = points_.size();
  if (n < 2) return;

  // Segment geometry and speed caps (the cost model's per-segment law).
  seg_.resize(n - 1);
  double s0 = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Segment& g = seg_[i];
    const Eigen::Vector3d d = points_[i + 1] - points_[i];
    g.start = points_[i];
    g.length = d.norm();
    g.tangent = d / g.length;
    g.s0 = s0;
    s0 += g.length;
    const double h = d.head<2>().norm();
    const double vert = d.z() >= 0 ? d.z() / p.climb_speed_mps : -d.z() / p.descent_speed_mps;
    g.cap = g.length / std::max(h / p.cruise_speed_mps, vert);
  }
  length_m_ = s0;

  // Vertex speeds: rest at both ends; interior ones capped by both segments and the corner.
  std::vector<double> w(n, 0.0);
  for (std::size_t j = 1; j + 1 < n; ++j) {
    double cap = std::min(seg_[j - 1].cap, seg_[j].cap);
    const double c = std::clamp(seg_[j - 1].tangent.dot(seg_[j].tangent), -1.0, 1.0);
    const double half_sin = std::sqrt(std::max(0.0, 0.5 * (1.0 - c)));  // sin(theta / 2)
    if (half_sin > 1e-9) cap = std::min(cap, p.corner_dv_mps / (2.0 * half_sin));
    w[j] = cap;
  }
  for (std::size_t j = 0; j + 1 < n; ++j)
    w[j + 1] = std::min(w[j + 1], std::sqrt(w[j] * w[j] + 2 * accel_ * seg_[j].length));
  for (std::size_t j = n - 1; j-- > 0;)
    w[j] = std::min(w[j], std::sqrt(w[j + 1] * w[j + 1] + 2 * decel_ * seg_[j].length));

  // Per segment: accelerate from u0 to the peak, cruise, decelerate to u1.
  double t = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Segment& g = seg_[i];
    const double a = accel_, dcl = decel_;
    g.u0 = w[i];
    g.u1 = w[i + 1];
    const double reach =
        std::sqrt((2 * a * dcl * g.length + dcl * g.u0 * g.u0 + a * g.u1 * g.u1) / (a + dcl));
    g.peak = std::max({std::min(g.cap, reach), g.u0, g.u1});
    g.t_acc = (g.peak - g.u0) / a;
    g.t_dec = (g.peak - g.u1) / dcl;
    const double s_acc = (g.peak * g.peak - g.u0 * g.u0) / (2 * a);
    const double s_dec = (g.peak * g.peak - g.u1 * g.u1) / (2 * dcl);
    g.t_cruise = std::max(0.0, g.length - s_acc - s_dec) / g.peak;
    g.t0 = t;
    t += g.t_acc + g.t_cruise + g.t_dec;
  }
  duration_s_ = t;
}

ReferencePoint ProfiledPath::sample(double t) const {
  TSTSIM_DEMAND(!points_.empty());
  ReferencePoint r;
  if (seg_.empty() || t >= duration_s_) {
    r.position_m = points_.back();
    r.arc_length_m = length_m_;
    r.done = true;
    return r;
  }
  t = std::max(t, 0.0);
  auto it = std::upper_bound(seg_.begin(), seg_.end(), t,
                             [](double x, const Segment& g) { return x < g.t0; });
  const Segment& g = *std::prev(it);
  const double tau = t - g.t0;
  double s = 0, v = 0, acc = 0;
  const double s_acc = g.u0 * g.t_acc + 0.5 * accel_ * g.t_acc * g.t_acc;
  if (tau < g.t_acc) {
    s = g.u0 * tau + 0.5 * accel_ * tau * tau;
    v = g.u0 + accel_ * tau;
    acc = accel_;
  } else if (tau < g.t_acc + g.t_cruise) {
    s = s_acc + g.peak * (tau - g.t_acc);
    v = g.peak;
  } else {
    const double td = std::min(tau - g.t_acc - g.t_cruise, g.t_dec);
    s = s_acc + g.peak * g.t_cruise + g.peak * td - 0.5 * decel_ * td * td;
    v = g.peak - decel_ * td;
    acc = -decel_;
  }
  s = std::clamp(s, 0.0, g.length);
  r.position_m = g.start + g.tangent * s;
  r.velocity_mps = g.tangent * v;
  r.accel_mps2 = g.tangent * acc;
  r.arc_length_m = g.s0 + s;
  return r;
}

// ---------------------------------------------------------------------------------------------
// FlightController

FlightController::FlightController(ControllerParams params)
    : params_(params), tan_max_tilt_(std::tan(params.max_tilt_rad)) {
  path_ = ProfiledPath({Eigen::Vector3d::Zero()}, SpeedProfile{});
}

void FlightController::set_path(std::vector<Eigen::Vector3d> waypoints,
                                const SpeedProfile& profile) {
  path_ = ProfiledPath(std::move(waypoints), profile);
  ref_time_s_ = 0.0;
  ref_ = path_.sample(0.0);
}

void FlightController::hold(const Eigen::Vector3d& position_m, double yaw_rad) {
  path_ = ProfiledPath({position_m}, SpeedProfile{});
  ref_time_s_ = 0.0;
  ref_ = path_.sample(0.0);
  yaw_sp_ = yaw_rad;
}

double FlightController::progress() const noexcept {
  if (path_.length_m() <= 0) return 1.0;
  return std::clamp(ref_.arc_length_m / path_.length_m(), 0.0, 1.0);
}

Wrench FlightController::compute(const RigidBodyState& s, const MassProperties& m, double dt_s) {
  const ControllerParams& k = params_;
  ref_ = path_.sample(ref_time_s_);
  const Eigen::Matrix3d R = s.orientation.toRotationMatrix();

  const Eigen::Vector3d ep = ref_.position_m - s.position_m;
  tracking_error_m_ = ep.norm();
  // Reference governor: a vehicle far behind its reference slows the reference clock (and the
  // feed-forward with it) instead of being dragged into a divergence.
  const double rate = std::clamp(
      (k.governor_stop_m - tracking_error_m_) / (k.governor_stop_m - k.governor_start_m), 0.0, 1.0);
  ref_.velocity_mps *= rate;
  ref_.accel_mps2 *= rate * rate;
  ref_time_s_ += dt_s * rate;
  const Eigen::Vector3d ev = ref_.velocity_mps - s.velocity_mps;
  integral_ += ep * dt_s;
  if (integral_.norm() > k.integral_limit_m_s) integral_ *= k.integral_limit_m_s / integral_.norm();

  Eigen::Vector3d a =
      ref_.accel_mps2 + k.kp_per_s2 * ep + k.kd_per_s * ev + k.ki_per_s3 * integral_;
  // Drag the airframe will feel at the reference velocity (still air), compensated up front.
  a += (k.drag_ff_coeff_kg_per_m / m.mass_kg) * ref_.velocity_mps.norm() * ref_.velocity_mps;

  Eigen::Vector2d ah = a.head<2>();
  if (ah.norm() > k.max_horizontal_accel_mps2) ah *= k.max_horizontal_accel_mps2 / ah.norm();
  const double az = std::clamp(a.z(), -k.max_down_accel_mps2, k.max_up_accel_mps2);

  Eigen::Vector3d F(m.mass_kg * ah.x(), m.mass_kg * ah.y(), m.mass_kg * (az + kG));
  F.z() = std::max(F.z(), 0.2 * m.mass_kg * kG);
  const double fh_max = F.z() * tan_max_tilt_;
  const double fh = F.head<2>().norm();
  if (fh > fh_max) F.head<2>() *= fh_max / fh;
  const Eigen::Vector3d b3d = F.normalized();

  Wrench w;
  w.thrust_n = std::clamp(F.dot(R.col(2)), 0.0, m.max_thrust_n);

  // Yaw set-point: turn towards the horizontal direction of travel, rate-limited.
  const Eigen::Vector2d vh = ref_.velocity_mps.head<2>();
  if (heading_follows_path_ && vh.norm() > 0.5) {
    const double target = std::atan2(vh.y(), vh.x());
    const double err = wrap_pi(target - yaw_sp_);
    const double max_step = k.max_yaw_rate_radps * dt_s;
    yaw_sp_ = wrap_pi(yaw_sp_ + std::clamp(err, -max_step, max_step));
  }
  if (yaw_sp_ != trig_yaw_) {
    trig_yaw_ = yaw_sp_;
    cos_yaw_ = std::cos(yaw_sp_);
    sin_yaw_ = std::sin(yaw_sp_);
  }
  const Eigen::Vector3d b1c(cos_yaw_, sin_yaw_, 0.0);
  const Eigen::Vector3d b2d = b3d.cross(b1c).normalized();
  const Eigen::Vector3d b1d = b2d.cross(b3d);
  Eigen::Matrix3d Rd;
  Rd.col(0) = b1d;
  Rd.col(1) = b2d;
  Rd.col(2) = b3d;

  const Eigen::Matrix3d E = 0.5 * (Rd.transpose() * R - R.transpose() * Rd);
  const Eigen::Vector3d eR(E(2, 1), E(0, 2), E(1, 0));
  const Eigen::Vector3d& W = s.angular_velocity_body_radps;
  const Eigen::Matrix3d& J = m.inertia_body_kgm2;
  Eigen::Vector3d M = J * (-k.k_att_per_s2 * eR - k.k_rate_per_s * W) + W.cross(J * W);
  for (int i = 0; i < 3; ++i) M[i] = std::clamp(M[i], -m.max_torque_nm[i], m.max_torque_nm[i]);
  w.torque_body_nm = M;
  return w;
}

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

double tilt_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::acos(std::clamp(R(2, 2), -1.0, 1.0));
}

}  // namespace tstsim::vehicles
