// Our interior-point QP solver against Ipopt (an independent solver, used as the oracle) on
// the axis QPs of Bézier trajectories through real flight corridors: random worlds, A*
// paths, corridors cut to 2..30 cubes, allocated segment times, random start and end
// states, references, weights and limits, at the planner's default degree 7. Feasible
// instances must reach the same optimum; instances built to be provably infeasible must be
// reported infeasible by both.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "planning/astar.hpp"
#include "planning/bezier_qp.hpp"
#include "planning/corridor.hpp"
#include "planning/qp/qp_json.hpp"
#include "planning/qp/qp_solver.hpp"
#include "planning/time_allocation.hpp"
#include "support/ipopt_qp.hpp"
#include "support/random_maps.hpp"
#include "support/sanitizer.hpp"

namespace quadtrack::planning {
namespace {

using common::AxisBox;

constexpr int kMinSegments = 2;
constexpr int kMaxSegments = 30;

// Ipopt takes ~100 ms per QP here (mostly MUMPS's fixed cost per solve), so each
// random corridor contributes the QP of one axis (x, y, z in turn): the feasible test
// compares 100 QPs of 100 corridors, enough for each segment count from 2 to 30 on each
// axis (87). 200 and 15 per family (the counts before) took 45 s of make test's
// CPU. Under AddressSanitizer (GCC defines __SANITIZE_ADDRESS__) everything runs several
// times slower; fewer instances still cover every path of the oracle.
constexpr int kFeasibleProblems = test::kUnderSanitizer ? 24 : 100;
constexpr int kInfeasiblePerFamily = test::kUnderSanitizer ? 6 : 8;

// Ours stops when its duality gap, which bounds the cost's excess over the optimum, is at
// most qp::QpSolverOptions::tolerance (1e-7) relative to 1 + |f|; Ipopt at scaled KKT
// residuals of 1e-10 (1e-6 when only acceptable, see IpoptQpStatus), and agreeing runs of
// both at 1e-10 measured at most 1e-7 relative. 1e-6 leaves room for both and still flags
// optima that really differ (those are off by 1e-3 and more).
constexpr double kObjectiveRelativeTolerance = 1e-6;
// Absolute, on rows whose coefficients reach 2e4 (acceleration rows of short segments):
// our solver's answers stay within primal_tolerance (1e-7), so no row scaling is needed.
constexpr double kViolationTolerance = 1e-7;

// A random corridor problem: everything buildAxisQp needs, and where it came from.
struct OracleCase {
  std::uint32_t seed = 0;
  BezierQpInput input;
  BezierQpOptions options;
  std::vector<Eigen::Vector3d> waypoints;  ///< start, one point per overlap, end (m, world)
};

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

bool chance(std::mt19937& rng, double probability) { return uniform(rng, 0.0, 1.0) < probability; }

// Exactly `segments` cubes of a real corridor with the time-allocation waypoints: A* between
// random free voxels at least 6 m apart in a random 12 m × 12 m × 3 m world, buildCorridor
// with a random cube size limit (small limits give many cubes), and its first `segments`
// cubes (consecutive ones overlap by construction). Retries until the corridor is long enough.
std::optional<OracleCase> randomCorridorCase(std::mt19937& rng, int segments) {
  test::RandomWorldSpec spec;
  spec.bounds = AxisBox{Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(12.0, 12.0, 3.0)};
  spec.resolution = 0.2;
  spec.box_count = 40;
  spec.min_box_edge = 0.4;
  spec.max_box_edge = 1.6;
  AStarPlanner astar;
  for (int world = 0; world < 10; ++world) {
    const map::VoxelGrid grid = test::randomWorldGrid(rng, spec);
    for (int attempt = 0; attempt < 20; ++attempt) {
      const Eigen::Vector3d start = grid.voxelCenter(test::randomFreeVoxel(rng, grid));
      const Eigen::Vector3d goal = grid.voxelCenter(test::randomFreeVoxel(rng, grid));
      if ((goal - start).norm() < 6.0) continue;
      const PathResult path = astar.search(grid, start, goal);
      if (!path.ok()) continue;
      CorridorOptions corridor_options;
      corridor_options.max_box_size = uniform(rng, 0.6, 2.0);
      const CorridorResult corridor = buildCorridor(grid, path.voxels, corridor_options);
      if (!corridor.ok() || corridor.corridor.boxes.size() < static_cast<std::size_t>(segments)) continue;
      OracleCase result;
      const auto& boxes = corridor.corridor.boxes;
      result.waypoints.push_back(path.points_world.front());
      for (int k = 0; k < segments; ++k) {
        const CorridorBox& box = boxes[static_cast<std::size_t>(k)];
        result.input.boxes.push_back(box.box);
        if (k > 0) result.waypoints.push_back(path.points_world[box.path_begin - 1]);
      }
      // The last path point of the last cube kept (the goal when the corridor is not cut).
      result.waypoints.push_back(path.points_world[boxes[static_cast<std::size_t>(segments - 1)].path_end - 1]);
      return result;
    }
  }
  return std::nullopt;
}

// Random limits, weights, start and end states, durations and reference on a random
// corridor of 2..30 cubes.
std::optional<OracleCase> randomCase(std::uint32_t seed) {
  std::mt19937 rng(seed);
  // M cycles through 2..30 with the seed, so that any run of consecutive seeds spreads
  // evenly over the range.
  const int segments = kMinSegments + static_cast<int>(seed % (kMaxSegments - kMinSegments + 1));
  std::optional<OracleCase> sample = randomCorridorCase(rng, segments);
  if (!sample) return std::nullopt;
  OracleCase& c = *sample;
  c.seed = seed;
  BezierQpOptions& options = c.options;
  options.max_velocity = uniform(rng, 1.0, 3.0);
  options.max_acceleration = uniform(rng, 1.5, 4.0);
  options.weight_tracking = chance(rng, 0.2) ? 0.0 : std::pow(10.0, uniform(rng, -3.0, 1.0));
  options.weight_length = std::pow(10.0, uniform(rng, -4.0, 0.0));

  BezierQpInput& input = c.input;
  input.start_position = c.waypoints.front();
  for (int axis = 0; axis < 3; ++axis) {
    input.start_velocity[axis] = uniform(rng, -0.3, 0.3) * options.max_velocity;
    input.start_acceleration[axis] = uniform(rng, -0.3, 0.3) * options.max_acceleration;
  }
  // Times as TrackingPlanner allocates them: 60 % of the limits along the path.
  TimeAllocationOptions timing;
  timing.max_speed = 0.6 * options.max_velocity;
  timing.max_acceleration = 0.6 * options.max_acceleration;
  input.durations = allocateSegmentTimes(c.waypoints, input.start_velocity.norm(), 0.0, timing);
  if (chance(rng, 0.8)) input.end_position = c.waypoints.back();
  if (chance(rng, 0.6)) {
    Eigen::Vector3d end_velocity;
    for (int axis = 0; axis < 3; ++axis) end_velocity[axis] = uniform(rng, -0.3, 0.3) * options.max_velocity;
    input.end_velocity = end_velocity;
  }
  if (chance(rng, 0.3)) input.end_acceleration = Eigen::Vector3d::Zero();
  if (options.weight_tracking > 0.0) {
    // A target that may stray up to 0.5 m outside the corridor, as a real one can.
    for (const AxisBox& box : input.boxes) {
      Eigen::Matrix<double, 3, Eigen::Dynamic> points(3, options.degree + 1);
      for (Eigen::Index i = 0; i < points.cols(); ++i) {
        for (int axis = 0; axis < 3; ++axis) points(axis, i) = uniform(rng, box.min[axis] - 0.5, box.max[axis] + 0.5);
      }
      input.reference.push_back(points);
    }
  }
  return sample;
}

// Writes the QP in the OSQP JSON form of `quadtrack plan --dump-qp` (P upper triangle, CSC,
// ±1e30 for infinite bounds) so that a disagreement can be replayed in any solver.
std::string dumpProblem(const qp::QpProblem& problem, const std::string& name) {
  const nlohmann::json json = qp::qpToOsqpJson(problem);
  const std::filesystem::path folder = std::filesystem::absolute("qp_oracle_failures");
  std::filesystem::create_directories(folder);
  const std::filesystem::path file = folder / (name + ".json");
  std::ofstream(file) << json.dump() << "\n";
  return file.string();
}

// Both solvers' answers for one axis QP.
struct AxisOutcome {
  qp::QpResult ours;
  test::IpoptQpResult ipopt;
  double ipopt_violation = 0.0;
  double ours_ms = 0.0;  ///< wall-clock time of each solve
  double ipopt_ms = 0.0;
};

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

AxisOutcome solveBoth(const qp::QpProblem& problem, const BezierQpOptions& options) {
  AxisOutcome outcome;
  auto start = std::chrono::steady_clock::now();
  outcome.ours = qp::QpSolver(options.solver).solve(problem);
  outcome.ours_ms = millisecondsSince(start);
  start = std::chrono::steady_clock::now();
  outcome.ipopt = test::solveWithIpopt(problem);
  outcome.ipopt_ms = millisecondsSince(start);
  if (outcome.ipopt.x.size() == problem.variables()) outcome.ipopt_violation = problem.maxViolation(outcome.ipopt.x);
  return outcome;
}

// f(a) - f(b) as (a - b)ᵀ (P (a + b) / 2 + q), an identity for quadratics. Evaluating f at
// each point instead loses ε·|x|ᵀ|P||x| to cancellation, which matters for any QP with
// entries of 1e13 (snap of short segments); in buildAxisQp's power basis those entries
// only meet the small high-order coefficients, but the oracle should not rely on that.
double objectiveDifference(const qp::QpProblem& problem, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd middle = 0.5 * (a + b);
  return (a - b).dot(Eigen::VectorXd(problem.P.selfadjointView<Eigen::Upper>() * middle) + problem.q);
}

// The instance, both answers (objectives as evaluated, and their accurate difference when
// both have a point) and where its dump was written, for a failure message.
std::string describe(const OracleCase& c, int axis, const AxisOutcome& o, const qp::QpProblem& problem) {
  const bool both = o.ours.x.size() == problem.variables() && o.ipopt.x.size() == problem.variables();
  const double shortest = *std::min_element(c.input.durations.begin(), c.input.durations.end());
  return fmt::format(
      "seed {} M {} axis {} (shortest segment {:.3f} s): ours {} ({}, kkt {}) f {:.12g} it {} primal {:.3e} dual {:.3e} "
      "gap {:.3e}; ipopt {} ({}) f {:.12g} it {} violation {:.3e}; f_ours - f_ipopt {}; problem {}",
      c.seed, c.input.boxes.size(), "xyz"[axis], shortest, qp::toString(o.ours.status), o.ours.message, o.ours.kkt_method,
      o.ours.objective, o.ours.iterations, o.ours.primal_residual, o.ours.dual_residual, o.ours.gap,
      test::toString(o.ipopt.status), o.ipopt.message, o.ipopt.objective, o.ipopt.iterations, o.ipopt_violation,
      both ? fmt::format("{:.3e}", objectiveDifference(problem, o.ours.x, o.ipopt.x)) : std::string("n/a"),
      dumpProblem(problem, fmt::format("seed{}_axis{}", c.seed, "xyz"[axis])));
}

// min 2 x0² + x0 x1 + x1² + x0 + x1 s.t. x0 + x1 = 1, -2 x0 ≤ -1 (x0 ≥ 0.5, a single-entry
// row with a negative coefficient): the bound is active (the equality alone gives
// x0 = 1/4), so x = (0.5, 0.5) and f = 2. P carries a lower-triangle entry that must be
// ignored (read, it would change the optimum).
qp::QpProblem smallQp() {
  Eigen::MatrixXd P(2, 2);
  P << 4.0, 1.0, 7.0, 2.0;
  Eigen::MatrixXd A(2, 2);
  A << 1.0, 1.0, -2.0, 0.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  return {P.sparseView(), Eigen::Vector2d(1.0, 1.0), A.sparseView(), Eigen::Vector2d(1.0, -kInf),
          Eigen::Vector2d(1.0, -1.0)};
}

TEST(IpoptQp, SolvesASmallQpWithAnActiveBound) {
  const test::IpoptQpResult result = test::solveWithIpopt(smallQp());
  ASSERT_TRUE(result.ok()) << result.message;
  // Condition number ~10 and Ipopt's tolerance 1e-10: x is good to about 1e-9.
  EXPECT_NEAR(result.x[0], 0.5, 1e-8);
  EXPECT_NEAR(result.x[1], 0.5, 1e-8);
  EXPECT_NEAR(result.objective, 2.0, 1e-8);
  EXPECT_GT(result.iterations, 0);
}

TEST(IpoptQp, ReportsInfeasibility) {
  // x0 - x1 ≥ 3 with x0 + x1 = 1 needs x0 ≥ 2, but the single-entry row caps x0 at 0.5 < 2
  // from the other side: only Ipopt's iterations can find that out.
  qp::QpProblem problem = smallQp();
  Eigen::MatrixXd A(3, 2);
  A << 1.0, 1.0, 2.0, 0.0, 1.0, -1.0;
  problem.A = A.sparseView();
  problem.l = Eigen::Vector3d(1.0, -std::numeric_limits<double>::infinity(), 3.0);
  problem.u = Eigen::Vector3d(1.0, 1.0, std::numeric_limits<double>::infinity());
  const test::IpoptQpResult iterated = test::solveWithIpopt(problem);
  EXPECT_EQ(iterated.status, test::IpoptQpStatus::kInfeasible) << iterated.message;
  EXPECT_GT(iterated.iterations, 0);

  // Two single-entry rows that exclude each other (x1 ≥ 1 and x1 ≤ 0) are caught up front.
  A << 1.0, 1.0, 0.0, 1.0, 0.0, 2.0;
  problem.A = A.sparseView();
  problem.l = Eigen::Vector3d(1.0, 1.0, -std::numeric_limits<double>::infinity());
  problem.u = Eigen::Vector3d(1.0, std::numeric_limits<double>::infinity(), 0.0);
  const test::IpoptQpResult presolved = test::solveWithIpopt(problem);
  EXPECT_EQ(presolved.status, test::IpoptQpStatus::kInfeasible) << presolved.message;
  EXPECT_EQ(presolved.iterations, 0);
}

TEST(IpoptQp, RejectsInvalidInput) {
  qp::QpProblem problem = smallQp();
  problem.l[0] = 2.0;  // l > u
  EXPECT_EQ(test::solveWithIpopt(problem).status, test::IpoptQpStatus::kOther);
  test::IpoptQpOptions options;
  options.tolerance = 0.0;
  const test::IpoptQpResult result = test::solveWithIpopt(smallQp(), options);
  EXPECT_EQ(result.status, test::IpoptQpStatus::kOther);
  EXPECT_NE(result.message.find("ipopt.tolerance"), std::string::npos) << result.message;
}

// Disagreements reported in full (with a dump) before the rest are only counted.
constexpr int kMaxReported = 25;

TEST(QpOracle, FeasibleCorridorProblemsMatchIpopt) {
  int feasible = 0;
  int both_infeasible = 0;
  int disagreements = 0;
  int ipopt_acceptable = 0;
  int min_segments = kMaxSegments + 1;
  int max_segments = 0;
  double max_relative_difference = 0.0;
  double max_violation_ours = 0.0;
  double max_violation_ipopt = 0.0;
  long iterations_ours = 0;
  long iterations_ipopt = 0;
  int max_iterations_ours = 0;
  int max_iterations_ipopt = 0;
  double ours_ms = 0.0;
  double ipopt_ms = 0.0;
  std::map<std::string, int> disagreement_kinds;  // "ours status / Ipopt's status"
  std::map<std::string, int> kkt_methods;         // how often each factorisation served
  constexpr std::uint32_t kFirstSeed = 1000;
  std::uint32_t seed = kFirstSeed;
  // Some random start states cannot be kept inside the corridor (both solvers must then
  // agree that the QP is infeasible); seeds are drawn until enough QPs are feasible.
  for (; feasible < kFeasibleProblems && seed < kFirstSeed + 2 * kFeasibleProblems; ++seed) {
    const std::optional<OracleCase> c = randomCase(seed);
    ASSERT_TRUE(c) << "seed " << seed << ": no corridor long enough";
    const int axis = static_cast<int>(seed % 3);
    const qp::QpProblem problem = buildAxisQp(c->input, c->options, axis);
    const AxisOutcome o = solveBoth(problem, c->options);
    ours_ms += o.ours_ms;
    ipopt_ms += o.ipopt_ms;
    ++kkt_methods[o.ours.kkt_method];
    if (o.ours.status == qp::QpStatus::kPrimalInfeasible && o.ipopt.status == test::IpoptQpStatus::kInfeasible) {
      ++both_infeasible;
      continue;
    }
    if (!o.ours.ok() || !o.ipopt.ok()) {
      ++disagreement_kinds[fmt::format("{} / {}", qp::toString(o.ours.status), o.ipopt.message)];
      if (++disagreements <= kMaxReported) ADD_FAILURE() << "statuses differ: " << describe(*c, axis, o, problem);
      continue;
    }
    ++feasible;
    const double relative =
        std::abs(objectiveDifference(problem, o.ours.x, o.ipopt.x)) / std::max(1.0, std::abs(o.ipopt.objective));
    const double violation = problem.maxViolation(o.ours.x);
    const bool differ = relative > kObjectiveRelativeTolerance || violation > kViolationTolerance;
    if (differ) ++disagreement_kinds["optima differ"];
    if (differ && ++disagreements <= kMaxReported) {
      ADD_FAILURE() << fmt::format("optima differ (relative {:.3e}, our violation {:.3e}): ", relative, violation)
                    << describe(*c, axis, o, problem);
    }
    if (o.ipopt.message == "Solved_To_Acceptable_Level") ++ipopt_acceptable;
    const int segments = static_cast<int>(c->input.boxes.size());
    min_segments = std::min(min_segments, segments);
    max_segments = std::max(max_segments, segments);
    max_relative_difference = std::max(max_relative_difference, relative);
    max_violation_ours = std::max(max_violation_ours, violation);
    max_violation_ipopt = std::max(max_violation_ipopt, o.ipopt_violation);
    iterations_ours += o.ours.iterations;
    iterations_ipopt += o.ipopt.iterations;
    max_iterations_ours = std::max(max_iterations_ours, o.ours.iterations);
    max_iterations_ipopt = std::max(max_iterations_ipopt, o.ipopt.iterations);
  }
  EXPECT_EQ(disagreements, 0) << "(the first " << kMaxReported << " are reported above)";
  // The condensed factorisation must carry nearly every solve alone: a fall-back costs a
  // sparse factorisation of the whole system (1 of 231 seeds fell back when measured on 2026-12-24).
  const int fall_backs = kkt_methods["block+augmented"] + kkt_methods["dense+augmented"];
  EXPECT_LE(20 * fall_backs, static_cast<int>(seed - kFirstSeed)) << "too many fall-backs";
  EXPECT_EQ(feasible, kFeasibleProblems) << "too few feasible instances among " << seed - kFirstSeed << " seeds";
  if constexpr (kFeasibleProblems >= 3 * (kMaxSegments - kMinSegments + 1)) {
    // M cycles with the seed (see randomCase): enough QPs hit both ends of the range.
    EXPECT_EQ(min_segments, kMinSegments);
    EXPECT_EQ(max_segments, kMaxSegments);
  }
  const double compared = std::max(1, feasible);
  const std::string summary = fmt::format(
      "qp oracle: {} seeds: {} feasible QPs compared (M {}..{}; Ipopt acceptable-level on {}), {} infeasible for "
      "both, {} disagreements; max |f_ours - f_ipopt| / max(1, |f_ipopt|) {:.2e}; max violation ours {:.2e}, "
      "ipopt {:.2e}; iterations ours mean {:.1f} max {}, ipopt mean {:.1f} max {}; time ours {:.0f} ms, ipopt "
      "{:.0f} ms",
      seed - kFirstSeed, feasible, min_segments, max_segments, ipopt_acceptable, both_infeasible, disagreements,
      max_relative_difference, max_violation_ours, max_violation_ipopt, iterations_ours / compared,
      max_iterations_ours, iterations_ipopt / compared, max_iterations_ipopt, ours_ms, ipopt_ms);
  std::string kinds;
  for (const auto& [method, count] : kkt_methods) kinds += fmt::format("\n  kkt {}: {} QPs", method, count);
  for (const auto& [kind, count] : disagreement_kinds) kinds += fmt::format("\n  {} x {}", count, kind);
  std::printf("%s%s\n", summary.c_str(), kinds.c_str());
  ::testing::Test::RecordProperty("feasible", feasible);
  ::testing::Test::RecordProperty("both_infeasible", both_infeasible);
  ::testing::Test::RecordProperty("disagreements", disagreements);
  ::testing::Test::RecordProperty("summary", summary);
}

// Axis extent of the union of the cubes: every control point, hence the whole curve, of
// this axis stays inside it.
std::pair<double, double> corridorExtent(const std::vector<AxisBox>& boxes, int axis) {
  double lo = boxes.front().min[axis];
  double hi = boxes.front().max[axis];
  for (const AxisBox& box : boxes) {
    lo = std::min(lo, box.min[axis]);
    hi = std::max(hi, box.max[axis]);
  }
  return {lo, hi};
}

// Makes the QP of `axis` infeasible by a start that cannot be stopped inside the corridor:
// the start speed v toward the nearer end of the corridor's extent, at distance d, with
// a_max = v² / (4 d), needs 2 d to brake. The curve is C² with |p''| ≤ a_max everywhere
// (hull property of eq. 18), so if the durations last the braking time 4 d / v it would
// pass p0 ± 2 d, outside the corridor; they are stretched to at least that.
void makeUnstoppable(OracleCase& c, int axis) {
  const auto [lo, hi] = corridorExtent(c.input.boxes, axis);
  const double p0 = c.input.start_position[axis];
  const bool toward_upper = hi - p0 < p0 - lo;
  const double distance = std::max(toward_upper ? hi - p0 : p0 - lo, 0.05);
  const double speed = c.options.max_velocity;
  c.input.start_velocity[axis] = toward_upper ? speed : -speed;
  c.options.max_acceleration = speed * speed / (4.0 * distance);
  c.input.start_acceleration.setZero();  // within every limit, so only the braking fails
  double total = 0.0;
  for (const double duration : c.input.durations) total += duration;
  const double braking_time = 4.0 * distance / speed;
  if (total < braking_time) {
    for (double& duration : c.input.durations) duration *= braking_time / total;
  }
}

// Makes the QP of `axis` infeasible by an end too far for the time: |p(T) - p(0)| ≤ v_max T
// for any curve whose velocity stays within ±v_max, so with v_max half of |Δp| / T the end
// position cannot be reached. The start velocity on the axis is zeroed to stay within it.
void makeTooFar(OracleCase& c, int axis) {
  c.input.end_position = c.waypoints.back();
  double total = 0.0;
  for (const double duration : c.input.durations) total += duration;
  const double distance = std::abs((*c.input.end_position)[axis] - c.input.start_position[axis]);
  c.options.max_velocity = 0.5 * distance / total;
  c.input.start_velocity[axis] = 0.0;
  c.input.start_acceleration[axis] = 0.0;
}

TEST(QpOracle, ProvablyInfeasibleProblemsAreReportedByBoth) {
  int unstoppable = 0;
  int too_far = 0;
  long iterations_ours = 0;
  long iterations_ipopt = 0;
  for (std::uint32_t seed = 5000; unstoppable + too_far < 2 * kInfeasiblePerFamily; ++seed) {
    std::optional<OracleCase> c = randomCase(seed);
    ASSERT_TRUE(c) << "seed " << seed << ": no corridor long enough";
    const bool family_unstoppable = unstoppable <= too_far;
    int axis = static_cast<int>(seed % 3);
    if (family_unstoppable) {
      makeUnstoppable(*c, axis);
    } else {
      // The axis with the longest way, so that v_max stays a sensible positive number.
      (c->waypoints.back() - c->waypoints.front()).cwiseAbs().maxCoeff(&axis);
      if (std::abs(c->waypoints.back()[axis] - c->waypoints.front()[axis]) < 0.5) continue;
      makeTooFar(*c, axis);
    }
    (family_unstoppable ? unstoppable : too_far) += 1;
    const qp::QpProblem problem = buildAxisQp(c->input, c->options, axis);
    const AxisOutcome o = solveBoth(problem, c->options);
    EXPECT_EQ(o.ours.status, qp::QpStatus::kPrimalInfeasible) << describe(*c, axis, o, problem);
    EXPECT_EQ(o.ipopt.status, test::IpoptQpStatus::kInfeasible) << describe(*c, axis, o, problem);
    iterations_ours += o.ours.iterations;
    iterations_ipopt += o.ipopt.iterations;
  }
  const double count = unstoppable + too_far;
  const std::string summary =
      fmt::format("qp oracle: {} unstoppable and {} too-far infeasible axis QPs; iterations ours mean {:.1f}, ipopt mean {:.1f}",
                  unstoppable, too_far, iterations_ours / count, iterations_ipopt / count);
  std::printf("%s\n", summary.c_str());
  ::testing::Test::RecordProperty("infeasible_unstoppable", unstoppable);
  ::testing::Test::RecordProperty("infeasible_too_far", too_far);
  ::testing::Test::RecordProperty("infeasible_summary", summary);
}

// The 36 replan QPs committed for bench_qp (scripts/dump-qp-set.sh): the same optimum as
// Ipopt's on each, at the planner's default solver options.
TEST(QpOracle, TheDumpedReplanQpsMatchIpopt) {
  const std::filesystem::path folder = std::filesystem::path(QUADTRACK_SOURCE_DIR) / "tests/planning/data/qp_dumps";
  int compared = 0;
  double max_relative_difference = 0.0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".json") continue;
    const qp::QpProblem problem = qp::readOsqpJsonFile(entry.path().string());
    const AxisOutcome o = solveBoth(problem, BezierQpOptions{});
    ASSERT_TRUE(o.ours.ok()) << entry.path() << ": " << qp::toString(o.ours.status) << " " << o.ours.message;
    ASSERT_TRUE(o.ipopt.ok()) << entry.path() << ": " << o.ipopt.message;
    const double relative =
        std::abs(objectiveDifference(problem, o.ours.x, o.ipopt.x)) / std::max(1.0, std::abs(o.ipopt.objective));
    EXPECT_LE(relative, kObjectiveRelativeTolerance) << entry.path();
    EXPECT_LE(problem.maxViolation(o.ours.x), kViolationTolerance) << entry.path();
    max_relative_difference = std::max(max_relative_difference, relative);
    ++compared;
  }
  EXPECT_EQ(compared, 36);
  std::printf("dumped QPs: %d compared, largest relative cost difference %.3g\n", compared, max_relative_difference);
}

}  // namespace
}  // namespace quadtrack::planning
