#include "vehicles/flight/helicopter.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace tstsim::vehicles {
namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

// Landing aims this far below the skids' touchdown height so the descent ends in contact.
constexpr double kLandingUndershootM = 0.05;

}  // namespace

// ---------------------------------------------------------------------------------------------
// WindField

WindField::WindField(WindParams params, std::function<double()> standard_normal)
    : params_(std::move(params)), normal_(std::move(standard_normal)) {
  TSTSIM_DEMAND(params_.gust_sd_mps == 0.0 || static_cast<bool>(normal_));
  init();
}

WindField::WindField(WindParams params, std::uint64_t seed)
    : params_(std::move(params)), state_(seed) {
  init();
}

void WindField::init() {
  TSTSIM_DEMAND(params_.sample_interval_s > 0 && params_.gust_time_constant_s > 0);
  TSTSIM_DEMAND(params_.gust_sd_mps >= 0 && params_.mean_mps.allFinite());
  if (params_.gust_sd_mps > 0) {
    const double sd = params_.gust_sd_mps;
    prev_ =
        Eigen::Vector3d(sd * normal(), sd * normal(), sd * params_.vertical_gust_scale * normal());
    next_ = draw_after(prev_);
  }
}

double WindField::normal() {
  if (normal_) return normal_();
  auto next_u64 = [this] {  // SplitMix64
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  // Box-Muller with 53-bit uniforms, u1 in (0, 1].
  const double u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Eigen::Vector3d WindField::draw_after(const Eigen::Vector3d& x) {
  // Exact discretisation of an Ornstein-Uhlenbeck process with stationary sd `gust_sd_mps`.
  const double phi = std::exp(-params_.sample_interval_s / params_.gust_time_constant_s);
  const double q = params_.gust_sd_mps * std::sqrt(1.0 - phi * phi);
  const double nx = normal(), ny = normal(), nz = normal();
  return Eigen::Vector3d(phi * x.x() + q * nx, phi * x.y() + q * ny,
                         phi * x.z() + q * params_.vertical_gust_scale * nz);
}

void WindField::add_gust(std::int64_t t0_ns, std::int64_t t1_ns, const Eigen::Vector3d& extra) {
  TSTSIM_DEMAND(t1_ns >= t0_ns && extra.allFinite());
  windows_.push_back({t0_ns, t1_ns, extra});
}

Eigen::Vector3d WindField::at(std::int64_t t_ns) {
  TSTSIM_DEMAND(t_ns >= last_query_ns_);
  last_query_ns_ = t_ns;
  Eigen::Vector3d w = params_.mean_mps;
  if (params_.gust_sd_mps > 0) {
    const auto interval_ns =
        static_cast<std::int64_t>(std::llround(params_.sample_interval_s * 1e9));
    while (t_ns >= next_index_ * interval_ns) {
      prev_ = next_;
      next_ = draw_after(prev_);
      ++next_index_;
    }
    const double frac = static_cast<double>(t_ns - (next_index_ - 1) * interval_ns) /
                        static_cast<double>(interval_ns);
    w += prev_ + frac * (next_ - prev_);
  }
  for (const Window& g : windows_) {
    if (t_ns >= g.t0_ns && t_ns < g.t1_ns) w += g.extra;
  }
  return w;
}

// ---------------------------------------------------------------------------------------------
// Names

bool is_failure(FlightStatus s) noexcept {
  return s != FlightStatus::kIdle && s != FlightStatus::kInProgress &&
         s != FlightStatus::kSucceeded;
}

const char* to_string(FlightStatus s) noexcept {
  switch (s) {
    case FlightStatus::kIdle:
      return "idle";
    case FlightStatus::kInProgress:
      return "in-progress";
    case FlightStatus::kSucceeded:
      return "succeeded";
    case FlightStatus::kTerrainContact:
      return "terrain-contact";
    case FlightStatus::kLossOfControl:
      return "loss-of-control";
    case FlightStatus::kNumericalFailure:
      return "numerical-failure";
    case FlightStatus::kPathDivergence:
      return "path-divergence";
    case FlightStatus::kCrashed:
      return "crashed";
  }
  return "?";
}

const char* to_string(FlightMode m) noexcept {
  switch (m) {
    case FlightMode::kLanded:
      return "landed";
    case FlightMode::kTakeoff:
      return "takeoff";
    case FlightMode::kHover:
      return "hover";
    case FlightMode::kFollowPath:
      return "follow-path";
    case FlightMode::kLanding:
      return "landing";
    case FlightMode::kFailed:
      return "failed";
  }
  return "?";
}

const char* to_string(CommandResult r) noexcept {
  switch (r) {
    case CommandResult::kAccepted:
      return "accepted";
    case CommandResult::kRejectedNotLanded:
      return "rejected: not landed";
    case CommandResult::kRejectedNotFlying:
      return "rejected: not flying";
    case CommandResult::kRejectedFailed:
      return "rejected: platform failed";
    case CommandResult::kRejectedBadInput:
      return "rejected: bad input";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Helicopter

Helicopter::Helicopter(PhysicsWorld& world, HelicopterParams params, GroundHeightFn ground,
                       const Eigen::Vector2d& start_xy, double yaw_rad)
    : world_(world),
      params_(std::move(params)),
      ground_(std::move(ground)),
      body_(world.create_body()),
      controller_(params_.controller),
      cos_loss_of_control_tilt_(std::cos(params_.loss_of_control_tilt_rad)) {
  TSTSIM_DEMAND(static_cast<bool>(ground_));
  TSTSIM_DEMAND(params_.airframe.mass_kg > 0);
  rebuild_mass();
  const Eigen::Vector3d p(start_xy.x(), start_xy.y(),
                          ground_(start_xy.x(), start_xy.y()) + params_.skid_height_m);
  body_.set_position(p);
  body_.set_orientation(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())));
  dBodyDisable(body_.id());
  last_good_position_ = p;
  controller_.hold(p, yaw_rad);
  world_.add_participant(this);
}

Helicopter::~Helicopter() { world_.remove_participant(this); }

void Helicopter::rebuild_mass() {
  const Eigen::Matrix3d& J = params_.airframe.inertia_body_kgm2;
  dMass m;
  dMassSetParameters(&m, params_.airframe.mass_kg, 0, 0, 0, J(0, 0), J(1, 1), J(2, 2), J(0, 1),
                     J(0, 2), J(1, 2));
  for (const Payload& pl : payloads_) {
    dMass pm;
    dMassSetParameters(&pm, pl.mass_kg, 0, 0, 0, pl.inertia(0, 0), pl.inertia(1, 1),
                       pl.inertia(2, 2), pl.inertia(0, 1), pl.inertia(0, 2), pl.inertia(1, 2));
    dMassTranslate(&pm, pl.offset.x(), pl.offset.y(), pl.offset.z());
    dMassAdd(&m, &pm);
  }
  // ODE wants the centre of mass at the body origin: keep the inertia about the combined centre
  // and neglect its small offset from the airframe origin (see the header).
  dMassTranslate(&m, -m.c[0], -m.c[1], -m.c[2]);
  dBodySetMass(body_.id(), &m);
  mass_ = params_.airframe;
  mass_.mass_kg = m.mass;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) mass_.inertia_body_kgm2(i, j) = m.I[i * 4 + j];
}

void Helicopter::attach_payload(int key, double mass_kg, const Eigen::Vector3d& offset,
                                const Eigen::Matrix3d& inertia) {
  TSTSIM_DEMAND(mass_kg > 0 && offset.allFinite() && inertia.allFinite());
  std::erase_if(payloads_, [key](const Payload& p) { return p.key == key; });
  payloads_.push_back({key, mass_kg, offset, inertia});
  rebuild_mass();
}

bool Helicopter::detach_payload(int key) {
  const auto n = std::erase_if(payloads_, [key](const Payload& p) { return p.key == key; });
  if (n == 0) return false;
  rebuild_mass();
  return true;
}

bool Helicopter::has_payload(int key) const {
  return std::any_of(payloads_.begin(), payloads_.end(),
                     [key](const Payload& p) { return p.key == key; });
}

void Helicopter::start_action(FlightMode mode) {
  mode_ = mode;
  status_ = FlightStatus::kInProgress;
  action_start_ns_ = world_.now_ns();
  status_time_ns_ = action_start_ns_;
}

CommandResult Helicopter::takeoff(double altitude_agl_m, const SpeedProfile& profile) {
  if (mode_ == FlightMode::kFailed) return CommandResult::kRejectedFailed;
  if (mode_ != FlightMode::kLanded) return CommandResult::kRejectedNotLanded;
  if (!std::isfinite(altitude_agl_m) || altitude_agl_m <= 0 || !is_valid(profile))
    return CommandResult::kRejectedBadInput;
  const Eigen::Vector3d p = position();
  const Eigen::Vector3d goal(p.x(), p.y(),
                             ground_(p.x(), p.y()) + params_.skid_height_m + altitude_agl_m);
  controller_.reset_integral();
  controller_.set_path({p, goal}, profile);
  dBodyEnable(body_.id());
  body_.set_linear_velocity(Eigen::Vector3d::Zero());
  body_.set_angular_velocity(Eigen::Vector3d::Zero());
  start_action(FlightMode::kTakeoff);
  return CommandResult::kAccepted;
}

CommandResult Helicopter::fly_path(std::vector<Eigen::Vector3d> waypoints,
                                   const SpeedProfile& profile) {
  if (mode_ == FlightMode::kFailed) return CommandResult::kRejectedFailed;
  if (mode_ == FlightMode::kLanded) return CommandResult::kRejectedNotFlying;
  if (waypoints.empty() || !is_valid(profile)) return CommandResult::kRejectedBadInput;
  for (const auto& w : waypoints)
    if (!w.allFinite()) return CommandResult::kRejectedBadInput;
  const Eigen::Vector3d p = position();
  if ((waypoints.front() - p).norm() < 2.0) {
    waypoints.front() = p;
  } else {
    waypoints.insert(waypoints.begin(), p);
  }
  controller_.set_path(std::move(waypoints), profile);
  start_action(FlightMode::kFollowPath);
  return CommandResult::kAccepted;
}

CommandResult Helicopter::hover() {
  if (mode_ == FlightMode::kFailed) return CommandResult::kRejectedFailed;
  if (mode_ == FlightMode::kLanded) return CommandResult::kRejectedNotFlying;
  controller_.hold(position(), controller_.yaw_setpoint());
  start_action(FlightMode::kHover);
  status_ = FlightStatus::kSucceeded;
  return CommandResult::kAccepted;
}

CommandResult Helicopter::land(const SpeedProfile& profile) {
  if (mode_ == FlightMode::kFailed) return CommandResult::kRejectedFailed;
  if (mode_ == FlightMode::kLanded) return CommandResult::kRejectedNotFlying;
  if (!is_valid(profile)) return CommandResult::kRejectedBadInput;
  const Eigen::Vector3d p = position();
  const Eigen::Vector3d goal(p.x(), p.y(),
                             ground_(p.x(), p.y()) + params_.skid_height_m - kLandingUndershootM);
  controller_.set_path({p, goal}, profile);
  start_action(FlightMode::kLanding);
  return CommandResult::kAccepted;
}

void Helicopter::inject_crash() {
  if (mode_ == FlightMode::kFailed) return;
  const bool airborne = mode_ != FlightMode::kLanded;
  fail(FlightStatus::kCrashed, world_.now_ns());
  if (!airborne) settle_on_ground();
}

void Helicopter::set_disturbance(const Eigen::Vector3d& force, const Eigen::Vector3d& torque) {
  TSTSIM_DEMAND(force.allFinite() && torque.allFinite());
  disturbance_force_ = force;
  disturbance_torque_ = torque;
}

bool Helicopter::finish(FlightStatus s, std::int64_t t_ns) {
  const bool changed = status_ != s;
  status_ = s;
  status_time_ns_ = t_ns;
  return changed;
}

void Helicopter::fail(FlightStatus s, std::int64_t t_ns) {
  mode_ = FlightMode::kFailed;
  status_ = s;
  status_time_ns_ = t_ns;
  wrench_ = Wrench{};
  falling_ = true;
}

void Helicopter::settle_on_ground() {
  Eigen::Vector3d p = position();
  p.z() = ground_(p.x(), p.y()) + params_.skid_height_m;
  body_.set_position(p);
  body_.set_linear_velocity(Eigen::Vector3d::Zero());
  body_.set_angular_velocity(Eigen::Vector3d::Zero());
  dBodyDisable(body_.id());
  falling_ = false;
  clearance_m_ = 0.0;
}

Eigen::Vector3d Helicopter::angular_velocity_body() const {
  return body_.rotation().transpose() * body_.angular_velocity();
}

RigidBodyState Helicopter::airframe_state() const {
  RigidBodyState s;
  s.position_m = body_.position();
  s.velocity_mps = body_.linear_velocity();
  s.orientation = body_.orientation();
  s.angular_velocity_body_radps = body_.rotation().transpose() * body_.angular_velocity();
  return s;
}

void Helicopter::before_step(std::int64_t t_ns, double dt_s) {
  if (mode_ == FlightMode::kLanded || (mode_ == FlightMode::kFailed && !falling_)) return;
  const dBodyID b = body_.id();
  const Eigen::Vector3d v = body_.linear_velocity();
  const Eigen::Vector3d wind = wind_ != nullptr ? wind_->at(t_ns) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d v_rel = v - wind;
  const Eigen::Vector3d drag = -params_.drag_coeff_kg_per_m * v_rel.norm() * v_rel;
  if (drag.allFinite()) dBodyAddForce(b, drag.x(), drag.y(), drag.z());
  dBodyAddForce(b, disturbance_force_.x(), disturbance_force_.y(), disturbance_force_.z());
  dBodyAddRelTorque(b, disturbance_torque_.x(), disturbance_torque_.y(), disturbance_torque_.z());
  if (falling_) return;  // rotor stopped

  const Wrench w = controller_.compute(airframe_state(), mass_, dt_s);
  if (!std::isfinite(w.thrust_n) || !w.torque_body_nm.allFinite()) {
    // Never hand a NaN to ODE (it aborts in _dNormalize4): freeze at the last good pose; the
    // status change is reported by after_step.
    fail(FlightStatus::kNumericalFailure, t_ns);
    body_.set_position(last_good_position_);
    settle_on_ground();
    event_pending_ = true;
    return;
  }
  wrench_ = w;
  dBodyAddRelForce(b, 0, 0, w.thrust_n);
  dBodyAddRelTorque(b, w.torque_body_nm.x(), w.torque_body_nm.y(), w.torque_body_nm.z());
}

bool Helicopter::after_step(std::int64_t t_ns, double /*dt_s*/) {
  if (mode_ == FlightMode::kLanded) return false;
  if (mode_ == FlightMode::kFailed && !falling_) {
    // A failure detected in before_step is reported once, at the end of its step.
    const bool event = event_pending_;
    event_pending_ = false;
    return event;
  }
  const Eigen::Vector3d p = body_.position();
  const Eigen::Vector3d v = body_.linear_velocity();
  const Eigen::Quaterniond q = body_.orientation();
  if (!finite(p) || !finite(v) || !finite(q) || !body_.angular_velocity().allFinite()) {
    const bool was_failed = mode_ == FlightMode::kFailed;
    if (!was_failed) fail(FlightStatus::kNumericalFailure, t_ns);
    body_.set_position(last_good_position_);
    body_.set_orientation(Eigen::Quaterniond::Identity());
    settle_on_ground();
    return !was_failed;
  }
  const double g = ground_(p.x(), p.y());
  const double skid_z = p.z() - params_.skid_height_m;
  clearance_m_ = skid_z - g;

  if (falling_) {
    if (skid_z <= g) settle_on_ground();
    return false;  // the failure itself was reported when it happened
  }
  last_good_position_ = p;

  // Tilt beyond the limit <=> the body z axis' world-z component below cos(limit).
  const double zz = 1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y());  // R(2,2) of a unit quaternion
  if (zz < cos_loss_of_control_tilt_) {
    fail(FlightStatus::kLossOfControl, t_ns);
    return true;
  }

  if (mode_ == FlightMode::kTakeoff || mode_ == FlightMode::kLanding) {
    if (skid_z < g) {
      if (mode_ == FlightMode::kLanding) {
        if (-v.z() > params_.max_touchdown_speed_mps) {
          fail(FlightStatus::kTerrainContact, t_ns);
          settle_on_ground();
          return true;
        }
        settle_on_ground();
        mode_ = FlightMode::kLanded;
        controller_.hold(position(), controller_.yaw_setpoint());
        return finish(FlightStatus::kSucceeded, t_ns);
      }
      // Take-off: the ground carries the helicopter until the rotor lifts it.
      body_.set_position(Eigen::Vector3d(p.x(), p.y(), g + params_.skid_height_m));
      clearance_m_ = 0.0;
      body_.set_linear_velocity(Eigen::Vector3d(v.x(), v.y(), std::max(v.z(), 0.0)));
    }
  } else {
    const double tol = params_.terrain_tolerance_m;
    bool contact = skid_z < g - tol;
    const bool check_tips = skid_z - g < params_.tip_check_clearance_m;
    const double tip_z = p.z() + params_.rotor_height_m;
    const double r = params_.rotor_radius_m;
    const double dx[4] = {r, -r, 0, 0};
    const double dy[4] = {0, 0, r, -r};
    for (int i = 0; i < 4 && check_tips && !contact; ++i)
      contact = tip_z < ground_(p.x() + dx[i], p.y() + dy[i]) - tol;
    if (contact) {
      fail(FlightStatus::kTerrainContact, t_ns);
      settle_on_ground();
      return true;
    }
  }

  if (controller_.tracking_error_m() > params_.max_path_deviation_m) {
    fail(FlightStatus::kPathDivergence, t_ns);
    return true;
  }

  if ((mode_ == FlightMode::kTakeoff || mode_ == FlightMode::kFollowPath) &&
      status_ == FlightStatus::kInProgress && controller_.last_reference().done) {
    const Eigen::Vector3d goal = controller_.path().goal();
    if ((p - goal).norm() < params_.arrival_tolerance_m && v.norm() < params_.arrival_speed_mps) {
      mode_ = FlightMode::kHover;
      controller_.hold(goal, controller_.yaw_setpoint());
      return finish(FlightStatus::kSucceeded, t_ns);
    }
  }
  return false;
}

}  // namespace tstsim::vehicles
