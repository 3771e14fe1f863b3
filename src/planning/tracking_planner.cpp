#include "planning/tracking_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "common/validation.hpp"
#include "planning/bernstein.hpp"

namespace quadtrack::planning {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Waypoints of the time allocation: the start, one path point in each overlap of
// consecutive cubes (the point before the next cube's piece), and the goal.
std::vector<Eigen::Vector3d> corridorWaypoints(const PathResult& path, const Corridor& corridor) {
  std::vector<Eigen::Vector3d> waypoints{path.points_world.front()};
  for (std::size_t k = 1; k < corridor.boxes.size(); ++k) {
    waypoints.push_back(path.points_world[corridor.boxes[k].path_begin - 1]);
  }
  waypoints.push_back(path.points_world.back());
  return waypoints;
}

// ∫ (f^(r))² dt of one axis of a segment as (D p)ᵀ G (D p) on the derivative's control
// points D p: pᵀ Q(r) p would cancel entries of up to 1e13 (short segments' snap) against
// world coordinates of several metres.
double derivativeEnergy(const Eigen::VectorXd& p, int r, double duration) {
  const int n = static_cast<int>(p.size()) - 1;
  const Eigen::VectorXd derivative_points = derivativeMatrix(n, r) * p;
  return std::pow(duration, 1 - 2 * r) * derivative_points.dot(bernsteinGram(n - r) * derivative_points);
}

PlanCost costTerms(const BezierTrajectory& trajectory, const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& reference) {
  PlanCost cost;
  for (std::size_t j = 0; j < trajectory.segments().size(); ++j) {
    const BezierSegment& segment = trajectory.segments()[j];
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::VectorXd p = segment.control_points.row(axis).transpose();
      cost.snap += derivativeEnergy(p, 4, segment.duration);
      cost.length += derivativeEnergy(p, 1, segment.duration);
      if (!reference.empty()) cost.tracking += derivativeEnergy(p - reference[j].row(axis).transpose(), 0, segment.duration);
    }
  }
  return cost;
}

}  // namespace

bool TrackingPlannerOptions::isValid(std::string* error) const {
  if (!astar.isValid(error) || !corridor.isValid(error) || !qp.isValid(error)) return false;
  if (!(horizon > 0.0) || !std::isfinite(horizon)) return common::reportInvalid(error, "planner.horizon must be > 0");
  if (!offset.allFinite()) return common::reportInvalid(error, "planner.offset must be finite");
  if (!(time_allocation_margin > 0.0 && time_allocation_margin <= 1.0)) {
    return common::reportInvalid(error, "planner.time_allocation_margin must lie in (0, 1]");
  }
  if (end_condition == EndCondition::kFree && !(qp.weight_tracking > 0.0)) {
    return common::reportInvalid(error, "planner.end_condition free needs a tracking weight (lambda1) > 0");
  }
  if (max_time_stretches < 0) return common::reportInvalid(error, "planner.max_time_stretches must be >= 0");
  if (!(stretch_factor > 1.0) || !std::isfinite(stretch_factor)) return common::reportInvalid(error, "planner.stretch_factor must be > 1");
  return true;
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInvalidInput: return "invalid_input";
    case PlanStatus::kFallback: return "fallback";
    case PlanStatus::kFailed: return "failed";
  }
  return "unknown";
}

TrackingPlanner::TrackingPlanner(TrackingPlannerOptions options) : options_(std::move(options)), astar_(options_.astar) {}

bool TrackingPlanner::verify(const BezierTrajectory& trajectory, const Corridor& corridor, std::string* why) const {
  constexpr double kTolerance = 1e-6;
  constexpr double kSampleStep = 0.01;  // s
  const double v_max = options_.qp.max_velocity + kTolerance;
  const double a_max = options_.qp.max_acceleration + kTolerance;
  auto insideCorridor = [&corridor](const Eigen::Vector3d& p) {
    return std::any_of(corridor.boxes.begin(), corridor.boxes.end(),
                       [&p](const CorridorBox& box) { return box.box.contains(p, kTolerance); });
  };
  double segment_start = trajectory.startTime();
  for (std::size_t j = 0; j < trajectory.segments().size(); ++j) {
    const BezierSegment& segment = trajectory.segments()[j];
    const auto& points = segment.control_points;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      if (!corridor.boxes[j].box.contains(Eigen::Vector3d(points.col(i)), kTolerance)) {
        *why = fmt::format("control point {} of segment {} leaves its cube", i, j);
        return false;
      }
    }
    const Eigen::Matrix<double, 3, Eigen::Dynamic> velocity = trajectory.derivativeControlPoints(j, 1);
    const Eigen::Matrix<double, 3, Eigen::Dynamic> acceleration = trajectory.derivativeControlPoints(j, 2);
    if (velocity.cwiseAbs().maxCoeff() > v_max || acceleration.cwiseAbs().maxCoeff() > a_max) {
      *why = fmt::format("segment {} exceeds the velocity or acceleration limit", j);
      return false;
    }
    // Dense samples, independent of the hull argument: a bug in the hull bounds shows here.
    const auto samples = static_cast<int>(std::ceil(segment.duration / kSampleStep));
    for (int k = 0; k <= samples; ++k) {
      const double tau = static_cast<double>(k) / samples;
      if (!insideCorridor(deCasteljau(points, tau)) || deCasteljau(velocity, tau).cwiseAbs().maxCoeff() > v_max ||
          deCasteljau(acceleration, tau).cwiseAbs().maxCoeff() > a_max) {
        *why = fmt::format("the sample at t = {:.3f} s violates the corridor or the limits",
                           segment_start + tau * segment.duration);
        return false;
      }
    }
    segment_start += segment.duration;
  }
  return true;
}

void TrackingPlanner::planFallback(const PlannerState& state, const map::VoxelGrid& grid, PlanResult& result) const {
  const std::optional<map::VoxelIndex> voxel = grid.indexOf(state.position);
  const CorridorResult cube = voxel ? buildCorridor(grid, {*voxel}, options_.corridor) : CorridorResult{};
  if (!cube.ok()) {
    result.status = PlanStatus::kFailed;
    result.message += "; no free cube around the UAV for the fallback";
    return;
  }
  // Stop with half the braking capacity, so that the hull bounds leave room.
  const double speed = state.velocity.cwiseAbs().maxCoeff();
  BezierQpInput stop;
  stop.boxes = {cube.corridor.boxes.front().box};
  stop.durations = {std::max(1.0, 2.0 * speed / options_.qp.max_acceleration)};
  stop.start_position = state.position;
  stop.start_velocity = state.velocity;
  stop.start_acceleration = state.acceleration;
  stop.end_velocity = Eigen::Vector3d::Zero();
  stop.end_acceleration = Eigen::Vector3d::Zero();
  BezierQpOptions qp_options = options_.qp;
  qp_options.weight_tracking = 0.0;
  const BezierQpResult solved = solveBezierQp(stop, qp_options, state.time);
  std::string why;
  if (solved.ok() && verify(solved.trajectory, cube.corridor, &why)) {
    result.status = PlanStatus::kFallback;
    result.trajectory = solved.trajectory;
    result.corridor = cube.corridor;
    return;
  }
  result.status = PlanStatus::kFailed;
  result.message += fmt::format("; the fallback failed too ({})", solved.ok() ? why : solved.message);
}

PlanResult TrackingPlanner::plan(const PlannerState& state, const SampledPath& prediction, const map::VoxelGrid& grid) {
  const Clock::time_point start = Clock::now();
  PlanResult result;
  const bool finite_state = std::isfinite(state.time) && state.position.allFinite() && state.velocity.allFinite() &&
                            state.acceleration.allFinite();
  if (!options_.isValid(&result.message)) return result;
  const bool increasing = std::adjacent_find(prediction.times.begin(), prediction.times.end(),
                                             [](double a, double b) { return !(b > a); }) == prediction.times.end();
  if (!finite_state || prediction.times.empty() || prediction.times.size() != prediction.positions.size() ||
      !increasing) {
    result.message = "the state must be finite and the prediction non-empty, with increasing times and one position each";
    return result;
  }
  const double end_time = state.time + options_.horizon;
  // A prediction may run on past a wall of the room (CTRV drives straight on); the
  // nearest point of the map, half a voxel inside its bounds, is then the goal to aim at.
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.5 * grid.resolution());
  const Eigen::Vector3d goal = (prediction.at(end_time) + options_.offset)
                                   .cwiseMax(grid.bounds().min + margin)
                                   .cwiseMin(grid.bounds().max - margin);

  Clock::time_point stage = Clock::now();
  result.path = astar_.search(grid, state.position, goal);
  result.timing_ms.astar = millisecondsSince(stage);
  if (!result.path.ok()) {
    result.message = fmt::format("A*: {} ({})", toString(result.path.status), result.path.message);
    planFallback(state, grid, result);
    result.timing_ms.total = millisecondsSince(start);
    return result;
  }
  stage = Clock::now();
  const CorridorResult corridor = buildCorridor(grid, result.path.voxels, options_.corridor);
  result.timing_ms.corridor = millisecondsSince(stage);
  if (!corridor.ok()) {
    result.message = fmt::format("corridor: {} ({})", toString(corridor.status), corridor.message);
    planFallback(state, grid, result);
    result.timing_ms.total = millisecondsSince(start);
    return result;
  }
  result.corridor = corridor.corridor;

  TimeAllocationOptions timing;
  timing.max_speed = options_.time_allocation_margin * options_.qp.max_velocity;
  timing.max_acceleration = options_.time_allocation_margin * options_.qp.max_acceleration;
  const std::vector<Eigen::Vector3d> waypoints = corridorWaypoints(result.path, result.corridor);
  std::vector<double> durations = allocateSegmentTimes(waypoints, state.velocity.norm(), timing);
  // Arrive where the target will be when it is there: the allocation is scaled to the
  // horizon, but never below what the full limits need (a profile ending at rest is too
  // slow to keep up with a moving target, and the QP says when even that is infeasible).
  TimeAllocationOptions full_limits;
  full_limits.max_speed = options_.qp.max_velocity;
  full_limits.max_acceleration = options_.qp.max_acceleration;
  double fastest = 0.0;
  for (const double duration : allocateSegmentTimes(waypoints, state.velocity.norm(), full_limits)) fastest += duration;
  double allocated = 0.0;
  for (const double duration : durations) allocated += duration;
  const double target_total = std::max(options_.horizon, std::min(allocated, fastest));
  for (double& duration : durations) duration *= target_total / allocated;
  // The end velocity of eq. (15): the target's, clamped to what the limits allow.
  const Eigen::Vector3d target_velocity =
      ((prediction.at(end_time) - prediction.at(end_time - 0.1)) / 0.1).cwiseMax(-options_.qp.max_velocity).cwiseMin(options_.qp.max_velocity);

  stage = Clock::now();
  std::string why;
  for (result.time_stretches = 0; result.time_stretches <= options_.max_time_stretches; ++result.time_stretches) {
    BezierQpInput input;
    for (const CorridorBox& box : result.corridor.boxes) input.boxes.push_back(box.box);
    input.durations = durations;
    input.start_position = state.position;
    input.start_velocity = state.velocity;
    input.start_acceleration = state.acceleration;
    if (options_.end_condition == EndCondition::kTargetState) {
      input.end_position = result.path.goal_world;
      // Matching the target's velocity right behind a corner of the corridor can be
      // infeasible at any duration (the last cube leaves no room to turn); after two
      // stretches the end velocity is left free, the end position kept.
      if (result.time_stretches < 2) input.end_velocity = target_velocity;
    }
    input.reference = fitReference(prediction, options_.offset, state.time, durations, options_.qp.degree);
    const BezierQpResult solved = solveBezierQp(input, options_.qp, state.time);
    result.solver = solved.axes;
    result.qp_input = input;
    if (solved.ok() && verify(solved.trajectory, result.corridor, &why)) {
      result.timing_ms.qp = millisecondsSince(stage);
      result.trajectory = solved.trajectory;
      result.cost = costTerms(result.trajectory, input.reference);
      result.status = PlanStatus::kOk;
      result.timing_ms.total = millisecondsSince(start);
      return result;
    }
    why = solved.ok() ? why : solved.message;
    for (double& duration : durations) duration *= options_.stretch_factor;
  }
  result.timing_ms.qp = millisecondsSince(stage);
  result.message = fmt::format("QP: {} after {} time stretches", why, options_.max_time_stretches);
  planFallback(state, grid, result);
  result.timing_ms.total = millisecondsSince(start);
  return result;
}

}  // namespace quadtrack::planning
