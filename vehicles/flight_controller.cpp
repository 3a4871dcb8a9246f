#include "vehicles/flight_controller.h"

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

double profile_leg_time_s(double path_length_m, double climb_m, const SpeedProfile& profile) {
  return trapezoid_time_s(path_length_m, profile.cruise_speed_mps, profile.accel_mps2) +
         trapezoid_time_s(std::abs(climb_m), profile.climb_speed_mps, profile.accel_mps2);
}

// ---------------------------------------------------------------------------------------------
// TrapezoidPath

TrapezoidPath::TrapezoidPath(std::vector<Eigen::Vector3d> waypoints, double v_mps, double a_mps2) {
  TSTSIM_DEMAND(!waypoints.empty());
  TSTSIM_DEMAND(v_mps > 0 && a_mps2 > 0);
  for (const auto& w : waypoints) {
    TSTSIM_DEMAND(w.allFinite());
    if (points_.empty() || (w - points_.back()).norm() > 1e-9) points_.push_back(w);
  }
  cum_m_.reserve(points_.size());
  cum_m_.push_back(0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    cum_m_.push_back(cum_m_.back() + (points_[i] - points_[i - 1]).norm());
  }
  length_m_ = cum_m_.back();
  a_ = a_mps2;
  if (length_m_ >= v_mps * v_mps / a_mps2) {
    v_ = v_mps;
  } else {
    v_ = std::sqrt(length_m_ * a_mps2);  // triangular profile: peak below cruise
  }
  t_acc_ = v_ / a_;
  duration_s_ = trapezoid_time_s(length_m_, v_mps, a_mps2);
}

void TrapezoidPath::at_arc(double s, Eigen::Vector3d& p, Eigen::Vector3d& tangent) const {
  if (points_.size() == 1) {
    p = points_.front();
    tangent.setZero();
    return;
  }
  s = std::clamp(s, 0.0, length_m_);
  // Segment i spans [cum_m_[i], cum_m_[i+1]].
  auto it = std::upper_bound(cum_m_.begin(), cum_m_.end(), s);
  std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - cum_m_.begin() - 1, 0));
  i = std::min(i, points_.size() - 2);
  const double seg = cum_m_[i + 1] - cum_m_[i];
  tangent = (points_[i + 1] - points_[i]) / seg;
  p = points_[i] + tangent * (s - cum_m_[i]);
}

ReferencePoint TrapezoidPath::sample(double t) const {
  ReferencePoint r;
  TSTSIM_DEMAND(!points_.empty());
  if (length_m_ <= 0 || t >= duration_s_) {
    r.position_m = points_.back();
    r.arc_length_m = length_m_;
    r.done = true;
    return r;
  }
  t = std::max(t, 0.0);
  double s = 0, sd = 0, sdd = 0;
  if (t < t_acc_) {
    s = 0.5 * a_ * t * t;
    sd = a_ * t;
    sdd = a_;
  } else if (t < duration_s_ - t_acc_) {
    s = 0.5 * a_ * t_acc_ * t_acc_ + v_ * (t - t_acc_);
    sd = v_;
  } else {
    const double rem = duration_s_ - t;
    s = length_m_ - 0.5 * a_ * rem * rem;
    sd = a_ * rem;
    sdd = -a_;
  }
  Eigen::Vector3d tangent;
  at_arc(s, r.position_m, tangent);
  r.velocity_mps = tangent * sd;
  r.accel_mps2 = tangent * sdd;
  r.arc_length_m = s;
  return r;
}

// ---------------------------------------------------------------------------------------------
// FlightController

FlightController::FlightController(ControllerParams params) : params_(params) {
  path_ = TrapezoidPath({Eigen::Vector3d::Zero()}, 1.0, 1.0);
}

void FlightController::set_path(std::vector<Eigen::Vector3d> waypoints,
                                const SpeedProfile& profile) {
  set_path(std::move(waypoints), profile.cruise_speed_mps, profile.accel_mps2);
}

void FlightController::set_path(std::vector<Eigen::Vector3d> waypoints, double v_mps,
                                double a_mps2) {
  path_ = TrapezoidPath(std::move(waypoints), v_mps, a_mps2);
  ref_ = path_.sample(0.0);
}

void FlightController::hold(const Eigen::Vector3d& position_m, double yaw_rad) {
  path_ = TrapezoidPath({position_m}, 1.0, 1.0);
  ref_ = path_.sample(0.0);
  yaw_sp_ = yaw_rad;
}

double FlightController::progress() const noexcept {
  if (path_.length_m() <= 0) return 1.0;
  return std::clamp(ref_.arc_length_m / path_.length_m(), 0.0, 1.0);
}

Wrench FlightController::compute(const RigidBodyState& s, const MassProperties& m, double t_s,
                                 double dt_s) {
  const ControllerParams& k = params_;
  ref_ = path_.sample(t_s);
  const Eigen::Matrix3d R = s.orientation.toRotationMatrix();

  const Eigen::Vector3d ep = ref_.position_m - s.position_m;
  const Eigen::Vector3d ev = ref_.velocity_mps - s.velocity_mps;
  tracking_error_m_ = ep.norm();
  integral_ += ep * dt_s;
  if (integral_.norm() > k.integral_limit_m_s) integral_ *= k.integral_limit_m_s / integral_.norm();

  Eigen::Vector3d a = ref_.accel_mps2 + k.kp_per_s2 * ep + k.kd_per_s * ev + k.ki_per_s3 * integral_;
  // Drag the airframe will feel at the reference velocity (still air), compensated up front.
  a += (k.drag_ff_coeff_kg_per_m / m.mass_kg) * ref_.velocity_mps.norm() * ref_.velocity_mps;

  Eigen::Vector2d ah = a.head<2>();
  if (ah.norm() > k.max_horizontal_accel_mps2) ah *= k.max_horizontal_accel_mps2 / ah.norm();
  const double az = std::clamp(a.z(), -k.max_down_accel_mps2, k.max_up_accel_mps2);

  Eigen::Vector3d F(m.mass_kg * ah.x(), m.mass_kg * ah.y(), m.mass_kg * (az + kG));
  F.z() = std::max(F.z(), 0.2 * m.mass_kg * kG);
  const double fh_max = F.z() * std::tan(k.max_tilt_rad);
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
  const Eigen::Vector3d b1c(std::cos(yaw_sp_), std::sin(yaw_sp_), 0.0);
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
