#include "target/ctrv_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/angles.hpp"
#include "common/validation.hpp"

namespace quadtrack::target {
namespace {

// Below this |θ̇·dt| the turn coefficients come from their Taylor series. Nine terms leave a
// truncation below |a|¹⁸/19! ≈ 3e-23 at |a| = 0.5, while the closed forms above it lose at
// most ~3ε/a² ≈ 3e-15 (relative) to cancellation in (a cos a - sin a)/a².
constexpr double kSeriesLimit = 0.5;
constexpr int kSeriesTerms = 9;
constexpr int kMaxSubsteps = 10000;

// The functions of a = θ̇·dt that integrate eq. (2) over dt: with φ(t) = θ + θ̇ t,
//   ∫₀^dt [cos φ, sin φ] dt = dt·[cos θ·S - sin θ·C, sin θ·S + cos θ·C],
// S = sin(a)/a, C = (1 - cos a)/a, and their derivatives S', C' for the Jacobian's θ̇
// column. All four are entire functions of a: no division by a small θ̇ anywhere.
struct TurnCoefficients {
  double s = 1.0;
  double c = 0.0;
  double ds = 0.0;
  double dc = 0.5;
};

// Taylor series: S = Σ t_k, t_k = (-a²)^k/(2k+1)!;  C = a Σ u_k, u_k = (-a²)^k/(2k+2)!;
// S' = -a Σ t_k/(2k+3);  C' = Σ (2k+1) u_k.
TurnCoefficients turnCoefficientsSeries(double a) {
  const double a2 = a * a;
  double t = 1.0;
  double u = 0.5;
  double sum_t = 0.0;
  double sum_u = 0.0;
  double sum_t_ds = 0.0;
  double sum_u_dc = 0.0;
  for (int k = 0; k < kSeriesTerms; ++k) {
    sum_t += t;
    sum_u += u;
    sum_t_ds += t / (2.0 * k + 3.0);
    sum_u_dc += (2.0 * k + 1.0) * u;
    t *= -a2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
    u *= -a2 / ((2.0 * k + 3.0) * (2.0 * k + 4.0));
  }
  return {sum_t, a * sum_u, -a * sum_t_ds, sum_u_dc};
}

TurnCoefficients turnCoefficientsClosed(double a) {
  const double sin_a = std::sin(a);
  const double cos_a = std::cos(a);
  const double half_sin = std::sin(0.5 * a);
  TurnCoefficients k;
  k.s = sin_a / a;
  k.c = 2.0 * half_sin * half_sin / a;  // (1 - cos a)/a without its cancellation
  k.ds = (cos_a - k.s) / a;
  k.dc = (sin_a - k.c) / a;
  return k;
}

TurnCoefficients turnCoefficients(double a) {
  return std::abs(a) < kSeriesLimit ? turnCoefficientsSeries(a) : turnCoefficientsClosed(a);
}

CtrvState withZeroTurnRate(const CtrvState& x) {
  CtrvState x_straight = x;
  x_straight[ctrv::kThetaDot] = 0.0;
  return x_straight;
}

// 4-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 4> kGaussNodes = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                               0.8611363115940526};
constexpr std::array<double, 4> kGaussWeights = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                                 0.3478548451374538};

}  // namespace

bool CtrvNoise::isValid(std::string* error) const {
  if (!std::isfinite(q_a) || q_a < 0.0) return common::reportInvalid(error, "q_a must be finite and >= 0");
  if (!std::isfinite(q_alpha) || q_alpha < 0.0) {
    return common::reportInvalid(error, "q_alpha must be finite and >= 0");
  }
  return true;
}

const char* toString(MotionModel model) {
  switch (model) {
    case MotionModel::kCtrv: return "ctrv";
    case MotionModel::kConstantVelocity: return "constant_velocity";
  }
  return "unknown";
}

Eigen::Vector2d sincAndDerivative(double a) {
  const TurnCoefficients k = turnCoefficients(a);
  return {k.s, k.ds};
}

CtrvState propagateCtrv(const CtrvState& x, double dt_s) {
  // eq. (2) integrated exactly: v and θ̇ constant, θ linear in t, p the integral of v·[cos θ, sin θ].
  const double v = x[ctrv::kV];
  const double theta_rad = x[ctrv::kTheta];
  const TurnCoefficients k = turnCoefficients(x[ctrv::kThetaDot] * dt_s);
  const double cos_theta = std::cos(theta_rad);
  const double sin_theta = std::sin(theta_rad);
  CtrvState next = x;
  next[ctrv::kPx] += v * dt_s * (cos_theta * k.s - sin_theta * k.c);
  next[ctrv::kPy] += v * dt_s * (sin_theta * k.s + cos_theta * k.c);
  next[ctrv::kTheta] = common::wrapAngle(theta_rad + x[ctrv::kThetaDot] * dt_s);
  return next;
}

CtrvMatrix ctrvJacobian(const CtrvState& x, double dt_s) {
  // With A = cos θ·S - sin θ·C and B = sin θ·S + cos θ·C (px += v·dt·A, py += v·dt·B):
  // ∂A/∂θ = -B, ∂B/∂θ = A, and ∂/∂θ̇ brings dt·(S', C') through a = θ̇·dt.
  const double v = x[ctrv::kV];
  const double cos_theta = std::cos(x[ctrv::kTheta]);
  const double sin_theta = std::sin(x[ctrv::kTheta]);
  const TurnCoefficients k = turnCoefficients(x[ctrv::kThetaDot] * dt_s);
  const double a_term = cos_theta * k.s - sin_theta * k.c;
  const double b_term = sin_theta * k.s + cos_theta * k.c;
  CtrvMatrix F = CtrvMatrix::Identity();
  F(ctrv::kPx, ctrv::kV) = dt_s * a_term;
  F(ctrv::kPy, ctrv::kV) = dt_s * b_term;
  F(ctrv::kPx, ctrv::kTheta) = -v * dt_s * b_term;
  F(ctrv::kPy, ctrv::kTheta) = v * dt_s * a_term;
  F(ctrv::kPx, ctrv::kThetaDot) = v * dt_s * dt_s * (cos_theta * k.ds - sin_theta * k.dc);
  F(ctrv::kPy, ctrv::kThetaDot) = v * dt_s * dt_s * (sin_theta * k.ds + cos_theta * k.dc);
  F(ctrv::kTheta, ctrv::kThetaDot) = dt_s;
  return F;
}

CtrvMatrix ctrvProcessNoise(const CtrvState& x, double dt_s, const CtrvNoise& noise) {
  // The w(t) of eq. (1) enters v̇ and θ̈ as white noise of densities q_a, q_alpha (G picks
  // the v and θ̇ rows). Noise entering at time s reaches dt through the transition matrix
  // of the flow linearised about the mean, Φ(dt, s) = F(x(s), dt - s), so
  //   Q = ∫₀^dt Φ G diag(q_a, q_alpha) Gᵀ Φᵀ ds.
  // We integrate it by 4-point Gauss-Legendre rather than use the usual closed form with a
  // frozen heading: along the turn the heading changes. The rule is exact at θ̇ = 0, where
  // the integrand is a polynomial of degree 4 (exact to degree 7); on a turn its relative
  // error is ≈ 2e-8·(θ̇ dt)⁸ (measured against a fine midpoint rule), 1e-12 at θ̇ = 3 rad/s
  // over the default 0.1 s sub-step. A positive-weight sum of outer products b bᵀ, each
  // formed from √(w q)·b, is exactly symmetric and positive semidefinite.
  CtrvMatrix Q = CtrvMatrix::Zero();
  if (dt_s <= 0.0) return Q;
  const double theta_dot = x[ctrv::kThetaDot];
  for (std::size_t i = 0; i < kGaussNodes.size(); ++i) {
    const double s = 0.5 * dt_s * (1.0 + kGaussNodes[i]);
    const double weight = 0.5 * dt_s * kGaussWeights[i];
    CtrvState x_at_s = x;
    x_at_s[ctrv::kTheta] += theta_dot * s;  // only θ changes among the states Φ depends on
    const CtrvMatrix phi = ctrvJacobian(x_at_s, dt_s - s);
    const CtrvState b_v = std::sqrt(weight * noise.q_a) * phi.col(ctrv::kV);
    const CtrvState b_theta_dot = std::sqrt(weight * noise.q_alpha) * phi.col(ctrv::kThetaDot);
    Q.noalias() += b_v * b_v.transpose();
    Q.noalias() += b_theta_dot * b_theta_dot.transpose();
  }
  return Q;
}

CtrvState propagateConstantVelocity(const CtrvState& x, double dt_s) {
  CtrvState next = propagateCtrv(withZeroTurnRate(x), dt_s);
  next[ctrv::kThetaDot] = x[ctrv::kThetaDot];
  return next;
}

CtrvMatrix constantVelocityJacobian(const CtrvState& x, double dt_s) {
  return ctrvJacobian(withZeroTurnRate(x), dt_s);
}

CtrvMatrix constantVelocityProcessNoise(const CtrvState& x, double dt_s, const CtrvNoise& noise) {
  return ctrvProcessNoise(withZeroTurnRate(x), dt_s, noise);
}

void propagateMeanAndCovariance(MotionModel model, const CtrvNoise& noise, double dt_s, double max_step_s,
                                CtrvState& x, CtrvMatrix& P) {
  if (!(dt_s > 0.0)) return;
  // Short steps keep |θ̇·h| small for the quadrature of Q and relinearise F along the way.
  const double wanted_steps = max_step_s > 0.0 ? std::ceil(dt_s / max_step_s) : 1.0;
  const int steps = static_cast<int>(std::clamp(wanted_steps, 1.0, static_cast<double>(kMaxSubsteps)));
  const double h_s = dt_s / steps;
  const bool ctrv_model = model == MotionModel::kCtrv;
  for (int i = 0; i < steps; ++i) {
    const CtrvMatrix F = ctrv_model ? ctrvJacobian(x, h_s) : constantVelocityJacobian(x, h_s);
    const CtrvMatrix Q = ctrv_model ? ctrvProcessNoise(x, h_s, noise) : constantVelocityProcessNoise(x, h_s, noise);
    x = ctrv_model ? propagateCtrv(x, h_s) : propagateConstantVelocity(x, h_s);
    P = F * P * F.transpose() + Q;
    P = 0.5 * (P + P.transpose()).eval();
  }
}

}  // namespace quadtrack::target
