#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "common/angles.hpp"
#include "common/dense_solvers.hpp"
#include "support/numeric_constants.hpp"
#include "target/ctrv_model.hpp"
#include "target/tag_frame_clock.hpp"
#include "target/target_ekf.hpp"

namespace quadtrack::target {
namespace {

using test::kTagFrameRateHz;
using test::nsToS;
using test::tagFrameTimeNs;

using test::kPi;

constexpr int64_t kNsPerS = 1000000000;

// A draw from N(0, Σ) for a positive semidefinite (possibly near-singular) Σ: eigen
// decomposition instead of Cholesky, since the 1/30 s process noise is badly conditioned.
CtrvState sampleGaussian(const CtrvMatrix& covariance, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const common::SymmetricEigen eigen = common::symmetricEigen(covariance);
  CtrvState white;
  for (int i = 0; i < 5; ++i) white[i] = normal(rng) * std::sqrt(std::max(eigen.values[i], 0.0));
  return eigen.vectors * white;
}

// p-quantile of χ²(k) by Wilson-Hilferty: (χ²/k)^(1/3) is nearly normal with mean
// 1 - 2/(9k) and variance 2/(9k); its relative error is ~1e-3 already at k = 30.
double chiSquareQuantileWilsonHilferty(double dof, double z) {
  const double c = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - c + z * std::sqrt(c), 3);
}
constexpr double kZ975 = 1.959963984540054;  // standard normal 97.5 % quantile

// Truth and detections of one run. The truth follows the filter's own discrete model,
// x_{k+1} = f(x_k, Δt) + w_k with w_k ~ N(0, Q(x_k, Δt)), so that NEES tests the filter
// against exactly the model it assumes; Q itself is checked against the continuous SDE in
// test_ctrv_model.cpp. The initial speed and turn rate are drawn from the filter's prior.
struct Run {
  std::vector<int64_t> t_ns;
  std::vector<CtrvState> truth;
  std::vector<Eigen::Vector3d> z_world;
};

Run simulateRun(const TargetEkfOptions& options, int frames, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Run run;
  CtrvState x;
  x << 5.0 * uniform(rng), 5.0 * uniform(rng), options.initial_sigma_v * normal(rng), kPi * uniform(rng),
      options.initial_sigma_theta_dot * normal(rng);
  for (int k = 0; k < frames; ++k) {
    run.t_ns.push_back(tagFrameTimeNs(k));
    if (k > 0) {
      const double dt_s = nsToS(run.t_ns[k] - run.t_ns[k - 1]);
      const CtrvMatrix Q = ctrvProcessNoise(x, dt_s, options.process_noise);
      x = propagateCtrv(x, dt_s) + sampleGaussian(Q, rng);
      x[ctrv::kTheta] = common::wrapAngle(x[ctrv::kTheta]);
    }
    run.truth.push_back(x);
    run.z_world.emplace_back(x[ctrv::kPx] + options.sigma_px * normal(rng), x[ctrv::kPy] + options.sigma_py * normal(rng),
                             common::wrapAngle(x[ctrv::kTheta] + options.sigma_theta * normal(rng)));
  }
  return run;
}

CtrvState estimationError(const TargetEkf& ekf, const CtrvState& truth) {
  CtrvState e = truth - ekf.state();
  e[ctrv::kTheta] = common::angleDifference(truth[ctrv::kTheta], ekf.state()[ctrv::kTheta]);
  return e;
}

double nees(const TargetEkf& ekf, const CtrvState& truth) {
  const CtrvState e = estimationError(ekf, truth);
  return e.dot(ekf.covariance().ldlt().solve(e));
}

// Gross outliers: the position jumps 2-5 m in a random direction (a wrong tag match, or a
// detection at the wrong time against the odometry).
void corrupt(Eigen::Vector3d& z_world, std::mt19937& rng) {
  std::uniform_real_distribution<double> jump_m(2.0, 5.0);
  std::uniform_real_distribution<double> direction_rad(-kPi, kPi);
  const double r = jump_m(rng);
  const double phi = direction_rad(rng);
  z_world.x() += r * std::cos(phi);
  z_world.y() += r * std::sin(phi);
}

constexpr int kRuns = 100;
constexpr int kFrames = 300;            // 10 s at 30 Hz
constexpr int kConvergedFrame = 60;     // 2 s: the velocity states have settled

struct MonteCarlo {
  std::vector<double> mean_nees = std::vector<double>(kFrames, 0.0);  // over runs, per frame
  std::vector<double> mean_nis = std::vector<double>(kFrames, 0.0);
  std::vector<double> run_nees;  // per run, averaged over frames 1..end
  double position_rmse_m = 0.0;  // per axis, over runs and frames after convergence
  int outliers_while_tracking = 0;
  int outliers_rejected = 0;
  int good_while_tracking = 0;
  int good_rejected = 0;
};

// kRuns runs of kFrames frames; a fraction of the detections replaced by gross outliers. The
// seeds of truth and noise do not depend on the outliers, so runs can be compared.
MonteCarlo runMonteCarlo(const TargetEkfOptions& truth_options, const TargetEkfOptions& filter_options,
                         double outlier_fraction) {
  MonteCarlo mc;
  double squared_error_sum = 0.0;
  int squared_error_count = 0;
  for (int r = 0; r < kRuns; ++r) {
    std::mt19937 rng(1000 + r);
    std::mt19937 outlier_rng(5000 + r);
    std::bernoulli_distribution is_outlier(outlier_fraction);
    Run run = simulateRun(truth_options, kFrames, rng);
    TargetEkf ekf(filter_options);
    double run_nees_sum = 0.0;
    for (int k = 0; k < kFrames; ++k) {
      const bool outlier = is_outlier(outlier_rng);
      if (outlier) corrupt(run.z_world[k], outlier_rng);
      const bool tracking = ekf.trackStatus() == TrackStatus::kTracking;
      const UpdateStatus status = ekf.update(run.t_ns[k], run.z_world[k]);
      const bool rejected = status == UpdateStatus::kRejectedOutlier;
      if (tracking) {
        (outlier ? mc.outliers_while_tracking : mc.good_while_tracking) += 1;
        (outlier ? mc.outliers_rejected : mc.good_rejected) += rejected ? 1 : 0;
      }
      if (k == 0) continue;
      const double step_nees = nees(ekf, run.truth[k]);
      run_nees_sum += step_nees;
      mc.mean_nees[k] += step_nees / kRuns;
      mc.mean_nis[k] += ekf.lastNis().value_or(0.0) / kRuns;
      if (k >= kConvergedFrame) {
        squared_error_sum += estimationError(ekf, run.truth[k]).head<2>().squaredNorm();
        squared_error_count += 2;
      }
    }
    mc.run_nees.push_back(run_nees_sum / (kFrames - 1));
  }
  mc.position_rmse_m = std::sqrt(squared_error_sum / squared_error_count);
  return mc;
}

// Fraction of frames 1..end whose run-average lies in [lo, hi].
double fractionInside(const std::vector<double>& per_frame, double lo, double hi) {
  int inside = 0;
  for (int k = 1; k < kFrames; ++k) inside += (per_frame[k] >= lo && per_frame[k] <= hi) ? 1 : 0;
  return static_cast<double>(inside) / (kFrames - 1);
}

double mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double standardDeviation(const std::vector<double>& values) {
  const double m = mean(values);
  double sum = 0.0;
  for (double v : values) sum += (v - m) * (v - m);
  return std::sqrt(sum / static_cast<double>(values.size() - 1));
}

// The 95 % two-sided interval of the average of kRuns independent χ²(dof) values:
// χ²(kRuns·dof)/kRuns (Bar-Shalom, Estimation with Applications to Tracking, §5.4).
struct Interval {
  double lo;
  double hi;
};
Interval averageChiSquareInterval(int dof) {
  const double total_dof = static_cast<double>(kRuns * dof);
  return {chiSquareQuantileWilsonHilferty(total_dof, -kZ975) / kRuns,
          chiSquareQuantileWilsonHilferty(total_dof, kZ975) / kRuns};
}

class TargetEkfConsistency : public ::testing::TestWithParam<EkfInitialisation> {};

TEST_P(TargetEkfConsistency, NeesAndNisMatchTheirChiSquareDistributions) {
  TargetEkfOptions options;
  options.initialisation = GetParam();
  const MonteCarlo mc = runMonteCarlo(options, options, 0.0);
  const Interval nees_interval = averageChiSquareInterval(5);  // [4.40, 5.64]
  const Interval nis_interval = averageChiSquareInterval(3);   // [2.54, 3.48]
  const double nees_inside = fractionInside(mc.mean_nees, nees_interval.lo, nees_interval.hi);
  const double nis_inside = fractionInside(mc.mean_nis, nis_interval.lo, nis_interval.hi);
  std::printf("[%s] NEES avg %.3f in [%.3f, %.3f] at %.1f %% of frames; NIS avg %.3f in [%.3f, %.3f] at %.1f %%\n",
              toString(GetParam()), mean(mc.run_nees), nees_interval.lo, nees_interval.hi, 100.0 * nees_inside,
              mean(std::vector<double>(mc.mean_nis.begin() + 1, mc.mean_nis.end())), nis_interval.lo, nis_interval.hi,
              100.0 * nis_inside);
  // For a consistent filter each frame's run-average falls inside with probability 0.95.
  // Innovations of a consistent filter are white, so the 299 NIS frames are independent:
  // Binomial(299, 0.95) has mean 284 and std 3.8, and 90 % (269) is 4 std below the mean.
  EXPECT_GE(nis_inside, 0.90);
  // Estimation errors, unlike innovations, are correlated over the filter's memory: the
  // NEES sequence of this set-up has an integrated autocorrelation time τ = 1 + 2Σρ_k ≈ 15
  // frames (measured over lags 1-60 on these runs), leaving N_eff ≈ 299/15 ≈ 20
  // independent frames. The fraction inside then has a std of about √(0.95·0.05/20) ≈ 0.05
  // for a consistent filter, and 80 % is 3 std below its mean of 95 % (90 % would be only
  // 1 std, failing one seed in six).
  EXPECT_GE(nees_inside, 0.80);
  // Runs are independent, so the per-run time averages are i.i.d.: their grand mean must
  // be 5 within 3 standard errors estimated from the runs themselves.
  const double standard_error = standardDeviation(mc.run_nees) / std::sqrt(static_cast<double>(kRuns));
  std::printf("[%s] time-averaged NEES %.3f, standard error over runs %.3f\n", toString(GetParam()),
              mean(mc.run_nees), standard_error);
  EXPECT_NEAR(mean(mc.run_nees), 5.0, 3.0 * standard_error);
  // After convergence, along track the filter is a steady-state α-β filter with tracking
  // index λ ≈ √(q_a·T³)/σ = 0.045-0.052 (T = 1/30 s, σ = 3 cm; the range covers the
  // continuous vs piecewise-constant noise conventions), so α = 0.26-0.28 (Kalata) and the
  // posterior std is √α·σ ≈ 0.51-0.53 σ. Across track the heading measurement and the
  // smaller lateral noise do better, so the RMSE averaged over both axes is at most that:
  // we require < 0.55 σ, the margin for the finite sample (30000 correlated frames).
  std::printf("[%s] position RMSE %.4f m per axis = %.3f sigma\n", toString(GetParam()), mc.position_rmse_m,
              mc.position_rmse_m / options.sigma_px);
  EXPECT_LT(mc.position_rmse_m, 0.55 * options.sigma_px);
}

INSTANTIATE_TEST_SUITE_P(BothInitialisations, TargetEkfConsistency,
                         ::testing::Values(EkfInitialisation::kPriorZeroSpeed, EkfInitialisation::kTwoDetections),
                         [](const ::testing::TestParamInfo<EkfInitialisation>& info) {
                           return std::string(toString(info.param));
                         });

TEST(TargetEkfConsistencyControl, AnOverconfidentFilterFailsTheNeesTest) {
  // The same test must be able to fail: a filter that assumes 20 times less process noise
  // than the truth has is overconfident, and its NEES leaves the interval.
  TargetEkfOptions truth;
  TargetEkfOptions filter = truth;
  filter.process_noise.q_a /= 20.0;
  filter.process_noise.q_alpha /= 20.0;
  const MonteCarlo mc = runMonteCarlo(truth, filter, 0.0);
  const Interval nees_interval = averageChiSquareInterval(5);
  std::printf("[overconfident] NEES avg %.3f, inside at %.1f %% of frames\n", mean(mc.run_nees),
              100.0 * fractionInside(mc.mean_nees, nees_interval.lo, nees_interval.hi));
  EXPECT_LT(fractionInside(mc.mean_nees, nees_interval.lo, nees_interval.hi), 0.5);
  EXPECT_GT(mean(mc.run_nees), nees_interval.hi);
}

TEST(TargetEkfOutliers, GateRejectsGrossOutliersAndKeepsTheAccuracy) {
  const TargetEkfOptions options;
  const MonteCarlo clean = runMonteCarlo(options, options, 0.0);
  const MonteCarlo noisy = runMonteCarlo(options, options, 0.10);
  std::printf("[outliers] RMSE clean %.4f m, with 10 %% outliers %.4f m (ratio %.3f); rejected %d of %d outliers, "
              "%d of %d good detections\n",
              clean.position_rmse_m, noisy.position_rmse_m, noisy.position_rmse_m / clean.position_rmse_m,
              noisy.outliers_rejected, noisy.outliers_while_tracking, noisy.good_rejected, noisy.good_while_tracking);
  // Skipping a tenth of the updates costs ~√(1/0.9) - 1 ≈ 5 % of accuracy; 20 % is the limit.
  EXPECT_LT(noisy.position_rmse_m, 1.2 * clean.position_rmse_m);
  // A 2 m jump against S ≈ σ² (σ = 3 cm) gives NIS > 4000 ≫ 11.3: every outlier on a
  // confirmed track is rejected.
  EXPECT_GT(noisy.outliers_while_tracking, 2000);  // ~10 % of 30000 frames
  EXPECT_EQ(noisy.outliers_rejected, noisy.outliers_while_tracking);
  // Good detections are rejected with probability 1 - gate_probability = 0.01: Binomial
  // (n, 0.01) within 4 std of its mean.
  const double expected_false = 0.01 * noisy.good_while_tracking;
  EXPECT_NEAR(noisy.good_rejected, expected_false, 4.0 * std::sqrt(expected_false));
}

// A target driving a circle of radius v/θ̇ from (0, 0) with heading θ0 (closed form of eq. 2).
Eigen::Vector3d circleTruth(double v, double theta_dot, double theta0_rad, double t_s) {
  const double radius_m = v / theta_dot;
  const double theta_rad = theta0_rad + theta_dot * t_s;
  return {radius_m * (std::sin(theta_rad) - std::sin(theta0_rad)), radius_m * (std::cos(theta0_rad) - std::cos(theta_rad)),
          theta_rad};
}

TEST(TargetEkf, FollowsACircleAcrossTheHeadingWrapManyTimes) {
  // 60 s at 1 rad/s: 9.5 turns, the heading crosses ±π nine times. The measured heading is
  // given unwrapped (up to 60 rad): the innovation must be wrapped, or the first crossing
  // makes a 2π innovation that the gate rejects.
  TargetEkf ekf;
  const double v = 1.0;
  const double theta_dot = 1.0;
  for (int k = 0; k < 1800; ++k) {
    const double t_s = nsToS(tagFrameTimeNs(k));
    const UpdateStatus status = ekf.update(tagFrameTimeNs(k), circleTruth(v, theta_dot, 0.5, t_s));
    ASSERT_EQ(status, k == 0 ? UpdateStatus::kInitialised : UpdateStatus::kAccepted) << k;
    ASSERT_GT(ekf.state()[ctrv::kTheta], -kPi);
    ASSERT_LE(ekf.state()[ctrv::kTheta], kPi);
  }
  const Eigen::Vector3d last = circleTruth(v, theta_dot, 0.5, nsToS(tagFrameTimeNs(1799)));
  // Noise-free detections of a path the model describes exactly: the estimate converges to
  // the truth (to 1 mm and 1 mrad here; errors decay with the filter's time constant).
  EXPECT_LT((ekf.state().head<2>() - last.head<2>()).norm(), 1e-3);
  EXPECT_LT(std::abs(common::angleDifference(ekf.state()[ctrv::kTheta], last.z())), 1e-3);
  EXPECT_NEAR(ekf.state()[ctrv::kV], v, 1e-3);
  EXPECT_NEAR(ekf.state()[ctrv::kThetaDot], theta_dot, 1e-3);
  EXPECT_EQ(ekf.counters().rejected_outliers, 0);
  EXPECT_EQ(ekf.counters().initialisations, 1);
  // Joseph form and symmetrisation: the covariance is exactly symmetric and positive definite.
  EXPECT_EQ((ekf.covariance() - ekf.covariance().transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(ekf.covariance().llt().info(), Eigen::Success);
}

TEST(TargetEkf, FirstDetectionStartsATentativeTrackWithTheZeroSpeedPrior) {
  const TargetEkfOptions options;
  TargetEkf ekf(options);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kUninitialised);
  EXPECT_EQ(ekf.update(kNsPerS, Eigen::Vector3d(1.0, 2.0, 3.5)), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTentative);
  CtrvState expected;
  expected << 1.0, 2.0, 0.0, 3.5 - 2.0 * kPi, 0.0;
  EXPECT_LT((ekf.state() - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_DOUBLE_EQ(ekf.covariance()(ctrv::kPx, ctrv::kPx), options.sigma_px * options.sigma_px);
  EXPECT_DOUBLE_EQ(ekf.covariance()(ctrv::kV, ctrv::kV), options.initial_sigma_v * options.initial_sigma_v);
  EXPECT_DOUBLE_EQ(ekf.covariance()(ctrv::kThetaDot, ctrv::kThetaDot),
                   options.initial_sigma_theta_dot * options.initial_sigma_theta_dot);
  EXPECT_EQ(ekf.stateTimeNs(), kNsPerS);
  // A consistent second detection confirms it.
  EXPECT_EQ(ekf.update(kNsPerS + tagFrameTimeNs(1), Eigen::Vector3d(1.01, 2.0, 3.5)), UpdateStatus::kAccepted);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTracking);
  EXPECT_EQ(ekf.counters().accepted, 1);
}

TEST(TargetEkf, TentativeTrackRestartsFromAnInconsistentDetection) {
  // The first detection was an outlier: the second does not fit it, so the track starts
  // again from the second, and the third confirms that.
  TargetEkf ekf;
  EXPECT_EQ(ekf.update(tagFrameTimeNs(0), Eigen::Vector3d(4.0, 4.0, 0.0)), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(1), Eigen::Vector3d(0.0, 0.0, 0.0)), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTentative);
  EXPECT_NEAR(ekf.state()[ctrv::kPx], 0.0, 1e-15);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(2), Eigen::Vector3d(0.01, 0.0, 0.0)), UpdateStatus::kAccepted);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTracking);
  EXPECT_EQ(ekf.counters().initialisations, 2);
  EXPECT_EQ(ekf.counters().rejected_outliers, 0);  // not a track yet: nothing to reject from
}

TEST(TargetEkf, TwoDetectionInitialisationRecoversSpeedAndTurnRate) {
  // Noise-free detections 0.1 s apart on a circle: the chord formula is exact under eq. (2).
  TargetEkfOptions options;
  options.initialisation = EkfInitialisation::kTwoDetections;
  TargetEkf ekf(options);
  const double v = 1.2;
  const double theta_dot = -0.8;
  const int64_t dt_ns = kNsPerS / 10;
  EXPECT_EQ(ekf.update(0, circleTruth(v, theta_dot, 3.0, 0.0)), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.update(dt_ns, circleTruth(v, theta_dot, 3.0, 0.1)), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTracking);
  EXPECT_NEAR(ekf.state()[ctrv::kV], v, 1e-12);
  EXPECT_NEAR(ekf.state()[ctrv::kThetaDot], theta_dot, 1e-12);
  EXPECT_NEAR(ekf.state()[ctrv::kTheta], common::wrapAngle(3.0 - 0.08), 1e-12);
  // Var v = 2σ²/(Δt·sinc(a/2))² from the two positions (σpx = σpy), plus q_a·Δt/3 for the
  // end speed against the interval's mean; Var θ̇ = 2σθ²/Δt² + q_alpha·Δt/3.
  const double sinc = std::sin(0.04) / 0.04;
  const double var_v = 2.0 * options.sigma_px * options.sigma_px / std::pow(0.1 * sinc, 2) +
                       options.process_noise.q_a * 0.1 / 3.0;
  const double var_theta_dot = 2.0 * options.sigma_theta * options.sigma_theta / 0.01 +
                               options.process_noise.q_alpha * 0.1 / 3.0;
  // The heading terms of Var v vanish here (the chord is along φ, v·sinc' is ~1e-2·v).
  EXPECT_NEAR(ekf.covariance()(ctrv::kV, ctrv::kV), var_v, 1e-3 * var_v);
  EXPECT_NEAR(ekf.covariance()(ctrv::kThetaDot, ctrv::kThetaDot), var_theta_dot, 1e-12 * var_theta_dot);
  EXPECT_NEAR(ekf.covariance()(ctrv::kTheta, ctrv::kThetaDot), options.sigma_theta * options.sigma_theta / 0.1, 1e-15);
}

TEST(TargetEkf, GateThresholdIsTheChiSquareQuantile) {
  // Put a detection at NIS just inside and just outside the gate along x, with S computed
  // from the reported covariance: the gate must use χ²₃(0.99) = 11.345 on exactly that S.
  for (double factor : {0.98, 1.02}) {
    TargetEkf ekf;
    for (int k = 0; k < 30; ++k) {
      ASSERT_NE(ekf.update(tagFrameTimeNs(k), Eigen::Vector3d::Zero()), UpdateStatus::kRejectedOutlier);
    }
    ASSERT_EQ(ekf.propagateTo(tagFrameTimeNs(30)), PropagateStatus::kPropagated);
    Eigen::Matrix3d S;
    const std::array<int, 3> rows = {0, 1, 3};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) S(i, j) = ekf.covariance()(rows[i], rows[j]);
    }
    const TargetEkfOptions& o = ekf.options();
    S += Eigen::Vector3d(o.sigma_px * o.sigma_px, o.sigma_py * o.sigma_py, o.sigma_theta * o.sigma_theta).asDiagonal();
    const Eigen::Vector3d e_x = Eigen::Vector3d::UnitX();
    const double offset_m = std::sqrt(factor * ekf.gateThreshold() / e_x.dot(S.ldlt().solve(e_x)));
    const Eigen::Vector3d z = ekf.state()[ctrv::kPx] * e_x + offset_m * e_x +
                              Eigen::Vector3d(0.0, ekf.state()[ctrv::kPy], ekf.state()[ctrv::kTheta]);
    const UpdateStatus status = ekf.update(tagFrameTimeNs(30), z);
    EXPECT_EQ(status, factor < 1.0 ? UpdateStatus::kAccepted : UpdateStatus::kRejectedOutlier) << factor;
    EXPECT_NEAR(*ekf.lastNis(), factor * 11.344866730144373, 1e-9);
  }
}

TEST(TargetEkf, MissedDetectionsOnlyPropagate) {
  TargetEkf ekf;
  for (int k = 0; k < 30; ++k) ekf.update(tagFrameTimeNs(k), circleTruth(0.5, 0.2, 0.0, nsToS(tagFrameTimeNs(k))));
  double previous_trace = ekf.covariance().trace();
  CtrvState expected = ekf.state();
  int64_t t_previous_ns = ekf.stateTimeNs();
  for (int k = 30; k < 45; ++k) {  // half a second without detections
    ASSERT_EQ(ekf.propagateTo(tagFrameTimeNs(k)), PropagateStatus::kPropagated);
    expected = propagateCtrv(expected, nsToS(tagFrameTimeNs(k) - t_previous_ns));
    t_previous_ns = tagFrameTimeNs(k);
    EXPECT_LT((ekf.state() - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT(ekf.covariance().trace(), previous_trace);
    previous_trace = ekf.covariance().trace();
    EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTracking);
  }
  // The next detection is accepted and shrinks the covariance again.
  const double t_s = nsToS(tagFrameTimeNs(45));
  EXPECT_EQ(ekf.update(tagFrameTimeNs(45), circleTruth(0.5, 0.2, 0.0, t_s)), UpdateStatus::kAccepted);
  EXPECT_LT(ekf.covariance().trace(), previous_trace);
}

TEST(TargetEkf, TimeoutLosesTheTrackAndANewDetectionRestartsIt) {
  TargetEkfOptions options;
  options.lost_timeout_s = 1.0;
  TargetEkf ekf(options);
  for (int k = 0; k < 30; ++k) ekf.update(tagFrameTimeNs(k), Eigen::Vector3d(0.1 * k / 30.0, 0.0, 0.0));
  const int64_t t_last_ns = tagFrameTimeNs(29);
  ASSERT_EQ(ekf.propagateTo(t_last_ns + kNsPerS), PropagateStatus::kPropagated);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTracking);  // exactly at the timeout: still tracking
  ASSERT_EQ(ekf.propagateTo(t_last_ns + kNsPerS + 1000000), PropagateStatus::kPropagated);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kLost);
  double previous_trace = ekf.covariance().trace();
  for (int s = 2; s <= 6; s += 2) {  // lost, the uncertainty keeps growing
    ASSERT_EQ(ekf.propagateTo(t_last_ns + s * kNsPerS), PropagateStatus::kPropagated);
    EXPECT_GT(ekf.covariance().trace(), previous_trace);
    previous_trace = ekf.covariance().trace();
    EXPECT_EQ(ekf.trackStatus(), TrackStatus::kLost);
  }
  // A detection far from the prediction re-initialises rather than being gated out.
  const int64_t t_new_ns = t_last_ns + 7 * kNsPerS;
  EXPECT_EQ(ekf.update(t_new_ns, Eigen::Vector3d(10.0, -3.0, 1.0)), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTentative);
  EXPECT_NEAR(ekf.state()[ctrv::kPx], 10.0, 1e-15);
  EXPECT_EQ(ekf.update(t_new_ns + tagFrameTimeNs(1), Eigen::Vector3d(10.0, -3.0, 1.0)), UpdateStatus::kAccepted);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kTracking);
}

TEST(TargetEkf, UnconfirmedTentativeTrackTimesOut) {
  TargetEkf ekf;
  ekf.update(0, Eigen::Vector3d(1.0, 1.0, 0.0));
  EXPECT_EQ(ekf.propagateTo(2 * kNsPerS), PropagateStatus::kPropagated);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kLost);
  EXPECT_EQ(ekf.update(2 * kNsPerS + 1, Eigen::Vector3d(1.0, 1.0, 0.0)), UpdateStatus::kInitialised);
}

TEST(TargetEkf, RejectsOutOfOrderDuplicateAndNonFiniteDetections) {
  TargetEkf ekf;
  ekf.update(tagFrameTimeNs(0), Eigen::Vector3d(0.0, 0.0, 0.0));
  ekf.update(tagFrameTimeNs(1), Eigen::Vector3d(0.01, 0.0, 0.0));
  const CtrvState state = ekf.state();
  const CtrvMatrix covariance = ekf.covariance();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ekf.update(tagFrameTimeNs(1), Eigen::Vector3d(0.02, 0.0, 0.0)), UpdateStatus::kRejectedDuplicate);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(0), Eigen::Vector3d(0.02, 0.0, 0.0)), UpdateStatus::kRejectedOutOfOrder);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(2), Eigen::Vector3d(nan, 0.0, 0.0)), UpdateStatus::kInvalid);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(2), Eigen::Vector3d(0.0, 0.0, inf)), UpdateStatus::kInvalid);
  EXPECT_EQ(ekf.state(), state);
  EXPECT_EQ(ekf.covariance(), covariance);
  EXPECT_EQ(ekf.propagateTo(tagFrameTimeNs(0)), PropagateStatus::kRejectedOutOfOrder);
  // Propagating moves the filter's time: a detection older than it is out of order.
  EXPECT_EQ(ekf.propagateTo(tagFrameTimeNs(5)), PropagateStatus::kPropagated);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(4), Eigen::Vector3d(0.02, 0.0, 0.0)), UpdateStatus::kRejectedOutOfOrder);
  EXPECT_EQ(ekf.update(tagFrameTimeNs(5), Eigen::Vector3d(0.02, 0.0, 0.0)), UpdateStatus::kAccepted);
  EXPECT_EQ(ekf.counters().rejected_duplicates, 1);
  EXPECT_EQ(ekf.counters().rejected_out_of_order, 2);
  EXPECT_EQ(ekf.counters().rejected_invalid, 2);
  EXPECT_EQ(ekf.counters().accepted, 2);
}

TEST(TargetEkf, NothingToPropagateBeforeTheFirstDetection) {
  TargetEkf ekf;
  EXPECT_EQ(ekf.propagateTo(kNsPerS), PropagateStatus::kUninitialised);
  EXPECT_FALSE(ekf.lastNis().has_value());
  EXPECT_EQ(ekf.state(), CtrvState::Zero());
}

TEST(TargetEkf, NonFiniteCovarianceResetsTheFilter) {
  // A valid but absurd acceleration density overflows the covariance within seconds: the
  // filter must say so and start over, never hand out the infinities.
  TargetEkfOptions options;
  options.process_noise.q_a = 1e308;
  TargetEkf ekf(options);
  ASSERT_EQ(ekf.update(0, Eigen::Vector3d::Zero()), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.propagateTo(10 * kNsPerS), PropagateStatus::kNumericalReset);
  EXPECT_EQ(ekf.trackStatus(), TrackStatus::kUninitialised);
  EXPECT_TRUE(ekf.covariance().allFinite());
  EXPECT_TRUE(ekf.state().allFinite());
  ASSERT_EQ(ekf.update(11 * kNsPerS, Eigen::Vector3d::Zero()), UpdateStatus::kInitialised);
  EXPECT_EQ(ekf.update(21 * kNsPerS, Eigen::Vector3d::Zero()), UpdateStatus::kNumericalReset);
  EXPECT_EQ(ekf.counters().numerical_resets, 2);
}

TEST(TargetEkf, HugeFiniteDetectionIsAnOutlierNotANan) {
  TargetEkf ekf;
  for (int k = 0; k < 10; ++k) ekf.update(tagFrameTimeNs(k), Eigen::Vector3d::Zero());
  EXPECT_EQ(ekf.update(tagFrameTimeNs(10), Eigen::Vector3d(1e300, -1e300, 0.0)), UpdateStatus::kRejectedOutlier);
  ASSERT_TRUE(ekf.lastNis().has_value());
  EXPECT_FALSE(std::isnan(*ekf.lastNis()));
  EXPECT_TRUE(ekf.state().allFinite());
}

TEST(TargetEkf, InvalidOptionsDisableTheFilter) {
  TargetEkfOptions options;
  options.sigma_px = 0.0;
  TargetEkf ekf(options);
  EXPECT_NE(ekf.optionsError().find("sigma_px"), std::string::npos);
  EXPECT_EQ(ekf.update(0, Eigen::Vector3d::Zero()), UpdateStatus::kInvalidOptions);
  EXPECT_EQ(ekf.propagateTo(1), PropagateStatus::kInvalidOptions);
  EXPECT_TRUE(TargetEkf().optionsError().empty());
}

TEST(TargetEkfOptions, NamesTheOffendingOption) {
  struct Bad {
    const char* name;
    void (*spoil)(TargetEkfOptions&);
  };
  const std::vector<Bad> cases = {
      {"q_a", [](TargetEkfOptions& o) { o.process_noise.q_a = -1.0; }},
      {"q_alpha", [](TargetEkfOptions& o) { o.process_noise.q_alpha = std::nan(""); }},
      {"sigma_px", [](TargetEkfOptions& o) { o.sigma_px = -0.1; }},
      {"sigma_py", [](TargetEkfOptions& o) { o.sigma_py = 0.0; }},
      {"sigma_theta", [](TargetEkfOptions& o) { o.sigma_theta = std::numeric_limits<double>::infinity(); }},
      {"gate_probability", [](TargetEkfOptions& o) { o.gate_probability = 1.0; }},
      {"gate_probability", [](TargetEkfOptions& o) { o.gate_probability = 0.0; }},
      {"lost_timeout_s", [](TargetEkfOptions& o) { o.lost_timeout_s = 0.0; }},
      {"initial_sigma_v", [](TargetEkfOptions& o) { o.initial_sigma_v = 0.0; }},
      {"initial_sigma_theta_dot", [](TargetEkfOptions& o) { o.initial_sigma_theta_dot = -1.0; }},
      {"max_propagation_step_s", [](TargetEkfOptions& o) { o.max_propagation_step_s = 0.0; }},
  };
  std::string error;
  EXPECT_TRUE(TargetEkfOptions{}.isValid(&error));
  for (const Bad& bad : cases) {
    TargetEkfOptions options;
    bad.spoil(options);
    EXPECT_FALSE(options.isValid(&error)) << bad.name;
    EXPECT_NE(error.find(bad.name), std::string::npos) << error;
  }
}

TEST(ChiSquare3Quantile, MatchesTabulatedValues) {
  EXPECT_NEAR(chiSquare3Quantile(0.99), 11.344866730144373, 1e-9);
  EXPECT_NEAR(chiSquare3Quantile(0.95), 7.814727903251178, 1e-9);
  EXPECT_NEAR(chiSquare3Quantile(0.5), 2.365973884375338, 1e-9);
  EXPECT_EQ(chiSquare3Quantile(0.0), 0.0);
  EXPECT_EQ(chiSquare3Quantile(1.0), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(TargetEkf().gateThreshold(), 11.344866730144373, 1e-9);
}

TEST(TargetEkfStatus, HasStableNames) {
  EXPECT_STREQ(toString(UpdateStatus::kRejectedOutlier), "rejected_outlier");
  EXPECT_STREQ(toString(UpdateStatus::kNumericalReset), "numerical_reset");
  EXPECT_STREQ(toString(PropagateStatus::kPropagated), "propagated");
  EXPECT_STREQ(toString(TrackStatus::kLost), "lost");
  EXPECT_STREQ(toString(EkfInitialisation::kTwoDetections), "two_detections");
}

}  // namespace
}  // namespace quadtrack::target
