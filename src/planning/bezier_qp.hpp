#pragma once
// The tracking-trajectory QP of paper section III-D, eq. (10)-(19), one independent QP per
// axis: piecewise Bézier position control points minimising snap + λ1·tracking error +
// λ2·velocity (length) cost, with the start and end states (15), continuity (16),
// corridor bounds on every control point (17) and velocity and acceleration bounds on the
// control points of the derivative curves (18), which hold over the whole curve.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/axis_box.hpp"
#include "planning/bezier_trajectory.hpp"
#include "planning/qp/qp_solver.hpp"

namespace quadtrack::planning {

/// Options of the Bézier QP.
struct BezierQpOptions {
  /// n, 5..10. With n = 5 a middle segment has 6 control points against 8 joint
  /// equalities (continuity to jerk at both ends): short middle segments then leave an
  /// almost degenerate feasible set; use n >= 7 for three or more segments.
  int degree = 7;
  double weight_tracking = 0.1;   ///< λ1 of eq. (10)
  double weight_length = 0.01;    ///< λ2 of eq. (10)
  double max_velocity = 2.0;      ///< per axis, m/s (eq. 18)
  double max_acceleration = 3.0;  ///< per axis, m/s² (eq. 18)
  qp::QpSolverOptions solver;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// The soft visibility band of issue 17 on the horizontal axes: at each sample time the
/// point where the camera's optical axis meets the tag's plane stays within half_width of
/// where the target will be. A body-fixed downward camera looks along -thrust, so with the
/// acceleration a it sees the plane h below at f - (h/g)·a (per axis, a_z ≪ g): accelerating
/// forward, it looks behind. Each sample's excess over the band is a slack s_k ≥ 0 that
/// costs weight·(s_k + ½ s_k²) in the objective (whose snap term is ½∫‖f⁽⁴⁾‖²): an exact
/// penalty (no excess when the band can be kept at moderate cost) that keeps the QP
/// feasible when it cannot, e.g. when the target is out of view already at the start.
struct VisibilityBand {
  std::vector<double> times;                ///< s after the trajectory's start, within it
  std::vector<Eigen::Vector2d> centres_xy;  ///< where the view should be centred then (target + offset), m
  double half_width = 0.3;                  ///< m per axis, > 0
  double tilt_gain = 0.08;                  ///< h/g, s², >= 0
  double weight = 100.0;                    ///< of the excess, > 0
  /// Per sample (empty: none), how far inside the band the view should also stay, m: a
  /// narrower band |viewed point - centre| <= half_width - margin whose excess is paid
  /// ½·margin_weight·excess², e.g. for the prediction's uncertainty at that time.
  std::vector<double> margins_m;
  double margin_weight = 1000.0;  ///< > 0

  /// The slack variables the band adds to an axis QP, after the curve's: one per sample for
  /// the band, then one per sample for the margins when there are margins.
  Eigen::Index slackCount() const {
    return static_cast<Eigen::Index>(times.size()) * (margins_m.empty() ? 1 : 2);
  }

  /// False, with the reason, for mismatched sizes, non-finite values or bad settings.
  bool isValid(std::string* error) const;
};

/// One planning problem: segments (a corridor box and a duration each), boundary states
/// and the target reference.
struct BezierQpInput {
  std::vector<common::AxisBox> boxes;  ///< box j holds every control point of segment j (eq. 17)
  std::vector<double> durations;       ///< s, one per box, > 0
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_acceleration = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> end_position;  ///< eq. (15); nullopt leaves the end free
  std::optional<Eigen::Vector3d> end_velocity;
  std::optional<Eigen::Vector3d> end_acceleration;  ///< e.g. 0 to end at rest
  /// Target reference f_T as position control points per segment (same degree and
  /// durations), for the tracking term; empty when λ1 = 0.
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> reference;
  /// The visibility band on x and y, when set; its slacks are extra variables of those axes' QPs.
  std::optional<VisibilityBand> visibility;

  /// False, with the reason, for inconsistent sizes, non-finite values, or a tracking
  /// weight without a reference.
  bool isValid(int degree, double weight_tracking, std::string* error) const;
};

/// Outcome of solving the three axis QPs.
enum class BezierQpStatus { kOk, kInvalidInput, kInfeasible, kSolverFailed };

/// Stable lower-case name of a status.
const char* toString(BezierQpStatus status);

/// The trajectory and the per-axis solver reports.
struct BezierQpResult {
  BezierQpStatus status = BezierQpStatus::kInvalidInput;
  std::string message;
  BezierTrajectory trajectory;  ///< valid when ok()
  std::array<qp::QpResult, 3> axes;
  bool ok() const { return status == BezierQpStatus::kOk; }
};

/// The QP of one axis (0 = x, 1 = y, 2 = z). Its variables are the power coefficients a of
/// each segment in order, (n + 1) per segment, f(T_{j-1} + τ d_j) = Σ_k a_k τ^k; the
/// control points are p = powerToBernstein(n) a (see power_basis.hpp for why). With a
/// visibility band, x and y have one slack per band sample after them.
qp::QpProblem buildAxisQp(const BezierQpInput& input, const BezierQpOptions& options, int axis);

/// Builds and solves the three axis QPs starting at time start_time (s), first_axis first
/// (then the others in order): the solve stops at the first infeasible axis, so a caller
/// that knows which axis is likely to fail (the one that failed last) saves the others,
/// and with that axis's last Farkas certificate (QpResult::y; see QpSolver::solve) often
/// its interior-point iterations too.
BezierQpResult solveBezierQp(const BezierQpInput& input, const BezierQpOptions& options, double start_time = 0.0,
                             int first_axis = 0, const Eigen::VectorXd* first_axis_certificate = nullptr);

}  // namespace quadtrack::planning
