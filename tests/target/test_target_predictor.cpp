#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "target/ctrv_model.hpp"
#include "target/tag_frame_clock.hpp"
#include "target/target_ekf.hpp"
#include "target/target_predictor.hpp"

namespace quadtrack::target {
namespace {

using test::kTagFrameRateHz;
using test::nsToS;
using test::tagFrameTimeNs;

constexpr int kFramesBeforePredicting = 300;  // 10 s of detections before predicting

// A UGV driving at constant speed v and turn rate θ̇ from the origin with heading θ0: the
// closed-form solution of eq. (2) (a straight line for θ̇ = 0). Returns [px, py, θ].
struct Path {
  double v = 0.5;
  double theta_dot = 0.4;
  double theta0_rad = 0.3;

  Eigen::Vector3d at(double t_s) const {
    const double theta_rad = theta0_rad + theta_dot * t_s;
    if (theta_dot == 0.0) return {v * t_s * std::cos(theta0_rad), v * t_s * std::sin(theta0_rad), theta_rad};
    const double radius_m = v / theta_dot;
    return {radius_m * (std::sin(theta_rad) - std::sin(theta0_rad)),
            radius_m * (std::cos(theta0_rad) - std::cos(theta_rad)), theta_rad};
  }
};

// A filter fed kFramesBeforePredicting detections of the path, with measurement noise of the filter's
// stds times noise_scale (0: noise-free).
TargetEkf trackPath(const Path& path, double noise_scale, std::mt19937& rng) {
  TargetEkf ekf;
  std::normal_distribution<double> normal(0.0, 1.0);
  const TargetEkfOptions& o = ekf.options();
  for (int k = 0; k < kFramesBeforePredicting; ++k) {
    Eigen::Vector3d z = path.at(nsToS(tagFrameTimeNs(k)));
    z += noise_scale * Eigen::Vector3d(o.sigma_px * normal(rng), o.sigma_py * normal(rng), o.sigma_theta * normal(rng));
    ekf.update(tagFrameTimeNs(k), z);
  }
  return ekf;
}

// Position error of the prediction's sample at horizon_s against the path.
double errorAt(const TargetPrediction& prediction, const Path& path, double horizon_s) {
  for (std::size_t i = 0; i < prediction.times_s.size(); ++i) {
    if (std::abs(prediction.times_s[i] - prediction.times_s.front() - horizon_s) < 1e-9) {
      return (prediction.p_world_xy[i] - path.at(prediction.times_s[i]).head<2>()).norm();
    }
  }
  ADD_FAILURE() << "no sample at " << horizon_s << " s";
  return std::numeric_limits<double>::infinity();
}

TargetPredictionOptions predictionOptions(MotionModel model, double horizon_s = 2.0) {
  TargetPredictionOptions options;
  options.horizon_s = horizon_s;
  options.dt_s = 0.1;
  options.model = model;
  return options;
}

TEST(TargetPredictor, NoiseFreeCircleAndLineArePredictedToCentimetres) {
  // Noise-free detections of a path eq. (2) describes exactly: after 10 s the estimate has
  // converged (to < 1 mm, < 1 mrad/s), so 2 s ahead the error must stay below 5 cm.
  std::mt19937 rng(1);
  for (const Path& path : {Path{0.5, 0.4, 0.3}, Path{0.8, 0.0, -2.0}}) {
    const TargetEkf ekf = trackPath(path, 0.0, rng);
    const TargetPrediction prediction = predictTarget(ekf, predictionOptions(MotionModel::kCtrv));
    ASSERT_TRUE(prediction.ok()) << prediction.message;
    const double error_m = errorAt(prediction, path, 2.0);
    std::printf("[predict] noise-free %s: 2 s CTRV error %.2e m\n", path.theta_dot == 0.0 ? "line" : "circle", error_m);
    EXPECT_LT(error_m, 0.05);
    // The velocity output is the state's v along θ.
    const double theta_end = path.theta0_rad + path.theta_dot * prediction.times_s.back();
    EXPECT_LT((prediction.v_world_xy.back() - path.v * Eigen::Vector2d(std::cos(theta_end), std::sin(theta_end))).norm(),
              0.01);
  }
}

TEST(TargetPredictor, ConstantVelocityIsWorseOnTheCircleThanCtrv) {
  // On a circle of radius 1.25 m at 0.5 m/s the target turns 0.8 rad in 2 s: a straight
  // prediction is off by R·|e^{ia} - 1 - ia|-ish ≈ 0.39 m, while CTRV follows the arc.
  std::mt19937 rng(2);
  const Path circle{0.5, 0.4, 0.3};
  const TargetEkf ekf = trackPath(circle, 0.0, rng);
  const double ctrv_error_m = errorAt(predictTarget(ekf, predictionOptions(MotionModel::kCtrv)), circle, 2.0);
  const double cv_error_m = errorAt(predictTarget(ekf, predictionOptions(MotionModel::kConstantVelocity)), circle, 2.0);
  std::printf("[predict] circle 2 s error: CTRV %.2e m, constant velocity %.3f m\n", ctrv_error_m, cv_error_m);
  EXPECT_GT(cv_error_m, 0.3);
  EXPECT_GT(cv_error_m, 10.0 * ctrv_error_m);
  // On a straight line the two models agree.
  const Path line{0.8, 0.0, -2.0};
  const TargetEkf line_ekf = trackPath(line, 0.0, rng);
  EXPECT_LT(errorAt(predictTarget(line_ekf, predictionOptions(MotionModel::kConstantVelocity)), line, 2.0), 0.05);
}

// With decays, each 0.1 s step starts with θ̇ and v scaled by exp(−0.1/τ): over the 3 s the
// speed falls to exactly v·exp(−3/τ_v), and the heading turns by the geometric sum
// θ̇·0.1·Σ_k exp(−0.1 k/τ_θ̇) (k = 1..30), far less than CTRV's constant-rate 3 θ̇.
TEST(TargetPredictor, DecaysBendTheCircleOpenAndSlowTheTarget) {
  std::mt19937 rng(5);
  const Path circle{0.5, 0.4, 0.3};
  const TargetEkf ekf = trackPath(circle, 0.0, rng);
  TargetPredictionOptions options = predictionOptions(MotionModel::kCtrv, 3.0);
  const TargetPrediction ctrv = predictTarget(ekf, options);
  options.turn_rate_decay_s = 1.0;
  options.speed_decay_s = 2.0;
  const TargetPrediction decayed = predictTarget(ekf, options);
  ASSERT_TRUE(decayed.ok()) << decayed.message;
  ASSERT_EQ(decayed.times_s, ctrv.times_s);
  const double v0 = ekf.speedMps();
  EXPECT_NEAR(decayed.v_world_xy.back().norm(), std::abs(v0) * std::exp(-3.0 / 2.0), 1e-9);
  const auto heading = [](const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); };
  double expected_turn = 0.0;
  for (int k = 1; k <= 30; ++k) expected_turn += ekf.state()[ctrv::kThetaDot] * 0.1 * std::exp(-0.1 * k / 1.0);
  const double turned = heading(decayed.v_world_xy.back()) - heading(decayed.v_world_xy.front());
  EXPECT_NEAR(turned, expected_turn, 1e-6);
  EXPECT_NEAR(heading(ctrv.v_world_xy.back()) - heading(ctrv.v_world_xy.front()), 3.0 * 0.4, 1e-3);
  // Infinite decay times are the model itself, to the bit.
  options.turn_rate_decay_s = options.speed_decay_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(predictTarget(ekf, options).p_world_xy, ctrv.p_world_xy);
  options.speed_decay_s = 0.0;
  EXPECT_EQ(predictTarget(ekf, options).status, PredictionStatus::kInvalidInput);
}

TEST(TargetPredictor, NoisyDetectionsGiveLargerErrorsCoveredByAGrowingCovariance) {
  // 50 independent runs with the filter's measurement noise. Each predicted covariance must
  // grow with the horizon; the mean error must exceed the noise-free one and grow with the
  // horizon (the estimation error of v, θ, θ̇ is extrapolated); and the covariance must cover
  // the error: the truth has no process noise, so the predicted covariance (which includes
  // it) is conservative, and the average of the 2-dof normalised errors must stay below the
  // 97.5 % point of χ²(2·50)/50 = 2.59 (Wilson-Hilferty).
  constexpr int kRuns = 50;
  const Path circle{0.5, 0.4, 0.3};
  std::mt19937 rng(3);
  const double noise_free_m = errorAt(predictTarget(trackPath(circle, 0.0, rng), predictionOptions(MotionModel::kCtrv)),
                                      circle, 2.0);
  double error_sum_m = 0.0;
  double half_second_error_sum_m = 0.0;
  double normalised_sum = 0.0;
  for (int r = 0; r < kRuns; ++r) {
    const TargetEkf ekf = trackPath(circle, 1.0, rng);
    const TargetPrediction prediction = predictTarget(ekf, predictionOptions(MotionModel::kCtrv));
    ASSERT_TRUE(prediction.ok());
    for (std::size_t i = 1; i < prediction.position_covariance.size(); ++i) {
      ASSERT_GT(prediction.position_covariance[i].trace(), prediction.position_covariance[i - 1].trace()) << i;
    }
    const Eigen::Vector2d e = prediction.p_world_xy.back() - circle.at(prediction.times_s.back()).head<2>();
    error_sum_m += e.norm() / kRuns;
    half_second_error_sum_m += errorAt(prediction, circle, 0.5) / kRuns;
    normalised_sum += e.dot(prediction.position_covariance.back().ldlt().solve(e)) / kRuns;
  }
  const double c = 2.0 / (9.0 * 2.0 * kRuns);
  const double upper = 2.0 * kRuns * std::pow(1.0 - c + 1.959963984540054 * std::sqrt(c), 3) / kRuns;
  std::printf("[predict] noisy circle: mean error 0.5 s %.4f m, 2 s %.4f m (noise-free %.2e m), mean normalised %.3f "
              "(< %.3f)\n",
              half_second_error_sum_m, error_sum_m, noise_free_m, normalised_sum, upper);
  EXPECT_GT(error_sum_m, noise_free_m);
  EXPECT_GT(error_sum_m, half_second_error_sum_m);
  EXPECT_LT(normalised_sum, upper);
}

TEST(TargetPredictor, SamplesFromTheFilterTimeToTheHorizon) {
  std::mt19937 rng(4);
  const TargetEkf ekf = trackPath(Path{}, 0.0, rng);
  TargetPredictionOptions options;
  options.horizon_s = 1.0;
  options.dt_s = 0.3;  // not a divisor: the last step is 0.1 s
  const TargetPrediction prediction = predictTarget(ekf, options);
  ASSERT_TRUE(prediction.ok());
  ASSERT_EQ(prediction.times_s.size(), 5u);
  const double t0_s = nsToS(ekf.stateTimeNs());
  const double expected_offsets_s[] = {0.0, 0.3, 0.6, 0.9, 1.0};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(prediction.times_s[i] - t0_s, expected_offsets_s[i], 1e-12);
  EXPECT_EQ(prediction.p_world_xy.size(), 5u);
  EXPECT_EQ(prediction.v_world_xy.size(), 5u);
  EXPECT_EQ(prediction.position_covariance.size(), 5u);
  // The first sample is the filter's estimate; the means follow eq. (2) exactly.
  EXPECT_EQ(prediction.p_world_xy[0], ekf.state().head<2>());
  EXPECT_EQ(prediction.position_covariance[0], (ekf.covariance().topLeftCorner<2, 2>()));
  EXPECT_LT((prediction.p_world_xy[4] - propagateCtrv(ekf.state(), 1.0).head<2>()).norm(), 1e-12);
  EXPECT_EQ(prediction.track_status, TrackStatus::kTracking);
}

TEST(TargetPrediction, LargestSigmaIsTheRootOfTheLargerEigenvalue) {
  TargetPrediction prediction;
  Eigen::Matrix2d P;
  P << 0.05, 0.02, 0.02, 0.01;
  prediction.position_covariance = {P, Eigen::Matrix2d::Identity() * 0.04, Eigen::Matrix2d::Zero()};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(P);
  EXPECT_NEAR(prediction.largestSigma(0), std::sqrt(eigen.eigenvalues().maxCoeff()), 1e-12);
  EXPECT_NEAR(prediction.largestSigma(1), 0.2, 1e-12);
  EXPECT_EQ(prediction.largestSigma(2), 0.0);
}

TEST(TargetPredictor, RejectsBadInputWithAStatus) {
  std::mt19937 rng(5);
  const TargetEkf ekf = trackPath(Path{}, 0.0, rng);
  struct Bad {
    double horizon_s;
    double dt_s;
    const char* name;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Bad& bad : {Bad{0.0, 0.1, "horizon_s"}, Bad{-1.0, 0.1, "horizon_s"}, Bad{nan, 0.1, "horizon_s"},
                         Bad{3.0, 0.0, "dt_s"}, Bad{3.0, -0.1, "dt_s"}, Bad{3.0, nan, "dt_s"}, Bad{1.0, 2.0, "dt_s"},
                         Bad{1e4, 1e-3, "100000"}}) {
    TargetPredictionOptions options;
    options.horizon_s = bad.horizon_s;
    options.dt_s = bad.dt_s;
    const TargetPrediction prediction = predictTarget(ekf, options);
    EXPECT_EQ(prediction.status, PredictionStatus::kInvalidInput) << bad.horizon_s << " " << bad.dt_s;
    EXPECT_NE(prediction.message.find(bad.name), std::string::npos) << prediction.message;
    EXPECT_TRUE(prediction.times_s.empty());
  }
  const TargetPrediction none = predictTarget(TargetEkf{}, TargetPredictionOptions{});
  EXPECT_EQ(none.status, PredictionStatus::kNoTrack);
  EXPECT_STREQ(toString(none.status), "no_track");
  EXPECT_STREQ(toString(PredictionStatus::kOk), "ok");
}

}  // namespace
}  // namespace quadtrack::target
