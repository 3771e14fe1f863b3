#pragma once
// The target UGV: unicycle kinematics (ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω) driving through a
// list of world-xy waypoints at a given speed with |ω| ≤ ω_max. The path is built once
// from straight lines and circular fillets, each driven at constant v and ω, so that
//  - straight segments are exact constant velocity (the CTRV model with θ̇ = 0), and arcs
//    are exact constant turn rate (CTRV with θ̇ = ±ω_max); only the joins depart from it;
//  - a corner of turn angle Δ is cut by the fillet of radius r = v/ω_max, tangent to both
//    segments (so intermediate waypoints are passed at most r(1/cos(Δ/2) − 1) away);
//  - where the segments are too short for that fillet (it may use half of an inner segment
//    and all of the first or last), the UGV drives to the waypoint, stops and turns in
//    place at ω_max (sharp corners, reversals);
//  - the UGV starts at the first waypoint facing the second and stops at the last one;
//  - with an acceleration limit it speeds up and slows down on the straight pieces at that
//    rate (from the start, into and out of turns in place, to the stop); a fillet whose
//    straight lead-in from a standstill is too short to reach cruise speed becomes a turn in
//    place. Without one (the default) speeds change instantly.
// Sampling is analytic, so UgvPath::sample(t) and a stepped Ugv agree exactly.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadtrack::sim {

/// Speed and turn-rate limit of the UGV.
struct UgvOptions {
  double speed_m_s = 0.17;            ///< cruise speed; the paper's UGV averages 0.17 m/s
  double max_turn_rate_rad_s = 1.0;   ///< |θ̇| bound; fillet radius speed/max_turn_rate (0.17 m)
  /// |v̇| bound on the straight pieces, m/s²; infinity: speed changes are instant.
  double max_acceleration_m_s2 = std::numeric_limits<double>::infinity();

  /// False, with a message naming the field, unless speed ≥ 0, the turn rate > 0 and finite,
  /// and the acceleration > 0.
  bool isValid(std::string* error) const;
};

/// Kinematic state of the UGV at one instant.
struct UgvState {
  Eigen::Vector2d p_world_xy = Eigen::Vector2d::Zero();  ///< m
  double heading_rad = 0.0;                              ///< from world x, in (−π, π]
  double speed_m_s = 0.0;                                ///< along the heading
  double turn_rate_rad_s = 0.0;                          ///< θ̇ (positive: turning left)
};

/// One constant-(v, ω) piece of the path, starting at t_start_s.
struct UgvPathPiece {
  double t_start_s = 0.0;
  double duration_s = 0.0;
  Eigen::Vector2d p_start_world_xy = Eigen::Vector2d::Zero();
  double heading_start_rad = 0.0;
  double speed_m_s = 0.0;         ///< at the piece's start
  double turn_rate_rad_s = 0.0;  ///< 0 on straight pieces
  double acceleration_m_s2 = 0.0;  ///< v̇, only on straight pieces

  /// The state τ_s ∈ [0, duration_s] seconds into the piece (exact CTRV flow).
  UgvState at(double tau_s) const;
};

/// The whole drive, as pieces in time order.
class UgvPath {
 public:
  /// Builds the path, or nullopt with a message for no waypoints, non-finite coordinates or
  /// invalid options. Consecutive duplicate waypoints are merged.
  static std::optional<UgvPath> create(const std::vector<Eigen::Vector2d>& waypoints_world_xy,
                                       const UgvOptions& options, std::string* error);

  /// The state at t_s seconds after the start; before 0 the start, after the end the last
  /// waypoint at rest.
  UgvState sample(double t_s) const;

  /// Time to reach the last waypoint, s.
  double duration_s() const { return duration_s_; }
  /// The constant-(v, ω) pieces in driving order (empty for a path that does not move).
  const std::vector<UgvPathPiece>& pieces() const { return pieces_; }

 private:
  UgvPath() = default;

  std::vector<UgvPathPiece> pieces_;
  UgvState start_;
  UgvState end_;  ///< at rest at the last waypoint
  double duration_s_ = 0.0;
};

/// A UGV driving a UgvPath in simulated time.
class Ugv {
 public:
  /// A UGV at the start of path, at time 0.
  explicit Ugv(UgvPath path) : path_(std::move(path)), state_(path_.sample(0.0)) {}

  /// Advances the clock by dt_s ≥ 0 (negative or non-finite: no change) and returns the state.
  const UgvState& step(double dt_s);

  /// The state at time_s().
  const UgvState& state() const { return state_; }
  /// Simulated time since the start, s.
  double time_s() const { return time_s_; }
  /// True once the last waypoint is reached.
  bool arrived() const { return time_s_ >= path_.duration_s(); }
  /// The path being driven.
  const UgvPath& path() const { return path_; }

 private:
  UgvPath path_;
  UgvState state_;
  double time_s_ = 0.0;
};

}  // namespace quadtrack::sim
