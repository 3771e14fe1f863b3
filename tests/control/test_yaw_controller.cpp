#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "common/angles.hpp"
#include "common/rotation.hpp"
#include "control/closed_loop.hpp"
#include "control/yaw_controller.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::control {
namespace {

using test::kEps;
using test::kNaN;
using test::kPi;

using test::ClosedLoop;
using test::kControlPeriod_s;

// ---------------------------------------------------------------------------------------
// Options and the PD law
// ---------------------------------------------------------------------------------------

TEST(YawControllerOptions, DefaultsValidAndBadOnesNamed) {
  YawControllerOptions o;
  std::string error;
  EXPECT_TRUE(o.isValid(&error)) << error;
  o.proportional_gain_1_s = -1.0;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("proportional_gain_1_s"), std::string::npos);
  o = {};
  o.derivative_gain = kNaN;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("derivative_gain"), std::string::npos);
  o = {};
  o.max_yaw_rate_rad_s = 0.0;
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("max_yaw_rate_rad_s"), std::string::npos);
  o = {};
  o.derivative_cutoff_hz = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(o.isValid(&error));
  EXPECT_NE(error.find("derivative_cutoff_hz"), std::string::npos);
  EXPECT_FALSE(o.isValid(nullptr));
}

TEST(YawController, FirstUpdateIsThePdLaw) {
  YawController controller;
  const YawControllerOptions& o = controller.options();
  // e = 0.2, ė = 0.3 − 0.1: r = 0.3 + 2.5 · 0.2 + 0.6 · 0.2 = 0.92 rad/s, a few roundings.
  const double r = controller.update(0.5, 0.1, 0.7, 0.3, kControlPeriod_s);
  EXPECT_NEAR(r, 0.3 + o.proportional_gain_1_s * 0.2 + o.derivative_gain * 0.2, 4.0 * kEps);
  EXPECT_NEAR(r, 0.92, 1e-15);
}

TEST(YawController, ClipsToTheRateLimit) {
  YawController controller;
  const double r_max = controller.options().max_yaw_rate_rad_s;
  EXPECT_EQ(controller.update(0.0, 0.0, 2.0, 0.0, kControlPeriod_s), r_max);
  controller.reset();
  EXPECT_EQ(controller.update(0.0, 0.0, -2.0, 0.0, kControlPeriod_s), -r_max);
  controller.reset();
  EXPECT_EQ(controller.update(0.0, 0.0, 0.0, 5.0, kControlPeriod_s), r_max);  // a fast reference too
}

TEST(YawController, TurnsTheShortWayAcrossPi) {
  YawController controller;
  const double k_p = controller.options().proportional_gain_1_s;
  // From 3.0 to −3.0 rad is +0.283 rad through π, not −6 rad.
  const double short_way = 2.0 * kPi - 6.0;
  EXPECT_NEAR(controller.update(3.0, 0.0, -3.0, 0.0, kControlPeriod_s), k_p * short_way, 1e-14);
  controller.reset();
  EXPECT_NEAR(controller.update(-3.0, 0.0, 3.0, 0.0, kControlPeriod_s), -k_p * short_way, 1e-14);
  controller.reset();
  // Unwrapped inputs mean the same headings.
  EXPECT_NEAR(controller.update(3.0 + 4.0 * kPi, 0.0, -3.0 - 2.0 * kPi, 0.0, kControlPeriod_s), k_p * short_way, 1e-13);
}

TEST(YawController, DerivativeIsLowPassedAndDtZeroHoldsIt) {
  YawController controller;
  const YawControllerOptions& o = controller.options();
  const double dt = kControlPeriod_s;
  const double beta = dt / (dt + 1.0 / (2.0 * kPi * o.derivative_cutoff_hz));
  // Start with ė = 0, then a rate error of 1 rad/s: the filter moves by β per period.
  EXPECT_EQ(controller.update(0.0, 0.0, 0.0, 0.0, dt), 0.0);
  EXPECT_NEAR(controller.update(0.0, -1.0, 0.0, 0.0, dt), o.derivative_gain * beta, 1e-15);
  EXPECT_NEAR(controller.update(0.0, -1.0, 0.0, 0.0, dt), o.derivative_gain * (1.0 - (1.0 - beta) * (1.0 - beta)),
              1e-15);
  // dt = 0 or NaN cannot advance the filter.
  const double held = o.derivative_gain * (1.0 - (1.0 - beta) * (1.0 - beta));
  EXPECT_NEAR(controller.update(0.0, 0.0, 0.0, 0.0, 0.0), held, 1e-15);
  EXPECT_NEAR(controller.update(0.0, 0.0, 0.0, 0.0, kNaN), held, 1e-15);
  // reset() starts the filter at the next ė.
  controller.reset();
  EXPECT_NEAR(controller.update(0.0, -1.0, 0.0, 0.0, dt), o.derivative_gain, 1e-15);
}

TEST(YawController, NonFiniteInputHoldsTheHeadingAndLeavesTheFilter) {
  YawController controller;
  EXPECT_EQ(controller.update(kNaN, 0.0, 0.0, 0.0, kControlPeriod_s), 0.0);
  EXPECT_EQ(controller.update(0.0, std::numeric_limits<double>::infinity(), 0.0, 0.0, kControlPeriod_s), 0.0);
  EXPECT_EQ(controller.update(0.0, 0.0, kNaN, 0.0, kControlPeriod_s), 0.0);
  EXPECT_EQ(controller.update(0.0, 0.0, 0.0, kNaN, kControlPeriod_s), 0.0);
  // None of them started the filter: this is still a first update.
  const double r = controller.update(0.5, 0.1, 0.7, 0.3, kControlPeriod_s);
  YawController fresh;
  EXPECT_EQ(r, fresh.update(0.5, 0.1, 0.7, 0.3, kControlPeriod_s));
}

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

TEST(YawTowards, PointsAlongTheHorizontalOffset) {
  const Eigen::Vector3d uav(1.0, 1.0, 0.8);
  EXPECT_NEAR(yawTowards(uav, Eigen::Vector3d(2.0, 2.0, 0.2), 0.0, 0.1), 0.25 * kPi, 1e-15);
  EXPECT_NEAR(yawTowards(uav, Eigen::Vector3d(0.0, 1.0, 5.0), 0.0, 0.1), kPi, 1e-15);  // height ignored
  EXPECT_NEAR(yawTowards(uav, Eigen::Vector3d(1.0, -1.0, 0.2), 0.0, 0.1), -0.5 * kPi, 1e-15);
  // Right above the target: the fallback.
  EXPECT_EQ(yawTowards(uav, Eigen::Vector3d(1.05, 0.97, 0.2), 0.4, 0.1), 0.4);
  EXPECT_EQ(yawTowards(uav, Eigen::Vector3d(kNaN, 0.0, 0.0), 0.4, 0.1), 0.4);
  EXPECT_EQ(yawTowards(uav, Eigen::Vector3d(2.0, 2.0, 0.2), 0.4, kNaN), 0.4);
}

TEST(YawRateOf, IsTheDerivativeOfTheYaw) {
  // A generic tilted attitude and rate; central difference of yawOf along q ⊗ Exp(ω t):
  // truncation h²|ψ'''|/6 with |ψ'''| ~ |ω|³ ≈ 2, h = 1e-5: 3e-11; rounding ε/h = 2e-11.
  const Eigen::Quaterniond q = common::expQuaternion(Eigen::Vector3d(0.3, -0.4, 1.2));
  const Eigen::Vector3d omega(0.7, -0.5, 0.9);
  const double h = 1e-5;
  const double numeric = common::angleDifference(common::yawOf(common::integrateBodyRate(q, omega, h)),
                                                 common::yawOf(common::integrateBodyRate(q, omega, -h))) /
                         (2.0 * h);
  EXPECT_NEAR(yawRateOf(q, omega), numeric, 1e-9);
  // Level, ψ̇ is the body z rate.
  EXPECT_NEAR(yawRateOf(common::yawQuaternion(2.0), Eigen::Vector3d(0.3, 0.2, 0.8)), 0.8, 1e-15);
  // Pitched 90°, where yaw is undefined: the world z rate, finite.
  const Eigen::Quaterniond up(Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(yawRateOf(up, omega), (up * omega).z(), 1e-15);
}

// ---------------------------------------------------------------------------------------
// Closed loop with the simulator's yaw axis
// ---------------------------------------------------------------------------------------

struct YawStepLog {
  double integrated_error_s = 0.0;  ///< ∫ e(t)/e₀ dt
  double overshoot_rad = 0.0;       ///< largest travel past the reference
  double turned_rad = 0.0;          ///< total signed rotation
  double max_command_rad_s = 0.0;
  double final_error_rad = 0.0;
};

// Hover at 1 m with the heading stepped from start_yaw to goal_yaw, for duration_s.
YawStepLog runYawStep(double start_yaw, double goal_yaw, double duration_s) {
  const sim::QuadrotorParameters parameters;
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  ClosedLoop loop(sim::hoverState(parameters, p, start_yaw));
  const test::ReferenceFunction reference = test::hoverReference(p, goal_yaw);
  const double e0 = common::angleDifference(goal_yaw, start_yaw);
  YawStepLog log;
  double previous_yaw = start_yaw;
  double previous_fraction = 1.0;
  while (loop.time_s() < duration_s) {
    loop.step(reference);
    const double yaw = common::yawOf(loop.state().q_world_body);
    const double fraction = common::angleDifference(goal_yaw, yaw) / e0;
    log.integrated_error_s += 0.5 * (previous_fraction + fraction) * kControlPeriod_s;  // trapezoid
    log.overshoot_rad = std::max(log.overshoot_rad, -fraction * std::abs(e0));
    log.turned_rad += common::angleDifference(yaw, previous_yaw);
    log.max_command_rad_s = std::max(log.max_command_rad_s, std::abs(loop.lastYawRateCommand()));
    previous_yaw = yaw;
    previous_fraction = fraction;
  }
  log.final_error_rad = common::angleDifference(goal_yaw, previous_yaw);
  return log;
}

TEST(YawControllerClosedLoop, SmallStepHasTheDesignTimeConstant) {
  const YawControllerOptions o;
  const sim::AttitudeControllerOptions inner;
  // Whatever the inner loop H(s) from r to ψ̇, the closed loop ψ/ψ_ref = H K_p / (s(1 + H K_d)
  // + H K_p) has ∫(1 − ψ/ψ_ref) dt = (1/H(0) + K_d)/K_p: the sum of its time constants. Here
  // H(0) = 1 + K_att,z (T + h)/2 (the attitude loop's P on the heading setpoint's mean lead,
  // see the geometric controller's circle test) = 1.009, so 0.636 s instead of (1 + K_d)/K_p =
  // 0.64 s. A 0.1 rad step asks 0.25 rad/s, within the yaw torque the mixer has at hover, so the
  // loop is linear; the trapezoid on 5 ms samples of a 0.6 s decay is exact to ~1e-5 s.
  const double dc_gain = 1.0 + inner.attitude_gain_1_s.z() * (kControlPeriod_s + 1e-3) / 2.0;
  const double expected_s = (1.0 / dc_gain + o.derivative_gain) / o.proportional_gain_1_s;
  const YawStepLog log = runYawStep(0.0, 0.1, 8.0);
  EXPECT_NEAR(log.integrated_error_s, expected_s, 0.01 * expected_s);
  // With the simulator's PI yaw rate loop (12 1/s, 24 1/s², torque inverted exactly), r → ψ̇ is
  // H = (12 s + 24)/(s² + 12 s + 24) and the loop's poles are the roots of s³ + 19.2 s² +
  // 68.4 s + 60: real, at −1.36, −2.97, −14.9 rad/s. No oscillation: overshoot below 1 % of
  // the step; the slowest pole leaves 0.1 rad · e^{−1.36 · 8} ≈ 2e-6 rad at 8 s.
  EXPECT_LT(log.overshoot_rad, 1e-3);
  EXPECT_NEAR(log.final_error_rad, 0.0, 1e-5);
  RecordProperty("yaw_step_time_constant_s", std::to_string(log.integrated_error_s));
  std::printf("0.1 rad yaw step: integral of e/e0 %.4f s (design %.4f s), overshoot %.1e rad\n",
              log.integrated_error_s, expected_s, log.overshoot_rad);
}

TEST(YawControllerClosedLoop, LargeStepIsRateLimitedAndSettles) {
  const YawControllerOptions o;
  // K_p · 1.5 rad = 3.75 rad/s is asked: the command sits at r_max until K_p e − K_d ψ̇ < r_max
  // (e ≈ 0.9 rad at 0.6 s), then the slowest pole takes over: 0.9 e^{−1.36 · 5.4} = 6e-4 rad at 6 s.
  const YawStepLog log = runYawStep(0.0, 1.5, 6.0);
  EXPECT_LE(log.max_command_rad_s, o.max_yaw_rate_rad_s);
  EXPECT_LT(log.overshoot_rad, 0.015);  // 1 % of the step
  EXPECT_NEAR(log.final_error_rad, 0.0, 1e-3);
  std::printf("1.5 rad yaw step: overshoot %.1e rad, error at 6 s %.1e rad\n", log.overshoot_rad, log.final_error_rad);
}

TEST(YawControllerClosedLoop, TurnsTheShortWayAcrossPi) {
  const YawStepLog log = runYawStep(3.0, -3.0, 6.0);
  // +0.283 rad through π, as the 0.28 rad step it is (0.283 e^{−1.36 · 6} ≈ 8e-5 rad left at
  // 6 s); the long way round would have turned −6 rad.
  EXPECT_NEAR(log.turned_rad, 2.0 * kPi - 6.0, 1e-3);
  EXPECT_NEAR(log.final_error_rad, 0.0, 1e-3);
  EXPECT_LT(log.overshoot_rad, 3e-3);  // 1 % of the step
  std::printf("3.0 -> -3.0 rad: turned %+.4f rad, error at 6 s %.1e rad\n", log.turned_rad, log.final_error_rad);
}

}  // namespace
}  // namespace quadtrack::control
