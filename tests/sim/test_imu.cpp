#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "common/rotation.hpp"
#include "sim/excitation_trajectory.hpp"
#include "sim/imu_model.hpp"
#include "sim/quadrotor.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::sim {
namespace {

using test::kEps;
using test::kPi;

const Eigen::Vector3d kGravityWorld(0.0, 0.0, -kGravity_m_s2);

std::int64_t sampleTimeNs(int k, double rate_hz) { return std::llround(k * 1e9 / rate_hz); }

// A mounting with both a rotation and a lever arm, so every term of the model matters.
Eigen::Isometry3d tiltedMount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(-0.5 * kPi, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.12, 0.03, -0.05);
  return T;
}

BodyKinematics atRestLevel() {
  BodyKinematics k;
  k.specific_force_body = Eigen::Vector3d(0.0, 0.0, kGravity_m_s2);
  return k;
}

TEST(ImuParameters, DefaultsAreValidAndMatchTheBmi055Datasheet) {
  const ImuParameters p;
  std::string error;
  EXPECT_TRUE(p.isValid(&error)) << error;
  EXPECT_NEAR(p.gyroscope_noise_density, 0.014 * kPi / 180.0, 1e-6);   // 0.014 °/s/√Hz
  EXPECT_NEAR(p.accelerometer_noise_density, 150e-6 * 9.80665, 1e-5);  // 150 µg/√Hz
  EXPECT_EQ(p.rate_hz, 200.0);
}

TEST(ImuParameters, RejectsBadValuesNamingTheField) {
  std::string error;
  ImuParameters p;
  p.gyroscope_noise_density = -1.0;
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("gyroscope_noise_density"), std::string::npos);
  p = {};
  p.rate_hz = 0.0;
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("rate_hz"), std::string::npos);
  p = {};
  p.T_body_imu.linear() = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();  // a reflection
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("T_body_imu"), std::string::npos);
  p = {};
  p.accelerometer_random_walk = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(p.isValid(&error));
  EXPECT_NE(error.find("accelerometer_random_walk"), std::string::npos);
}

TEST(IdealImuSample, LeverArmAndMountingOfKnownMotions) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // IMU x along body y
  T.translation() = Eigen::Vector3d(0.12, 0.0, 0.0);
  // Spinning at 2 rad/s about z: the centripetal −ω²r = (−0.48, 0, 0) in body axes, which
  // the IMU, turned +90° about z, sees along its +y.
  BodyKinematics spin = atRestLevel();
  spin.omega_body = Eigen::Vector3d(0.0, 0.0, 2.0);
  ImuSample s = idealImuSample(7, T, spin);
  EXPECT_EQ(s.t_ns, 7);
  EXPECT_LT((s.accel_imu - Eigen::Vector3d(0.0, 0.48, kGravity_m_s2)).norm(), 1e-14);
  EXPECT_LT((s.gyro_imu - Eigen::Vector3d(0.0, 0.0, 2.0)).norm(), 1e-15);
  // Angular acceleration 3 rad/s² about z: tangential α × r = (0, 0.36, 0) in body axes,
  // along the IMU's +x.
  BodyKinematics spin_up = atRestLevel();
  spin_up.alpha_body = Eigen::Vector3d(0.0, 0.0, 3.0);
  s = idealImuSample(0, T, spin_up);
  EXPECT_LT((s.accel_imu - Eigen::Vector3d(0.36, 0.0, kGravity_m_s2)).norm(), 1e-14);
}

// Truth of the IMU frame along the excitation flight: pose and velocity of the IMU origin.
struct ImuFrameTruth {
  BodyKinematics body;
  Eigen::Vector3d p_world_imu;
  Eigen::Vector3d v_world_imu;
  Eigen::Quaterniond q_world_imu;
};

ImuFrameTruth imuTruth(const ExcitationTrajectory& traj, double t, const Eigen::Isometry3d& T_body_imu) {
  const FlatOutput f = traj.evaluate(t);
  const FlatAttitude att = flatnessToAttitude(f, 1.5, kGravity_m_s2);
  EXPECT_TRUE(att.ok);
  ImuFrameTruth truth;
  truth.body = att.kinematics;
  const Eigen::Matrix3d R = att.kinematics.q_world_body.toRotationMatrix();
  const Eigen::Vector3d& r = T_body_imu.translation();
  truth.p_world_imu = f.p_world + R * r;
  truth.v_world_imu = f.v_world + R * att.kinematics.omega_body.cross(r);
  truth.q_world_imu = att.kinematics.q_world_body * Eigen::Quaterniond(T_body_imu.linear());
  return truth;
}

// Strapdown state of the IMU frame and its derivative for one IMU sample.
struct Strapdown {
  Eigen::Vector3d p, v;
  Eigen::Vector4d q;  // coefficients x y z w, integrated as a vector and renormalised per step
};
Strapdown strapdownRate(const Strapdown& y, const ImuSample& s) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(y.q(3), y.q(0), y.q(1), y.q(2)).normalized();
  const Eigen::Quaterniond q_dot_half = Eigen::Quaterniond(y.q(3), y.q(0), y.q(1), y.q(2)) *
                                        Eigen::Quaterniond(0.0, s.gyro_imu.x(), s.gyro_imu.y(), s.gyro_imu.z());
  return {y.v, q * s.accel_imu + kGravityWorld, 0.5 * q_dot_half.coeffs()};
}
Strapdown axpy(const Strapdown& y, double a, const Strapdown& k) { return {y.p + a * k.p, y.v + a * k.v, y.q + a * k.q}; }

TEST(ImuSimulator, NoiseFreeSamplesIntegrateBackToTheTrajectory) {
  // Truth: the analytic excitation flight (exact specific force, rate and angular
  // acceleration by flatness), with the IMU on a tilted mount with a lever arm.
  const ExcitationTrajectory traj = *ExcitationTrajectory::create(ExcitationOptions{}, nullptr);
  ImuParameters params;
  params.T_body_imu = tiltedMount();
  params.noise_enabled = false;
  ImuSimulator imu(params, 1);
  const int n = 2001;  // 10 s at 200 Hz
  std::vector<ImuSample> samples;
  for (int k = 0; k < n; ++k) samples.push_back(imu.sample(sampleTimeNs(k, params.rate_hz), imuTruth(traj, k / params.rate_hz, params.T_body_imu).body));

  // Classical RK4 over pairs of samples, H = 2/rate = 10 ms: sample k at the start, k + 1 at
  // the midpoint, k + 2 at the end. Its global error is O(H⁴): the motion's frequencies are
  // ≲ 2 rad/s, so the fifth derivatives are ≲ 2⁵ × (amplitude ≲ 1) and the error per step
  // ≈ H⁵/2880 · 32 ≈ 1e-12; through gravity a rotation error δθ becomes 9.8 δθ m/s² and is
  // integrated twice over 10 s (×50 s²), so the position error stays ≲ 1000 · 1e-12 · 500
  // ≈ 5e-7 m, far below 1 mm.
  const ImuFrameTruth start = imuTruth(traj, 0.0, params.T_body_imu);
  Strapdown y{start.p_world_imu, start.v_world_imu, start.q_world_imu.coeffs()};
  const double H = 2.0 / params.rate_hz;
  double max_error_m = 0.0;
  for (int k = 0; k + 2 < n; k += 2) {
    const Strapdown k1 = strapdownRate(y, samples[k]);
    const Strapdown k2 = strapdownRate(axpy(y, 0.5 * H, k1), samples[k + 1]);
    const Strapdown k3 = strapdownRate(axpy(y, 0.5 * H, k2), samples[k + 1]);
    const Strapdown k4 = strapdownRate(axpy(y, H, k3), samples[k + 2]);
    y.p += H / 6.0 * (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p);
    y.v += H / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
    y.q += H / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
    y.q.normalize();
    const ImuFrameTruth truth = imuTruth(traj, (k + 2) / params.rate_hz, params.T_body_imu);
    max_error_m = std::max(max_error_m, (y.p - truth.p_world_imu).norm());
  }
  const ImuFrameTruth end = imuTruth(traj, (n - 1) / params.rate_hz, params.T_body_imu);
  EXPECT_LT(max_error_m, 1e-3);
  EXPECT_GT((end.p_world_imu - start.p_world_imu).norm(), 0.3);  // it did fly somewhere
  RecordProperty("strapdown_max_position_error_m", std::to_string(max_error_m));
  std::printf("strapdown over 10 s: max position error %.3e m\n", max_error_m);
}

TEST(ImuSimulator, MatchesTheQuadrotorDynamicsThroughItsLeverArm) {
  // An independent route to the IMU truth: the second difference of the IMU origin's
  // position along the integrated dynamics, and the first difference of its attitude.
  const QuadrotorDynamics dynamics;
  const QuadrotorParameters& p = dynamics.parameters();
  QuadrotorState s0 = hoverState(p, Eigen::Vector3d(0.0, 0.0, 1.0), 0.4);
  s0.v_world = Eigen::Vector3d(0.5, -0.2, 0.1);
  s0.q_world_body = common::expQuaternion(Eigen::Vector3d(0.25, -0.1, 0.4));
  s0.omega_body = Eigen::Vector3d(1.0, -0.8, 1.2);
  s0.rotor_speeds = Eigen::Vector4d(760.0, 640.0, 700.0, 690.0);  // held: no motor transient
  const Eigen::Vector4d commands = s0.rotor_speeds;
  const double h = 5e-4;
  const QuadrotorState s1 = dynamics.step(s0, commands, h);
  const QuadrotorState s2 = dynamics.step(s1, commands, h);
  const Eigen::Isometry3d T_body_imu = tiltedMount();
  auto p_imu = [&T_body_imu](const QuadrotorState& s) { return Eigen::Vector3d(s.p_world + s.q_world_body * T_body_imu.translation()); };
  auto R_imu = [&T_body_imu](const QuadrotorState& s) { return Eigen::Matrix3d(s.q_world_body.toRotationMatrix() * T_body_imu.linear()); };
  const ImuSample sample = idealImuSample(0, T_body_imu, bodyKinematics(s1, dynamics.derivatives(s1, commands)));
  // Second difference: truncation h²/12·|p⁽⁴⁾|. The thrust (≈ g) turns with the body, so
  // |p⁽⁴⁾| ≲ g(|ω|² + |α|) ≈ 9.8·(1.8² + 5.7) ≈ 90 m/s⁴ (the lever-arm terms add < 2):
  // ≤ 2e-6 at h = 5e-4; rounding 4ε·|p|/h² ≈ 4e-9. Tolerance 1e-5.
  const Eigen::Vector3d a_imu_numeric = (p_imu(s2) - 2.0 * p_imu(s1) + p_imu(s0)) / (h * h);
  EXPECT_LT((R_imu(s1) * sample.accel_imu + kGravityWorld - a_imu_numeric).norm(), 1e-5);
  // Central difference of R: truncation h²/6·|R'''|, |R'''| ≲ |ω|³ + 3|ω||α| ≈ 37 1/s³:
  // ≤ 2e-6. Tolerance 1e-5.
  const Eigen::Vector3d gyro_numeric = common::vee(R_imu(s1).transpose() * (R_imu(s2) - R_imu(s0)) / (2.0 * h));
  EXPECT_LT((gyro_numeric - sample.gyro_imu).norm(), 1e-5);
  // Not vacuous: the lever-arm terms are far larger than the tolerance.
  const Eigen::Vector3d& r = T_body_imu.translation();
  EXPECT_GT((s1.omega_body.cross(s1.omega_body.cross(r))).norm(), 0.05);
}

// Sample statistics of n samples of a static IMU, per axis of accel and gyro, minus truth.
struct Residuals {
  std::vector<Eigen::Vector3d> gyro, accel;
};
Residuals staticResiduals(const ImuParameters& params, std::uint64_t seed, int n) {
  ImuSimulator imu(params, seed);
  const BodyKinematics truth = atRestLevel();
  const ImuSample ideal = idealImuSample(0, params.T_body_imu, truth);
  Residuals r;
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.sample(sampleTimeNs(k, params.rate_hz), truth);
    r.gyro.push_back(s.gyro_imu - ideal.gyro_imu);
    r.accel.push_back(s.accel_imu - ideal.accel_imu);
  }
  return r;
}

TEST(ImuSimulator, WhiteNoiseHasTheDiscreteStandardDeviation) {
  ImuParameters params;
  params.gyroscope_random_walk = 0.0;
  params.accelerometer_random_walk = 0.0;
  const int n = 20000;
  const Residuals r = staticResiduals(params, 5, n);
  const double sqrt_rate = std::sqrt(params.rate_hz);
  // For Gaussian samples, (n−1)s²/σ² ~ χ²(n−1), so s/σ has standard deviation ≈ 1/√(2n) =
  // 0.005 at n = 20000: a 5 % tolerance is 10 standard deviations (P ≈ 1e-23 per axis).
  // The mean has σ/√n = 0.7 % of σ: 5σ/√n bounds it.
  for (int axis = 0; axis < 3; ++axis) {
    for (const auto& [samples, sigma_c] : {std::pair{&r.gyro, params.gyroscope_noise_density},
                                           std::pair{&r.accel, params.accelerometer_noise_density}}) {
      double sum = 0.0;
      double sum_sq = 0.0;
      for (const Eigen::Vector3d& e : *samples) {
        sum += e(axis);
        sum_sq += e(axis) * e(axis);
      }
      const double mean = sum / n;
      const double std_dev = std::sqrt((sum_sq - n * mean * mean) / (n - 1));
      const double sigma_d = sigma_c * sqrt_rate;
      EXPECT_NEAR(std_dev / sigma_d, 1.0, 0.05) << "axis " << axis;
      EXPECT_LT(std::abs(mean), 5.0 * sigma_d / std::sqrt(n));
    }
  }
}

TEST(ImuSimulator, AveragedWhiteNoiseFallsLikeOneOverTau) {
  // Allan-style: the mean of m samples (τ = m/rate) has variance σ_d²/m = σ_c²/τ.
  ImuParameters params;
  params.gyroscope_random_walk = 0.0;
  params.accelerometer_random_walk = 0.0;
  const int n = 200000;
  const int m = 100;
  const Residuals r = staticResiduals(params, 9, n);
  double sum_sq = 0.0;
  int count = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int start = 0; start + m <= n; start += m) {
      double mean = 0.0;
      for (int k = start; k < start + m; ++k) mean += r.accel[k](axis);
      mean /= m;
      sum_sq += mean * mean;
      ++count;
    }
  }
  const double tau_s = m / params.rate_hz;
  const double expected = params.accelerometer_noise_density * params.accelerometer_noise_density / tau_s;
  // 6000 zero-mean averages: the variance estimate has relative σ √(2/6000) = 1.8 %; 10 % is > 5σ.
  EXPECT_NEAR(sum_sq / count / expected, 1.0, 0.10);
}

TEST(ImuSimulator, BiasRandomWalkVarianceGrowsLinearly) {
  ImuParameters params;
  params.gyroscope_noise_density = 0.0;  // only the walk: the residual is the bias itself
  params.accelerometer_noise_density = 0.0;
  const int n = 200000;  // 1000 s
  const Residuals r = staticResiduals(params, 13, n);
  const double dt = 1.0 / params.rate_hz;
  // Non-overlapping increments over m samples have variance σ_b²·m·Δt (independent steps).
  // Pooling 3 axes gives K = 3n/m increments: relative σ of the estimate √(2/K), at most
  // 1.8 % (m = 100), so 10 % is > 5σ.
  for (int m : {1, 10, 100}) {
    for (const auto& [samples, sigma_b] : {std::pair{&r.gyro, params.gyroscope_random_walk},
                                           std::pair{&r.accel, params.accelerometer_random_walk}}) {
      double sum_sq = 0.0;
      int count = 0;
      for (int axis = 0; axis < 3; ++axis) {
        for (int k = 0; k + m < n; k += m) {
          const double d = (*samples)[k + m](axis) - (*samples)[k](axis);
          sum_sq += d * d;
          ++count;
        }
      }
      const double expected = sigma_b * sigma_b * m * dt;
      EXPECT_NEAR(sum_sq / count / expected, 1.0, 0.10) << "lag " << m;
    }
  }
}

TEST(ImuSimulator, SameSeedSameSamplesDifferentSeedDifferent) {
  const ImuParameters params;
  ImuSimulator a(params, 42);
  ImuSimulator b(params, 42);
  ImuSimulator c(params, 43);
  const BodyKinematics truth = atRestLevel();
  int differing = 0;
  for (int k = 0; k < 1000; ++k) {
    const ImuSample sa = a.sample(sampleTimeNs(k, 200.0), truth);
    const ImuSample sb = b.sample(sampleTimeNs(k, 200.0), truth);
    const ImuSample sc = c.sample(sampleTimeNs(k, 200.0), truth);
    ASSERT_EQ(sa.accel_imu, sb.accel_imu);
    ASSERT_EQ(sa.gyro_imu, sb.gyro_imu);
    ASSERT_EQ(sa.t_ns, sb.t_ns);
    if (sa.accel_imu != sc.accel_imu && sa.gyro_imu != sc.gyro_imu) ++differing;
  }
  EXPECT_EQ(differing, 1000);
  EXPECT_EQ(a.gyroscopeBias(), b.gyroscopeBias());
  EXPECT_NE(a.gyroscopeBias(), c.gyroscopeBias());
}

TEST(ImuSimulator, NoiseSwitchedOffLeavesTruthPlusInitialBias) {
  ImuParameters params;
  params.T_body_imu = tiltedMount();
  params.noise_enabled = false;
  params.initial_gyroscope_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  params.initial_accelerometer_bias = Eigen::Vector3d(-0.1, 0.05, 0.2);
  ImuSimulator imu(params, 3);
  BodyKinematics truth = atRestLevel();
  truth.omega_body = Eigen::Vector3d(0.3, -0.2, 0.9);
  truth.alpha_body = Eigen::Vector3d(1.0, 0.5, -0.7);
  const ImuSample ideal = idealImuSample(0, params.T_body_imu, truth);
  for (int k = 0; k < 100; ++k) {
    const ImuSample s = imu.sample(0, truth);
    ASSERT_EQ(s.gyro_imu, ideal.gyro_imu + params.initial_gyroscope_bias);
    ASSERT_EQ(s.accel_imu, ideal.accel_imu + params.initial_accelerometer_bias);
  }
  EXPECT_EQ(imu.gyroscopeBias(), params.initial_gyroscope_bias);
}

// The axes' sensitivities: a reading is M · (true value) + bias, so a 1 % scale error on x
// and a 2 mrad coupling of y into x show up exactly as such.
TEST(ImuSimulator, SensitivitiesScaleAndCoupleTheAxes) {
  ImuParameters params;
  params.noise_enabled = false;
  params.T_body_imu = Eigen::Isometry3d::Identity();  // no lever arm: the true value is the body's
  params.initial_accelerometer_bias = Eigen::Vector3d(0.1, 0.0, 0.0);
  params.accelerometer_sensitivity(0, 0) = 1.01;
  params.accelerometer_sensitivity(0, 1) = 0.002;
  params.gyroscope_sensitivity(2, 2) = 0.995;
  ImuSimulator imu(params, 1);
  BodyKinematics truth;
  truth.specific_force_body = Eigen::Vector3d(1.0, 2.0, 9.81);
  truth.omega_body = Eigen::Vector3d(0.1, 0.2, 0.5);
  const ImuSample s = imu.sample(0, truth);
  EXPECT_NEAR(s.accel_imu.x(), 1.01 * 1.0 + 0.002 * 2.0 + 0.1, 1e-12);
  EXPECT_NEAR(s.accel_imu.y(), 2.0, 1e-12);
  EXPECT_NEAR(s.gyro_imu.z(), 0.995 * 0.5, 1e-12);
  params.gyroscope_sensitivity(1, 1) = -1.0;  // an axis reversed is not a sensitivity
  std::string error;
  EXPECT_FALSE(params.isValid(&error));
  EXPECT_NE(error.find("gyroscope_sensitivity"), std::string::npos) << error;
}

// ---------------------------------------------------------------------------------------
// Rotor vibration

/// Parameters of a noise-free IMU shaken by rotors hovering at 700 rad/s.
ImuParameters shakenImu(double acceleration_rms, double angular_rate_rms) {
  ImuParameters params;
  params.noise_enabled = false;
  params.vibration.acceleration_rms = acceleration_rms;
  params.vibration.angular_rate_rms = angular_rate_rms;
  params.vibration.hover_rotor_speed = 700.0;
  return params;
}

// At hover the vibration has the RMS it was given: four rotors at slightly different
// speeds (their cross terms average out over 20 s; they beat at ≤ 2.4 Hz, so 50 beats).
TEST(RotorVibration, HasItsRmsAtHover) {
  const ImuParameters params = shakenImu(1.3, 0.1);
  ImuSimulator imu(params, 5);
  const Eigen::Vector4d speeds(695.0, 700.0, 705.0, 710.0);
  const ImuSample ideal = idealImuSample(0, params.T_body_imu, atRestLevel());
  double accel_sq = 0.0, gyro_sq = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.sample(sampleTimeNs(k, params.rate_hz), atRestLevel(), speeds);
    accel_sq += (s.accel_imu - ideal.accel_imu).squaredNorm();
    gyro_sq += (s.gyro_imu - ideal.gyro_imu).squaredNorm();
  }
  // Speeds within 1.5 % of hover: the RMS scales as speed², within 3 %; 5 % for the averaging.
  EXPECT_NEAR(std::sqrt(accel_sq / n), 1.3, 0.05 * 1.3);
  EXPECT_NEAR(std::sqrt(gyro_sq / n), 0.1, 0.05 * 0.1);
}

// The vibration lies at the rotor frequency as the 200 Hz IMU samples it: one rotor at
// 700 rad/s (111.4 Hz) folds to 200 − 111.4 = 88.6 Hz, where the spectrum peaks.
TEST(RotorVibration, PeaksAtTheAliasedRotorFrequency) {
  const ImuParameters params = shakenImu(1.0, 0.0);
  ImuSimulator imu(params, 9);
  const double rotor_hz = 700.0 / (2.0 * kPi);
  const double alias_hz = params.rate_hz - rotor_hz;
  const int n = 2000;  // 10 s: 0.1 Hz bins
  std::vector<Eigen::Vector3d> x(n);
  const Eigen::Vector3d gravity = idealImuSample(0, params.T_body_imu, atRestLevel()).accel_imu;
  for (int k = 0; k < n; ++k) {
    x[k] = imu.sample(sampleTimeNs(k, params.rate_hz), atRestLevel(), Eigen::Vector4d(700.0, 0.0, 0.0, 0.0)).accel_imu -
           gravity;
  }
  // The power summed over the three axes (the rotor shakes along a random direction).
  double best_power = 0.0, best_hz = 0.0;
  for (int bin = 1; bin < n / 2; ++bin) {
    Eigen::Vector3d re = Eigen::Vector3d::Zero(), im = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      re += x[k] * std::cos(2.0 * kPi * bin * k / n);
      im -= x[k] * std::sin(2.0 * kPi * bin * k / n);
    }
    const double power = re.squaredNorm() + im.squaredNorm();
    if (power > best_power) best_power = power, best_hz = bin * params.rate_hz / n;
  }
  EXPECT_NEAR(best_hz, alias_hz, 0.1);
}

// Off (the bare IMU's default), or with the rotors stopped, the readings are those without
// rotor speeds; on, the noise stream is unchanged: the difference is the vibration alone.
TEST(RotorVibration, OffByDefaultAndApartFromTheNoise) {
  ImuParameters bare;
  EXPECT_FALSE(bare.vibration.enabled());
  ImuSimulator a(bare, 4), b(bare, 4);
  const Eigen::Vector4d hover = Eigen::Vector4d::Constant(700.0);
  for (int k = 0; k < 50; ++k) {
    const ImuSample with = a.sample(sampleTimeNs(k, 200.0), atRestLevel(), hover);
    const ImuSample without = b.sample(sampleTimeNs(k, 200.0), atRestLevel());
    ASSERT_EQ(with.accel_imu, without.accel_imu);
    ASSERT_EQ(with.gyro_imu, without.gyro_imu);
  }
  ImuParameters shaken = bare;
  shaken.vibration = shakenImu(1.3, 0.1).vibration;
  ImuSimulator c(shaken, 4), d(bare, 4);
  double largest = 0.0;
  for (int k = 0; k < 50; ++k) {
    const ImuSample with = c.sample(sampleTimeNs(k, 200.0), atRestLevel(), hover);
    const ImuSample without = d.sample(sampleTimeNs(k, 200.0), atRestLevel());
    // Four rotors' amplitudes 1.3/√2 each bound the vibration's norm.
    ASSERT_LE((with.accel_imu - without.accel_imu).norm(), 4.0 * 1.3 / std::sqrt(2.0) + 1e-9);
    largest = std::max(largest, (with.accel_imu - without.accel_imu).norm());
  }
  EXPECT_GT(largest, 0.5);
  ImuSimulator stopped(shaken, 4), e(bare, 4);
  EXPECT_EQ(stopped.sample(0, atRestLevel(), Eigen::Vector4d::Zero()).accel_imu, e.sample(0, atRestLevel()).accel_imu);
}

TEST(RotorVibration, RejectsBadOptionsNamingTheField) {
  ImuParameters params = shakenImu(-1.0, 0.1);
  std::string error;
  EXPECT_FALSE(params.isValid(&error));
  EXPECT_NE(error.find("vibration_acceleration"), std::string::npos) << error;
  params = shakenImu(1.0, 0.1);
  params.vibration.hover_rotor_speed = 0.0;
  EXPECT_FALSE(params.isValid(&error));
  EXPECT_NE(error.find("hover_rotor_speed"), std::string::npos) << error;
}

}  // namespace
}  // namespace quadtrack::sim
