#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "common/rotation.hpp"
#include "support/recorded_data.hpp"
#include "support/synthetic_motion.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/imu_factor.hpp"
#include "vio/imu_preintegration.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::Vector3d;

const Vector3d kGravity = test::kGravityWorld;
using test::SyntheticMotion;

ImuPreintegration integrateMotion(const SyntheticMotion& motion, double t0, double t1, double rate_hz,
                                  const ImuBias& measured_bias, const ImuBias& linearisation_bias) {
  const int steps = static_cast<int>(std::lround((t1 - t0) * rate_hz));
  ImuPreintegration preintegration(motion.sample(t0, measured_bias), linearisation_bias, ImuNoise{});
  for (int k = 1; k <= steps; ++k) {
    EXPECT_TRUE(preintegration.add(motion.sample(t0 + (t1 - t0) * k / steps, measured_bias)));
  }
  return preintegration;
}

double motionResidual(const SyntheticMotion& motion, double rate_hz) {
  const ImuPreintegration preintegration = integrateMotion(motion, 0.0, 1.0, rate_hz, {}, {});
  return preintegration.residual(motion.state(0.0), motion.state(1.0), kGravity).head<9>().norm();
}

// Midpoint integration is second-order: the residual between the true states falls 4× per
// halving of the sample period, and is small at the rates of real IMUs.
TEST(ImuPreintegration, ResidualOfTheTrueMotionVanishesAtSecondOrder) {
  const SyntheticMotion motion;
  const double at_200 = motionResidual(motion, 200.0);
  const double at_400 = motionResidual(motion, 400.0);
  const double at_800 = motionResidual(motion, 800.0);
  EXPECT_LT(at_200, 1e-4);
  EXPECT_NEAR(at_200 / at_400, 4.0, 0.6);
  EXPECT_NEAR(at_400 / at_800, 4.0, 0.6);
}

TEST(ImuPreintegration, AtRestMeasuresOnlyGravity) {
  common::ImuSample rest;
  rest.accel_imu = -kGravity;
  ImuPreintegration preintegration(rest, {}, ImuNoise{});
  for (int k = 1; k <= 40; ++k) {
    rest.t_ns = k * 5'000'000;
    ASSERT_TRUE(preintegration.add(rest));
  }
  EXPECT_DOUBLE_EQ(preintegration.deltaTime(), 0.2);
  EXPECT_TRUE(preintegration.deltaRotation().isIdentity(1e-15));
  EXPECT_NEAR((preintegration.deltaVelocity() - Vector3d(0, 0, 9.81 * 0.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((preintegration.deltaPosition() - Vector3d(0, 0, 0.5 * 9.81 * 0.04)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(preintegration.residual(NavState{}, NavState{}, kGravity).norm(), 0.0, 1e-12);
}

// The first-order bias correction agrees with re-integration up to second order in δb:
// halving δb quarters the difference.
TEST(ImuPreintegration, BiasCorrectionMatchesReintegrationToSecondOrder) {
  const SyntheticMotion motion;
  ImuBias bias;
  bias.gyroscope = Vector3d(0.02, -0.015, 0.01);
  bias.accelerometer = Vector3d(0.2, 0.1, -0.15);
  const auto correctionError = [&](double scale) {
    ImuBias scaled;
    scaled.gyroscope = scale * bias.gyroscope;
    scaled.accelerometer = scale * bias.accelerometer;
    const ImuPreintegration about_zero = integrateMotion(motion, 0.0, 0.5, 200.0, scaled, ImuBias{});
    ImuPreintegration exact = about_zero;
    exact.repropagate(scaled);
    return Eigen::Vector3d(
        common::logSO3(about_zero.correctedDeltaRotation(scaled).transpose() * exact.deltaRotation()).norm(),
        (about_zero.correctedDeltaVelocity(scaled) - exact.deltaVelocity()).norm(),
        (about_zero.correctedDeltaPosition(scaled) - exact.deltaPosition()).norm());
  };
  const Vector3d full = correctionError(1.0);
  const Vector3d half = correctionError(0.5);
  for (int block = 0; block < 3; ++block) {
    EXPECT_GT(full[block], 0.0);
    EXPECT_NEAR(full[block] / half[block], 4.0, 0.5) << "block " << block;
  }
  // Re-integration about the true bias makes the residual of the true motion vanish again.
  ImuPreintegration measured = integrateMotion(motion, 0.0, 0.5, 400.0, bias, ImuBias{});
  EXPECT_TRUE(measured.needsRepropagation(bias));
  measured.repropagate(bias);
  EXPECT_FALSE(measured.needsRepropagation(bias));
  EXPECT_LT(measured.residual(motion.state(0.0, bias), motion.state(0.5, bias), kGravity).norm(), 1e-4);
}

// Monte Carlo over noisy IMUs with walking biases: the residual's normalised squared norm
// averages its dimension (15) when the propagated covariance is right.
TEST(ImuPreintegration, CovarianceMatchesMonteCarloNoise) {
  const SyntheticMotion motion;
  ImuNoise noise;
  noise.gyroscope_noise_density = 2e-3;
  noise.accelerometer_noise_density = 2e-2;
  noise.gyroscope_random_walk = 2e-3;
  noise.accelerometer_random_walk = 2e-2;
  const double rate_hz = 200.0, duration_s = 0.5;
  const int steps = static_cast<int>(rate_hz * duration_s);
  const double dt = 1.0 / rate_hz;
  std::mt19937 rng(7);
  std::normal_distribution<double> unit;
  const auto randomVector = [&](double sigma) -> Vector3d { return Vector3d(unit(rng), unit(rng), unit(rng)) * sigma; };
  const int runs = 400;
  double nees_sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    ImuBias bias;
    const auto noisySample = [&](int k) {
      common::ImuSample s = motion.sample(k * dt, bias);
      s.gyro_imu += randomVector(noise.gyroscope_noise_density / std::sqrt(dt));
      s.accel_imu += randomVector(noise.accelerometer_noise_density / std::sqrt(dt));
      return s;
    };
    ImuPreintegration preintegration(noisySample(0), ImuBias{}, noise);
    for (int k = 1; k <= steps; ++k) {
      bias.gyroscope += randomVector(noise.gyroscope_random_walk * std::sqrt(dt));
      bias.accelerometer += randomVector(noise.accelerometer_random_walk * std::sqrt(dt));
      ASSERT_TRUE(preintegration.add(noisySample(k)));
    }
    const Vector15d r = preintegration.residual(motion.state(0.0), motion.state(duration_s, bias), kGravity);
    nees_sum += r.dot(preintegration.covariance().ldlt().solve(r));
  }
  // The mean of `runs` χ²(15) draws has standard deviation √(2·15/runs) ≈ 0.27.
  EXPECT_NEAR(nees_sum / runs, 15.0, 4.0 * std::sqrt(30.0 / runs));
}

TEST(ImuPreintegration, RefusesSamplesThatDoNotMoveForward) {
  common::ImuSample sample;
  sample.t_ns = 100;
  ImuPreintegration preintegration(sample, {}, ImuNoise{});
  EXPECT_FALSE(preintegration.add(sample));
  sample.t_ns = 50;
  EXPECT_FALSE(preintegration.add(sample));
  sample.t_ns = 200;
  sample.gyro_imu.x() = std::nan("");
  EXPECT_FALSE(preintegration.add(sample));
  EXPECT_EQ(preintegration.intervalCount(), 0u);
  EXPECT_EQ(preintegration.deltaTime(), 0.0);
}

TEST(ImuPreintegration, PreintegratesBetweenTimesThatFallBetweenSamples) {
  const SyntheticMotion motion;
  std::vector<common::ImuSample> samples;
  for (int k = 0; k <= 200; ++k) samples.push_back(motion.sample(k * 0.005));
  const auto t_ns = [](double t) { return std::llround(t * 1e9); };
  const auto preintegration = preintegrate(samples, t_ns(0.1023), t_ns(0.4517), {}, ImuNoise{});
  ASSERT_TRUE(preintegration.has_value());
  EXPECT_EQ(preintegration->startTimeNs(), t_ns(0.1023));
  EXPECT_EQ(preintegration->endTimeNs(), t_ns(0.4517));
  EXPECT_NEAR(preintegration->deltaTime(), 0.4517 - 0.1023, 1e-12);
  // Linear interpolation of the readings at the ends costs O(dt²) per end.
  EXPECT_LT(preintegration->residual(motion.state(0.1023), motion.state(0.4517), kGravity).head<9>().norm(), 1e-4);
  EXPECT_FALSE(preintegrate(samples, t_ns(0.5), t_ns(0.5), {}, ImuNoise{}).has_value());
  EXPECT_FALSE(preintegrate(samples, t_ns(0.9), t_ns(1.2), {}, ImuNoise{}).has_value());
  EXPECT_FALSE(preintegrate({}, 0, 1, {}, ImuNoise{}).has_value());
}

// Lost readings (issue 23's IMU gap: 0.3 s of 200 Hz): the step across the gap interpolates
// the motion it did not measure, and its covariance says by how much (ImuNoise::gap_*), so
// that the true motion's residual stays within the χ² bound where the white noise alone
// would put it far outside.
TEST(ImuPreintegration, AGapInTheReadingsWidensTheCovarianceToCoverTheInterpolation) {
  const SyntheticMotion motion;
  std::vector<common::ImuSample> samples;
  for (int k = 0; k <= 200; ++k) {
    if (k > 80 && k < 140) continue;  // no readings in (0.4, 0.7) s
    samples.push_back(motion.sample(k * 0.005));
  }
  const ImuNoise noise;
  const auto across = preintegrate(samples, 0, std::llround(1e9), {}, noise);
  ASSERT_TRUE(across.has_value());
  // The rotation's 1σ is the gap's α·T²/2 (the white noise adds 1e-4 rad).
  const double gap_s = 0.3;
  const double expected_sigma_rad = 0.5 * noise.gap_angular_acceleration_rad_s2 * gap_s * gap_s;
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(std::sqrt(across->covariance()(kRotation + axis, kRotation + axis)), expected_sigma_rad,
                0.05 * expected_sigma_rad);
  }
  // Each block's marginal normalised error against the true motion, for block 0 (position),
  // 3 (rotation) or 6 (velocity).
  const auto blockNees = [&](const ImuPreintegration& preintegration, int block) {
    const Vector15d r = preintegration.residual(motion.state(0.0), motion.state(1.0), kGravity);
    const Eigen::Vector3d r_block = r.segment<3>(block);
    return r_block.dot(preintegration.covariance().block<3, 3>(block, block).ldlt().solve(r_block));
  };
  ImuNoise white_only = noise;
  white_only.gap_angular_acceleration_rad_s2 = 0.0;
  white_only.gap_jerk_m_s3 = 0.0;
  const auto overconfident = preintegrate(samples, 0, std::llround(1e9), {}, white_only);
  ASSERT_TRUE(overconfident.has_value());
  // Cut by a frame time inside the gap (two factors, 0-0.55 s and 0.55-1 s), the two pieces'
  // rotation variances add up to the whole gap's.
  const auto first = preintegrate(samples, 0, 550'000'000, {}, noise);
  const auto second = preintegrate(samples, 550'000'000, std::llround(1e9), {}, noise);
  ASSERT_TRUE(first && second);
  for (int axis = 0; axis < 3; ++axis) {
    const int i = kRotation + axis;
    EXPECT_NEAR(std::sqrt(first->covariance()(i, i) + second->covariance()(i, i)), expected_sigma_rad,
                0.05 * expected_sigma_rad);
  }
  constexpr double kChiSquare3At999 = 16.27;
  for (const int block : {kPosition, kRotation, kVelocity}) EXPECT_LT(blockNees(*across, block), kChiSquare3At999) << block;
  // The white noise alone puts the interpolated position beyond its χ² bound.
  EXPECT_GT(blockNees(*overconfident, kPosition), kChiSquare3At999);
}

TEST(ImuPreintegration, ValidatesItsNoise) {
  ImuNoise noise;
  std::string error;
  EXPECT_TRUE(noise.isValid(&error));
  noise.accelerometer_random_walk = -1.0;
  EXPECT_FALSE(noise.isValid(&error));
  EXPECT_NE(error.find("accelerometer_random_walk"), std::string::npos);
  noise = ImuNoise{};
  noise.gap_interval_s = 0.0;
  EXPECT_FALSE(noise.isValid(&error));
  EXPECT_NE(error.find("gap_interval_s"), std::string::npos);
}

NavState toNavState(const GroundTruthState& g) {
  NavState s;
  s.p_world_body = g.p_world_body;
  s.q_world_body = g.q_world_body;
  s.v_world = g.v_world;
  s.bias.gyroscope = g.gyroscope_bias;
  s.bias.accelerometer = g.accelerometer_bias;
  return s;
}

// Mean normalised squared residual of eq. (6) between consecutive ground-truth states of
// the recorded sequence, with the ground truth's biases and the IMU clock shifted by shift_ns.
double meanRecordedNees(const EurocDataset& dataset, std::int64_t shift_ns, int* pairs) {
  const ImuNoise noise = ImuNoise::fromEuroc(dataset.imu);
  std::vector<common::ImuSample> samples = dataset.imu_samples;
  for (common::ImuSample& sample : samples) sample.t_ns += shift_ns;
  const auto& truth = dataset.ground_truth;
  double nees_sum = 0.0;
  *pairs = 0;
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
    const NavState state_i = toNavState(truth[i]);
    const auto preintegration = preintegrate(samples, truth[i].t_ns, truth[i + 1].t_ns, state_i.bias, noise);
    if (!preintegration) continue;
    const Vector15d r = preintegration->residual(state_i, toNavState(truth[i + 1]), kGravity);
    nees_sum += r.dot(preintegration->covariance().ldlt().solve(r));
    ++*pairs;
  }
  return nees_sum / std::max(*pairs, 1);
}

// eq. (6) on real data, over the whole 145 s of EuRoC V1_01 (2,894 pairs of ground-truth
// states 50 ms apart): the preintegrated IMU fits the ground truth best on the recorded
// clock, and a shift by 1 ms (a fifth of the sample period) at least doubles the normalised
// residual. The mean itself is 55.7 for dimension 15 with the sensor.yaml densities: it
// grows linearly with the interval (109 at 100 ms, 216 at 200 ms), the mark of a
// low-frequency error (IMU scale and axis misalignment, ground-truth bias error) that a
// white-noise and random-walk model cannot hold; see the issue-7 note.
TEST(ImuPreintegration, ResidualOfRecordedGroundTruthIsSmallestOnTheRecordedClock) {
  const fs::path folder = test::recordedDataFolder() / "euroc_v101_micro";
  if (!fs::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder << " (set QUADTRACK_DATA_DIR)";
  const EurocDataset dataset = readEurocDataset(folder);
  int pairs = 0;
  const double nees = meanRecordedNees(dataset, 0, &pairs);
  EXPECT_EQ(pairs, static_cast<int>(dataset.ground_truth.size()) - 1);
  RecordProperty("mean_nees", std::to_string(nees));
  std::cout << "mean normalised squared residual " << nees << " (dimension 15) over " << pairs << " pairs\n";
  EXPECT_TRUE(std::isfinite(nees));
  int shifted_pairs = 0;
  EXPECT_GT(meanRecordedNees(dataset, 1'000'000, &shifted_pairs), 2.0 * nees);
  EXPECT_GT(meanRecordedNees(dataset, -1'000'000, &shifted_pairs), 2.0 * nees);
}

// The normalised squared residuals of eq. (6) between ground-truth states `stride` rows
// apart, with the ground truth's biases corrected by one constant per `pairs_per_fit` pairs
// (6 parameters, fitted by weighted least squares through the analytic Jacobians of
// ImuFactor), over the pairs the IMU covers; the IMU clock shifted by shift_ns.
struct RefitNees {
  double mean = 0.0;                             ///< over all 15 components
  Eigen::Matrix<double, 15, 1> per_component = Eigen::Matrix<double, 15, 1>::Zero();  ///< mean r_k²/σ_k²
  int pairs = 0;
};

RefitNees refitNees(const EurocDataset& dataset, std::size_t stride, std::size_t pairs_per_fit, std::int64_t shift_ns) {
  const ImuNoise noise = ImuNoise::fromEuroc(dataset.imu);
  std::vector<common::ImuSample> samples = dataset.imu_samples;
  for (common::ImuSample& sample : samples) sample.t_ns += shift_ns;
  const auto& truth = dataset.ground_truth;
  struct Term {
    Vector15d r;
    Matrix15d information;
    Eigen::Matrix<double, 15, 6> d_bias;  // ∂r/∂δb for one correction of b_i and b_j alike
    Vector15d sigma;
  };
  RefitNees result;
  double nees_sum = 0.0;
  std::vector<Term> terms;
  const auto fitAndAdd = [&] {
    if (terms.empty()) return;
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Term& t : terms) {
      H += t.d_bias.transpose() * t.information * t.d_bias;
      g += t.d_bias.transpose() * t.information * t.r;
    }
    const Eigen::Matrix<double, 6, 1> correction = -H.ldlt().solve(g);
    for (const Term& t : terms) {
      const Vector15d r = t.r + t.d_bias * correction;
      nees_sum += r.dot(t.information * r);
      result.per_component += r.cwiseQuotient(t.sigma).cwiseAbs2();
      ++result.pairs;
    }
    terms.clear();
  };
  for (std::size_t i = 0; i + stride < truth.size(); i += stride) {
    const auto preintegration =
        preintegrate(samples, truth[i].t_ns, truth[i + stride].t_ns, toNavState(truth[i]).bias, noise);
    if (!preintegration) continue;  // beyond the IMU's recording
    double pose_i[kPoseSize], speed_bias_i[kSpeedBiasSize], pose_j[kPoseSize], speed_bias_j[kSpeedBiasSize];
    navStateToBlocks(toNavState(truth[i]), pose_i, speed_bias_i);
    navStateToBlocks(toNavState(truth[i + stride]), pose_j, speed_bias_j);
    const ImuFactor factor(&*preintegration, kGravity);
    const double* parameters[] = {pose_i, speed_bias_i, pose_j, speed_bias_j};
    ImuFactor::TangentJacobians J;
    const Vector15d r = factor.residualAndJacobians(parameters, &J);
    terms.push_back({r, preintegration->covariance().inverse(),
                     J.speed_bias_i.rightCols<6>() + J.speed_bias_j.rightCols<6>(),
                     preintegration->covariance().diagonal().cwiseSqrt()});
    if (terms.size() == pairs_per_fit) fitAndAdd();
  }
  fitAndAdd();
  result.mean = nees_sum / std::max(result.pairs, 1);
  result.per_component /= std::max(result.pairs, 1);
  return result;
}

// The same residuals with the ground truth's biases corrected by one constant per second
// (6 parameters against 20 × 15 residuals): the mean normalised squared residual is then
// within a factor of 3 of its dimension. So the excess above is an error of the ground
// truth's biases that varies over seconds (0.016 m/s² and 1.5e-3 rad/s explain it), not of
// the preintegrated covariance, which this test would expose by a factor in either direction.
TEST(ImuPreintegration, ResidualOfRecordedGroundTruthIsConsistentOnceItsBiasesAreRefitEachSecond) {
  const fs::path folder = test::recordedDataFolder() / "euroc_v101_micro";
  if (!fs::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder << " (set QUADTRACK_DATA_DIR)";
  const RefitNees nees = refitNees(readEurocDataset(folder), 1, 20, 0);  // 50 ms pairs, 1 s fits
  RecordProperty("mean_nees_refit", std::to_string(nees.mean));
  std::cout << "mean normalised squared residual with biases refit each second " << nees.mean << " over "
            << nees.pairs << " pairs\n";
  EXPECT_GT(nees.mean, 15.0 / 3.0);
  EXPECT_LT(nees.mean, 15.0 * 3.0);
}

// eq. (6) on real motion: EuRoC V1_02 moving at up to 2.2 m/s, 779 pairs of ground-truth
// states 50 ms apart over the IMU's 40 s, biases refit each second as above. The residual
// is smallest on the recorded clock: shifted by 1 ms (a fifth of the IMU period) it grows
// by over a quarter, by 2 ms over twice. The V1_01 criterion (a mean within 3× of the
// dimension) does not hold on this ground truth: the mean is 1332, 192, 145 and 165 at 25,
// 50, 100 and 200 ms. At 25 ms it is the position rows (216 per component): a ground-truth
// position noise of about a millimetre against the IMU's 25 ms covariance. Beyond 50 ms every
// block is 10-30× its expectation, and the rotation rows prefer a clock 1 ms later than the
// position rows do: this is EuRoC's original ground truth, not the vicon2gt recomputation of
// the V1_01 excerpt, and its attitude is known to be less accurate (see the data README).
TEST(ImuPreintegration, ResidualOfAMovingFlightIsSmallestOnTheRecordedClock) {
  const fs::path folder = test::recordedDataFolder() / "euroc_v102_imu_gt";
  if (!fs::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder << " (set QUADTRACK_DATA_DIR)";
  const EurocDataset dataset = readEurocDataset(folder);
  EXPECT_TRUE(dataset.cameras.empty());  // an IMU-only recording
  const RefitNees on_clock = refitNees(dataset, 2, 20, 0);
  EXPECT_EQ(on_clock.pairs, 779);
  ASSERT_TRUE(std::isfinite(on_clock.mean));
  RecordProperty("mean_nees_refit_50ms", std::to_string(on_clock.mean));
  for (const std::int64_t shift_ns : {-1'000'000, 1'000'000}) {
    EXPECT_GT(refitNees(dataset, 2, 20, shift_ns).mean, 1.25 * on_clock.mean) << shift_ns;
  }
  for (const std::int64_t shift_ns : {-2'000'000, 2'000'000}) {
    EXPECT_GT(refitNees(dataset, 2, 20, shift_ns).mean, 2.0 * on_clock.mean) << shift_ns;
  }
}

}  // namespace
}  // namespace quadtrack::vio
