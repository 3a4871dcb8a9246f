// Tests of vehicles/flight_controller.h: the trapezoidal time law and the control law, without ODE.
#include "vehicles/flight_controller.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace tstsim::vehicles {
namespace {

using Eigen::Vector3d;

TEST(TrapezoidTimeTest, BothBranchesOfTheFormula) {
  // Long leg: 1000 m at 10 m/s, 2 m/s^2: 100 s cruise-equivalent + 5 s.
  EXPECT_DOUBLE_EQ(trapezoid_time_s(1000, 10, 2), 105.0);
  // Exactly v^2/a = 50 m: accelerate 5 s, decelerate 5 s.
  EXPECT_DOUBLE_EQ(trapezoid_time_s(50, 10, 2), 10.0);
  // Short leg (triangle): 8 m at a = 2: 2 * sqrt(4) = 4 s.
  EXPECT_DOUBLE_EQ(trapezoid_time_s(8, 10, 2), 4.0);
  EXPECT_DOUBLE_EQ(trapezoid_time_s(0, 10, 2), 0.0);
  EXPECT_DOUBLE_EQ(trapezoid_time_s(-3, 10, 2), 0.0);
  // Continuous at the branch point.
  EXPECT_NEAR(trapezoid_time_s(50 - 1e-9, 10, 2), 10.0, 1e-6);
}

TEST(TrapezoidTimeTest, LegTimeAddsAVerticalClimbAtClimbSpeed) {
  SpeedProfile p{10.0, 2.0, 3.0};
  EXPECT_DOUBLE_EQ(profile_leg_time_s(1000, 30, p), 105.0 + trapezoid_time_s(30, 3, 2));
  EXPECT_DOUBLE_EQ(profile_leg_time_s(1000, -30, p), profile_leg_time_s(1000, 30, p));
}

// Oracle: integrate the speed law numerically and compare with the closed-form samples.
TEST(TrapezoidPathTest, SamplesFollowTheTimeLawAlongThePolyline) {
  const std::vector<Vector3d> pts = {{0, 0, 10}, {100, 0, 10}, {100, 50, 30}, {100, 50, 30}};
  const TrapezoidPath path(pts, 8.0, 1.5);
  const double len = 100 + std::sqrt(50.0 * 50 + 20 * 20);
  EXPECT_NEAR(path.length_m(), len, 1e-9);
  EXPECT_EQ(path.waypoints().size(), 3u);  // the duplicate is dropped
  EXPECT_NEAR(path.duration_s(), trapezoid_time_s(len, 8.0, 1.5), 1e-12);

  double s_integrated = 0;
  const double dt = 1e-3;
  double max_speed = 0;
  for (double t = 0; t < path.duration_s(); t += dt) {
    const ReferencePoint r0 = path.sample(t);
    const ReferencePoint r1 = path.sample(t + dt);
    EXPECT_NEAR(r0.arc_length_m, s_integrated, 1e-3);
    s_integrated += 0.5 * (r0.velocity_mps.norm() + r1.velocity_mps.norm()) * dt;
    max_speed = std::max(max_speed, r0.velocity_mps.norm());
    EXPECT_LE(r0.accel_mps2.norm(), 1.5 + 1e-9);
  }
  EXPECT_NEAR(s_integrated, len, 0.05);
  EXPECT_NEAR(max_speed, 8.0, 1e-9);
  // Position at the corner and at the end.
  const ReferencePoint end = path.sample(path.duration_s() + 1);
  EXPECT_TRUE(end.done);
  EXPECT_EQ(end.position_m, pts.back());
  EXPECT_EQ(end.velocity_mps, Vector3d::Zero());
  const ReferencePoint start = path.sample(-1);
  EXPECT_EQ(start.position_m, pts.front());
  EXPECT_FALSE(start.done);
}

TEST(TrapezoidPathTest, ShortPathPeaksBelowCruise) {
  const TrapezoidPath path({{0, 0, 0}, {8, 0, 0}}, 10.0, 2.0);
  EXPECT_DOUBLE_EQ(path.duration_s(), 4.0);
  EXPECT_NEAR(path.sample(2.0).velocity_mps.x(), 4.0, 1e-12);  // peak sqrt(L a) = 4
  EXPECT_NEAR(path.sample(2.0).position_m.x(), 4.0, 1e-12);
}

TEST(TrapezoidPathTest, SinglePointIsAHover) {
  const TrapezoidPath path({{1, 2, 3}}, 10.0, 2.0);
  EXPECT_EQ(path.length_m(), 0.0);
  EXPECT_EQ(path.duration_s(), 0.0);
  EXPECT_TRUE(path.sample(0).done);
  EXPECT_EQ(path.sample(0).position_m, Vector3d(1, 2, 3));
}

TEST(FlightControllerTest, HoverAtTheReferenceNeedsWeightAndNoTorque) {
  FlightController c;
  c.hold(Vector3d(0, 0, 10), 0.0);
  RigidBodyState s;
  s.position_m = Vector3d(0, 0, 10);
  MassProperties m;
  const Wrench w = c.compute(s, m, 0.0, 0.002);
  EXPECT_NEAR(w.thrust_n, m.mass_kg * 9.81, 1e-9);
  EXPECT_NEAR(w.torque_body_nm.norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.progress(), 1.0);
}

TEST(FlightControllerTest, PositionErrorTiltsTowardsTheReference) {
  // Reference 5 m ahead in +x: the body must pitch its thrust towards +x, i.e. a positive
  // torque about body y (rotating body z towards +x).
  FlightController c;
  c.hold(Vector3d(5, 0, 10), 0.0);
  RigidBodyState s;
  s.position_m = Vector3d(0, 0, 10);
  const Wrench w = c.compute(s, MassProperties{}, 0.0, 0.002);
  EXPECT_GT(w.torque_body_nm.y(), 0.0);
  EXPECT_NEAR(w.torque_body_nm.x(), 0.0, 1e-9);
  // +y error: negative roll torque (rotating body z towards +y is negative about x).
  c.hold(Vector3d(0, 5, 10), 0.0);
  const Wrench w2 = c.compute(s, MassProperties{}, 0.0, 0.002);
  EXPECT_LT(w2.torque_body_nm.x(), 0.0);
  // Above the reference: less thrust than weight.
  c.hold(Vector3d(0, 0, 5), 0.0);
  EXPECT_LT(c.compute(s, MassProperties{}, 0.0, 0.002).thrust_n, 95.0 * 9.81);
}

TEST(FlightControllerTest, ThrustAndTorqueStayWithinLimits) {
  FlightController c;
  c.hold(Vector3d(1e4, -1e4, 1e4), 0.0);
  RigidBodyState s;
  s.angular_velocity_body_radps = Vector3d(3, -3, 2);
  MassProperties m;
  const Wrench w = c.compute(s, m, 0.0, 0.002);
  EXPECT_LE(w.thrust_n, m.max_thrust_n);
  EXPECT_GE(w.thrust_n, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(w.torque_body_nm[i]), m.max_torque_nm[i] + 1e-9);
}

// Oracle for the tilt limit: an idealised vehicle whose attitude equals the desired one. The
// thrust axis then equals the commanded force direction, whose tilt must respect max_tilt_rad.
TEST(FlightControllerTest, CommandedTiltIsLimited) {
  ControllerParams p;
  p.max_horizontal_accel_mps2 = 100.0;  // only the tilt clamp limits
  FlightController c(p);
  c.hold(Vector3d(500, 0, 0), 0.0);
  RigidBodyState s;
  MassProperties m;
  // Iterate the attitude to the commanded one with a pure pitch rotation and look at the
  // steady state: zero pitch torque happens where the tilt equals the clamp.
  double lo = 0, hi = std::numbers::pi / 2;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(mid, Vector3d::UnitY()));
    FlightController ci(p);
    ci.hold(Vector3d(500, 0, 0), 0.0);
    const Wrench w = ci.compute(s, m, 0.0, 0.002);
    (w.torque_body_nm.y() > 0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, p.max_tilt_rad, 1e-6);
}

TEST(FlightControllerTest, YawSetpointTurnsTowardsTravelAtLimitedRate) {
  FlightController c;
  c.set_path({Vector3d(0, 0, 10), Vector3d(0, 100, 10)}, SpeedProfile{10, 2, 3});
  RigidBodyState s;
  s.position_m = Vector3d(0, 0, 10);
  const double dt = 0.002;
  for (int i = 0; i < 500; ++i) {
    (void)c.compute(s, MassProperties{}, 1.0 + i * dt, dt);
  }
  // One second at 0.6 rad/s from 0 towards +pi/2.
  EXPECT_NEAR(c.yaw_setpoint(), 0.6, 1e-6);
  for (int i = 0; i < 2000; ++i) (void)c.compute(s, MassProperties{}, 2.0 + i * dt, dt);
  EXPECT_NEAR(c.yaw_setpoint(), std::numbers::pi / 2, 1e-6);
}

TEST(FlightControllerTest, AngleHelpers) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Vector3d::UnitY()));
  EXPECT_NEAR(yaw_of(q), 0.7, 1e-12);
  EXPECT_NEAR(tilt_of(q), 0.2, 1e-12);
}

}  // namespace
}  // namespace tstsim::vehicles
