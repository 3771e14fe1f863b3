#pragma once
// Geometric measures of a planned trajectory, used to compare planner settings (the weight
// sweep of paper Fig. 4) and, later, runs: arc length and distance to the target reference.

#include <Eigen/Core>

#include "planning/bezier_trajectory.hpp"
#include "planning/reference_fit.hpp"

namespace quadtrack::planning {

/// Arc length ∫‖f'(t)‖ dt over the whole trajectory, m, by composite Simpson quadrature
/// with `intervals_per_segment` (even, >= 2) intervals on each segment. 0 when empty.
double arcLength(const BezierTrajectory& trajectory, int intervals_per_segment = 64);

/// Mean over uniform time samples (spacing <= `step` s, both ends included) of
/// ‖f(t) - (target(t) + offset)‖, m: how closely the trajectory follows the target
/// reference of eq. (10). 0 when the trajectory is empty.
double meanDistanceToTarget(const BezierTrajectory& trajectory, const SampledPath& target,
                            const Eigen::Vector3d& offset, double step = 0.01);

}  // namespace quadtrack::planning
