// The IMU-rate odometry between VIO estimates: exact on motion the midpoint rule integrates
// exactly, the same whether or not it was restarted on the way, and careful with its inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/rotation.hpp"
#include "vio/imu_propagator.hpp"

namespace quadtrack::vio {
namespace {

constexpr double kGravity = 9.81;
constexpr std::int64_t kImuPeriodNs = 5'000'000;  // 200 Hz

// A body turning at a constant rate ω (body axes) while its origin accelerates at a constant
// a_world: the gyro reads ω + b_g and the accelerometer Rᵀ(a − g) + b_a. The midpoint rule
// integrates this exactly: R_k f_k = a − g at every reading, so their mean is too, and the
// rotation increment Exp(ω Δt) is exact for a constant rate.
struct ConstantMotion {
  Eigen::Vector3d omega_body{0.3, -0.2, 0.5};
  Eigen::Vector3d a_world{0.4, -0.3, 0.2};
  Eigen::Vector3d v0_world{1.0, 0.5, -0.2};
  Eigen::Vector3d p0_world{2.0, -1.0, 1.5};
  ImuBias bias;

  ConstantMotion() {
    bias.gyroscope = Eigen::Vector3d(0.01, -0.02, 0.005);
    bias.accelerometer = Eigen::Vector3d(0.05, 0.1, -0.08);
  }
  Eigen::Quaterniond attitude(double t_s) const { return common::expQuaternion(omega_body * t_s); }
  common::ImuSample reading(std::int64_t t_ns) const {
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    common::ImuSample sample;
    sample.t_ns = t_ns;
    sample.gyro_imu = omega_body + bias.gyroscope;
    sample.accel_imu = attitude(t_s).inverse() * (a_world - Eigen::Vector3d(0.0, 0.0, -kGravity)) + bias.accelerometer;
    return sample;
  }
  NavState state(double t_s) const {
    NavState s;
    s.p_world_body = p0_world + v0_world * t_s + 0.5 * a_world * t_s * t_s;
    s.v_world = v0_world + a_world * t_s;
    s.q_world_body = attitude(t_s);
    s.bias = bias;
    return s;
  }
};

void expectNear(const NavState& actual, const NavState& expected, double tolerance) {
  EXPECT_LE((actual.p_world_body - expected.p_world_body).norm(), tolerance);
  EXPECT_LE((actual.v_world - expected.v_world).norm(), tolerance);
  EXPECT_LE(actual.q_world_body.angularDistance(expected.q_world_body), tolerance);
}

TEST(ImuPropagator, IntegratesConstantRateAndAccelerationExactly) {
  const ConstantMotion motion;
  ImuPropagator propagator(kGravity);
  propagator.reset(0, motion.state(0.0));
  for (int k = 0; k <= 400; ++k) ASSERT_TRUE(propagator.addImu(motion.reading(k * kImuPeriodNs)));
  // 2 s of readings: only rounding separates the propagation from the motion (1e-9 m is
  // 10⁶ times the rounding of one step and far below any real error).
  const std::optional<PropagatedState> at_end = propagator.stateAt(400 * kImuPeriodNs);
  ASSERT_TRUE(at_end);
  expectNear(at_end->state, motion.state(2.0), 1e-9);
  EXPECT_LT((at_end->omega_body - motion.omega_body).norm(), 1e-12);  // the bias is removed
  // Between two readings the reading is interpolated linearly, off by at most
  // Δt²/8 · |f̈| ≈ 3e-6 s² · |ω|² · 10 m/s² ≈ 1.2e-5 m/s² over half a period: 1e-7 covers it.
  const std::optional<PropagatedState> between = propagator.stateAt(1'002'500'000);
  ASSERT_TRUE(between);
  expectNear(between->state, motion.state(1.0025), 1e-7);
}

TEST(ImuPropagator, RestartingOnTheWayChangesNothing) {
  const ConstantMotion motion;
  ImuPropagator straight(kGravity);
  ImuPropagator restarted(kGravity);
  straight.reset(0, motion.state(0.0));
  restarted.reset(0, motion.state(0.0));
  for (int k = 0; k <= 200; ++k) {
    straight.addImu(motion.reading(k * kImuPeriodNs));
    restarted.addImu(motion.reading(k * kImuPeriodNs));
  }
  // An estimate arrives late for a time between readings (as the VIO's does): the readings
  // after it are replayed from it.
  const std::int64_t estimate_ns = 733'333'333;
  restarted.reset(estimate_ns, motion.state(static_cast<double>(estimate_ns) * 1e-9));
  for (int k = 201; k <= 260; ++k) {
    straight.addImu(motion.reading(k * kImuPeriodNs));
    restarted.addImu(motion.reading(k * kImuPeriodNs));
  }
  // Both agree with the motion to the interpolation error of the reading at the restart
  // (1e-7, as between readings above).
  const std::int64_t query_ns = 260 * kImuPeriodNs;
  expectNear(restarted.stateAt(query_ns)->state, straight.stateAt(query_ns)->state, 1e-7);
  expectNear(restarted.stateAt(query_ns)->state, motion.state(1.3), 1e-7);
}

TEST(ImuPropagator, HoldsPastTheLastReadingAndReturnsTheOriginBeforeIt) {
  const ConstantMotion motion;
  ImuPropagator propagator(kGravity);
  EXPECT_FALSE(propagator.stateAt(0));  // nothing to propagate yet
  propagator.reset(100'000'000, motion.state(0.1));
  for (int k = 0; k <= 40; ++k) propagator.addImu(motion.reading(k * kImuPeriodNs));
  // Before the origin: the origin itself.
  expectNear(propagator.stateAt(50'000'000)->state, motion.state(0.1), 0.0);
  // 10 ms past the last reading (0.2 s): constant velocity and rate from there.
  const PropagatedState last = *propagator.stateAt(200'000'000);
  const PropagatedState held = *propagator.stateAt(210'000'000);
  EXPECT_LT((held.state.p_world_body - (last.state.p_world_body + 0.01 * last.state.v_world)).norm(), 1e-12);
  EXPECT_LT((held.state.v_world - last.state.v_world).norm(), 1e-12);
  EXPECT_NEAR(held.state.q_world_body.angularDistance(last.state.q_world_body), 0.01 * motion.omega_body.norm(), 1e-9);
}

TEST(ImuPropagator, RefusesReadingsOutOfOrderOrNotFinite) {
  const ConstantMotion motion;
  ImuPropagator propagator(kGravity);
  propagator.reset(0, motion.state(0.0));
  ASSERT_TRUE(propagator.addImu(motion.reading(0)));
  ASSERT_TRUE(propagator.addImu(motion.reading(kImuPeriodNs)));
  EXPECT_FALSE(propagator.addImu(motion.reading(kImuPeriodNs)));  // same time
  EXPECT_FALSE(propagator.addImu(motion.reading(0)));             // earlier
  common::ImuSample broken = motion.reading(2 * kImuPeriodNs);
  broken.accel_imu.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(propagator.addImu(broken));
  ASSERT_TRUE(propagator.addImu(motion.reading(2 * kImuPeriodNs)));
  const std::optional<PropagatedState> state = propagator.stateAt(2 * kImuPeriodNs);
  ASSERT_TRUE(state);
  EXPECT_TRUE(state->state.p_world_body.allFinite());
  expectNear(state->state, motion.state(0.01), 1e-12);
}

}  // namespace
}  // namespace quadtrack::vio
