#include "planning/tracking_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>

#include <fmt/format.h>

#include "common/validation.hpp"
#include "planning/bernstein.hpp"
#include "planning/visible_goal.hpp"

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

// The box less margin_m on every face (an axis thinner than twice the margin shrinks to its
// centre), except a face that one of the points it must keep lies within the margin of:
// that face stays where it was, so that a start moving towards it keeps the room it had.
// (Keeping instead a margin's room ahead of such a start let consecutive plans ride the
// face, and the UAV touched paper_obstacles' wall in the early-hold test with truth
// measurements; clamping the face to the start left no room to brake.)
common::AxisBox shrunkBox(const common::AxisBox& box, double margin_m, std::initializer_list<const Eigen::Vector3d*> keep) {
  common::AxisBox shrunk{box.min.array() + margin_m, box.max.array() - margin_m};
  for (int axis = 0; axis < 3; ++axis) {
    if (shrunk.min[axis] > shrunk.max[axis]) shrunk.min[axis] = shrunk.max[axis] = box.center()[axis];
  }
  for (const Eigen::Vector3d* point : keep) {
    if (point == nullptr || !box.contains(*point)) continue;
    for (int axis = 0; axis < 3; ++axis) {
      if ((*point)[axis] < shrunk.min[axis]) shrunk.min[axis] = box.min[axis];
      if ((*point)[axis] > shrunk.max[axis]) shrunk.max[axis] = box.max[axis];
    }
  }
  return shrunk;
}

// The control margin for a map: at most a quarter voxel, so that consecutive cubes, which
// share at least a voxel (corridor.hpp), still overlap by half of one once shrunk.
double controlMargin(const TrackingPlannerOptions& options, const map::VoxelGrid& grid) {
  return std::min(options.control_margin_m, 0.25 * grid.resolution());
}

// Where a trajectory ending at time t ends: the predicted target plus the offset, half a
// voxel inside the map (a CTRV prediction may run on past a wall of the room), moving with
// the target's velocity, clamped to the limits.
struct TargetGoal {
  const SampledPath& prediction;
  Eigen::Vector3d offset;
  const map::VoxelGrid& grid;
  double max_velocity;

  Eigen::Vector3d position(double t) const {
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.5 * grid.resolution());
    return (prediction.at(t) + offset).cwiseMax(grid.bounds().min + margin).cwiseMin(grid.bounds().max - margin);
  }
  Eigen::Vector3d velocity(double t) const {
    constexpr double kDifferenceStep = 0.1;  // s
    const Eigen::Vector3d v = (prediction.at(t) - prediction.at(t - kDifferenceStep)) / kDifferenceStep;
    return v.cwiseMax(-max_velocity).cwiseMin(max_velocity);
  }
};

// Where a trajectory ending at end_time ends: the goal's position, or when that lies in an
// obstacle or out of sight of the target, the nearest free point that sees it
// (visible_goal.hpp), with *relocated set.
Eigen::Vector3d endGoal(const TargetGoal& goal, double end_time, const map::VoxelGrid& grid,
                        const VisibilityOptions& visibility, bool* relocated) {
  const Eigen::Vector3d desired = goal.position(end_time);
  *relocated = false;
  if (!(visibility.tan_half_fov > 0.0)) return desired;
  const Eigen::Vector3d target = goal.prediction.at(end_time);
  if (clearViewpoint(grid, desired, target)) return desired;
  const std::optional<Eigen::Vector3d> moved =
      visibleGoal(grid, desired, target, visibility.tan_half_fov, visibility.goal_search_radius_m);
  if (!moved) return desired;  // A* moves it to the nearest free voxel, seen or not
  *relocated = true;
  return *moved;
}

// The band of the plan's first visibility.duration_s (none when the half width is 0): the
// view centred on the predicted target plus offset at each sample, tilted by the planned
// acceleration for a camera offset.z() above the tag. A sample whose point above the target
// lies in an obstacle or has one between it and the target (the target under a wall) is
// left out: no view of the target is to be had there, and a band pulling the UAV against
// the corridor's walls made plans it could not stop from (paper_obstacles: 9.6 s unseen).
std::optional<VisibilityBand> visibilityBand(const SampledPath& prediction, double start_time, double duration,
                                             const Eigen::Vector3d& offset, const map::VoxelGrid& grid,
                                             const TrackingPlannerOptions& options) {
  const VisibilityOptions& visibility = options.visibility;
  if (!(visibility.half_width_m > 0.0)) return std::nullopt;
  VisibilityBand band;
  band.half_width = visibility.half_width_m;
  band.tilt_gain = offset.z() / visibility.gravity_m_s2;
  band.weight = visibility.weight;
  const double last = std::min(visibility.duration_s, duration);
  band.margin_weight = visibility.margin_weight;
  const bool margins = visibility.margin_sigmas > 0.0 && !prediction.sigmas_m.empty();
  for (double t = visibility.sample_step_s; t <= last + 1e-9; t += visibility.sample_step_s) {
    const Eigen::Vector3d target = prediction.at(start_time + t);
    const Eigen::Vector3d viewpoint = target + offset;
    if (!clearViewpoint(grid, viewpoint, target)) continue;
    band.times.push_back(t);
    band.centres_xy.push_back(viewpoint.head<2>());
    if (margins) band.margins_m.push_back(visibility.margin_sigmas * prediction.sigmaAt(start_time + t));
  }
  if (band.times.empty()) return std::nullopt;
  return band;
}

// The band's largest excess in a solved plan: its slacks, the first after the curve's variables.
double visibilityExcess(const BezierQpInput& input, const std::array<qp::QpResult, 3>& axes) {
  if (!input.visibility) return 0.0;
  const auto samples = static_cast<Eigen::Index>(input.visibility->times.size());
  const Eigen::Index slacks = input.visibility->slackCount();
  double excess = 0.0;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::VectorXd& x = axes[static_cast<std::size_t>(axis)].x;
    if (x.size() >= slacks) excess = std::max(excess, x.segment(x.size() - slacks, samples).maxCoeff());
  }
  return std::max(0.0, excess);
}

// The earliest duration, not below the horizon, after which the fastest trapezoid at the
// full limits (ending at the target's speed) reaches where the target is then. The
// iteration T ← time(distance to the goal at t + T) rises monotonically to its fixed point:
// it contracts while the target is slower than the speed limit, else it stops at the longest.
double interceptDuration(const PlannerState& state, const TargetGoal& goal, const TrackingPlannerOptions& options,
                         double horizon) {
  TimeAllocationOptions full_limits;
  full_limits.max_speed = options.qp.max_velocity;
  full_limits.max_acceleration = options.qp.max_acceleration;
  constexpr double kTolerance = 1e-3;  // s
  constexpr int kMaxIterations = 20;
  double duration = horizon;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const double end_time = state.time + duration;
    const double distance = (goal.position(end_time) - state.position).norm();
    const double needed =
        trapezoidTime(distance, distance, state.velocity.norm(), goal.velocity(end_time).norm(), full_limits);
    if (needed <= duration + kTolerance) break;
    duration = std::min(needed, options.longestDuration());
  }
  return duration;
}

}  // namespace

bool VisibilityOptions::isValid(std::string* error) const {
  const auto finiteAtLeastZero = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (!finiteAtLeastZero(half_width_m)) return common::reportInvalid(error, "planner visibility half width must be >= 0");
  if (!finiteAtLeastZero(tan_half_fov)) return common::reportInvalid(error, "planner visibility tan_half_fov must be >= 0");
  if (!finiteAtLeastZero(duration_s)) return common::reportInvalid(error, "planner visibility duration must be >= 0");
  if (!(sample_step_s > 0.0) || !std::isfinite(sample_step_s)) {
    return common::reportInvalid(error, "planner visibility sample step must be > 0");
  }
  if (!(weight > 0.0) || !std::isfinite(weight)) return common::reportInvalid(error, "planner visibility weight must be > 0");
  if (!finiteAtLeastZero(margin_sigmas)) return common::reportInvalid(error, "planner margin_sigmas must be >= 0");
  if (!(margin_weight > 0.0) || !std::isfinite(margin_weight)) {
    return common::reportInvalid(error, "planner visibility margin weight must be > 0");
  }
  if (!(gravity_m_s2 > 0.0) || !std::isfinite(gravity_m_s2)) return common::reportInvalid(error, "gravity must be > 0");
  if (!finiteAtLeastZero(goal_search_radius_m)) return common::reportInvalid(error, "goal search radius must be >= 0");
  return true;
}

double TrackingPlannerOptions::longestDuration() const { return horizon * std::pow(stretch_factor, max_time_stretches); }

bool TrackingPlannerOptions::isValid(std::string* error) const {
  if (!astar.isValid(error) || !corridor.isValid(error) || !qp.isValid(error) || !visibility.isValid(error) ||
      !boundary_split.isValid(error)) return false;
  if (!(horizon > 0.0) || !std::isfinite(horizon)) return common::reportInvalid(error, "planner.horizon must be > 0");
  if (!offset.allFinite()) return common::reportInvalid(error, "planner.offset must be finite");
  if (!(time_allocation_margin > 0.0 && time_allocation_margin <= 1.0)) {
    return common::reportInvalid(error, "planner.time_allocation_margin must lie in (0, 1]");
  }
  if (!(control_margin_m >= 0.0) || !std::isfinite(control_margin_m)) {
    return common::reportInvalid(error, "planner.control_margin must be finite and >= 0");
  }
  if (end_condition == EndCondition::kFree && !(qp.weight_tracking > 0.0)) {
    return common::reportInvalid(error, "planner.end_condition free needs a tracking weight (lambda1) > 0");
  }
  if (max_time_stretches < 0) return common::reportInvalid(error, "planner.max_time_stretches must be >= 0");
  if (!(stretch_factor > 1.0) || !std::isfinite(stretch_factor)) return common::reportInvalid(error, "planner.stretch_factor must be > 1");
  if (!(stretch_memory_s >= 0.0) || !std::isfinite(stretch_memory_s)) {
    return common::reportInvalid(error, "planner.stretch_memory must be finite and >= 0");
  }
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

bool TrackingPlanner::verify(const BezierTrajectory& trajectory, const std::vector<common::AxisBox>& boxes,
                             std::string* why) const {
  constexpr double kTolerance = 1e-6;
  constexpr double kSampleStep = 0.01;  // s
  const double v_max = options_.qp.max_velocity + kTolerance;
  const double a_max = options_.qp.max_acceleration + kTolerance;
  auto insideCorridor = [&boxes](const Eigen::Vector3d& p) {
    return std::any_of(boxes.begin(), boxes.end(), [&p](const common::AxisBox& box) { return box.contains(p, kTolerance); });
  };
  double segment_start = trajectory.startTime();
  for (std::size_t j = 0; j < trajectory.segments().size(); ++j) {
    const BezierSegment& segment = trajectory.segments()[j];
    const auto& points = segment.control_points;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      if (!boxes[j].contains(Eigen::Vector3d(points.col(i)), kTolerance)) {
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
  stop.boxes = {shrunkBox(cube.corridor.boxes.front().box, controlMargin(options_, grid), {&state.position})};
  stop.durations = {std::max(1.0, 2.0 * speed / options_.qp.max_acceleration)};
  stop.start_position = state.position;
  stop.start_velocity = state.velocity;
  stop.start_acceleration = state.acceleration;
  stop.end_velocity = Eigen::Vector3d::Zero();
  stop.end_acceleration = Eigen::Vector3d::Zero();
  const BoundarySplit split = splitBoundarySegments(stop, options_.qp.degree, options_.boundary_split);
  BezierQpOptions qp_options = options_.qp;
  qp_options.weight_tracking = 0.0;
  const BezierQpResult solved = solveBezierQp(stop, qp_options, state.time);
  std::string why;
  if (solved.ok() && verify(solved.trajectory, stop.boxes, &why)) {
    result.status = PlanStatus::kFallback;
    result.trajectory = solved.trajectory;
    result.corridor = cube.corridor;
    result.segment_cubes = split.segmentCubes(1);
    return;
  }
  result.status = PlanStatus::kFailed;
  result.message += fmt::format("; the fallback failed too ({})", solved.ok() ? why : solved.message);
}

bool TrackingPlanner::searchCorridor(const PlannerState& state, const Eigen::Vector3d& goal, const map::VoxelGrid& grid,
                                     PlanResult& result) {
  Clock::time_point stage = Clock::now();
  result.path = astar_.search(grid, state.position, goal);
  result.timing_ms.astar += millisecondsSince(stage);
  if (!result.path.ok()) {
    result.message = fmt::format("A*: {} ({})", toString(result.path.status), result.path.message);
    return false;
  }
  stage = Clock::now();
  const CorridorResult corridor = buildCorridor(grid, result.path.voxels, options_.corridor);
  result.timing_ms.corridor += millisecondsSince(stage);
  if (!corridor.ok()) {
    result.message = fmt::format("corridor: {} ({})", toString(corridor.status), corridor.message);
    return false;
  }
  result.corridor = corridor.corridor;
  return true;
}

namespace {

// The axis whose QP was found infeasible (the last one solved).
int infeasibleAxis(const BezierQpResult& solved) {
  for (int axis = 0; axis < 3; ++axis) {
    if (solved.axes[static_cast<std::size_t>(axis)].status == qp::QpStatus::kPrimalInfeasible) return axis;
  }
  return 0;
}

}  // namespace

int TrackingPlanner::firstStretchLevel(double time, double horizon, double climb_m) const {
  const StretchMemory& memory = stretch_memory_;
  // Strictly later: the same replan repeated (a benchmark, a test) starts afresh each time.
  // Another climb (the loop searches for a lost target) or a horizon more than a tenth
  // shorter or longer (the loop's adaptation follows the target's speed and turn rate
  // smoothly, and caps it when the target is lost) is another problem, whose stretch the
  // last one does not tell.
  constexpr double kSameHorizon = 0.1;
  const bool recent = memory.valid && time > memory.time && time - memory.time <= options_.stretch_memory_s;
  const bool same_problem =
      std::abs(horizon - memory.horizon) <= kSameHorizon * memory.horizon && climb_m == memory.climb_m;
  if (!recent || !same_problem) return 0;
  return std::clamp(memory.level - 1, 0, options_.max_time_stretches);
}

PlanResult TrackingPlanner::plan(const PlannerState& state, const SampledPath& prediction, const map::VoxelGrid& grid) {
  return plan(state, prediction, grid, options_.horizon);
}

PlanResult TrackingPlanner::plan(const PlannerState& state, const SampledPath& prediction, const map::VoxelGrid& grid,
                                 double horizon, double climb_m) {
  const Clock::time_point start = Clock::now();
  PlanResult result;
  const bool finite_state = std::isfinite(state.time) && state.position.allFinite() && state.velocity.allFinite() &&
                            state.acceleration.allFinite();
  if (!options_.isValid(&result.message)) return result;
  if (!(horizon > 0.0 && horizon <= options_.horizon)) {
    result.message = fmt::format("the horizon must lie in (0, {}] s (planner.horizon), got {}", options_.horizon, horizon);
    return result;
  }
  if (!(climb_m >= 0.0) || !std::isfinite(climb_m)) {
    result.message = fmt::format("the climb must be finite and >= 0, got {}", climb_m);
    return result;
  }
  const Eigen::Vector3d offset = options_.offset + Eigen::Vector3d(0.0, 0.0, climb_m);
  const bool increasing = std::adjacent_find(prediction.times.begin(), prediction.times.end(),
                                             [](double a, double b) { return !(b > a); }) == prediction.times.end();
  if (!finite_state || prediction.times.empty() || prediction.times.size() != prediction.positions.size() ||
      !increasing) {
    result.message = "the state must be finite and the prediction non-empty, with increasing times and one position each";
    return result;
  }
  const TargetGoal goal{prediction, offset, grid, options_.qp.max_velocity};
  // Arrive where the target will be when the UAV gets there: not before the horizon, and
  // not before the fastest profile the limits allow could (the QP says when even that is
  // infeasible, and each stretch aims at where the target will be at the later time).
  const int first_level = firstStretchLevel(state.time, horizon, climb_m);
  const double unstretched_duration = interceptDuration(state, goal, options_, horizon);
  TimeAllocationOptions timing;
  timing.max_speed = options_.time_allocation_margin * options_.qp.max_velocity;
  timing.max_acceleration = options_.time_allocation_margin * options_.qp.max_acceleration;

  const double margin_m = controlMargin(options_, grid);
  std::string why;
  // One try at a stretch level: the corridor to where the target will be at the stretched
  // end time, the QP over it and the independent verification; `out` holds the plan, or
  // its message says why not. Counters and timings accumulate in `out`.
  enum class Attempt { kPlanned, kInfeasible, kNoCorridor };
  auto tryLevel = [&](int level, PlanResult& out) {
    const double duration = unstretched_duration * std::pow(options_.stretch_factor, level);
    const double end_time = state.time + duration;
    out.time_stretches = level;
    if (!searchCorridor(state, endGoal(goal, end_time, grid, options_.visibility, &out.goal_relocated), grid, out)) {
      return Attempt::kNoCorridor;
    }
    ++out.qp_attempts;
    const Eigen::Vector3d target_velocity = goal.velocity(end_time);
    // The allocation's proportions: the limits' profile with a margin, scaled to the total.
    std::vector<double> durations = allocateSegmentTimes(corridorWaypoints(out.path, out.corridor), state.velocity.norm(),
                                                         target_velocity.norm(), timing);
    double allocated = 0.0;
    for (const double segment : durations) allocated += segment;
    for (double& segment : durations) segment *= duration / allocated;

    const Clock::time_point stage = Clock::now();
    BezierQpInput input;
    const bool fixed_end = options_.end_condition == EndCondition::kTargetState;
    for (std::size_t k = 0; k < out.corridor.boxes.size(); ++k) {
      const Eigen::Vector3d* start = k == 0 ? &state.position : nullptr;
      const Eigen::Vector3d* end = fixed_end && k + 1 == out.corridor.boxes.size() ? &out.path.goal_world : nullptr;
      input.boxes.push_back(shrunkBox(out.corridor.boxes[k].box, margin_m, {start, end}));
    }
    input.durations = durations;
    input.start_position = state.position;
    input.start_velocity = state.velocity;
    input.start_acceleration = state.acceleration;
    if (fixed_end) {
      input.end_position = out.path.goal_world;
      // Matching the target's velocity right behind a corner of the corridor can be
      // infeasible at any duration (the last cube leaves no room to turn); after two
      // stretches the end velocity is left free, the end position kept.
      if (level < 2) input.end_velocity = target_velocity;  // eq. (15)
    }
    const BoundarySplit split = splitBoundarySegments(input, options_.qp.degree, options_.boundary_split);
    input.reference = fitReference(prediction, offset, state.time, input.durations, options_.qp.degree);
    input.visibility = visibilityBand(prediction, state.time, duration, offset, grid, options_);
    const BezierQpResult solved = solveBezierQp(input, options_.qp, state.time, infeasible_axis_, &infeasible_certificate_);
    out.solver = solved.axes;
    out.qp_input = input;
    const auto refitted = [](const qp::QpResult& axis) { return axis.kkt_method == "refit"; };
    if (std::any_of(solved.axes.begin(), solved.axes.end(), refitted)) ++out.qp_refits;
    const bool verified = solved.ok() && verify(solved.trajectory, input.boxes, &why);
    out.timing_ms.qp += millisecondsSince(stage);
    if (!verified) {
      if (solved.status == BezierQpStatus::kInfeasible) {
        infeasible_axis_ = infeasibleAxis(solved);
        infeasible_certificate_ = solved.axes[static_cast<std::size_t>(infeasible_axis_)].y;
      }
      why = solved.ok() ? why : solved.message;
      out.message = fmt::format("QP: {} at stretch level {} ({} QPs)", why, level, out.qp_attempts);
      return Attempt::kInfeasible;
    }
    out.trajectory = solved.trajectory;
    out.segment_cubes = split.segmentCubes(static_cast<int>(out.corridor.boxes.size()));
    out.cost = costTerms(out.trajectory, input.reference);
    out.visibility_excess_m = visibilityExcess(input, solved.axes);
    out.status = PlanStatus::kOk;
    return Attempt::kPlanned;
  };
  // Started from the memory and feasible at once: the levels below were not tried (the
  // last replan may itself have started above them), so go down while they stay feasible.
  // (Feasibility is nearly but not strictly monotone in the level: the end velocity is
  // imposed below level 2 only, and the goal moves with the end time.)
  auto descend = [&](int level) {
    for (int lower = level - 1; lower >= 0; --lower) {
      PlanResult shorter = result;
      const bool planned = tryLevel(lower, shorter) == Attempt::kPlanned;
      result.qp_attempts = shorter.qp_attempts;
      result.qp_refits = shorter.qp_refits;
      result.timing_ms = shorter.timing_ms;
      if (!planned) return;
      result = std::move(shorter);
    }
  };
  // The plan in `result` succeeded; remembered for the next replan.
  auto succeed = [&]() {
    const int level = result.time_stretches;
    // A stretch that succeeded: the failures of the shorter ones are no longer the news.
    result.message = level == 0 ? std::string() : fmt::format("ok at stretch level {} ({} QPs)", level, result.qp_attempts);
    stretch_memory_ = {true, state.time, horizon, climb_m, level};
    result.timing_ms.total = millisecondsSince(start);
    return result;
  };
  for (int level = first_level; level <= options_.max_time_stretches; ++level) {
    const Attempt attempt = tryLevel(level, result);
    if (attempt == Attempt::kNoCorridor) break;
    if (attempt == Attempt::kInfeasible) {
      result.time_stretches = level + 1;  // max_time_stretches + 1 when every level fails
      continue;
    }
    if (level == first_level) descend(level);
    return succeed();
  }
  stretch_memory_ = {};
  planFallback(state, grid, result);
  result.timing_ms.total = millisecondsSince(start);
  return result;
}

}  // namespace quadtrack::planning
