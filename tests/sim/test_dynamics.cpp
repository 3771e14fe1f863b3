#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "common/angles.hpp"
#include "common/rotation.hpp"
#include "sim/attitude_controller.hpp"
#include "sim/collision.hpp"
#include "sim/excitation_trajectory.hpp"
#include "sim/quadrotor.hpp"
#include "sim/ugv.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::sim {
namespace {

using test::kEps;
using test::kPi;

// ---------------------------------------------------------------------------------------
// Quadrotor parameters and rigid-body dynamics
// ---------------------------------------------------------------------------------------

TEST(QuadrotorParameters, DefaultsAreValidAndHoverNearHalfThrust) {
  const QuadrotorParameters p;
  std::string error;
  EXPECT_TRUE(p.isValid(&error)) << error;
  const double max_thrust_n = 4.0 * p.thrust_coefficient * p.max_rotor_speed_rad_s * p.max_rotor_speed_rad_s;
  const double hover_fraction = p.mass_kg * p.gravity_m_s2 / max_thrust_n;
  EXPECT_GT(hover_fraction, 0.45);
  EXPECT_LT(hover_fraction, 0.55);
}

TEST(QuadrotorParameters, RejectsBadValuesNamingTheField) {
  std::string error;
  QuadrotorParameters p;
  p.mass_kg = -1.0;
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("mass_kg"), std::string::npos);
  p = {};
  p.inertia_diag_kg_m2 = Eigen::Vector3d(0.01, 0.01, 0.05);  // J_z > J_x + J_y: not a rigid body
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("inertia_diag_kg_m2"), std::string::npos);
  p = {};
  p.max_rotor_speed_rad_s = 500.0;  // 4 · 7.5e-6 · 500² = 7.5 N < 14.7 N of weight
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("max_rotor_speed_rad_s"), std::string::npos);
  p = {};
  p.motor_time_constant_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("motor_time_constant_s"), std::string::npos);
  EXPECT_FALSE(p.isValid(nullptr));
}

TEST(QuadrotorDynamics, AllocationMatchesTheRotorGeometry) {
  const QuadrotorParameters p;
  const Eigen::Matrix4d A = allocationMatrix(p);
  // Front-left rotor alone: lifts, rolls the left side up (+τx), lifts the nose (−τy: in
  // FLU a positive torque about y lowers the nose), and pushes its reaction torque +z.
  const double d = p.arm_length_m * std::sqrt(0.5);
  EXPECT_NEAR(A(0, 0), 1.0, kEps);
  EXPECT_NEAR(A(1, 0), d, kEps);
  EXPECT_NEAR(A(2, 0), -d, kEps);
  EXPECT_NEAR(A(3, 0), p.drag_torque_coefficient / p.thrust_coefficient, kEps);
  // Equal thrusts make no torque.
  const Eigen::Vector4d wrench = A * Eigen::Vector4d::Constant(2.0);
  EXPECT_NEAR(wrench(0), 8.0, 8.0 * kEps);
  EXPECT_LT(wrench.tail<3>().norm(), 10.0 * kEps);
}

TEST(QuadrotorDynamics, HoverIsAnEquilibrium) {
  const QuadrotorDynamics dynamics;
  const QuadrotorState hover = hoverState(dynamics.parameters(), Eigen::Vector3d(1.0, 2.0, 1.5), 0.8);
  const QuadrotorDerivatives d = dynamics.derivatives(hover, hover.rotor_speeds);
  // The weight is balanced up to the rounding of k_f·(√(mg/4k_f))² ≈ 3ε relative: ~1e-14 m/s².
  EXPECT_LT(d.a_world.norm(), 1e-13);
  EXPECT_LT(d.alpha_body.norm(), 1e-13);
  EXPECT_EQ(d.rotor_accelerations, Eigen::Vector4d::Zero());
  EXPECT_NEAR(d.specific_force_body.z(), dynamics.parameters().gravity_m_s2, 1e-13);
}

// A generic state: moving, tilted, rotating, rotors away from their commands.
QuadrotorState genericState(const QuadrotorParameters& p) {
  QuadrotorState s = hoverState(p, Eigen::Vector3d(0.5, -1.0, 1.2), 0.3);
  s.v_world = Eigen::Vector3d(0.8, -0.3, 0.2);
  s.q_world_body = common::expQuaternion(Eigen::Vector3d(0.2, -0.15, 0.3));
  s.omega_body = Eigen::Vector3d(0.7, -1.1, 0.4);
  s.rotor_speeds = Eigen::Vector4d(650.0, 720.0, 700.0, 760.0);
  return s;
}

TEST(QuadrotorDynamics, SpecificForceIsAccelerationMinusGravity) {
  const QuadrotorDynamics dynamics;
  const QuadrotorState s = genericState(dynamics.parameters());
  const QuadrotorDerivatives d = dynamics.derivatives(s, Eigen::Vector4d(800.0, 600.0, 700.0, 650.0));
  const Eigen::Vector3d g_world(0.0, 0.0, -dynamics.parameters().gravity_m_s2);
  // One rotation and a subtraction on values ≤ 10 m/s²: a few ε · 10.
  EXPECT_LT((s.q_world_body.conjugate() * (d.a_world - g_world) - d.specific_force_body).norm(), 1e-13);
  EXPECT_NEAR(d.thrust_n, dynamics.parameters().thrust_coefficient * s.rotor_speeds.squaredNorm(), 1e-12);
}

TEST(QuadrotorDynamics, DerivativesMatchTheIntegratedMotion) {
  const QuadrotorDynamics dynamics;
  const QuadrotorState s0 = genericState(dynamics.parameters());
  const Eigen::Vector4d commands(800.0, 600.0, 700.0, 650.0);
  // One-sided 3-point difference (−3x₀ + 4x₁ − x₂)/(2h): truncation h²/3·|x'''|. The rotors
  // start 50-150 rad/s from their commands: ω̇_r ≈ Δω/τ_m ≈ 6e3 rad/s², ω̈_r ≈ 2.4e5 rad/s³,
  // so each rotor's thrust has a second derivative 2k_f(ω̇_r² + ω_r ω̈_r) ≈ 3e3 N/s². Over m
  // that bounds v''' by ≈ 8e3 m/s⁴; through the arm (0.16 m) over J (0.029 kg m²) ω''' by
  // ≈ 7e4 rad/s⁴. With h = 5e-6: ≤ 6e-7; rounding 3ε·|x|/h ≈ 2e-10. Tolerance 1e-6.
  const double h = 5e-6;
  const QuadrotorState s1 = dynamics.step(s0, commands, h);
  const QuadrotorState s2 = dynamics.step(s0, commands, 2.0 * h);
  const QuadrotorDerivatives d = dynamics.derivatives(s0, commands);
  const Eigen::Vector3d a_numeric = (-3.0 * s0.v_world + 4.0 * s1.v_world - s2.v_world) / (2.0 * h);
  const Eigen::Vector3d alpha_numeric = (-3.0 * s0.omega_body + 4.0 * s1.omega_body - s2.omega_body) / (2.0 * h);
  EXPECT_LT((a_numeric - d.a_world).norm(), 1e-6);
  EXPECT_LT((alpha_numeric - d.alpha_body).norm(), 1e-6);
  EXPECT_NEAR(s1.q_world_body.norm(), 1.0, 4.0 * kEps);
}

TEST(QuadrotorDynamics, RotorLagIsFirstOrder) {
  const QuadrotorDynamics dynamics;
  const QuadrotorParameters& p = dynamics.parameters();
  QuadrotorState s = hoverState(p, Eigen::Vector3d::Zero(), 0.0);
  const double w0 = s.rotor_speeds(0);
  const Eigen::Vector4d commands(950.0, 950.0, 950.0, 950.0);
  for (int i = 0; i < 100; ++i) s = dynamics.step(s, commands, 1e-3);
  // RK4 on ẇ = (c − w)/τ multiplies the error by P(x) = Σ_{k≤4} (−x)^k/k! per step, x = h/τ
  // = 0.04, against e^{−x}: |P − e^{−x}| ≤ x⁵/120 = 8.5e-10, so after 100 steps the
  // relative error is ≤ 1e-7 of the 243 rad/s step: ≤ 3e-5 rad/s.
  const double expected = 950.0 + (w0 - 950.0) * std::exp(-0.1 / p.motor_time_constant_s);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.rotor_speeds(i), expected, 3e-5);
}

TEST(QuadrotorDynamics, ConstantYawTorqueSpinsUpLinearly) {
  const QuadrotorDynamics dynamics;
  const QuadrotorParameters& p = dynamics.parameters();
  // Rotors 0, 2 at a and 1, 3 at b with 2k_f(a² + b²) = mg: the weight is carried, roll and
  // pitch torques cancel, the yaw torque 2k_m(a² − b²) is constant.
  const double a = 720.0;
  const double b = std::sqrt(p.mass_kg * p.gravity_m_s2 / (2.0 * p.thrust_coefficient) - a * a);
  QuadrotorState s = hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  s.rotor_speeds = Eigen::Vector4d(a, b, a, b);
  const double alpha_z = 2.0 * p.drag_torque_coefficient * (a * a - b * b) / p.inertia_diag_kg_m2.z();
  const double t = 1.5;
  for (int i = 0; i < 1500; ++i) s = dynamics.step(s, s.rotor_speeds, 1e-3);
  // ω_z is linear in t, which RK4 integrates exactly; the quaternion of the yaw ½αt² has
  // derivatives ~(αt)^k ≤ 3^k, so RK4's global error is ≈ t·h⁴·3⁵/2880 ≈ 1e-13.
  EXPECT_NEAR(s.omega_body.z(), alpha_z * t, 1e-12);
  EXPECT_NEAR(common::angleDifference(common::yawOf(s.q_world_body), 0.5 * alpha_z * t * t), 0.0, 1e-10);
  EXPECT_LT(s.omega_body.head<2>().norm(), 1e-12);
  // Body z stays vertical, so the vehicle hovers in place.
  EXPECT_LT((s.p_world - Eigen::Vector3d(0.0, 0.0, 1.0)).norm(), 1e-10);
}

TEST(QuadrotorDynamics, TorqueFreeRotationConservesMomentumAndEnergy) {
  const QuadrotorDynamics dynamics;
  const QuadrotorParameters& p = dynamics.parameters();
  QuadrotorState s = hoverState(p, Eigen::Vector3d::Zero(), 0.0);
  s.omega_body = Eigen::Vector3d(1.0, 0.5, 2.0);  // equal rotor speeds: no torque
  const Eigen::Vector3d& J = p.inertia_diag_kg_m2;
  auto momentum_world = [&J](const QuadrotorState& x) { return Eigen::Vector3d(x.q_world_body * J.cwiseProduct(x.omega_body)); };
  auto energy = [&J](const QuadrotorState& x) { return 0.5 * x.omega_body.dot(J.cwiseProduct(x.omega_body)); };
  const Eigen::Vector3d L0 = momentum_world(s);
  const double E0 = energy(s);
  for (int i = 0; i < 2000; ++i) s = dynamics.step(s, s.rotor_speeds, 1e-3);
  // RK4 with |ω|h ≈ 2.3e-3: the local error ~(|ω|h)⁵/120 ≈ 5e-16 per step, 2000 steps
  // ≈ 1e-12 relative, plus renormalisation rounding; 1e-10 leaves a margin.
  EXPECT_LT((momentum_world(s) - L0).norm(), 1e-10 * L0.norm());
  EXPECT_NEAR(energy(s), E0, 1e-10 * E0);
  // Gyroscopic coupling moved the body rate off its start (J_x = J_y ≠ J_z precesses ω).
  EXPECT_GT((s.omega_body - Eigen::Vector3d(1.0, 0.5, 2.0)).norm(), 0.1);
}

TEST(QuadrotorDynamics, LinearDragDecaysVelocityExponentially) {
  const QuadrotorDynamics dynamics;
  const QuadrotorParameters& p = dynamics.parameters();
  QuadrotorState s = hoverState(p, Eigen::Vector3d::Zero(), 0.0);
  s.v_world = Eigen::Vector3d(2.0, -1.0, 0.5);
  const double t = 3.0;
  for (int i = 0; i < 3000; ++i) s = dynamics.step(s, s.rotor_speeds, 1e-3);
  // Level and torque-free, each axis is v̇ = −(D/m) v; RK4 with hD/m ≤ 2.3e-4 is exact to
  // ~(hD/m)⁵/120 per step: far below the 1e-12 tolerance.
  for (int i = 0; i < 3; ++i) {
    const double v0 = i == 0 ? 2.0 : (i == 1 ? -1.0 : 0.5);
    EXPECT_NEAR(s.v_world(i), v0 * std::exp(-p.linear_drag_n_s_m(i) / p.mass_kg * t), 1e-12);
  }
}

TEST(QuadrotorDynamics, StepSplitsLongIntervalsAndIgnoresBadDt) {
  const QuadrotorDynamics dynamics;
  const QuadrotorState s = genericState(dynamics.parameters());
  const Eigen::Vector4d c(800.0, 600.0, 700.0, 650.0);
  // One 5 ms call is five 1 ms steps.
  QuadrotorState stepped = s;
  for (int i = 0; i < 5; ++i) stepped = dynamics.step(stepped, c, 1e-3);
  const QuadrotorState once = dynamics.step(s, c, 5e-3);
  EXPECT_LT((once.p_world - stepped.p_world).norm(), 1e-15);
  EXPECT_LT((once.omega_body - stepped.omega_body).norm(), 1e-13);
  EXPECT_EQ(dynamics.step(s, c, 0.0).p_world, s.p_world);
  EXPECT_EQ(dynamics.step(s, c, -1.0).p_world, s.p_world);
  EXPECT_EQ(dynamics.step(s, c, std::numeric_limits<double>::quiet_NaN()).p_world, s.p_world);
}

// ---------------------------------------------------------------------------------------
// Mixer and inner loop
// ---------------------------------------------------------------------------------------

TEST(QuadrotorMixer, RealisesFeasibleDemandsExactly) {
  const QuadrotorParameters p;
  const QuadrotorMixer mixer(p);
  const Eigen::Vector3d torque(0.3, -0.2, 0.05);
  const MixerOutput out = mixer.allocate(16.0, torque);
  EXPECT_FALSE(out.saturated);
  // A 4×4 inverse and product on values ≤ 16: rounding ~1e-14.
  EXPECT_NEAR(out.thrust_n, 16.0, 1e-12);
  EXPECT_LT((out.torque_body_nm - torque).norm(), 1e-12);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.thrust_coefficient * out.rotor_speed_commands(i) * out.rotor_speed_commands(i),
                out.rotor_thrusts_n(i), 1e-12);
  }
}

TEST(QuadrotorMixer, ClipsYawBeforeThrustAndTilt) {
  const QuadrotorParameters p;
  const QuadrotorMixer mixer(p);
  const double hover_n = p.mass_kg * p.gravity_m_s2;
  // 1 N m of yaw needs ±15.6 N per rotor pair, far beyond the ±3.8 N of headroom at hover.
  const Eigen::Vector3d torque(0.4, 0.1, 1.0);
  const MixerOutput out = mixer.allocate(hover_n, torque);
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.thrust_n, hover_n, 1e-12);
  EXPECT_LT((out.torque_body_nm.head<2>() - torque.head<2>()).norm(), 1e-12);
  EXPECT_GT(out.torque_body_nm.z(), 0.0);
  EXPECT_LT(out.torque_body_nm.z(), 1.0);
  // The yaw torque was pushed until a rotor hit a limit.
  const double f_max = p.thrust_coefficient * p.max_rotor_speed_rad_s * p.max_rotor_speed_rad_s;
  const double f_min = p.thrust_coefficient * p.min_rotor_speed_rad_s * p.min_rotor_speed_rad_s;
  const bool at_limit = (out.rotor_thrusts_n.array() >= f_max - 1e-12).any() ||
                        (out.rotor_thrusts_n.array() <= f_min + 1e-12).any();
  EXPECT_TRUE(at_limit);
}

TEST(QuadrotorMixer, ScalesExcessiveTiltTorqueKeepingItsDirection) {
  const QuadrotorParameters p;
  const QuadrotorMixer mixer(p);
  const Eigen::Vector3d torque(6.0, -3.0, 0.5);  // far beyond the ~1.2 N m the arms allow
  const MixerOutput out = mixer.allocate(14.0, torque);
  EXPECT_TRUE(out.saturated);
  // Same direction in the roll/pitch plane; yaw had no headroom left.
  const Eigen::Vector2d tilt = out.torque_body_nm.head<2>();
  EXPECT_NEAR(tilt.normalized().dot(torque.head<2>().normalized()), 1.0, 1e-12);
  EXPECT_LT(tilt.norm(), torque.head<2>().norm());
  EXPECT_NEAR(out.torque_body_nm.z(), 0.0, 1e-12);
  EXPECT_TRUE((out.rotor_speed_commands.array() >= p.min_rotor_speed_rad_s).all());
  EXPECT_TRUE((out.rotor_speed_commands.array() <= p.max_rotor_speed_rad_s).all());
}

TEST(QuadrotorMixer, TreatsNonFiniteDemandsAsZero) {
  const QuadrotorParameters p;
  const QuadrotorMixer mixer(p);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const MixerOutput out = mixer.allocate(nan, Eigen::Vector3d(nan, 0.1, std::numeric_limits<double>::infinity()));
  EXPECT_TRUE(out.rotor_speed_commands.allFinite());
  EXPECT_TRUE(out.torque_body_nm.allFinite());
}

TEST(AttitudeControllerOptions, DefaultsValidAndBadOnesNamed) {
  AttitudeControllerOptions o;
  std::string error;
  EXPECT_TRUE(o.isValid(&error)) << error;
  o.rate_p_gain_1_s.x() = -1.0;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("rate_p_gain_1_s"), std::string::npos);
  o = {};
  o.derivative_cutoff_hz = 0.0;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("derivative_cutoff_hz"), std::string::npos);
}

// Closed loop: attitude controller and dynamics at 1 kHz (PX4's rate loop runs at 0.4-1 kHz).
struct LoopLog {
  std::vector<QuadrotorState> states;
  std::vector<InnerLoopOutput> outputs;
};

LoopLog runAttitudeLoop(QuadrotorState s, const AttitudeSetpoint& setpoint, double duration_s) {
  constexpr double dt = 1e-3;
  const QuadrotorDynamics dynamics;
  AttitudeController controller(dynamics.parameters());
  LoopLog log;
  const int steps = static_cast<int>(std::lround(duration_s / dt));
  for (int i = 0; i < steps; ++i) {
    const InnerLoopOutput out = controller.updateAttitude(s, setpoint, dt);
    s = dynamics.step(s, out.mixer.rotor_speed_commands, dt);
    log.states.push_back(s);
    log.outputs.push_back(out);
  }
  return log;
}

TEST(AttitudeController, HoverHoldsPositionFromRest) {
  const QuadrotorParameters p;
  const Eigen::Vector3d start(1.0, -0.5, 1.0);
  const double yaw = 0.7;
  AttitudeSetpoint setpoint;
  setpoint.collective_thrust_n = p.mass_kg * p.gravity_m_s2;
  setpoint.q_world_body_desired = common::yawQuaternion(yaw);
  const LoopLog log = runAttitudeLoop(hoverState(p, start, yaw), setpoint, 5.0);
  double max_drift_m = 0.0;
  for (const QuadrotorState& s : log.states) max_drift_m = std::max(max_drift_m, (s.p_world - start).norm());
  EXPECT_LT(max_drift_m, 0.01);
  RecordProperty("hover_max_drift_m", std::to_string(max_drift_m));
}

TEST(AttitudeController, RollStepOf20DegreesSettlesWithoutLargeOvershoot) {
  const QuadrotorParameters p;
  const double step_rad = 20.0 * kPi / 180.0;
  AttitudeSetpoint setpoint;
  setpoint.collective_thrust_n = p.mass_kg * p.gravity_m_s2 / std::cos(step_rad);
  setpoint.q_world_body_desired = Eigen::Quaterniond(Eigen::AngleAxisd(step_rad, Eigen::Vector3d::UnitX()));
  const LoopLog log = runAttitudeLoop(hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0), setpoint, 1.5);
  double peak_rad = 0.0;
  double settle_s = 0.0;
  for (std::size_t i = 0; i < log.states.size(); ++i) {
    // Progress along the step: the rotation from level towards the setpoint.
    const double roll_rad = common::logQuaternion(log.states[i].q_world_body).x();
    peak_rad = std::max(peak_rad, roll_rad);
    const Eigen::Quaterniond& q = log.states[i].q_world_body;
    if (q.angularDistance(setpoint.q_world_body_desired) > 0.02 * step_rad) settle_s = 1e-3 * (i + 1);
  }
  const double overshoot = (peak_rad - step_rad) / step_rad;
  EXPECT_LT(settle_s, 0.5) << "2 % settling time";
  EXPECT_LT(overshoot, 0.2);
  RecordProperty("roll_step_settle_2pct_s", std::to_string(settle_s));
  RecordProperty("roll_step_overshoot", std::to_string(overshoot));
  std::printf("20 deg roll step: 2%% settling %.3f s, overshoot %.2f %%\n", settle_s, 100.0 * overshoot);
}

TEST(AttitudeController, YawStepConvergesAndKeepsAltitudeAuthority) {
  const QuadrotorParameters p;
  AttitudeSetpoint setpoint;
  setpoint.collective_thrust_n = p.mass_kg * p.gravity_m_s2;
  setpoint.q_world_body_desired = common::yawQuaternion(1.0);
  const LoopLog log = runAttitudeLoop(hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0), setpoint, 3.0);
  EXPECT_NEAR(common::yawOf(log.states.back().q_world_body), 1.0, 0.01);
  // Yaw is the lowest priority: the thrust is delivered throughout.
  for (const InnerLoopOutput& out : log.outputs) EXPECT_NEAR(out.mixer.thrust_n, setpoint.collective_thrust_n, 1e-9);
}

TEST(AttitudeController, SaturationNeverProducesNanAndKeepsRotorLimits) {
  const QuadrotorParameters p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<AttitudeSetpoint> setpoints = {
      {100.0, Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero()},
      {0.0, Eigen::Quaterniond(Eigen::AngleAxisd(2.5, Eigen::Vector3d(1.0, 1.0, 1.0).normalized())),
       Eigen::Vector3d(50.0, -50.0, 50.0)},
      {nan, Eigen::Quaterniond(nan, 0.0, 0.0, 0.0), Eigen::Vector3d(nan, 0.0, 0.0)},
  };
  for (const AttitudeSetpoint& setpoint : setpoints) {
    const LoopLog log = runAttitudeLoop(hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0), setpoint, 2.0);
    for (std::size_t i = 0; i < log.states.size(); ++i) {
      ASSERT_TRUE(isFinite(log.states[i])) << "step " << i;
      const Eigen::Vector4d& w = log.states[i].rotor_speeds;
      const Eigen::Vector4d& c = log.outputs[i].mixer.rotor_speed_commands;
      ASSERT_TRUE(c.allFinite());
      // RK4 on the linear lag toward a clamped command is a convex combination (its
      // amplification 0 < P(h/τ) < 1), so the speeds stay inside the limits up to rounding.
      ASSERT_TRUE((w.array() >= p.min_rotor_speed_rad_s - 1e-9).all() && (w.array() <= p.max_rotor_speed_rad_s + 1e-9).all())
          << w.transpose();
      ASSERT_TRUE((c.array() >= p.min_rotor_speed_rad_s).all() && (c.array() <= p.max_rotor_speed_rad_s).all());
    }
  }
  // Non-finite rotor commands straight into the dynamics count as idle.
  const QuadrotorDynamics dynamics;
  QuadrotorState s = hoverState(p, Eigen::Vector3d::Zero(), 0.0);
  for (int i = 0; i < 200; ++i) s = dynamics.step(s, Eigen::Vector4d(nan, 1e9, -1e9, 500.0), 1e-3);
  EXPECT_TRUE(isFinite(s));
  EXPECT_TRUE((s.rotor_speeds.array() >= p.min_rotor_speed_rad_s - 1e-9).all());
  EXPECT_TRUE((s.rotor_speeds.array() <= p.max_rotor_speed_rad_s + 1e-9).all());
}

TEST(AttitudeController, RateModeTracksABodyRate) {
  const QuadrotorParameters p;
  const QuadrotorDynamics dynamics;
  AttitudeController controller(p);
  QuadrotorState s = hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  const RateSetpoint setpoint{p.mass_kg * p.gravity_m_s2, Eigen::Vector3d(0.0, 0.0, 0.8)};
  for (int i = 0; i < 3000; ++i) {
    s = dynamics.step(s, controller.updateRates(s, setpoint, 1e-3).mixer.rotor_speed_commands, 1e-3);
  }
  // The integral wound up during the spin-up unwinds through the PI zero K_i/K_p = 2 rad/s:
  // a tail ∝ e^{−2t} of a few 1e-2 rad/s, below 1e-3 rad/s after 3 s; nothing else is left.
  EXPECT_NEAR(s.omega_body.z(), 0.8, 1e-3);
  EXPECT_LT(s.omega_body.head<2>().norm(), 1e-6);
}

// ---------------------------------------------------------------------------------------
// UGV
// ---------------------------------------------------------------------------------------

UgvPath makePath(const std::vector<Eigen::Vector2d>& waypoints, const UgvOptions& options = {}) {
  std::string error;
  const std::optional<UgvPath> path = UgvPath::create(waypoints, options, &error);
  EXPECT_TRUE(path.has_value()) << error;
  return *path;
}

const std::vector<Eigen::Vector2d> kPaperWaypoints = {{1.5, 0.5}, {3.0, 0.5}, {6.0, 0.0}, {8.0, 0.0}};

TEST(UgvPath, RejectsBadInputs) {
  std::string error;
  EXPECT_FALSE(UgvPath::create({}, UgvOptions{}, &error).has_value());
  EXPECT_NE(error.find("waypoint"), std::string::npos);
  EXPECT_FALSE(UgvPath::create({{0.0, std::nan("")}}, UgvOptions{}, &error).has_value());
  UgvOptions options;
  options.max_turn_rate_rad_s = 0.0;
  EXPECT_FALSE(UgvPath::create(kPaperWaypoints, options, &error).has_value());
  EXPECT_NE(error.find("max_turn_rate_rad_s"), std::string::npos);
}

TEST(UgvPath, StraightPiecesAreExactConstantVelocity) {
  const UgvOptions options;
  const UgvPath path = makePath(kPaperWaypoints, options);
  int straight_pieces = 0;
  for (const UgvPathPiece& piece : path.pieces()) {
    if (piece.turn_rate_rad_s != 0.0) continue;
    ++straight_pieces;
    const Eigen::Vector2d direction(std::cos(piece.heading_start_rad), std::sin(piece.heading_start_rad));
    for (int k = 0; k < 10; ++k) {  // the piece's end instant belongs to the next piece
      const double t = piece.t_start_s + piece.duration_s * k / 10.0;
      const UgvState s = path.sample(t);
      EXPECT_EQ(s.speed_m_s, options.speed_m_s);
      EXPECT_EQ(s.turn_rate_rad_s, 0.0);
      EXPECT_NEAR(s.heading_rad, piece.heading_start_rad, 4.0 * kEps);
      // On the line through the piece's start, at distance v·τ along it: coordinates ≤ 8 m,
      // so a few ε·8 of rounding.
      const Eigen::Vector2d offset = s.p_world_xy - piece.p_start_world_xy;
      EXPECT_NEAR(offset.dot(direction), options.speed_m_s * (t - piece.t_start_s), 1e-14 * 8.0 * 4.0);
      EXPECT_NEAR(offset.x() * direction.y() - offset.y() * direction.x(), 0.0, 1e-14 * 8.0 * 4.0);
    }
  }
  EXPECT_EQ(straight_pieces, 3);
}

TEST(UgvPath, TurnRateBoundedAndHeadingAndPositionContinuous) {
  const UgvOptions options;
  const std::vector<std::vector<Eigen::Vector2d>> cases = {
      kPaperWaypoints,
      {{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}, {0.0, 2.0}, {0.0, 0.1}},  // right angles
      {{0.0, 0.0}, {1.0, 0.0}, {0.0, 0.05}},                        // sharp: turn in place
      {{0.0, 0.0}, {0.1, 0.0}, {0.1, 0.1}, {0.3, 0.1}},             // segments too short to fillet
  };
  const double dt = 1e-3;
  for (const auto& waypoints : cases) {
    const UgvPath path = makePath(waypoints, options);
    for (const UgvPathPiece& piece : path.pieces()) {
      EXPECT_LE(std::abs(piece.turn_rate_rad_s), options.max_turn_rate_rad_s);
    }
    UgvState previous = path.sample(0.0);
    for (double t = dt; t < path.duration_s() + 1.0; t += dt) {
      const UgvState s = path.sample(t);
      // Heading moves at most ω_max·dt per step (plus rounding of angles ≤ π); the position
      // at most v·dt (the chord is shorter than the arc).
      EXPECT_LE(std::abs(common::angleDifference(s.heading_rad, previous.heading_rad)),
                options.max_turn_rate_rad_s * dt + 1e-12);
      EXPECT_LE((s.p_world_xy - previous.p_world_xy).norm(), options.speed_m_s * dt + 1e-12);
      previous = s;
    }
    // Stops exactly at the last waypoint.
    const UgvState end = path.sample(path.duration_s());
    EXPECT_EQ(end.p_world_xy, waypoints.back());
    EXPECT_EQ(end.speed_m_s, 0.0);
    EXPECT_EQ(end.turn_rate_rad_s, 0.0);
    EXPECT_EQ(path.sample(path.duration_s() + 100.0).p_world_xy, waypoints.back());
  }
}

TEST(UgvPath, RightAngleCornerIsAFilletOfRadiusSpeedOverTurnRate) {
  UgvOptions options;
  options.speed_m_s = 0.5;
  options.max_turn_rate_rad_s = 2.0;  // r = 0.25 m
  const UgvPath path = makePath({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}, options);
  const double r = 0.25;
  // Two straights of 1 − r and a quarter circle of radius r, all at 0.5 m/s.
  EXPECT_NEAR(path.duration_s(), 2.0 * (1.0 - r) / 0.5 + 0.5 * kPi * r / 0.5, 1e-14);
  ASSERT_EQ(path.pieces().size(), 3u);
  const UgvPathPiece& arc = path.pieces()[1];
  EXPECT_EQ(arc.turn_rate_rad_s, 2.0);
  const Eigen::Vector2d center(1.0 - r, r);
  for (int k = 0; k <= 20; ++k) {
    const UgvState s = arc.at(arc.duration_s * k / 20.0);
    EXPECT_NEAR((s.p_world_xy - center).norm(), r, 1e-15);
    EXPECT_EQ(s.speed_m_s, 0.5);
  }
  // Closest approach to the corner waypoint: r(√2 − 1).
  const UgvState mid = arc.at(0.5 * arc.duration_s);
  EXPECT_NEAR((mid.p_world_xy - Eigen::Vector2d(1.0, 0.0)).norm(), r * (std::sqrt(2.0) - 1.0), 1e-15);
}

TEST(UgvPath, ReversalTurnsInPlaceAtTheWaypoint) {
  const UgvOptions options;
  const UgvPath path = makePath({{0.0, 0.0}, {1.0, 0.0}, {0.0, 0.0}}, options);
  ASSERT_EQ(path.pieces().size(), 3u);
  const UgvPathPiece& turn = path.pieces()[1];
  EXPECT_EQ(turn.speed_m_s, 0.0);
  EXPECT_EQ(turn.p_start_world_xy, Eigen::Vector2d(1.0, 0.0));
  EXPECT_NEAR(turn.duration_s, kPi / options.max_turn_rate_rad_s, 1e-15);
  EXPECT_NEAR(path.duration_s(), 2.0 / options.speed_m_s + kPi / options.max_turn_rate_rad_s, 1e-13);
}

TEST(UgvPath, AccelerationLimitRampsTheSpeedOnStraights) {
  UgvOptions options;
  options.speed_m_s = 2.0;
  options.max_acceleration_m_s2 = 1.0;
  // 10 m: 2 s and 2 m to cruise speed, 6 m cruising in 3 s, 2 s and 2 m braking.
  const UgvPath line = makePath({{0.0, 0.0}, {10.0, 0.0}}, options);
  EXPECT_NEAR(line.duration_s(), 7.0, 1e-12);
  EXPECT_NEAR(line.sample(1.0).p_world_xy.x(), 0.5, 1e-12);  // ½ a t²
  EXPECT_NEAR(line.sample(1.0).speed_m_s, 1.0, 1e-12);
  EXPECT_NEAR(line.sample(6.0).p_world_xy.x(), 9.5, 1e-12);
  EXPECT_NEAR(line.sample(6.0).speed_m_s, 1.0, 1e-12);
  // 1 m is too short for cruise speed: a triangle to √(a L) = 1 m/s, 2 s in all.
  const UgvPath short_line = makePath({{0.0, 0.0}, {0.0, 1.0}}, options);
  EXPECT_NEAR(short_line.duration_s(), 2.0, 1e-12);
  EXPECT_NEAR(short_line.sample(1.0).speed_m_s, 1.0, 1e-12);
}

TEST(UgvPath, AccelerationLimitedPathsAreContinuousAndWithinTheLimits) {
  UgvOptions options;
  options.speed_m_s = 2.0;
  options.max_turn_rate_rad_s = 1.0;  // 2 m fillets
  options.max_acceleration_m_s2 = 1.5;
  // Long legs get fillets; the 2.5 m first leg has room for the fillet's 2 m tangent but
  // not also for the 1.33 m ramp to 2 m/s, so that corner becomes a turn in place.
  const UgvPath path = makePath({{0.0, 0.0}, {2.5, 0.0}, {2.5, 8.0}, {9.0, 8.0}, {9.0, 0.0}}, options);
  bool stopped_at_first_corner = false;
  for (const UgvPathPiece& piece : path.pieces()) {
    if (piece.turn_rate_rad_s != 0.0 && piece.speed_m_s == 0.0) {
      stopped_at_first_corner = piece.p_start_world_xy.isApprox(Eigen::Vector2d(2.5, 0.0));
    }
  }
  EXPECT_TRUE(stopped_at_first_corner);
  int fillets = 0;
  for (const UgvPathPiece& piece : path.pieces()) fillets += piece.turn_rate_rad_s != 0.0 && piece.speed_m_s > 0.0;
  EXPECT_EQ(fillets, 2);
  const double dt = 1e-3;
  UgvState previous = path.sample(0.0);
  EXPECT_EQ(previous.speed_m_s, 0.0);
  for (double t = dt; t <= path.duration_s() + 0.5; t += dt) {
    const UgvState s = path.sample(t);
    EXPECT_LE(s.speed_m_s, options.speed_m_s + 1e-12);
    EXPECT_LE(std::abs(s.speed_m_s - previous.speed_m_s), options.max_acceleration_m_s2 * dt + 1e-9) << "t = " << t;
    EXPECT_LE((s.p_world_xy - previous.p_world_xy).norm(), options.speed_m_s * dt + 1e-9) << "t = " << t;
    previous = s;
  }
  EXPECT_LT((previous.p_world_xy - Eigen::Vector2d(9.0, 0.0)).norm(), 1e-9);
  EXPECT_EQ(previous.speed_m_s, 0.0);
  options.max_acceleration_m_s2 = 0.0;
  std::string error;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("max_acceleration"), std::string::npos);
}

TEST(UgvPath, DegeneratePathsStayPut) {
  const UgvPath single = makePath({{2.0, 3.0}});
  EXPECT_EQ(single.duration_s(), 0.0);
  EXPECT_EQ(single.sample(5.0).p_world_xy, Eigen::Vector2d(2.0, 3.0));
  const UgvPath duplicates = makePath({{2.0, 3.0}, {2.0, 3.0}, {4.0, 3.0}});
  EXPECT_EQ(duplicates.pieces().size(), 1u);
  UgvOptions stopped;
  stopped.speed_m_s = 0.0;
  EXPECT_EQ(makePath(kPaperWaypoints, stopped).sample(10.0).p_world_xy, kPaperWaypoints.front());
}

TEST(Ugv, SteppingAgreesWithSamplingAndArrives) {
  const UgvPath path = makePath(kPaperWaypoints);
  Ugv ugv(path);
  EXPECT_EQ(ugv.state().speed_m_s, UgvOptions{}.speed_m_s);
  while (!ugv.arrived()) {
    const UgvState& s = ugv.step(0.02);
    const UgvState expected = path.sample(ugv.time_s());
    ASSERT_EQ(s.p_world_xy, expected.p_world_xy);
    ASSERT_EQ(s.heading_rad, expected.heading_rad);
  }
  EXPECT_EQ(ugv.state().p_world_xy, kPaperWaypoints.back());
  EXPECT_EQ(ugv.state().speed_m_s, 0.0);
}

// ---------------------------------------------------------------------------------------
// Collision
// ---------------------------------------------------------------------------------------

const common::AxisBox kRoom{Eigen::Vector3d(-10.0, -10.0, 0.0), Eigen::Vector3d(10.0, 10.0, 5.0)};
const common::AxisBox kHall{Eigen::Vector3d(-10.0, -10.0, -10.0), Eigen::Vector3d(10.0, 10.0, 10.0)};
const common::AxisBox kUnitBox{Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.0)};

TEST(Collision, FaceEdgeAndCornerDistancesAreExact) {
  const std::vector<common::AxisBox> obstacles = {kUnitBox};
  // Values chosen as binary fractions so the expected distances are exact.
  CollisionResult r = checkSphereCollision(Eigen::Vector3d(2.0, 0.5, 0.5), 0.25, obstacles, kHall);
  EXPECT_EQ(r.clearance_m, 0.75);
  EXPECT_EQ(r.nearest_obstacle, 0);
  EXPECT_FALSE(r.collision);
  r = checkSphereCollision(Eigen::Vector3d(2.0, 2.0, 0.5), 0.25, obstacles, kHall);  // edge
  EXPECT_NEAR(r.clearance_m, std::sqrt(2.0) - 0.25, kEps);
  r = checkSphereCollision(Eigen::Vector3d(-1.0, -2.0, 3.0), 0.5, obstacles, kHall);  // corner
  EXPECT_NEAR(r.clearance_m, std::sqrt(1.0 + 4.0 + 4.0) - 0.5, kEps);
}

TEST(Collision, PenetrationAndTouching) {
  const std::vector<common::AxisBox> obstacles = {kUnitBox};
  CollisionResult r = checkSphereCollision(Eigen::Vector3d(0.5, 0.5, 1.125), 0.25, obstacles, kHall);
  EXPECT_EQ(r.clearance_m, -0.125);
  EXPECT_TRUE(r.collision);
  r = checkSphereCollision(Eigen::Vector3d(0.5, 0.75, 0.5), 0.25, obstacles, kHall);  // centre inside
  EXPECT_EQ(r.clearance_m, -0.5);
  EXPECT_TRUE(r.collision);
  r = checkSphereCollision(Eigen::Vector3d(1.25, 0.5, 0.5), 0.25, obstacles, kHall);  // touching
  EXPECT_EQ(r.clearance_m, 0.0);
  EXPECT_FALSE(r.collision);
}

TEST(Collision, LeavingTheBoundsIsACollision) {
  CollisionResult r = checkSphereCollision(Eigen::Vector3d(0.0, 0.0, 0.125), 0.25, {}, kRoom);
  EXPECT_EQ(r.clearance_m, -0.125);
  EXPECT_TRUE(r.collision);
  EXPECT_EQ(r.nearest_obstacle, -1);
  r = checkSphereCollision(Eigen::Vector3d(0.0, 0.0, -0.5), 0.25, {}, kRoom);  // centre outside
  EXPECT_EQ(r.clearance_m, -0.75);
  r = checkSphereCollision(Eigen::Vector3d(9.0, 0.0, 2.5), 0.25, {}, kRoom);
  EXPECT_EQ(r.clearance_m, 0.75);
  EXPECT_FALSE(r.collision);
  r = checkSphereCollision(Eigen::Vector3d(0.0, std::nan(""), 1.0), 0.25, {}, kRoom);
  EXPECT_TRUE(r.collision);
  EXPECT_EQ(r.clearance_m, -std::numeric_limits<double>::infinity());
}

TEST(Collision, MatchesABruteForceSurfaceSearch) {
  // Oracle: the nearest of a 201×201 grid on each face of the box. It can only overestimate
  // the distance, by at most half a grid diagonal (0.5 · √2 · 1/200 ≈ 3.6e-3 m).
  const common::AxisBox box{Eigen::Vector3d(-0.5, 0.2, 0.3), Eigen::Vector3d(0.5, 1.2, 1.3)};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 3.0);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) + 1.0);
    double best = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis) {
      for (double face : {box.min(axis), box.max(axis)}) {
        for (int i = 0; i <= 200; ++i) {
          for (int j = 0; j <= 200; ++j) {
            Eigen::Vector3d q;
            q(axis) = face;
            q((axis + 1) % 3) = box.min((axis + 1) % 3) + box.size()((axis + 1) % 3) * i / 200.0;
            q((axis + 2) % 3) = box.min((axis + 2) % 3) + box.size()((axis + 2) % 3) * j / 200.0;
            best = std::min(best, (q - p).norm());
          }
        }
      }
    }
    const double signed_oracle = box.contains(p) ? -best : best;
    const double d = signedDistanceToBox(box, p);
    EXPECT_LE(std::abs(d), std::abs(signed_oracle) + 1e-12);
    EXPECT_NEAR(d, signed_oracle, 3.6e-3);
  }
}

// ---------------------------------------------------------------------------------------
// Excitation trajectory
// ---------------------------------------------------------------------------------------

TEST(SmoothRamp, BoundaryConditionsAndDerivative) {
  EXPECT_EQ(smoothRamp(0.0, 0), 0.0);
  EXPECT_NEAR(smoothRamp(1.0, 0), 1.0, 1e-13);
  EXPECT_NEAR(smoothRamp(0.5, 0), 0.5, 1e-13);
  for (int order = 1; order <= 4; ++order) {
    EXPECT_EQ(smoothRamp(0.0, order), 0.0);
    // Horner sums of coefficients up to 70·9!/5! ≈ 2e5: rounding ~1e-10 at u = 1.
    EXPECT_NEAR(smoothRamp(1.0, order), 0.0, 1e-9) << order;
  }
  EXPECT_GT(std::abs(smoothRamp(1.0 - 1e-9, 5)), 1.0);  // C⁴ but not C⁵ at the end
  for (double u = 0.05; u < 1.0; u += 0.05) {
    EXPECT_NEAR(smoothRamp(u, 1), 630.0 * std::pow(u * (1.0 - u), 4), 1e-12);
  }
  EXPECT_EQ(smoothRamp(-1.0, 0), 0.0);
  EXPECT_EQ(smoothRamp(2.0, 0), 1.0);
  EXPECT_EQ(smoothRamp(2.0, 1), 0.0);
}

ExcitationTrajectory makeTrajectory(const ExcitationOptions& options = {}) {
  std::string error;
  const std::optional<ExcitationTrajectory> t = ExcitationTrajectory::create(options, &error);
  EXPECT_TRUE(t.has_value()) << error;
  return *t;
}

TEST(ExcitationTrajectory, RejectsBadOptions) {
  std::string error;
  ExcitationOptions o;
  o.margin_m = 2.0;  // the 4 m wide room has no room left
  EXPECT_FALSE(ExcitationTrajectory::create(o, &error).has_value());
  EXPECT_NE(error.find("margin_m"), std::string::npos);
  o = {};
  o.max_speed_m_s = 0.0;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("max_speed_m_s"), std::string::npos);
}

TEST(ExcitationTrajectory, StartsAtRestAndStaysInsideItsLimits) {
  ExcitationOptions options;
  options.bounds_world = {Eigen::Vector3d(-1.0, -3.0, 0.0), Eigen::Vector3d(10.0, 3.0, 2.5)};  // the paper's room
  const ExcitationTrajectory traj = makeTrajectory(options);
  const FlatOutput start = traj.evaluate(0.0);
  EXPECT_EQ(start.p_world, traj.flightBox().center());
  EXPECT_EQ(start.v_world, Eigen::Vector3d::Zero());
  EXPECT_EQ(start.snap_world, Eigen::Vector3d::Zero());
  Eigen::Vector3d max_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_a = Eigen::Vector3d::Zero();
  double max_yaw_rate = 0.0;
  for (double t = 0.0; t < 300.0; t += 0.005) {
    const FlatOutput f = traj.evaluate(t);
    ASSERT_TRUE(traj.flightBox().contains(f.p_world, 1e-12)) << t;
    max_v = max_v.cwiseMax(f.v_world.cwiseAbs());
    max_a = max_a.cwiseMax(f.a_world.cwiseAbs());
    max_yaw_rate = std::max(max_yaw_rate, std::abs(f.yaw_rate_rad_s));
  }
  EXPECT_LE(max_v.maxCoeff(), options.max_speed_m_s);
  EXPECT_LE(max_a.maxCoeff(), options.max_acceleration_m_s2);
  EXPECT_LE(max_yaw_rate, options.max_yaw_rate_rad_s);
  // The bound is not vacuous: the flight uses a good part of the allowance.
  EXPECT_GT(max_v.maxCoeff(), 0.5 * options.max_speed_m_s);
  EXPECT_GT(max_a.maxCoeff(), 0.5 * options.max_acceleration_m_s2);
  std::printf("excitation over 300 s: max |v| per axis %.2f %.2f %.2f m/s, |a| %.2f %.2f %.2f m/s², yaw rate %.2f rad/s\n",
              max_v.x(), max_v.y(), max_v.z(), max_a.x(), max_a.y(), max_a.z(), max_yaw_rate);
}

// Upper bound of |x_j^(n)| over all t by Leibniz' rule, with the ramp maxima max|S^(k)|
// taken from 20001 samples (+1 %: the polynomials vary by < 1 % between samples).
double derivativeBound(const ExcitationTrajectory& traj, int j, int n) {
  double bound = 0.0;
  for (int k = 0; k <= n; ++k) {
    double ramp_max = 0.0;
    for (int i = 0; i <= 20000; ++i) ramp_max = std::max(ramp_max, std::abs(smoothRamp(i / 20000.0, k)));
    ramp_max *= 1.01 / std::pow(traj.rampDuration_s(), k);
    double sigma_max = 0.0;
    for (int h = 0; h < 2; ++h) sigma_max += traj.axes()[j].amplitude[h] * std::pow(traj.axes()[j].angular_frequency_rad_s[h], n - k);
    double binomial = 1.0;
    for (int i = 1; i <= k; ++i) binomial = binomial * (n - k + i) / i;
    bound += binomial * ramp_max * sigma_max;
  }
  return bound;
}

// Component j (x, y, z, yaw) of derivative `order` (0-4; yaw 0-2).
double flatComponent(const FlatOutput& f, int j, int order) {
  if (j == 3) return order == 0 ? f.yaw_rad : (order == 1 ? f.yaw_rate_rad_s : f.yaw_acceleration_rad_s2);
  const Eigen::Vector3d* v[] = {&f.p_world, &f.v_world, &f.a_world, &f.jerk_world, &f.snap_world};
  return (*v[order])(j);
}

TEST(ExcitationTrajectory, DerivativesAgreeWithFiniteDifferences) {
  const ExcitationTrajectory traj = makeTrajectory();
  const double h = 1e-4;
  // Times in the ramp, across its end and after it.
  for (double t : {0.3, 1.7, 2.5, 4.9, 5.0 + 0.5 * h, 5.3, 12.0, 61.3}) {
    const FlatOutput minus = traj.evaluate(t - h);
    const FlatOutput plus = traj.evaluate(t + h);
    const FlatOutput at = traj.evaluate(t);
    for (int j = 0; j < 4; ++j) {
      const int max_order = j == 3 ? 2 : 4;
      for (int m = 1; m <= max_order; ++m) {
        // Central difference of order m − 1: truncation h²/6·max|x^(m+2)|, rounding
        // ~2ε·max|x^(m−1)|/h. The ramp's end makes x^(5) jump, so across it the truncation
        // is of first order: h/2·max|x^(5)| covers that case. Factor 2 margin on both.
        double yaw_lo = flatComponent(minus, j, m - 1);
        double yaw_hi = flatComponent(plus, j, m - 1);
        if (j == 3 && m == 1) yaw_hi = yaw_lo + common::angleDifference(yaw_hi, yaw_lo);  // wrapped angle
        const double numeric = (yaw_hi - yaw_lo) / (2.0 * h);
        const double truncation = m + 2 <= 4 ? h * h / 6.0 * derivativeBound(traj, j, m + 2)
                                             : h / 2.0 * derivativeBound(traj, j, 5);
        const double rounding = 2.0 * kEps * (std::abs(yaw_lo) + 10.0) / h;
        EXPECT_NEAR(numeric, flatComponent(at, j, m), 2.0 * (truncation + rounding)) << "t " << t << " axis " << j << " order " << m;
      }
    }
  }
}

TEST(ExcitationTrajectory, IsC4AtTheRampJoins) {
  const ExcitationTrajectory traj = makeTrajectory();
  const double T = traj.rampDuration_s();
  const double d = 1e-8;
  // Lipschitz in each derivative up to snap: |x^(4)(T + d) − x^(4)(T − d)| ≤ 2d·max|x^(5)|.
  for (double join : {0.0, T}) {
    const FlatOutput lo = traj.evaluate(join - d);
    const FlatOutput hi = traj.evaluate(join + d);
    for (int j = 0; j < 3; ++j) {
      for (int m = 0; m <= 4; ++m) {
        const double jump_bound = 2.0 * d * derivativeBound(traj, j, m + 1) + 1e-12;
        EXPECT_NEAR(flatComponent(lo, j, m), flatComponent(hi, j, m), jump_bound) << join << " " << j << " " << m;
      }
    }
  }
}

TEST(FlatnessToAttitude, BuildsTheAttitudeOfTheThrustAndYaw) {
  const ExcitationTrajectory traj = makeTrajectory();
  const double mass = 1.5;
  const double g = kGravity_m_s2;
  for (double t : {0.0, 2.0, 6.5, 13.1, 40.0}) {
    const FlatOutput f = traj.evaluate(t);
    const FlatAttitude att = flatnessToAttitude(f, mass, g);
    ASSERT_TRUE(att.ok);
    const Eigen::Vector3d thrust_dir = f.a_world + Eigen::Vector3d(0.0, 0.0, g);
    EXPECT_LT((att.kinematics.q_world_body * Eigen::Vector3d::UnitZ() - thrust_dir.normalized()).norm(), 1e-14);
    EXPECT_NEAR(common::angleDifference(common::yawOf(att.kinematics.q_world_body), f.yaw_rad), 0.0, 1e-14);
    EXPECT_NEAR(att.thrust_n, mass * thrust_dir.norm(), 1e-13);
    EXPECT_LT((att.kinematics.specific_force_body - Eigen::Vector3d(0.0, 0.0, thrust_dir.norm())).norm(), 1e-13);
  }
}

TEST(FlatnessToAttitude, RatesMatchFiniteDifferencesOfTheAttitude) {
  const ExcitationTrajectory traj = makeTrajectory();
  const double h = 1e-4;
  for (double t : {1.0, 3.3, 7.7, 21.4}) {
    auto attitude = [&traj](double time) { return flatnessToAttitude(traj.evaluate(time), 1.5, kGravity_m_s2); };
    const FlatAttitude at = attitude(t);
    const FlatAttitude minus = attitude(t - h);
    const FlatAttitude plus = attitude(t + h);
    const Eigen::Matrix3d R = at.kinematics.q_world_body.toRotationMatrix();
    const Eigen::Matrix3d R_dot = (plus.kinematics.q_world_body.toRotationMatrix() -
                                   minus.kinematics.q_world_body.toRotationMatrix()) / (2.0 * h);
    // The attitude moves at |ω| ≲ 1 rad/s with frequencies ≲ 3 rad/s, so |R'''| ≲ 30 and
    // the truncation h²/6·30 ≈ 5e-8; rounding ε/h ≈ 2e-12. Tolerance 2e-7.
    EXPECT_LT((common::vee(R.transpose() * R_dot) - at.kinematics.omega_body).norm(), 2e-7) << t;
    const Eigen::Vector3d alpha_numeric = (plus.kinematics.omega_body - minus.kinematics.omega_body) / (2.0 * h);
    EXPECT_LT((alpha_numeric - at.kinematics.alpha_body).norm(), 2e-7) << t;
  }
}

TEST(FlatnessToAttitude, FreeFallIsReportedNotNan) {
  FlatOutput f;
  f.a_world = Eigen::Vector3d(0.0, 0.0, -kGravity_m_s2);
  f.yaw_rad = 0.5;
  const FlatAttitude att = flatnessToAttitude(f, 1.5, kGravity_m_s2);
  EXPECT_FALSE(att.ok);
  EXPECT_TRUE(att.kinematics.q_world_body.coeffs().allFinite());
  EXPECT_TRUE(att.kinematics.omega_body.allFinite());
  EXPECT_EQ(att.thrust_n, 0.0);
}

}  // namespace
}  // namespace quadtrack::sim
