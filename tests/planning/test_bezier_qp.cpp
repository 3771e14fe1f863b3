#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "planning/bernstein.hpp"
#include "planning/bezier_qp.hpp"

namespace quadtrack::planning {
namespace {

using common::AxisBox;

// An L-shaped corridor of two overlapping cubes, from rest to rest.
BezierQpInput lCorridor() {
  BezierQpInput input;
  input.boxes = {AxisBox{Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(2, 0.6, 1.5)},
                 AxisBox{Eigen::Vector3d(1.4, 0, 0.5), Eigen::Vector3d(2, 3, 1.5)}};
  input.durations = {2.0, 2.0};
  input.start_position = Eigen::Vector3d(0.3, 0.3, 1.0);
  input.end_position = Eigen::Vector3d(1.7, 2.5, 1.0);
  input.end_velocity = Eigen::Vector3d::Zero();
  return input;
}

// Every constraint of eq. (15)-(18), checked on the returned trajectory, not on the QP.
void expectFeasible(const BezierQpInput& input, const BezierQpOptions& options, const BezierTrajectory& trajectory) {
  constexpr double kTolerance = 1e-7;
  const double t0 = trajectory.startTime();
  EXPECT_LT((trajectory.evaluate(t0) - input.start_position).norm(), kTolerance);
  EXPECT_LT((trajectory.evaluate(t0, 1) - input.start_velocity).norm(), kTolerance);
  EXPECT_LT((trajectory.evaluate(t0, 2) - input.start_acceleration).norm(), kTolerance);
  if (input.end_position) {
    EXPECT_LT((trajectory.evaluate(trajectory.endTime()) - *input.end_position).norm(), kTolerance);
  }
  if (input.end_velocity) {
    EXPECT_LT((trajectory.evaluate(trajectory.endTime(), 1) - *input.end_velocity).norm(), kTolerance);
  }
  const std::size_t segments = trajectory.segments().size();
  for (std::size_t j = 0; j < segments; ++j) {
    const auto& points = trajectory.segments()[j].control_points;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      EXPECT_TRUE(input.boxes[j].contains(Eigen::Vector3d(points.col(i)), kTolerance)) << "segment " << j << " point " << i;
    }
    EXPECT_LE(trajectory.derivativeControlPoints(j, 1).cwiseAbs().maxCoeff(), options.max_velocity + kTolerance);
    EXPECT_LE(trajectory.derivativeControlPoints(j, 2).cwiseAbs().maxCoeff(), options.max_acceleration + kTolerance);
    if (j + 1 == segments) continue;
    for (int r = 0; r <= 3; ++r) {
      const Eigen::Vector3d left = trajectory.derivativeControlPoints(j, r).rightCols<1>();
      const Eigen::Vector3d right = trajectory.derivativeControlPoints(j + 1, r).leftCols<1>();
      EXPECT_LT((left - right).norm(), 1e-6 * (1.0 + left.norm())) << "joint " << j << " derivative " << r;
    }
  }
  // Dense samples: inside the union of the cubes and within the limits everywhere.
  for (double t = t0; t <= trajectory.endTime(); t += 0.01) {
    const Eigen::Vector3d p = trajectory.evaluate(t);
    bool inside = false;
    for (const AxisBox& box : input.boxes) inside = inside || box.contains(p, kTolerance);
    EXPECT_TRUE(inside) << "t " << t;
    EXPECT_LE(trajectory.evaluate(t, 1).cwiseAbs().maxCoeff(), options.max_velocity + kTolerance);
    EXPECT_LE(trajectory.evaluate(t, 2).cwiseAbs().maxCoeff(), options.max_acceleration + kTolerance);
  }
}

TEST(BezierQp, LCorridorMeetsEveryConstraint) {
  for (int degree : {5, 7, 10}) {
    BezierQpOptions options;
    options.degree = degree;
    options.weight_tracking = 0.0;
    const BezierQpInput input = lCorridor();
    const BezierQpResult result = solveBezierQp(input, options, 5.0);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_DOUBLE_EQ(result.trajectory.startTime(), 5.0);
    EXPECT_EQ(result.trajectory.degree(), degree);
    expectFeasible(input, options, result.trajectory);
  }
}

// Limits that the unconstrained minimum-snap curve exceeds: the bounds become active
// (reached within 1 %) and hold.
TEST(BezierQp, TightLimitsAreActiveAndHeld) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  BezierQpInput input = lCorridor();
  const BezierQpResult loose = solveBezierQp(input, options);
  ASSERT_TRUE(loose.ok()) << loose.message;
  double peak_velocity = 0.0;
  for (std::size_t j = 0; j < 2; ++j) {
    peak_velocity = std::max(peak_velocity, loose.trajectory.derivativeControlPoints(j, 1).cwiseAbs().maxCoeff());
  }
  options.max_velocity = 0.9 * peak_velocity;
  const BezierQpResult tight = solveBezierQp(input, options);
  ASSERT_TRUE(tight.ok()) << tight.message;
  expectFeasible(input, options, tight.trajectory);
  double tight_peak = 0.0;
  for (std::size_t j = 0; j < 2; ++j) {
    tight_peak = std::max(tight_peak, tight.trajectory.derivativeControlPoints(j, 1).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(tight_peak, 0.99 * options.max_velocity);
}

// The tracking term pulls the trajectory to the reference (paper Fig. 4 (a) -> (f)).
TEST(BezierQp, TrackingWeightPullsTowardsTheReference) {
  BezierQpInput input = lCorridor();
  input.end_position.reset();  // a free end: the reference decides where it goes
  input.end_velocity.reset();
  // Reference: the target standing at (1.8, 2.8, 1.2) over the whole horizon.
  for (int j = 0; j < 2; ++j) {
    input.reference.push_back(Eigen::Vector3d(1.8, 2.8, 1.2).replicate(1, 8));
  }
  double previous = INFINITY;
  for (double lambda1 : {1e-4, 1e-2, 1.0}) {
    BezierQpOptions options;
    options.weight_tracking = lambda1;
    const BezierQpResult result = solveBezierQp(input, options);
    ASSERT_TRUE(result.ok()) << result.message;
    expectFeasible(input, options, result.trajectory);
    double distance = 0.0;
    for (double t = 0.0; t <= 4.0; t += 0.05) distance += (result.trajectory.evaluate(t) - Eigen::Vector3d(1.8, 2.8, 1.2)).norm();
    EXPECT_LT(distance, previous) << "lambda1 " << lambda1;
    previous = distance;
  }
}

// Four 1 m cubes in a row, rest to rest. At 0.8 s per cube the hull bounds cannot be met
// (a feasibility QP with a unit objective proves it). With the snap cost, about 1e7 here,
// the certificate may not show: then the solver fails instead, and never returns ok. At
// 1.2 s per cube the problem is feasible.
TEST(BezierQp, TooShortSegmentsAreNeverOk) {
  BezierQpInput row;
  for (int j = 0; j < 4; ++j) {
    row.boxes.push_back({Eigen::Vector3d(j - 0.2, -0.5 + 0.1 * (j % 2), 0.5), Eigen::Vector3d(j + 1.2, 0.5 + 0.1 * (j % 2), 1.5)});
    row.durations.push_back(0.8);
  }
  row.start_position = Eigen::Vector3d(0, 0, 1);
  row.end_position = Eigen::Vector3d(4, 0, 1);
  row.end_velocity = Eigen::Vector3d::Zero();
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  const BezierQpStatus too_short = solveBezierQp(row, options).status;
  EXPECT_TRUE(too_short == BezierQpStatus::kInfeasible || too_short == BezierQpStatus::kSolverFailed);
  for (double& d : row.durations) d = 1.2;
  const BezierQpResult feasible = solveBezierQp(row, options);
  ASSERT_TRUE(feasible.ok()) << feasible.message;
  expectFeasible(row, options, feasible.trajectory);
}

// Optimality, not only feasibility: with roomy cubes and limits no inequality is active,
// so the optimum is the solution of the equality-constrained KKT system, solved densely
// here. Unequal durations (a short middle segment) make P badly scaled on purpose.
TEST(BezierQp, OptimalAgainstADenseKktSolveWithUnequalDurations) {
  for (const std::vector<double>& durations : {std::vector<double>{2.0, 0.4, 1.5}, std::vector<double>{1.0, 1.0, 3.0}}) {
    BezierQpInput input;
    input.durations = durations;
    for (int j = 0; j < 3; ++j) input.boxes.push_back({Eigen::Vector3d::Constant(-50), Eigen::Vector3d::Constant(50)});
    input.start_position = Eigen::Vector3d(0, 0, 1);
    input.start_velocity = Eigen::Vector3d(0.2, -0.1, 0);
    input.end_position = Eigen::Vector3d(1, 2, 1.5);
    for (int j = 0; j < 3; ++j) input.reference.push_back(Eigen::Vector3d(0.5 * j, 1.0, 1.2).replicate(1, 8));
    BezierQpOptions options;
    options.max_velocity = 100.0;
    options.max_acceleration = 100.0;
    options.weight_tracking = 0.5;
    const BezierQpResult result = solveBezierQp(input, options);
    ASSERT_TRUE(result.ok()) << result.message;
    for (int axis = 0; axis < 3; ++axis) {
      const qp::QpProblem problem = buildAxisQp(input, options, axis);
      const Eigen::MatrixXd A = Eigen::MatrixXd(problem.A);
      std::vector<Eigen::Index> equalities;
      for (Eigen::Index i = 0; i < A.rows(); ++i) {
        if (problem.l[i] == problem.u[i]) equalities.push_back(i);
      }
      const Eigen::Index n = problem.variables();
      const auto me = static_cast<Eigen::Index>(equalities.size());
      Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + me, n + me);
      Eigen::VectorXd rhs(n + me);
      kkt.topLeftCorner(n, n) = Eigen::MatrixXd(problem.P).selfadjointView<Eigen::Upper>();
      rhs.head(n) = -problem.q;
      for (Eigen::Index k = 0; k < me; ++k) {
        kkt.block(n + k, 0, 1, n) = A.row(equalities[static_cast<std::size_t>(k)]);
        kkt.block(0, n + k, n, 1) = A.row(equalities[static_cast<std::size_t>(k)]).transpose();
        rhs[n + k] = problem.l[equalities[static_cast<std::size_t>(k)]];
      }
      const Eigen::VectorXd exact = kkt.fullPivLu().solve(rhs).head(n);
      ASSERT_LT(problem.maxViolation(exact), 1e-6);  // inequalities inactive: the premise holds
      EXPECT_LT((result.axes[static_cast<std::size_t>(axis)].x - exact).cwiseAbs().maxCoeff(), 1e-6) << "axis " << axis;
      // The interior point stops inside its duality gap, up to (constraints × tolerance)
      // relative to the objective: 1e-6 is the accuracy the Ipopt oracle asks for.
      EXPECT_NEAR(result.axes[static_cast<std::size_t>(axis)].objective, problem.objective(exact),
                  1e-6 * (1.0 + std::abs(problem.objective(exact))));
    }
  }
}

// The axes are independent QPs: the order they are solved in changes nothing but which
// one an infeasible problem reports.
TEST(BezierQp, TheAxisOrderChangesNoSolution) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  const BezierQpInput input = lCorridor();
  const BezierQpResult in_order = solveBezierQp(input, options, 2.0);
  ASSERT_TRUE(in_order.ok()) << in_order.message;
  for (int first_axis = 1; first_axis < 3; ++first_axis) {
    const BezierQpResult reordered = solveBezierQp(input, options, 2.0, first_axis);
    ASSERT_TRUE(reordered.ok()) << reordered.message;
    for (std::size_t j = 0; j < in_order.trajectory.segments().size(); ++j) {
      EXPECT_EQ(reordered.trajectory.segments()[j].control_points, in_order.trajectory.segments()[j].control_points);
    }
  }
  EXPECT_EQ(solveBezierQp(input, options, 2.0, 3).status, BezierQpStatus::kInvalidInput);
  EXPECT_EQ(solveBezierQp(input, options, 2.0, -1).status, BezierQpStatus::kInvalidInput);
  BezierQpInput fast_in_y = lCorridor();
  fast_in_y.start_velocity = Eigen::Vector3d(0.0, 3.0, 0.0);  // above the 2 m/s limit on y only
  const BezierQpResult y_first = solveBezierQp(fast_in_y, options, 0.0, 1);
  EXPECT_EQ(y_first.status, BezierQpStatus::kInfeasible);
  EXPECT_EQ(y_first.axes[1].status, qp::QpStatus::kPrimalInfeasible);
  EXPECT_EQ(y_first.axes[0].status, qp::QpStatus::kInvalidInput);  // x was not solved at all
  EXPECT_EQ(y_first.axes[0].x.size(), 0);
}

TEST(BezierQp, ReportsInfeasibleAndInvalidProblems) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  BezierQpInput fast = lCorridor();
  fast.start_velocity = Eigen::Vector3d(3.0, 0, 0);  // above the 2 m/s limit
  EXPECT_EQ(solveBezierQp(fast, options).status, BezierQpStatus::kInfeasible);
  BezierQpInput outside = lCorridor();
  outside.end_position = Eigen::Vector3d(5, 5, 5);  // not in the last cube
  EXPECT_EQ(solveBezierQp(outside, options).status, BezierQpStatus::kInfeasible);
  BezierQpInput mismatched = lCorridor();
  mismatched.durations.pop_back();
  EXPECT_EQ(solveBezierQp(mismatched, options).status, BezierQpStatus::kInvalidInput);
  BezierQpInput nan_start = lCorridor();
  nan_start.start_position.x() = NAN;
  EXPECT_EQ(solveBezierQp(nan_start, options).status, BezierQpStatus::kInvalidInput);
  BezierQpOptions tracking;
  tracking.weight_tracking = 1.0;  // a tracking weight with no reference
  EXPECT_EQ(solveBezierQp(lCorridor(), tracking).status, BezierQpStatus::kInvalidInput);
  BezierQpOptions bad_degree = options;
  bad_degree.degree = 4;
  EXPECT_EQ(solveBezierQp(lCorridor(), bad_degree).status, BezierQpStatus::kInvalidInput);
}

// The point a downward camera sees on the tag's plane, f - k·f'' (bezier_qp.hpp), at t.
Eigen::Vector2d viewedPoint(const BezierTrajectory& trajectory, double t, double tilt_gain) {
  return (trajectory.evaluate(t) - tilt_gain * trajectory.evaluate(t, 2)).head<2>();
}

// A target driving the L corridor's route, (0.3, 0.3) to (1.7, 0.3) in 2 s and on to (1.7, 2.5)
// in 2 s more, sampled every 0.25 s as a band of the given half width (k = 1 m / g).
VisibilityBand drivingTargetBand(double half_width) {
  VisibilityBand band;
  band.half_width = half_width;
  band.tilt_gain = 1.0 / 9.81;
  for (double t = 0.25; t < 4.0; t += 0.25) {
    band.times.push_back(t);
    band.centres_xy.push_back(t <= 2.0 ? Eigen::Vector2d(0.3 + 0.7 * t, 0.3) : Eigen::Vector2d(1.7, 0.3 + 1.1 * (t - 2.0)));
  }
  return band;
}

// Per sample, how far the view of `trajectory` lies outside the band on either axis.
std::vector<Eigen::Vector2d> bandExcess(const BezierTrajectory& trajectory, const VisibilityBand& band) {
  std::vector<Eigen::Vector2d> excess;
  for (std::size_t k = 0; k < band.times.size(); ++k) {
    const Eigen::Vector2d off = (viewedPoint(trajectory, band.times[k], band.tilt_gain) - band.centres_xy[k]).cwiseAbs();
    excess.push_back((off.array() - band.half_width).cwiseMax(0.0).matrix());
  }
  return excess;
}

double totalExcess(const std::vector<Eigen::Vector2d>& excess) {
  double total = 0.0;
  for (const Eigen::Vector2d& e : excess) total += e.sum();
  return total;
}

// The view of a trajectory at the band's times, as the band's centres.
VisibilityBand bandAround(const BezierTrajectory& trajectory, double half_width) {
  VisibilityBand band = drivingTargetBand(half_width);
  for (std::size_t k = 0; k < band.times.size(); ++k) band.centres_xy[k] = viewedPoint(trajectory, band.times[k], band.tilt_gain);
  return band;
}

// The slacks are the view's excess over the band, computed by the QP's power-basis rows and
// checked here on the Bézier curve itself. The band is an exact penalty: centred on the view
// of another feasible curve (one that chased a driving target), it is kept to solver
// precision, where the min-snap curve left it.
TEST(BezierQp, AKeepableBandIsKept) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  BezierQpInput input = lCorridor();
  BezierQpInput chasing = input;  // another feasible curve: one that chases a driving target
  chasing.visibility = drivingTargetBand(0.1);
  const BezierQpResult other = solveBezierQp(chasing, options);
  const BezierQpResult free_view = solveBezierQp(input, options);
  ASSERT_TRUE(other.ok() && free_view.ok());
  const VisibilityBand band = bandAround(other.trajectory, 0.02);
  ASSERT_GT(totalExcess(bandExcess(free_view.trajectory, band)), 0.1);  // the min-snap curve leaves it
  input.visibility = band;
  input.visibility->weight = 1000.0;
  const BezierQpResult banded = solveBezierQp(input, options);
  ASSERT_TRUE(banded.ok()) << banded.message;
  expectFeasible(input, options, banded.trajectory);
  EXPECT_LT(totalExcess(bandExcess(banded.trajectory, band)), 1e-6);
  EXPECT_EQ(banded.axes[2].x.size(), free_view.axes[2].x.size());  // z has no band
}

// Where the band cannot be kept (a target that starts at 0.7 m/s beside a UAV at rest), the
// QP stays feasible and its slacks are the excess, sample by sample.
TEST(BezierQp, AnUnkeepableBandReportsItsExcessAsSlacks) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  BezierQpInput input = lCorridor();
  input.visibility = drivingTargetBand(0.1);
  const BezierQpResult banded = solveBezierQp(input, options);
  ASSERT_TRUE(banded.ok()) << banded.message;
  expectFeasible(input, options, banded.trajectory);
  const std::vector<Eigen::Vector2d> excess = bandExcess(banded.trajectory, *input.visibility);
  EXPECT_GT(totalExcess(excess), 0.1);
  const auto samples = static_cast<Eigen::Index>(input.visibility->times.size());
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::VectorXd slacks = banded.axes[static_cast<std::size_t>(axis)].x.tail(samples);
    for (Eigen::Index k = 0; k < samples; ++k) {
      EXPECT_NEAR(slacks[k], excess[static_cast<std::size_t>(k)][axis], 1e-6) << "axis " << axis << " sample " << k;
    }
  }
}

// A band sample at the planned end is valid although the durations scaled to that end sum
// to it only up to rounding (here 1e-12 s past their sum); one a microsecond past the
// trajectory is not.
TEST(BezierQp, ABandSampleAtTheEndIsValidUpToRounding) {
  BezierQpInput input = lCorridor();
  const double total = input.durations[0] + input.durations[1];
  input.visibility = drivingTargetBand(0.3);
  input.visibility->times.back() = total + 1e-12;
  std::string error;
  EXPECT_TRUE(input.isValid(7, 0.0, &error)) << error;
  input.visibility->times.back() = total + 1e-6;
  EXPECT_FALSE(input.isValid(7, 0.0, &error));
  EXPECT_NE(error.find("band times"), std::string::npos) << error;
}

// A band wide enough never to bind changes nothing, with or without zero margins.
TEST(BezierQp, AnInactiveBandChangesNothing) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  BezierQpInput input = lCorridor();
  const BezierQpResult plain = solveBezierQp(input, options);
  input.visibility = drivingTargetBand(10.0);
  const BezierQpResult wide = solveBezierQp(input, options);
  input.visibility->margins_m.assign(input.visibility->times.size(), 0.0);
  const BezierQpResult wide_with_margins = solveBezierQp(input, options);
  ASSERT_TRUE(plain.ok() && wide.ok() && wide_with_margins.ok());
  for (double t = 0.0; t <= 4.0; t += 0.1) {
    EXPECT_LT((plain.trajectory.evaluate(t) - wide.trajectory.evaluate(t)).norm(), 1e-6) << "t " << t;
    EXPECT_LT((plain.trajectory.evaluate(t) - wide_with_margins.trajectory.evaluate(t)).norm(), 1e-6) << "t " << t;
  }
}

// The margin is a narrower band with a quadratic price: its slacks are the view's excess
// over half_width - margin, checked on the Bézier curve, and that excess falls as its
// weight grows; the band itself stays an exact penalty beside it.
TEST(BezierQp, AMarginPullsTheViewIntoTheNarrowerBand) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  BezierQpInput input = lCorridor();
  input.visibility = drivingTargetBand(0.5);
  const BezierQpResult unmargined = solveBezierQp(input, options);
  ASSERT_TRUE(unmargined.ok()) << unmargined.message;
  VisibilityBand inner = *input.visibility;
  inner.half_width = 0.2;
  double previous = totalExcess(bandExcess(unmargined.trajectory, inner));
  ASSERT_GT(previous, 0.1);  // the band alone leaves the narrower one
  const auto samples = static_cast<Eigen::Index>(inner.times.size());
  for (double weight : {10.0, 100.0, 1000.0}) {
    input.visibility->margins_m.assign(inner.times.size(), 0.3);
    input.visibility->margin_weight = weight;
    const BezierQpResult margined = solveBezierQp(input, options);
    ASSERT_TRUE(margined.ok()) << margined.message;
    expectFeasible(input, options, margined.trajectory);
    EXPECT_EQ(margined.axes[0].x.size(), unmargined.axes[0].x.size() + samples);
    const std::vector<Eigen::Vector2d> excess = bandExcess(margined.trajectory, inner);
    for (int axis = 0; axis < 2; ++axis) {
      const qp::QpResult& solved = margined.axes[static_cast<std::size_t>(axis)];
      const Eigen::VectorXd slacks = solved.x.tail(samples);
      // A slack priced only by its square has no pull at zero: where the view is inside,
      // the interior point stops with s·z within the gap sᵀz ≤ tolerance·(1 + |f|) while
      // stationarity makes z = weight·s, so s ≤ √(tolerance·(1 + |f|) / weight).
      const double lingering = std::sqrt(options.solver.tolerance * (1.0 + std::abs(solved.objective)) / weight);
      for (Eigen::Index k = 0; k < samples; ++k) {
        EXPECT_NEAR(slacks[k], excess[static_cast<std::size_t>(k)][axis], lingering) << "axis " << axis << " sample " << k;
      }
    }
    EXPECT_LT(totalExcess(excess), previous) << "margin weight " << weight;
    previous = totalExcess(excess);
    EXPECT_LE(totalExcess(bandExcess(margined.trajectory, *input.visibility)),
              totalExcess(bandExcess(unmargined.trajectory, *input.visibility)) + 1e-6);
  }
}

TEST(BezierQp, RejectsAnInvalidBand) {
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  auto withBand = [](const VisibilityBand& band) {
    BezierQpInput input = lCorridor();
    input.visibility = band;
    return input;
  };
  VisibilityBand late = drivingTargetBand(0.3);
  late.times.back() = 4.5;  // after the trajectory's 4 s
  EXPECT_EQ(solveBezierQp(withBand(late), options).status, BezierQpStatus::kInvalidInput);
  VisibilityBand uneven = drivingTargetBand(0.3);
  uneven.centres_xy.pop_back();
  EXPECT_EQ(solveBezierQp(withBand(uneven), options).status, BezierQpStatus::kInvalidInput);
  VisibilityBand unpaid = drivingTargetBand(0.3);
  unpaid.weight = 0.0;
  EXPECT_EQ(solveBezierQp(withBand(unpaid), options).status, BezierQpStatus::kInvalidInput);
  VisibilityBand nan_centre = drivingTargetBand(0.3);
  nan_centre.centres_xy.front().x() = NAN;
  EXPECT_EQ(solveBezierQp(withBand(nan_centre), options).status, BezierQpStatus::kInvalidInput);
  VisibilityBand short_margins = drivingTargetBand(0.3);
  short_margins.margins_m.assign(short_margins.times.size() - 1, 0.1);
  EXPECT_EQ(solveBezierQp(withBand(short_margins), options).status, BezierQpStatus::kInvalidInput);
  VisibilityBand negative_margin = drivingTargetBand(0.3);
  negative_margin.margins_m.assign(negative_margin.times.size(), 0.1);
  negative_margin.margins_m.back() = -0.1;
  EXPECT_EQ(solveBezierQp(withBand(negative_margin), options).status, BezierQpStatus::kInvalidInput);
  VisibilityBand free_margin = drivingTargetBand(0.3);
  free_margin.margins_m.assign(free_margin.times.size(), 0.1);
  free_margin.margin_weight = 0.0;
  EXPECT_EQ(solveBezierQp(withBand(free_margin), options).status, BezierQpStatus::kInvalidInput);
}

}  // namespace
}  // namespace quadtrack::planning
