#pragma once
// One replanning step of the tracker (paper section III-C/D): A* from the UAV to the
// predicted target position (plus offset) at the end of the trajectory (the horizon, or
// the earliest time the limits can get there; moved to a point that sees the target when
// it lies in an obstacle), the flight corridor, time allocation, the boundary split (a
// first or last segment too long for its start or end velocity in its cube is cut in two),
// the Bézier QP on three axes with the visibility band of its first seconds, stretched in
// time (and re-aimed at the later target position) when infeasible, verification of every
// constraint on the result, and a safe fallback.

#include <array>
#include <string>

#include <Eigen/Core>

#include "map/voxel_grid.hpp"
#include "planning/astar.hpp"
#include "planning/bezier_qp.hpp"
#include "planning/boundary_split.hpp"
#include "planning/corridor.hpp"
#include "planning/reference_fit.hpp"
#include "planning/time_allocation.hpp"

namespace quadtrack::planning {

/// How the trajectory ends (eq. 15).
enum class EndCondition {
  /// The paper's: end position at the predicted target plus offset, end velocity equal to
  /// the target's. The default, because without it λ1 = 0 (Fig. 4 a) tracks nothing.
  kTargetState,
  /// Free end, pulled towards the target only by the tracking term (needs λ1 > 0): the
  /// QP may then stop short of a goal it cannot reach within the limits.
  kFree,
};

/// The visibility band of each plan's first seconds (BezierQpInput::visibility) and the
/// relocation of a goal that falls in an obstacle (planning/visible_goal.hpp).
struct VisibilityOptions {
  /// Half the side of the square, centred under the camera on the tag's plane, that the
  /// predicted target keeps inside, m. 0 (the default) plans without the band and
  /// relocates goals to the nearest free voxel only; system::trackingPlannerOptions sets it
  /// from the tag camera and the tracking height.
  double half_width_m = 0.0;
  /// Tangent of the camera's smaller half field of view: a relocated goal keeps the target
  /// within it (0: no relocation beyond the nearest free voxel).
  double tan_half_fov = 0.0;
  double duration_s = 1.5;     ///< stretch of each plan the band holds over, from its start
  double sample_step_s = 0.25;  ///< spacing of the band's samples
  /// Of the band's excess (VisibilityBand::weight): chosen on issue 17's tuning set
  /// (obstacle_course_2ms_arcs seeds 1-2, generated seeds 1-2 of each kind); with 100 the
  /// arcs lost the target for 15 s on seed 2.
  double weight = 1000.0;
  /// The margin inside the band, in standard deviations of the target's prediction at each
  /// sample (0: none; 2 keeps a predicted target in view with ~95 % per axis), and the
  /// weight of its squared excess (VisibilityBand::margins_m), the band's own weight. It
  /// replaced a term that pulled the view to the target's centre at any certainty (30·Σ
  /// (view − target)²/2): on the tuning set that held the view away from the tracking point
  /// where nothing called for it (0.259 against 0.244 m of mean error, the 2 m/s course
  /// 0.281 against 0.249 m); 3σ: 0.235 m, but the arcs' seed 1 past 0.5 m.
  double margin_sigmas = 2.0;
  double margin_weight = 1000.0;
  double gravity_m_s2 = 9.81;  ///< for the tilt the acceleration implies
  /// Farthest a blocked goal moves to a free voxel that sees the target, m.
  double goal_search_radius_m = 1.5;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Options of TrackingPlanner.
struct TrackingPlannerOptions {
  AStarOptions astar;
  CorridorOptions corridor;
  BezierQpOptions qp;               ///< degree, weights λ1 λ2, per-axis limits
  /// Shortest trajectory planned, s: it ends where the target will be then (later when the
  /// limits cannot get there sooner).
  double horizon = 3.0;
  Eigen::Vector3d offset = Eigen::Vector3d(0.0, 0.0, 0.8);  ///< UAV relative to the target, m
  /// Fraction of the per-axis limits used by the time allocation: leaves the QP room to
  /// shape the curve, since Bézier hull bounds are conservative.
  double time_allocation_margin = 0.6;
  /// Distance the trajectory keeps inside every face of its cubes, m (>= 0): the room for
  /// the controller's tracking error. The map is inflated by the UAV's radius only, and a
  /// cube's face there lies exactly a radius from an obstacle, so a plan along it left the
  /// UAV touching the wall by the tracking error (paper_obstacles with an early hold: 2 mm).
  /// The UAV follows its setpoints to within 1.2-1.9 cm in the paper scenarios and the
  /// generated worlds (largest |p − p_set| over a run); 2 cm covers that. 3 cm cost the
  /// 2 m/s course 5 cm of mean error (its stop at the route's end overshot), 1 cm left the
  /// early-hold case 9 mm of clearance. The 2 m/s courses reach 5-8 cm of tracking error in
  /// their sharpest turns, which only narrower passages everywhere would cover.
  /// A face that the start (first cube) or the end (last) lies within the margin of stays
  /// where it was, so that a start moving towards it keeps the room it had. At most a
  /// quarter of the map's voxel is used, so that consecutive cubes (sharing a voxel) overlap.
  double control_margin_m = 0.02;
  EndCondition end_condition = EndCondition::kTargetState;
  VisibilityOptions visibility;
  /// A first (last) segment too long for the start (end) velocity in its cube is split in two.
  BoundarySplitOptions boundary_split;
  int max_time_stretches = 4;       ///< retries with longer segments when the QP is infeasible
  double stretch_factor = 1.5;
  /// Consecutive replans (10 Hz) mostly need the same stretch: a replan within this many
  /// seconds after a successful one at stretch level L > 0 (with the same climb and a
  /// horizon within a tenth of its) starts at level L - 1, so that the levels further
  /// below, which were infeasible 0.1 s ago, are not solved again. When level L - 1 is
  /// feasible at once, the levels below it are tried while they stay feasible, so that
  /// the plan is the one a replan from level 0 finds when feasibility grows with the
  /// level (nearly always). 0 disables the memory (every replan starts at level 0, as a
  /// one-shot plan does).
  double stretch_memory_s = 0.5;

  /// The longest trajectory a replan tries, s (horizon × stretch_factor^max_time_stretches):
  /// the target prediction should reach that far.
  double longestDuration() const;
  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// The UAV's state at the replanning time (the current trajectory's, for continuity).
struct PlannerState {
  double time = 0.0;  ///< s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

/// Outcome of a replan.
enum class PlanStatus {
  kOk,
  kInvalidInput,
  kFallback,  ///< no tracking trajectory; `trajectory` brings the UAV to rest in free space
  kFailed,    ///< not even the fallback could be planned: keep the previous trajectory
};

/// Stable lower-case name of a status.
const char* toString(PlanStatus status);

/// Cost terms of eq. (10), unweighted: ∫‖f⁽⁴⁾‖², ∫‖f - f_T‖², ∫‖f'‖² over the trajectory.
struct PlanCost {
  double snap = 0.0;
  double tracking = 0.0;
  double length = 0.0;
};

/// Wall-clock time of each stage, ms.
struct PlanTimings {
  double astar = 0.0;
  double corridor = 0.0;
  double qp = 0.0;
  double total = 0.0;
};

/// A replan's trajectory and report.
struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidInput;
  std::string message;
  BezierTrajectory trajectory;  ///< valid for kOk and kFallback
  PathResult path;
  Corridor corridor;
  /// For each segment of the trajectory, the index of its cube in corridor.boxes: one each,
  /// but a boundary segment that was split (boundary_split.hpp) shares its cube.
  std::vector<int> segment_cubes;
  PlanCost cost;
  PlanTimings timing_ms;
  /// The stretch level of the trajectory (its duration is the intercept duration times
  /// stretch_factor to this power); max_time_stretches + 1 when every level failed.
  int time_stretches = 0;
  int qp_attempts = 0;  ///< tracking QPs solved in this replan (levels whose corridor was found)
  /// Of those, the ones proven infeasible by refitting the last certificate (no iterations).
  int qp_refits = 0;
  bool goal_relocated = false;  ///< the goal lay in an obstacle and moved to a free point that sees the target
  /// Largest excess of the visibility band's samples over its half width, m (0: kept, or no band).
  double visibility_excess_m = 0.0;
  /// The last tracking QP solved (for dumps and diagnosis; empty when the corridor search
  /// failed first): after a fallback or a failure, the one that failed.
  BezierQpInput qp_input;
  std::array<qp::QpResult, 3> solver;  ///< that QP's solver reports, per axis

  bool ok() const { return status == PlanStatus::kOk; }
};

/// Plans tracking trajectories; keeps between replans the A* work arrays, the last stretch
/// level (stretch_memory_s), and which axis was infeasible last with its certificate
/// (move-only, not thread-safe).
class TrackingPlanner {
 public:
  explicit TrackingPlanner(TrackingPlannerOptions options = {});

  /// Replans from `state` to follow `prediction` (the target's predicted path, world).
  PlanResult plan(const PlannerState& state, const SampledPath& prediction, const map::VoxelGrid& grid);
  /// The same over a shorter horizon, in (0, options().horizon] s (the loop's adaptation,
  /// system/tracking_horizon.hpp), climb_m (>= 0) higher than the offset (the loop's search
  /// for a lost target); other values give kInvalidInput.
  PlanResult plan(const PlannerState& state, const SampledPath& prediction, const map::VoxelGrid& grid,
                  double horizon, double climb_m = 0.0);

  const TrackingPlannerOptions& options() const { return options_; }

 private:
  /// A* to the goal and the corridor around its path into `result`; false, with the
  /// message set, when either fails.
  bool searchCorridor(const PlannerState& state, const Eigen::Vector3d& goal, const map::VoxelGrid& grid,
                      PlanResult& result);
  /// Brings the UAV to rest inside a cube of free space grown around its position.
  void planFallback(const PlannerState& state, const map::VoxelGrid& grid, PlanResult& result) const;
  /// Every constraint checked on the result: control points in their segments' cubes, derivative
  /// control points within the limits, and dense samples of both.
  bool verify(const BezierTrajectory& trajectory, const std::vector<common::AxisBox>& boxes, std::string* why) const;

  /// The stretch level a replan at `time` over `horizon` and `climb_m` starts at (see
  /// stretch_memory_s).
  int firstStretchLevel(double time, double horizon, double climb_m) const;

  // The last successful replan's stretch level and what it planned for.
  struct StretchMemory {
    bool valid = false;
    double time = 0.0;
    double horizon = 0.0;
    double climb_m = 0.0;
    int level = 0;
  };

  TrackingPlannerOptions options_;
  AStarPlanner astar_;
  StretchMemory stretch_memory_;
  /// The axis whose QP was infeasible last (solved first in the next attempt: the same
  /// obstacle or limit usually blocks the same axis at the next stretch and replan).
  int infeasible_axis_ = 0;
  /// That QP's Farkas certificate (QpResult::y), tried first on the axis's next QP.
  Eigen::VectorXd infeasible_certificate_;
};

}  // namespace quadtrack::planning
