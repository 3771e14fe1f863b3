#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "common/angles.hpp"
#include "common/dense_solvers.hpp"
#include "target/ctrv_model.hpp"

namespace quadtrack::target {
namespace {

CtrvState makeState(double px, double py, double v, double theta_rad, double theta_dot) {
  CtrvState x;
  x << px, py, v, theta_rad, theta_dot;
  return x;
}

// States covering the cases that matter: generic, straight (θ̇ = 0), nearly straight
// (series branch), both sides of the series/closed-form switch at |θ̇·dt| = 0.5, more than
// a full turn, reversing, and a heading near ±π.
struct Case {
  CtrvState x;
  double dt_s;
};
std::vector<Case> testCases() {
  return {
      {makeState(1.0, -2.0, 1.3, 0.7, 0.4), 0.5},
      {makeState(0.5, 0.2, 0.8, -1.1, 0.0), 0.7},
      {makeState(0.5, 0.2, 0.8, -1.1, 1e-9), 0.7},
      {makeState(0.5, 0.2, 0.8, 2.0, 1e-4), 0.7},
      {makeState(-3.0, 4.0, 1.1, 0.3, 1.0 - 1e-9), 0.5},
      {makeState(-3.0, 4.0, 1.1, 0.3, 1.0 + 1e-9), 0.5},
      {makeState(2.0, 1.0, 0.9, -2.5, -3.5), 2.0},
      {makeState(0.0, 0.0, -0.6, 3.1, 0.25), 1.5},
  };
}

// The ODE of eq. (2), integrated by classical RK4 as an independent reference.
CtrvState rk4(CtrvState x, double dt_s, int steps) {
  auto f = [](const CtrvState& s) {
    CtrvState d = CtrvState::Zero();
    d[ctrv::kPx] = s[ctrv::kV] * std::cos(s[ctrv::kTheta]);
    d[ctrv::kPy] = s[ctrv::kV] * std::sin(s[ctrv::kTheta]);
    d[ctrv::kTheta] = s[ctrv::kThetaDot];
    return d;
  };
  const double h = dt_s / steps;
  for (int i = 0; i < steps; ++i) {
    const CtrvState k1 = f(x);
    const CtrvState k2 = f(x + 0.5 * h * k1);
    const CtrvState k3 = f(x + 0.5 * h * k2);
    const CtrvState k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

// The difference of two states with the heading taken the short way round.
CtrvState stateDifference(const CtrvState& a, const CtrvState& b) {
  CtrvState d = a - b;
  d[ctrv::kTheta] = common::angleDifference(a[ctrv::kTheta], b[ctrv::kTheta]);
  return d;
}

TEST(CtrvModel, ExactIntegrationMatchesRk4OfTheOde) {
  for (const Case& c : testCases()) {
    const CtrvState exact = propagateCtrv(c.x, c.dt_s);
    const CtrvState reference = rk4(c.x, c.dt_s, 4000);
    // RK4's global error ~ (h·θ̇)⁴·|v|·dt with h = dt/4000: below 1e-13 here.
    EXPECT_LT(stateDifference(exact, reference).cwiseAbs().maxCoeff(), 1e-11) << c.x.transpose();
    EXPECT_GT(exact[ctrv::kTheta], -std::numbers::pi);
    EXPECT_LE(exact[ctrv::kTheta], std::numbers::pi);
  }
}

TEST(CtrvModel, StraightLineAndCircleHaveTheirClosedForms) {
  const CtrvState straight = propagateCtrv(makeState(1.0, 2.0, 2.0, std::numbers::pi / 2.0, 0.0), 3.0);
  EXPECT_NEAR(straight[ctrv::kPx], 1.0, 1e-15);
  EXPECT_NEAR(straight[ctrv::kPy], 8.0, 1e-15);
  // Half a turn on a circle of radius v/θ̇ = 2 m ends 4 m across, heading reversed.
  const CtrvState half_turn = propagateCtrv(makeState(0.0, 0.0, 1.0, 0.0, 0.5), std::numbers::pi / 0.5);
  EXPECT_NEAR(half_turn[ctrv::kPx], 0.0, 1e-14);
  EXPECT_NEAR(half_turn[ctrv::kPy], 4.0, 1e-14);
  EXPECT_NEAR(std::abs(half_turn[ctrv::kTheta]), std::numbers::pi, 1e-14);
}

// Central differences; the heading row is differenced the short way round.
CtrvMatrix numericJacobian(const CtrvState& x, double dt_s) {
  CtrvMatrix F;
  for (int j = 0; j < 5; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    CtrvState plus = x;
    CtrvState minus = x;
    plus[j] += h;
    minus[j] -= h;
    F.col(j) = stateDifference(propagateCtrv(plus, dt_s), propagateCtrv(minus, dt_s)) / (2.0 * h);
  }
  return F;
}

TEST(CtrvModel, JacobianMatchesCentralDifferences) {
  for (const Case& c : testCases()) {
    const CtrvMatrix analytic = ctrvJacobian(c.x, c.dt_s);
    const CtrvMatrix numeric = numericJacobian(c.x, c.dt_s);
    // Central differences with h = 1e-6: truncation h²·|f'''|/6 ≈ 1e-11·|v|·dt⁴, rounding
    // ε·|p|/h ≈ 1e-9; an error in any entry larger than 1e-7 is a wrong derivative.
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-7) << c.x.transpose() << "\n" << analytic - numeric;
  }
}

// eq. (2) in closed form at long double precision: px += v/θ̇·(sin(θ+a) - sin θ), ...,
// and its θ̇ derivatives; a reference for the double-precision, series-switched code.
struct LongDoubleReference {
  long double px, py, dpx_dtheta_dot, dpy_dtheta_dot;
};
LongDoubleReference longDoubleReference(const CtrvState& x, double dt_s) {
  const long double v = x[ctrv::kV];
  const long double theta = x[ctrv::kTheta];
  const long double w = x[ctrv::kThetaDot];
  const long double dt = dt_s;
  const long double theta_end = theta + w * dt;
  const long double dsin = std::sin(theta_end) - std::sin(theta);
  const long double dcos = std::cos(theta) - std::cos(theta_end);
  return {x[ctrv::kPx] + v / w * dsin, x[ctrv::kPy] + v / w * dcos,
          -v / (w * w) * dsin + v * dt / w * std::cos(theta_end), -v / (w * w) * dcos + v * dt / w * std::sin(theta_end)};
}

TEST(CtrvModel, SmoothThroughZeroTurnRateAndAcrossTheSeriesSwitch) {
  const double dt_s = 0.8;
  const double v = 1.7;
  // Sweep a = θ̇·dt over ±[1e-3, 3] through the switch at 0.5. The long double closed form
  // of the θ̇ column cancels to ~ε_ld/a² ≈ 5e-14 (relative to v·dt²) at a = 1e-3, which is
  // why the sweep starts there; the double result must agree to 1e-12 of v·dt (state) and
  // of v·dt² (θ̇ column). Below 1e-3 the Taylor check that follows takes over.
  for (double sign : {-1.0, 1.0}) {
    for (double a = 1e-3; a < 3.0; a *= 1.05) {
      const CtrvState x = makeState(0.3, -0.2, v, 0.9, sign * a / dt_s);
      const CtrvState next = propagateCtrv(x, dt_s);
      const CtrvMatrix F = ctrvJacobian(x, dt_s);
      const LongDoubleReference ref = longDoubleReference(x, dt_s);
      ASSERT_NEAR(next[ctrv::kPx], static_cast<double>(ref.px), 1e-12 * v * dt_s) << a;
      ASSERT_NEAR(next[ctrv::kPy], static_cast<double>(ref.py), 1e-12 * v * dt_s) << a;
      ASSERT_NEAR(F(ctrv::kPx, ctrv::kThetaDot), static_cast<double>(ref.dpx_dtheta_dot), 1e-12 * v * dt_s * dt_s) << a;
      ASSERT_NEAR(F(ctrv::kPy, ctrv::kThetaDot), static_cast<double>(ref.dpy_dtheta_dot), 1e-12 * v * dt_s * dt_s) << a;
    }
  }
  // Towards θ̇ = 0 the flow is a smooth function of θ̇: f(θ̇) = f(0) + θ̇·∂f/∂θ̇(0) + O(θ̇²),
  // the remainder bounded by |v|·dt³·θ̇² (|S''|, |C''| ≤ 1/3 along the segment).
  const CtrvState x0 = makeState(0.3, -0.2, v, 0.9, 0.0);
  const CtrvState f0 = propagateCtrv(x0, dt_s);
  const CtrvMatrix F0 = ctrvJacobian(x0, dt_s);
  for (double theta_dot = 1e-12; theta_dot < 1e-1; theta_dot *= 10.0) {
    CtrvState x = x0;
    x[ctrv::kThetaDot] = theta_dot;
    const CtrvState first_order = f0 + F0.col(ctrv::kThetaDot) * theta_dot;
    const double bound = v * std::pow(dt_s, 3) * theta_dot * theta_dot + 4e-16 * (1.0 + v * dt_s);
    EXPECT_LT(stateDifference(propagateCtrv(x, dt_s), first_order).head<2>().cwiseAbs().maxCoeff(), bound) << theta_dot;
    EXPECT_LT((ctrvJacobian(x, dt_s) - F0).cwiseAbs().maxCoeff(), v * dt_s * dt_s * theta_dot * dt_s + 1e-15) << theta_dot;
  }
}

TEST(CtrvModel, SincAndDerivativeMatchTheirClosedForms) {
  EXPECT_EQ(sincAndDerivative(0.0), Eigen::Vector2d(1.0, 0.0));
  for (double a : {1e-6, 1e-3, 0.1, 0.49, 0.51, 1.0, 3.0, -2.0}) {
    const Eigen::Vector2d s = sincAndDerivative(a);
    EXPECT_NEAR(s[0], std::sin(a) / a, 1e-15) << a;
    // The closed-form derivative cancels to ~ε/a²; compare where it is trustworthy.
    const double expected = std::abs(a) > 1e-2 ? (a * std::cos(a) - std::sin(a)) / (a * a) : -a / 3.0 + a * a * a / 30.0;
    EXPECT_NEAR(s[1], expected, std::abs(a) > 1e-2 ? 1e-13 : 1e-15) << a;
  }
}

// ∫₀^dt b bᵀ ds by the midpoint rule on many points: the definition of Q, as a reference
// for the 4-point Gauss-Legendre rule in ctrvProcessNoise.
CtrvMatrix processNoiseByMidpointRule(const CtrvState& x, double dt_s, const CtrvNoise& noise, int points) {
  CtrvMatrix Q = CtrvMatrix::Zero();
  const double ds = dt_s / points;
  for (int i = 0; i < points; ++i) {
    const double s = (i + 0.5) * ds;
    CtrvState x_at_s = x;
    x_at_s[ctrv::kTheta] += x[ctrv::kThetaDot] * s;
    const CtrvMatrix phi = ctrvJacobian(x_at_s, dt_s - s);
    Q += ds * (noise.q_a * phi.col(ctrv::kV) * phi.col(ctrv::kV).transpose() +
               noise.q_alpha * phi.col(ctrv::kThetaDot) * phi.col(ctrv::kThetaDot).transpose());
  }
  return Q;
}

TEST(CtrvProcessNoise, IsSymmetricPositiveSemidefinite) {
  const CtrvNoise noise{0.3, 0.7};
  for (const Case& c : testCases()) {
    const CtrvMatrix Q = ctrvProcessNoise(c.x, c.dt_s, noise);
    EXPECT_EQ((Q - Q.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::VectorXd eigenvalues = common::symmetricEigenvalues(Q);
    EXPECT_GE(eigenvalues.minCoeff(), -1e-14 * eigenvalues.maxCoeff()) << c.x.transpose();
    EXPECT_GT(Q(ctrv::kV, ctrv::kV), 0.0);
  }
}

TEST(CtrvProcessNoise, HasTheClosedFormOfTheStraightLine) {
  // At θ̇ = 0 the noise columns of Φ(τ) are b_v = [τ u, 1, 0, 0] and
  // b_θ̇ = [v τ²/2 n, 0, τ, 1] (u along the heading, n left of it); integrating the
  // polynomials over τ ∈ [0, dt] gives the familiar white-noise-jerk/acceleration blocks.
  const double q_a = 0.4;
  const double q_alpha = 0.9;
  const double v = 1.5;
  const double theta_rad = 0.6;
  const double dt = 0.3;
  const CtrvMatrix Q = ctrvProcessNoise(makeState(1.0, 2.0, v, theta_rad, 0.0), dt, CtrvNoise{q_a, q_alpha});
  const Eigen::Vector2d u(std::cos(theta_rad), std::sin(theta_rad));
  const Eigen::Vector2d n(-std::sin(theta_rad), std::cos(theta_rad));
  CtrvMatrix expected = CtrvMatrix::Zero();
  expected.topLeftCorner<2, 2>() = q_a * std::pow(dt, 3) / 3.0 * u * u.transpose() +
                                   q_alpha * v * v * std::pow(dt, 5) / 20.0 * n * n.transpose();
  expected.block<2, 1>(0, ctrv::kV) = q_a * dt * dt / 2.0 * u;
  expected.block<2, 1>(0, ctrv::kTheta) = q_alpha * v * std::pow(dt, 4) / 8.0 * n;
  expected.block<2, 1>(0, ctrv::kThetaDot) = q_alpha * v * std::pow(dt, 3) / 6.0 * n;
  expected(ctrv::kV, ctrv::kV) = q_a * dt;
  expected(ctrv::kTheta, ctrv::kTheta) = q_alpha * std::pow(dt, 3) / 3.0;
  expected(ctrv::kTheta, ctrv::kThetaDot) = q_alpha * dt * dt / 2.0;
  expected(ctrv::kThetaDot, ctrv::kThetaDot) = q_alpha * dt;
  expected.triangularView<Eigen::StrictlyLower>() = expected.transpose().triangularView<Eigen::StrictlyLower>();
  EXPECT_LT((Q - expected).cwiseAbs().maxCoeff(), 1e-15 * expected.cwiseAbs().maxCoeff() + 1e-18) << Q - expected;
}

TEST(CtrvProcessNoise, QuadratureMatchesFineIntegrationOnATurn) {
  // Half a radian of turn within the step (five times the default sub-step's at 2 rad/s).
  // The midpoint rule's relative error ~ (dt/n)²/24·|b''|/|b| ≈ 1e-12 with n = 20000
  // points; the Gauss-Legendre rule's ≈ 2e-8·(θ̇ dt)⁸ ≈ 6e-11. A Q built with a frozen
  // heading would be off by ~(θ̇ dt)²/10 ≈ 2e-2.
  const CtrvNoise noise{0.2, 0.5};
  const CtrvState x = makeState(0.0, 0.0, 1.5, -0.4, 2.0);
  const CtrvMatrix Q = ctrvProcessNoise(x, 0.25, noise);
  const CtrvMatrix reference = processNoiseByMidpointRule(x, 0.25, noise, 20000);
  EXPECT_LT((Q - reference).cwiseAbs().maxCoeff(), 1e-9 * reference.cwiseAbs().maxCoeff());
}

TEST(CtrvProcessNoise, ScalesWithTheDensitiesAndVanishesForZeroStep) {
  const CtrvState x = makeState(0.0, 0.0, 1.0, 0.2, 0.3);
  const CtrvMatrix q_a_only = ctrvProcessNoise(x, 0.2, CtrvNoise{1.0, 0.0});
  const CtrvMatrix q_alpha_only = ctrvProcessNoise(x, 0.2, CtrvNoise{0.0, 1.0});
  const CtrvMatrix both = ctrvProcessNoise(x, 0.2, CtrvNoise{0.3, 0.7});
  EXPECT_LT((both - (0.3 * q_a_only + 0.7 * q_alpha_only)).cwiseAbs().maxCoeff(), 1e-16);
  EXPECT_EQ(ctrvProcessNoise(x, 0.0, CtrvNoise{0.3, 0.7}), CtrvMatrix::Zero());
}

// One step of the continuous model dx = f(x) dt + G dW by Strang splitting: half a step
// of the exact flow, the white-noise kicks on v and θ̇, another half step. Kicking at the
// midpoint makes the covariance error O(1/n²): -1/(4n²) relative on the position blocks.
CtrvState simulateSde(CtrvState x, double dt_s, int substeps, const CtrvNoise& noise, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const double h = dt_s / substeps;
  for (int i = 0; i < substeps; ++i) {
    x = propagateCtrv(x, 0.5 * h);
    x[ctrv::kV] += std::sqrt(noise.q_a * h) * normal(rng);
    x[ctrv::kThetaDot] += std::sqrt(noise.q_alpha * h) * normal(rng);
    x = propagateCtrv(x, 0.5 * h);
  }
  return x;
}

TEST(CtrvProcessNoise, MatchesTheCovarianceOfTheContinuousModel) {
  // The physics check of the derivation: sample the SDE of eq. (1) with white accelerations
  // and compare the spread after dt with Q. Noise is kept small against the motion
  // (Var Δv/v² = 0.02, Var Δθ = 0.008 rad²) so the linearisation behind Q is good to ~1 %;
  // the turn (0.4 rad) exercises the rotation inside Q. With N samples the standard error
  // of a sample covariance entry is √((Q_ii Q_jj + Q_ij²)/N); we allow 4.5 of them, so
  // the 15 entries of a correct Q pass together with probability > 0.9999.
  const CtrvNoise noise{0.04, 0.2};
  const CtrvState x0 = makeState(0.0, 0.0, 1.0, 0.3, 0.8);
  const double dt_s = 0.5;
  const CtrvMatrix Q = ctrvProcessNoise(x0, dt_s, noise);
  const CtrvState mean_model = propagateCtrv(x0, dt_s);
  constexpr int kSamples = 20000;
  std::mt19937 rng(12345);
  std::vector<CtrvState> deviations;
  CtrvState mean = CtrvState::Zero();
  for (int i = 0; i < kSamples; ++i) {
    deviations.push_back(stateDifference(simulateSde(x0, dt_s, 50, noise, rng), mean_model));
    mean += deviations.back() / kSamples;
  }
  CtrvMatrix sample = CtrvMatrix::Zero();
  for (const CtrvState& d : deviations) sample += (d - mean) * (d - mean).transpose() / (kSamples - 1);
  for (int i = 0; i < 5; ++i) {
    // The mean stays at the deterministic flow to within its standard error.
    EXPECT_LT(std::abs(mean[i]), 4.5 * std::sqrt(Q(i, i) / kSamples)) << i;
    for (int j = i; j < 5; ++j) {
      const double standard_error = std::sqrt((Q(i, i) * Q(j, j) + Q(i, j) * Q(i, j)) / kSamples);
      EXPECT_LT(std::abs(sample(i, j) - Q(i, j)), 4.5 * standard_error) << i << "," << j << " sample " << sample(i, j)
                                                                       << " model " << Q(i, j);
    }
  }
}

TEST(ConstantVelocityModel, DrivesStraightAndKeepsTheTurnRate) {
  const CtrvState x = makeState(1.0, 2.0, 0.5, std::numbers::pi / 4.0, 0.7);
  const CtrvState next = propagateConstantVelocity(x, 2.0);
  EXPECT_NEAR(next[ctrv::kPx], 1.0 + std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(next[ctrv::kPy], 2.0 + std::sqrt(0.5), 1e-15);
  EXPECT_EQ(next[ctrv::kTheta], x[ctrv::kTheta]);
  EXPECT_EQ(next[ctrv::kThetaDot], 0.7);
  CtrvState straight = x;
  straight[ctrv::kThetaDot] = 0.0;
  EXPECT_EQ(constantVelocityJacobian(x, 2.0), ctrvJacobian(straight, 2.0));
  EXPECT_EQ(constantVelocityProcessNoise(x, 2.0, CtrvNoise{}), ctrvProcessNoise(straight, 2.0, CtrvNoise{}));
}

TEST(PropagateMeanAndCovariance, SubstepsComposeToOneStep) {
  // The flow composes exactly (f(f(x, h₁), h₂) = f(x, h₁ + h₂)) and so, by the chain rule,
  // do the Jacobians: without process noise, sub-stepping must not change mean or covariance.
  const CtrvState x0 = makeState(1.0, -1.0, 1.2, 2.9, 0.9);
  CtrvMatrix P0 = CtrvMatrix::Identity() * 0.01;
  P0(0, 3) = P0(3, 0) = 0.004;
  CtrvState x_one = x0;
  CtrvState x_many = x0;
  CtrvMatrix P_one = P0;
  CtrvMatrix P_many = P0;
  propagateMeanAndCovariance(MotionModel::kCtrv, CtrvNoise{0.0, 0.0}, 2.0, 10.0, x_one, P_one);
  propagateMeanAndCovariance(MotionModel::kCtrv, CtrvNoise{0.0, 0.0}, 2.0, 0.07, x_many, P_many);
  EXPECT_LT(stateDifference(x_one, x_many).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((P_one - P_many).cwiseAbs().maxCoeff(), 1e-13);
  const CtrvMatrix F = ctrvJacobian(x0, 2.0);
  EXPECT_LT((P_one - F * P0 * F.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  // With noise the covariance grows, and a zero step changes nothing.
  CtrvState x_noisy = x0;
  CtrvMatrix P_noisy = P0;
  propagateMeanAndCovariance(MotionModel::kCtrv, CtrvNoise{}, 2.0, 0.1, x_noisy, P_noisy);
  EXPECT_GT(P_noisy.trace(), P_many.trace());
  CtrvState x_same = x0;
  CtrvMatrix P_same = P0;
  propagateMeanAndCovariance(MotionModel::kCtrv, CtrvNoise{}, 0.0, 0.1, x_same, P_same);
  EXPECT_EQ(x_same, x0);
  EXPECT_EQ(P_same, P0);
}

TEST(PropagateMeanAndCovariance, ConstantVelocityModelIgnoresTheTurnRate) {
  const CtrvState x0 = makeState(0.0, 0.0, 1.0, 0.0, 0.5);
  CtrvState x = x0;
  CtrvMatrix P = CtrvMatrix::Identity() * 0.01;
  propagateMeanAndCovariance(MotionModel::kConstantVelocity, CtrvNoise{}, 3.0, 0.1, x, P);
  EXPECT_NEAR(x[ctrv::kPx], 3.0, 1e-14);
  EXPECT_NEAR(x[ctrv::kPy], 0.0, 1e-14);
  EXPECT_TRUE(P.allFinite());
  EXPECT_GT(P(ctrv::kPy, ctrv::kPy), 0.01);  // the turn rate's variance still spreads it
}

TEST(PropagateMeanAndCovariance, AVeryLongGapStaysFiniteAndQuick) {
  // 10⁶ s at a 0.1 s step would be 10⁷ sub-steps; the cap keeps it at 10⁴.
  CtrvState x = makeState(0.0, 0.0, 0.5, 0.0, 0.1);
  CtrvMatrix P = CtrvMatrix::Identity() * 0.01;
  propagateMeanAndCovariance(MotionModel::kCtrv, CtrvNoise{}, 1e6, 0.1, x, P);
  EXPECT_TRUE(x.allFinite());
  EXPECT_TRUE(P.allFinite());
  EXPECT_GT(P(ctrv::kV, ctrv::kV), 0.05 * 1e6 * 0.99);  // q_a·t at least
}

TEST(CtrvNoise, ValidatesDensities) {
  std::string error;
  EXPECT_TRUE(CtrvNoise{}.isValid(&error));
  EXPECT_TRUE((CtrvNoise{0.0, 0.0}).isValid(&error));
  EXPECT_FALSE((CtrvNoise{-1.0, 0.1}).isValid(&error));
  EXPECT_NE(error.find("q_a"), std::string::npos);
  EXPECT_FALSE((CtrvNoise{0.1, std::nan("")}).isValid(&error));
  EXPECT_NE(error.find("q_alpha"), std::string::npos);
  EXPECT_FALSE((CtrvNoise{0.1, -0.1}).isValid(nullptr));
}

TEST(MotionModel, HasStableNames) {
  EXPECT_STREQ(toString(MotionModel::kCtrv), "ctrv");
  EXPECT_STREQ(toString(MotionModel::kConstantVelocity), "constant_velocity");
}

}  // namespace
}  // namespace quadtrack::target
