#include "planning/bezier_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/validation.hpp"
#include "planning/bernstein.hpp"
#include "planning/power_basis.hpp"

namespace quadtrack::planning {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

// Rows of l ≤ A x ≤ u collected one at a time.
struct RowBuilder {
  Triplets entries;
  std::vector<double> lower;
  std::vector<double> upper;

  // Adds Σ coefficients[k]·x[first + k] in [lo, hi].
  void add(Eigen::Index first, const Eigen::RowVectorXd& coefficients, double lo, double hi) {
    const auto row = static_cast<Eigen::Index>(lower.size());
    for (Eigen::Index k = 0; k < coefficients.size(); ++k) {
      if (coefficients[k] != 0.0) entries.emplace_back(row, first + k, coefficients[k]);
    }
    lower.push_back(lo);
    upper.push_back(hi);
  }
  // Adds the difference of two such sums, equal to zero (continuity).
  void addDifference(Eigen::Index first_a, const Eigen::RowVectorXd& a, Eigen::Index first_b,
                     const Eigen::RowVectorXd& b) {
    const auto row = static_cast<Eigen::Index>(lower.size());
    for (Eigen::Index k = 0; k < a.size(); ++k) entries.emplace_back(row, first_a + k, a[k]);
    for (Eigen::Index k = 0; k < b.size(); ++k) entries.emplace_back(row, first_b + k, -b[k]);
    lower.push_back(0.0);
    upper.push_back(0.0);
  }
};

// Row of weights giving the r-th time derivative at τ = 0 (at_end false) or τ = 1 from a
// segment's n + 1 power coefficients.
Eigen::RowVectorXd endpointDerivative(int n, int r, double duration, bool at_end) {
  return powerEndpointDerivative(n, r, at_end) / std::pow(duration, r);
}

// Power-basis weights of the point the camera sees at τ of a segment of duration d:
// f(τ) - tilt_gain·f''(τ) with f'' the time derivative, Σ a_k (τ^k - g k(k-1) τ^(k-2) / d²).
Eigen::RowVectorXd viewedPointWeights(int n, double tau, double duration, double tilt_gain) {
  Eigen::RowVectorXd weights(n + 1);
  for (int k = 0; k <= n; ++k) {
    weights[k] = std::pow(tau, k);
    if (k >= 2) weights[k] -= tilt_gain * k * (k - 1) * std::pow(tau, k - 2) / (duration * duration);
  }
  return weights;
}

// Rows c - w ≤ φ·a + s and φ·a - s ≤ c + w on the segment's coefficients from first, with
// s ≥ 0 the variable slack, paid linear·s + ½·quadratic·s².
void addSlackedBand(const Eigen::RowVectorXd& weights, Eigen::Index first, double centre, double half_width,
                    Eigen::Index slack, double linear, double quadratic, RowBuilder& rows, Triplets& p_entries,
                    Eigen::VectorXd& q) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // Σ weights·a ± s: the slack as one more coefficient after the segment's.
  Eigen::RowVectorXd with_slack = Eigen::RowVectorXd::Zero(slack - first + 1);
  with_slack.head(weights.size()) = weights;
  with_slack[slack - first] = 1.0;
  rows.add(first, with_slack, centre - half_width, kInfinity);
  with_slack[slack - first] = -1.0;
  rows.add(first, with_slack, -kInfinity, centre + half_width);
  rows.add(slack, Eigen::RowVectorXd::Ones(1), 0.0, kInfinity);
  p_entries.emplace_back(slack, slack, quadratic);
  q[slack] = linear;
}

// The band's rows on one axis: for sample k in segment j, the band with its slack
// slack_first + k (an exact penalty), and the margin's narrower band with its slack
// slack_first + samples + k (quadratic).
void addVisibilityRows(const BezierQpInput& input, int n, int axis, Eigen::Index slack_first, RowBuilder& rows,
                       Triplets& p_entries, Eigen::VectorXd& q) {
  const VisibilityBand& band = *input.visibility;
  const Eigen::Index points = n + 1;
  const auto samples = static_cast<Eigen::Index>(band.times.size());
  for (std::size_t k = 0; k < band.times.size(); ++k) {
    // The segment holding the sample, and the sample's τ in it.
    std::size_t j = 0;
    double segment_start = 0.0;
    while (j + 1 < input.durations.size() && band.times[k] > segment_start + input.durations[j]) {
      segment_start += input.durations[j++];
    }
    const double duration = input.durations[j];
    const double tau = std::clamp((band.times[k] - segment_start) / duration, 0.0, 1.0);
    const Eigen::RowVectorXd weights = viewedPointWeights(n, tau, duration, band.tilt_gain);
    const Eigen::Index slack = slack_first + static_cast<Eigen::Index>(k);
    const Eigen::Index first = static_cast<Eigen::Index>(j) * points;
    const double centre = band.centres_xy[k][axis];
    addSlackedBand(weights, first, centre, band.half_width, slack, band.weight, band.weight, rows, p_entries, q);
    if (band.margins_m.empty()) continue;
    const double inner = std::max(0.0, band.half_width - band.margins_m[k]);
    addSlackedBand(weights, first, centre, inner, slack + samples, 0.0, band.margin_weight, rows, p_entries, q);
  }
}

}  // namespace

bool VisibilityBand::isValid(std::string* error) const {
  if (times.size() != centres_xy.size()) {
    return common::reportInvalid(error, fmt::format("{} band times for {} centres", times.size(), centres_xy.size()));
  }
  const bool finite = std::all_of(times.begin(), times.end(), [](double t) { return std::isfinite(t); }) &&
                      std::all_of(centres_xy.begin(), centres_xy.end(), [](const Eigen::Vector2d& c) { return c.allFinite(); });
  if (!finite) return common::reportInvalid(error, "the visibility band's times and centres must be finite");
  if (!(half_width > 0.0) || !std::isfinite(half_width)) return common::reportInvalid(error, "the band's half width must be > 0");
  if (!(tilt_gain >= 0.0) || !std::isfinite(tilt_gain)) return common::reportInvalid(error, "the band's tilt gain must be >= 0");
  if (!(weight > 0.0) || !std::isfinite(weight)) return common::reportInvalid(error, "the band's weight must be > 0");
  if (!margins_m.empty() && margins_m.size() != times.size()) {
    return common::reportInvalid(error, fmt::format("{} band margins for {} times", margins_m.size(), times.size()));
  }
  if (!std::all_of(margins_m.begin(), margins_m.end(), [](double m) { return m >= 0.0 && std::isfinite(m); })) {
    return common::reportInvalid(error, "the band's margins must be finite and >= 0");
  }
  if (!(margin_weight > 0.0) || !std::isfinite(margin_weight)) {
    return common::reportInvalid(error, "the band's margin weight must be > 0");
  }
  return true;
}

bool BezierQpOptions::isValid(std::string* error) const {
  if (degree < 5 || degree > 10) return common::reportInvalid(error, fmt::format("planner.degree must be 5..10, got {}", degree));
  if (!(weight_tracking >= 0.0) || !(weight_length >= 0.0) || !std::isfinite(weight_tracking + weight_length)) {
    return common::reportInvalid(error, "planner weights must be finite and >= 0");
  }
  if (!(max_velocity > 0.0) || !(max_acceleration > 0.0) || !std::isfinite(max_velocity + max_acceleration)) {
    return common::reportInvalid(error, "planner limits must be finite and > 0");
  }
  return solver.isValid(error);
}

bool BezierQpInput::isValid(int degree, double weight_tracking, std::string* error) const {
  if (boxes.empty()) return common::reportInvalid(error, "at least one segment is needed");
  if (durations.size() != boxes.size()) {
    return common::reportInvalid(error, fmt::format("{} durations for {} boxes", durations.size(), boxes.size()));
  }
  for (std::size_t j = 0; j < boxes.size(); ++j) {
    if (!boxes[j].isValid()) return common::reportInvalid(error, fmt::format("box {} is not a valid box", j));
    if (!std::isfinite(durations[j]) || durations[j] <= 0.0) return common::reportInvalid(error, fmt::format("duration {} must be > 0", j));
  }
  if (!start_position.allFinite() || !start_velocity.allFinite() || !start_acceleration.allFinite()) {
    return common::reportInvalid(error, "the start state must be finite");
  }
  if ((end_position && !end_position->allFinite()) || (end_velocity && !end_velocity->allFinite()) ||
      (end_acceleration && !end_acceleration->allFinite())) {
    return common::reportInvalid(error, "the end state must be finite");
  }
  if (reference.empty() && weight_tracking > 0.0) return common::reportInvalid(error, "a tracking weight needs a reference");
  if (!reference.empty() && reference.size() != boxes.size()) {
    return common::reportInvalid(error, fmt::format("{} reference segments for {} boxes", reference.size(), boxes.size()));
  }
  for (const auto& segment : reference) {
    if (segment.cols() != degree + 1 || !segment.allFinite()) {
      return common::reportInvalid(error, fmt::format("reference segments need {} finite control points", degree + 1));
    }
  }
  if (!visibility) return true;
  if (!visibility->isValid(error)) return false;
  double total = 0.0;
  for (const double duration : durations) total += duration;
  // Within a nanosecond of the end: the band samples up to the planned duration, which the
  // segments' durations (scaled, or split) sum to only up to rounding.
  constexpr double kEndTolerance = 1e-9;  // s
  const bool inside = std::all_of(visibility->times.begin(), visibility->times.end(),
                                  [total](double t) { return t >= 0.0 && t <= total + kEndTolerance; });
  if (!inside) return common::reportInvalid(error, fmt::format("band times must lie within the trajectory's {} s", total));
  return true;
}

const char* toString(BezierQpStatus status) {
  switch (status) {
    case BezierQpStatus::kOk: return "ok";
    case BezierQpStatus::kInvalidInput: return "invalid_input";
    case BezierQpStatus::kInfeasible: return "infeasible";
    case BezierQpStatus::kSolverFailed: return "solver_failed";
  }
  return "unknown";
}

qp::QpProblem buildAxisQp(const BezierQpInput& input, const BezierQpOptions& options, int axis) {
  const int n = options.degree;
  const auto segments = static_cast<Eigen::Index>(input.boxes.size());
  const Eigen::Index points = n + 1;
  const bool banded = input.visibility && axis < 2;
  const Eigen::Index curve_variables = segments * points;
  const Eigen::Index variables = curve_variables + (banded ? input.visibility->slackCount() : 0);
  const double lambda1 = options.weight_tracking;
  const double lambda2 = options.weight_length;

  // Cost, eq. (13)-(14), in the power basis a of each segment (p = B a, see
  // power_basis.hpp): block-diagonal P = Q(4) + λ1 Q(0) + λ2 Q(1) with Q(r) = d^(1-2r) M(r),
  // and q = -λ1 Bᵀ Q_bernstein(0) c0 for the reference control points c0 (the same
  // objective as in control points, without forming Bᵀ Q(4) B and its cancellations).
  const Eigen::MatrixXd to_bernstein = powerToBernstein(n);
  const Eigen::MatrixXd snap = powerDerivativeCost(n, 4);
  const Eigen::MatrixXd position = powerDerivativeCost(n, 0);
  const Eigen::MatrixXd velocity_cost = powerDerivativeCost(n, 1);
  Triplets p_entries;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(variables);
  for (Eigen::Index j = 0; j < segments; ++j) {
    const double d = input.durations[static_cast<std::size_t>(j)];
    const Eigen::MatrixXd block = std::pow(d, -7) * snap + lambda1 * d * position + lambda2 / d * velocity_cost;
    for (Eigen::Index r = 0; r < points; ++r) {
      for (Eigen::Index c = r; c < points; ++c) p_entries.emplace_back(j * points + r, j * points + c, block(r, c));
    }
    if (!input.reference.empty() && lambda1 > 0.0) {
      const Eigen::VectorXd c0 = input.reference[static_cast<std::size_t>(j)].row(axis).transpose();
      q.segment(j * points, points) = -lambda1 * to_bernstein.transpose() * (segmentCost(n, 0, d) * c0);
    }
  }

  RowBuilder rows;
  const Eigen::VectorXd start_state =
      Eigen::Vector3d(input.start_position[axis], input.start_velocity[axis], input.start_acceleration[axis]);
  const double first_duration = input.durations.front();
  const double last_duration = input.durations.back();
  const Eigen::Index last = (segments - 1) * points;
  // Eq. (15): position, velocity and acceleration at the start; those given at the end.
  for (int r = 0; r <= 2; ++r) {
    rows.add(0, endpointDerivative(n, r, first_duration, false), start_state[r], start_state[r]);
  }
  if (input.end_position) {
    const double value = (*input.end_position)[axis];
    rows.add(last, endpointDerivative(n, 0, last_duration, true), value, value);
  }
  if (input.end_velocity) {
    const double value = (*input.end_velocity)[axis];
    rows.add(last, endpointDerivative(n, 1, last_duration, true), value, value);
  }
  if (input.end_acceleration) {
    const double value = (*input.end_acceleration)[axis];
    rows.add(last, endpointDerivative(n, 2, last_duration, true), value, value);
  }
  // Eq. (16): continuity of position, velocity, acceleration and jerk at every joint.
  for (Eigen::Index j = 0; j + 1 < segments; ++j) {
    const double d_here = input.durations[static_cast<std::size_t>(j)];
    const double d_next = input.durations[static_cast<std::size_t>(j + 1)];
    for (int r = 0; r <= 3; ++r) {
      rows.addDifference(j * points, endpointDerivative(n, r, d_here, true), (j + 1) * points,
                         endpointDerivative(n, r, d_next, false));
    }
  }
  // Control points of the τ-derivative curves (degrees n - 1, n - 2) from a.
  const Eigen::MatrixXd velocity_points = powerToBernstein(n - 1) * powerDerivative(n, 1);
  const Eigen::MatrixXd acceleration_points = powerToBernstein(n - 2) * powerDerivative(n, 2);
  for (Eigen::Index j = 0; j < segments; ++j) {
    const common::AxisBox& box = input.boxes[static_cast<std::size_t>(j)];
    const double d = input.durations[static_cast<std::size_t>(j)];
    // Eq. (17): every control point inside the segment's cube.
    for (Eigen::Index i = 0; i < points; ++i) rows.add(j * points, to_bernstein.row(i), box.min[axis], box.max[axis]);
    // Eq. (18): the control points of the velocity and acceleration curves, whose convex
    // hulls hold the whole derivative curves.
    const Eigen::MatrixXd velocity = velocity_points / d;
    for (Eigen::Index k = 0; k < velocity.rows(); ++k) {
      rows.add(j * points, velocity.row(k), -options.max_velocity, options.max_velocity);
    }
    const Eigen::MatrixXd acceleration = acceleration_points / (d * d);
    for (Eigen::Index k = 0; k < acceleration.rows(); ++k) {
      rows.add(j * points, acceleration.row(k), -options.max_acceleration, options.max_acceleration);
    }
  }

  if (banded) addVisibilityRows(input, n, axis, curve_variables, rows, p_entries, q);

  qp::QpProblem problem;
  problem.P.resize(variables, variables);
  problem.P.setFromTriplets(p_entries.begin(), p_entries.end());
  problem.q = q;
  problem.A.resize(static_cast<Eigen::Index>(rows.lower.size()), variables);
  problem.A.setFromTriplets(rows.entries.begin(), rows.entries.end());
  problem.l = Eigen::Map<const Eigen::VectorXd>(rows.lower.data(), static_cast<Eigen::Index>(rows.lower.size()));
  problem.u = Eigen::Map<const Eigen::VectorXd>(rows.upper.data(), static_cast<Eigen::Index>(rows.upper.size()));
  return problem;
}

BezierQpResult solveBezierQp(const BezierQpInput& input, const BezierQpOptions& options, double start_time,
                             int first_axis, const Eigen::VectorXd* first_axis_certificate) {
  BezierQpResult result;
  if (!options.isValid(&result.message) || !input.isValid(options.degree, options.weight_tracking, &result.message)) return result;
  if (first_axis < 0 || first_axis > 2) {
    result.message = fmt::format("the first axis must be 0, 1 or 2, got {}", first_axis);
    return result;
  }
  const qp::QpSolver solver(options.solver);
  const Eigen::Index points = options.degree + 1;
  const Eigen::MatrixXd to_bernstein = powerToBernstein(options.degree);
  std::vector<BezierSegment> segments(input.boxes.size());
  for (std::size_t j = 0; j < segments.size(); ++j) {
    segments[j].duration = input.durations[j];
    segments[j].control_points.resize(3, points);
  }
  for (int k = 0; k < 3; ++k) {
    const int axis = k == 0 ? first_axis : (k <= first_axis ? k - 1 : k);
    const qp::QpProblem problem = buildAxisQp(input, options, axis);
    const bool hinted = k == 0 && first_axis_certificate != nullptr;
    result.axes[static_cast<std::size_t>(axis)] = hinted ? solver.solve(problem, *first_axis_certificate) : solver.solve(problem);
    const qp::QpResult& solved = result.axes[static_cast<std::size_t>(axis)];
    if (!solved.ok()) {
      const bool infeasible = solved.status == qp::QpStatus::kPrimalInfeasible;
      result.status = infeasible ? BezierQpStatus::kInfeasible : BezierQpStatus::kSolverFailed;
      result.message = fmt::format("axis {}: {} {}", "xyz"[axis], qp::toString(solved.status), solved.message);
      return result;
    }
    for (std::size_t j = 0; j < segments.size(); ++j) {
      const Eigen::VectorXd power = solved.x.segment(static_cast<Eigen::Index>(j) * points, points);
      segments[j].control_points.row(axis) = (to_bernstein * power).transpose();
    }
  }
  result.trajectory = BezierTrajectory(start_time, std::move(segments));
  result.status = BezierQpStatus::kOk;
  return result;
}

}  // namespace quadtrack::planning
