#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "common/rotation.hpp"
#include "control/closed_loop.hpp"
#include "control/geometric_controller.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::control {
namespace {

using test::kNaN;
using test::kPi;

using test::ClosedLoop;
using test::ReferenceFunction;

VehicleState hoverAt(const Eigen::Vector3d& p_world, double yaw_rad) {
  VehicleState s;
  s.p_world = p_world;
  s.q_world_body = common::yawQuaternion(yaw_rad);
  return s;
}

FlatReference referenceAt(const Eigen::Vector3d& p_world) {
  FlatReference r;
  r.p_world = p_world;
  return r;
}

// Angle of the desired thrust axis from world z.
double tiltOf(const Eigen::Quaterniond& q_world_body) {
  return std::acos(std::clamp((q_world_body * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
}

// ---------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------

TEST(GeometricControllerOptions, DefaultsValidAndBadOnesNamed) {
  GeometricControllerOptions o;
  std::string error;
  EXPECT_TRUE(o.isValid(&error)) << error;
  // The defaults are the critically damped loop of the header: K_v² = 4 K_p.
  EXPECT_NEAR(o.velocity_gain_1_s.x() * o.velocity_gain_1_s.x(), 4.0 * o.position_gain_1_s2.x(), 1e-12);
  o.position_gain_1_s2.y() = -1.0;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("position_gain_1_s2"), std::string::npos);
  o = {};
  o.max_tilt_rad = 0.5 * kPi;  // b3 could reach the horizon, where y_c × b3 may vanish
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("max_tilt_rad"), std::string::npos);
  o = {};
  o.max_thrust_n = 14.0;  // below the 14.7 N weight: cannot hover
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("max_thrust_n"), std::string::npos);
  o = {};
  o.min_thrust_n = kNaN;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("min_thrust_n"), std::string::npos);
  o = {};
  o.rotor_drag_n_s_m.z() = kNaN;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("rotor_drag_n_s_m"), std::string::npos);
  EXPECT_FALSE(o.isValid(nullptr));
}

// ---------------------------------------------------------------------------------------
// Static behaviour: hover, limits, invalid input
// ---------------------------------------------------------------------------------------

TEST(GeometricController, HoverWithZeroErrorIsWeightLevelAndNoFeedforward) {
  const GeometricController controller;
  const GeometricControllerOptions& o = controller.options();
  const Eigen::Vector3d p(1.0, -2.0, 1.5);
  for (const double yaw : {0.0, 0.7, -2.0, kPi, -kPi + 1e-9}) {
    const ControlCommand c = controller.update(hoverAt(p, yaw), referenceAt(p), yaw, 0.0);
    EXPECT_TRUE(c.valid);
    EXPECT_FALSE(c.thrust_limited);
    EXPECT_FALSE(c.tilt_limited);
    // F = m g e_z exactly; its projection on a level body z is one product: ≤ 1 ulp of 14.7.
    EXPECT_NEAR(c.collective_thrust_n, o.mass_kg * o.gravity_m_s2, 1e-12);
    // R_d = R_z(ψ) built from sin, cos and a cross product: a few ε.
    EXPECT_LT(c.q_world_body_desired.angularDistance(common::yawQuaternion(yaw)), 1e-12) << yaw;
    EXPECT_LT(c.omega_body_feedforward.norm(), 1e-12);
  }
}

TEST(GeometricController, YawRateFeedforwardIsTheBodyRateAtHover) {
  const GeometricController controller;
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  const ControlCommand c = controller.update(hoverAt(p, 0.4), referenceAt(p), 0.4, 0.8);
  // Level: ψ̇ about world z is the body z rate, r = ψ̇ b1·x_c / b2·y_c = ψ̇ · 1/1.
  EXPECT_LT((c.omega_body_feedforward - Eigen::Vector3d(0.0, 0.0, 0.8)).norm(), 1e-12);
}

TEST(GeometricController, TiltLimitScalesTheHorizontalForceAndKeepsTheVertical) {
  const GeometricController controller;
  const GeometricControllerOptions& o = controller.options();
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  FlatReference reference = referenceAt(p);
  reference.a_world = Eigen::Vector3d(6.0, 8.0, 0.0);  // 10 m/s² wanted, 6.7 m/s² allowed
  reference.j_world = Eigen::Vector3d(1.0, -2.0, 0.5);
  const ControlCommand c = controller.update(hoverAt(p, 0.3), reference, 0.3, 0.0);
  EXPECT_TRUE(c.tilt_limited);
  EXPECT_FALSE(c.thrust_limited);
  // The angle comes out of atan of a ratio, normalisation and acos near 0.6: a few ε / sin.
  EXPECT_NEAR(tiltOf(c.q_world_body_desired), o.max_tilt_rad, 1e-12);
  // Direction kept: b3's horizontal part points along the demanded (6, 8).
  const Eigen::Vector3d b3 = c.q_world_body_desired * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(b3.x() * 8.0 - b3.y() * 6.0, 0.0, 1e-12);
  EXPECT_GT(b3.x(), 0.0);
  // Vertical kept: projected on the current (level) body z, the thrust is F_z = m g.
  EXPECT_NEAR(c.collective_thrust_n, o.mass_kg * o.gravity_m_s2, 1e-12);
  // The jerk no longer describes b3's motion: only the yaw part is fed forward.
  EXPECT_EQ(c.omega_body_feedforward.head<2>(), Eigen::Vector2d::Zero());
}

TEST(GeometricController, ThrustLimitsClampTheDemand) {
  const GeometricController controller;
  const GeometricControllerOptions& o = controller.options();
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  FlatReference reference = referenceAt(p);

  reference.a_world = Eigen::Vector3d(0.0, 0.0, 20.0);  // m (g + 20) = 44.7 N > 27 N
  ControlCommand c = controller.update(hoverAt(p, 0.0), reference, 0.0, 0.0);
  EXPECT_TRUE(c.thrust_limited);
  EXPECT_EQ(c.collective_thrust_n, o.max_thrust_n);

  reference.a_world = Eigen::Vector3d(0.0, 0.0, -9.0);  // m (g − 9) = 1.2 N < 3 N
  c = controller.update(hoverAt(p, 0.0), reference, 0.0, 0.0);
  EXPECT_TRUE(c.thrust_limited);
  EXPECT_EQ(c.collective_thrust_n, o.min_thrust_n);

  // F_z = 25 N leaves √(27² − 25²) = 10.2 N horizontally, less than the tilt's 17.1 N: the
  // total is cut to T_max with the vertical kept, and the tilt stays below θ_max.
  reference.a_world = Eigen::Vector3d(10.0, 0.0, 25.0 / o.mass_kg - o.gravity_m_s2);
  const VehicleState level = hoverAt(p, 0.0);
  c = controller.update(level, reference, 0.0, 0.0);
  EXPECT_TRUE(c.thrust_limited);
  EXPECT_FALSE(c.tilt_limited);
  EXPECT_NEAR(c.collective_thrust_n, 25.0, 1e-12);
  const double tilt = tiltOf(c.q_world_body_desired);
  EXPECT_NEAR(std::cos(tilt) * o.max_thrust_n, 25.0, 1e-11);
  EXPECT_LT(tilt, o.max_tilt_rad);
  // Already at that attitude, the projection is the whole |F| = T_max.
  VehicleState aligned = level;
  aligned.q_world_body = c.q_world_body_desired;
  EXPECT_NEAR(controller.update(aligned, reference, 0.0, 0.0).collective_thrust_n, o.max_thrust_n, 1e-11);

  // Upside down, F · (R e_z) < 0: the thrust stays at T_min, never negative.
  VehicleState inverted = level;
  inverted.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  c = controller.update(inverted, referenceAt(p), 0.0, 0.0);
  EXPECT_TRUE(c.thrust_limited);
  EXPECT_EQ(c.collective_thrust_n, o.min_thrust_n);
}

TEST(GeometricController, NonFiniteInputGivesTheSafeHover) {
  const GeometricController controller;
  const GeometricControllerOptions& o = controller.options();
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  std::vector<ControlCommand> commands;
  VehicleState state = hoverAt(p, 0.5);
  state.v_world.x() = kNaN;
  commands.push_back(controller.update(state, referenceAt(p), 0.5, 0.0));
  FlatReference reference = referenceAt(p);
  reference.j_world.z() = std::numeric_limits<double>::infinity();
  commands.push_back(controller.update(hoverAt(p, 0.5), reference, 0.5, 0.0));
  commands.push_back(controller.update(hoverAt(p, 0.5), referenceAt(p), kNaN, 0.0));
  commands.push_back(controller.update(hoverAt(p, 0.5), referenceAt(p), 0.5, kNaN));
  commands.push_back(controller.update(hoverAt(p, 0.5), referenceAt(Eigen::Vector3d(1e308, 0.0, 0.0)), 0.5, 0.0));
  for (const ControlCommand& c : commands) {
    EXPECT_FALSE(c.valid);
    EXPECT_EQ(c.collective_thrust_n, o.mass_kg * o.gravity_m_s2);
    EXPECT_LT(c.q_world_body_desired.angularDistance(common::yawQuaternion(0.5)), 1e-12);  // level, heading kept
    EXPECT_EQ(c.omega_body_feedforward, Eigen::Vector3d::Zero());
  }
  // With the attitude itself unknown, level at yaw 0.
  state = hoverAt(p, 0.5);
  state.q_world_body = Eigen::Quaterniond(kNaN, 0.0, 0.0, 0.0);
  const ControlCommand c = controller.update(state, referenceAt(p), 0.5, 0.0);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(c.q_world_body_desired.coeffs().allFinite());
  EXPECT_LT(c.q_world_body_desired.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
}

TEST(GeometricController, DragCompensationTiltsIntoTheWind) {
  GeometricControllerOptions o;
  o.rotor_drag_n_s_m = Eigen::Vector3d(0.35, 0.35, 0.15);
  const GeometricController controller(o);
  // Level, flying at 2 m/s along x with zero error: the drag 0.7 N is pushed against.
  VehicleState state = hoverAt(Eigen::Vector3d::Zero(), 0.0);
  state.v_world = Eigen::Vector3d(2.0, 0.0, 0.0);
  FlatReference reference = referenceAt(Eigen::Vector3d::Zero());
  reference.v_world = state.v_world;
  const ControlCommand c = controller.update(state, reference, 0.0, 0.0);
  const Eigen::Vector3d b3 = c.q_world_body_desired * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(b3.x() / b3.z(), 0.7 / (o.mass_kg * o.gravity_m_s2), 1e-12);
}

// ---------------------------------------------------------------------------------------
// Differential flatness: the feed-forward is the rate of the desired attitude
// ---------------------------------------------------------------------------------------

// A flat trajectory exercising every term: a 2 m circle at 1.5 rad/s (4.5 m/s² centripetal,
// 0.48 rad of tilt, inside the limits), a vertical oscillation, and a yaw that turns and swings.
FlatReference wobblyCircle(double t) {
  constexpr double radius = 2.0;
  constexpr double w = 1.5;
  const double c = std::cos(w * t);
  const double s = std::sin(w * t);
  FlatReference r;
  r.p_world = Eigen::Vector3d(radius * c, radius * s, 1.0 + 0.3 * std::sin(2.0 * t));
  r.v_world = Eigen::Vector3d(-radius * w * s, radius * w * c, 0.6 * std::cos(2.0 * t));
  r.a_world = Eigen::Vector3d(-radius * w * w * c, -radius * w * w * s, -1.2 * std::sin(2.0 * t));
  r.j_world = Eigen::Vector3d(radius * w * w * w * s, -radius * w * w * w * c, -2.4 * std::cos(2.0 * t));
  r.yaw_rad = 0.3 * t + 0.5 * std::sin(0.8 * t);
  r.yaw_rate_rad_s = 0.3 + 0.4 * std::cos(0.8 * t);
  return r;
}

ControlCommand commandOnReference(const GeometricController& controller, const FlatReference& r) {
  VehicleState state = hoverAt(r.p_world, 0.0);
  state.v_world = r.v_world;
  return controller.update(state, r, r.yaw_rad, r.yaw_rate_rad_s);
}

TEST(GeometricController, FeedforwardIsTheRateOfTheDesiredAttitude) {
  // With the drag term: the vehicle held level keeps R D Rᵀ constant, so Ḟ = m j + D a is exact.
  GeometricControllerOptions options;
  options.rotor_drag_n_s_m = sim::QuadrotorParameters{}.linear_drag_n_s_m;
  const GeometricController controller(options);
  // Central difference ω ≈ Log(R(t−h)ᵀ R(t+h))/(2h): truncation h²|ω''|/6 with |ω| ≲ 1.5
  // rad/s varying at ≲ 3 rad/s, so |ω''| ≲ 14 rad/s³ and h = 1e-4 gives ≤ 2.3e-8; rounding
  // ≈ ε/h = 2e-12. Tolerance 5e-8.
  const double h = 1e-4;
  double max_error = 0.0;
  double max_mellinger_error = 0.0;
  for (double t = 0.0; t < 8.0; t += 0.37) {
    const FlatReference r = wobblyCircle(t);
    const ControlCommand c = commandOnReference(controller, r);
    ASSERT_TRUE(c.valid);
    ASSERT_FALSE(c.tilt_limited || c.thrust_limited);
    const Eigen::Matrix3d R_before = commandOnReference(controller, wobblyCircle(t - h)).q_world_body_desired.toRotationMatrix();
    const Eigen::Matrix3d R_after = commandOnReference(controller, wobblyCircle(t + h)).q_world_body_desired.toRotationMatrix();
    const Eigen::Vector3d omega_numeric = common::logSO3(R_before.transpose() * R_after) / (2.0 * h);
    max_error = std::max(max_error, (c.omega_body_feedforward - omega_numeric).norm());
    // The desired heading is the commanded one.
    EXPECT_NEAR(common::angleDifference(common::yawOf(c.q_world_body_desired), r.yaw_rad), 0.0, 1e-12);
    // Mellinger and Kumar's r = ψ̇ e_z·b3, for comparison.
    const Eigen::Vector3d b3 = c.q_world_body_desired * Eigen::Vector3d::UnitZ();
    max_mellinger_error = std::max(max_mellinger_error, std::abs(r.yaw_rate_rad_s * b3.z() - omega_numeric.z()));
  }
  EXPECT_LT(max_error, 5e-8);
  // Leaving out the q b3·y_c term is not a rounding matter on a tilted trajectory.
  EXPECT_GT(max_mellinger_error, 1e-2);
  std::printf("feed-forward vs differentiated attitude: max error %.2e rad/s (Mellinger-Kumar r: %.2e)\n",
              max_error, max_mellinger_error);
}

// ---------------------------------------------------------------------------------------
// Closed loop with the simulator
// ---------------------------------------------------------------------------------------

// A horizontal circle of radius 1 m at 1 m/s around (0, 0, 1), the camera towards its centre.
FlatReference circle(double t) {
  constexpr double radius = 1.0;
  constexpr double w = 1.0;
  const double c = std::cos(w * t);
  const double s = std::sin(w * t);
  FlatReference r;
  r.p_world = Eigen::Vector3d(radius * c, radius * s, 1.0);
  r.v_world = radius * w * Eigen::Vector3d(-s, c, 0.0);
  r.a_world = -radius * w * w * Eigen::Vector3d(c, s, 0.0);
  r.j_world = radius * w * w * w * Eigen::Vector3d(s, -c, 0.0);
  r.yaw_rad = common::wrapAngle(w * t + kPi);
  r.yaw_rate_rad_s = w;
  return r;
}

struct TrackingErrors {
  double max_position_m = 0.0;
  double rms_position_m = 0.0;
  double max_yaw_rad = 0.0;
};

TrackingErrors trackCircle(const GeometricControllerOptions& options, double settle_s, double duration_s) {
  const sim::QuadrotorParameters parameters;
  ClosedLoop loop(sim::hoverState(parameters, circle(0.0).p_world, circle(0.0).yaw_rad), options);
  TrackingErrors errors;
  double sum_squares = 0.0;
  int samples = 0;
  while (loop.time_s() < duration_s) {
    loop.step(circle);
    EXPECT_TRUE(loop.lastCommand().valid);
    if (loop.time_s() < settle_s) continue;
    const FlatReference r = circle(loop.time_s());
    const double e = (loop.state().p_world - r.p_world).norm();
    errors.max_position_m = std::max(errors.max_position_m, e);
    errors.max_yaw_rad =
        std::max(errors.max_yaw_rad, std::abs(common::angleDifference(common::yawOf(loop.state().q_world_body), r.yaw_rad)));
    sum_squares += e * e;
    ++samples;
  }
  errors.rms_position_m = std::sqrt(sum_squares / samples);
  return errors;
}

TEST(GeometricControllerClosedLoop, TracksACircleFromHover) {
  // Starting at rest on a reference moving at 1 m/s, the critically damped error is
  // e(t) = v₀ t e^{−ω_n t}: 0.15 m at 0.4 s, below 1 mm after 4 s. Measure after 5 s, for two laps.
  const double settle_s = 5.0;
  const double duration_s = settle_s + 4.0 * kPi;
  const sim::QuadrotorParameters parameters;
  const GeometricControllerOptions defaults;
  // A disturbance Δa rotating with the circle (ω = 1 rad/s) leaves the steady error
  // |Δa| / |K_p − ω² + i K_v ω| = |Δa| / 7.25 s⁻².
  const double gain_at_circle = std::abs(std::complex<double>(defaults.position_gain_1_s2.x() - 1.0, defaults.velocity_gain_1_s.x()));

  // Drag compensated, all that is left is the 200 Hz hold: the command computed at t acts
  // over the period, (T + h)/2 = 3 ms late on average (T = 5 ms, h = 1 ms inner step), so
  // Δa ≈ |j| · 3 ms = 3e-3 m/s² and the error ≈ 0.4 mm. Bound 1 mm.
  GeometricControllerOptions compensated;
  compensated.rotor_drag_n_s_m = parameters.linear_drag_n_s_m;
  const TrackingErrors with_drag = trackCircle(compensated, settle_s, duration_s);
  EXPECT_LT(with_drag.max_position_m, 1e-3);
  // The yaw PD follows ψ̇_ref = 1 rad/s fed forward, but the held heading setpoint leads the
  // vehicle by r (T + h)/2 on average, on which the attitude loop's yaw P (K_att,z = 3) adds
  // K_att,z r (T + h)/2 to the rate; the PD balances it with e = K_att,z ψ̇ (T + h)/(2 K_p)
  // = 3.6 mrad. Bound 5 mrad.
  EXPECT_LT(with_drag.max_yaw_rad, 5e-3);

  // Uncompensated, the rotor drag D v / m = 0.233 m/s² is the disturbance: 3.22 cm. The hold's
  // 0.4 mm adds at most that.
  const TrackingErrors without_drag = trackCircle(defaults, settle_s, duration_s);
  const double drag_error_m = parameters.linear_drag_n_s_m.x() / parameters.mass_kg / gain_at_circle;
  EXPECT_NEAR(without_drag.rms_position_m, drag_error_m, 1e-3);
  EXPECT_NEAR(without_drag.max_position_m, drag_error_m, 1e-3);

  RecordProperty("circle_compensated_max_error_m", std::to_string(with_drag.max_position_m));
  RecordProperty("circle_uncompensated_rms_error_m", std::to_string(without_drag.rms_position_m));
  std::printf("circle 1 m at 1 m/s: drag compensated max %.2e m rms %.2e m, yaw max %.2e rad; "
              "uncompensated rms %.4f m (predicted %.4f m)\n",
              with_drag.max_position_m, with_drag.rms_position_m, with_drag.max_yaw_rad, without_drag.rms_position_m,
              drag_error_m);
}

// 2 % settling time of the ideal critically damped loop, 1 − (1 + ω_n t) e^{−ω_n t}.
double idealSettlingTime(double omega_n) {
  double t = 0.0;
  while ((1.0 + omega_n * t) * std::exp(-omega_n * t) > 0.02) t += 1e-4;
  return t;
}

TEST(GeometricControllerClosedLoop, OneMetreStepsConvergeWithoutOvershoot) {
  const sim::QuadrotorParameters parameters;
  const GeometricControllerOptions defaults;
  const Eigen::Vector3d start(0.0, 0.0, 1.0);
  for (const int axis : {0, 2}) {
    const Eigen::Vector3d goal = start + Eigen::Vector3d::Unit(axis);
    ClosedLoop loop(sim::hoverState(parameters, start, 0.0));
    const ReferenceFunction reference = test::hoverReference(goal, 0.0);
    double peak_m = 0.0;
    double settle_s = 0.0;
    double max_cross_axis_m = 0.0;
    while (loop.time_s() < 6.0) {
      loop.step(reference);
      EXPECT_FALSE(loop.lastCommand().tilt_limited || loop.lastCommand().thrust_limited);
      const Eigen::Vector3d offset = loop.state().p_world - start;
      peak_m = std::max(peak_m, offset(axis));
      if (std::abs(offset(axis) - 1.0) > 0.02) settle_s = loop.time_s();
      max_cross_axis_m = std::max(max_cross_axis_m, (offset - offset(axis) * Eigen::Vector3d::Unit(axis)).norm());
    }
    const double ideal_settle_s = idealSettlingTime(std::sqrt(defaults.position_gain_1_s2(axis)));
    const double overshoot_m = peak_m - 1.0;
    // ζ = 1 has no overshoot, and neither has the linear cascade with the attitude loop's
    // 15 rad/s, ζ 0.9 pole pair (or a 0.12 s first-order lag) in it; 5 mm (¼ of the 2 % band)
    // is for what the linearisation leaves out.
    EXPECT_LT(overshoot_m, 5e-3) << "xyz"[axis];
    // Ideal 2.33 s; that cascade settles in 2.46 s. 3 s bounds the nonlinear remainder.
    EXPECT_GE(settle_s, ideal_settle_s - 0.05) << "xyz"[axis];
    EXPECT_LT(settle_s, 3.0) << "xyz"[axis];
    // The ideal tail is 5e-6 m at 6 s; the attitude rate loop's integral unwinds more slowly.
    EXPECT_LT((loop.state().p_world - goal).norm(), 1e-3) << "xyz"[axis];
    // Lift from the projected thrust, (F·b3) b3_z, falls short of F_z by |F| sin θ sin(θ − θ_d)
    // while the tilt θ runs ahead of the desired θ_d, as it does when the horizontal demand
    // reverses at t ≈ 1/ω_n = 0.4 s: up to 0.7 m/s² for ≈ 0.15 s, a sink of ≈ 0.1 m/s that
    // costs ≈ 2 cm before the vertical loop catches it. A vertical step moves nothing else.
    EXPECT_LT(max_cross_axis_m, axis == 2 ? 1e-6 : 0.04) << "xyz"[axis];
    std::printf("1 m step along %c: overshoot %.1e m, 2%% settling %.3f s (ideal loop %.3f s), cross-axis %.4f m, "
                "error at 6 s %.1e m\n",
                "xyz"[axis], overshoot_m, settle_s, ideal_settle_s, max_cross_axis_m,
                (loop.state().p_world - goal).norm());
  }
}

}  // namespace
}  // namespace quadtrack::control
