#pragma once
// How far ahead the planner follows the target's prediction: only as far as it can be
// trusted. The paper plans over a fixed horizon (3 s), which a target at 0.17 m/s allows;
// at 1 m/s and more a fixed 3 s fails twice over: the CTRV prediction of a turn in progress
// is a circle that real paths leave after a fraction of it, and a plan that meets the
// target only 3 s ahead lets the UAV lag behind it by more than the camera sees (a 0.8 m
// tracking height sees ±0.6 m of floor across). So the horizon shrinks, down to a minimum,
//  - with the turn rate: at most max_heading_change of a turn in progress is followed;
//  - with the speed: the target travels at most view_fraction of the camera footprint's
//    narrow half-width (tracking height × tan(narrow half field of view)) in it, so that
//    the plan's end point stays about where the camera sees now.
// A lost target's prediction (from its last sighting) is trusted no farther than a tracked
// one's, and what counts then is getting a view back soon: a plan that meets the target
// only 3 s ahead is re-aimed 3 s ahead at every replan and approaches the goal ever slower,
// so the horizon is at most the lost horizon, and the limits set how soon the UAV arrives.

#include <string>

namespace quadtrack::system {

/// The adaptation's settings (scenario keys planner.min_horizon, planner.max_heading_change,
/// planner.view_fraction, planner.lost_horizon; planner.horizon is the longest).
struct HorizonOptions {
  double min_s = 1.0;                   ///< shortest horizon; equal to the longest: the paper's fixed one
  double max_heading_change_rad = 0.5;  ///< of a turn in progress followed
  double view_fraction = 1.0;           ///< of the footprint's narrow half-width travelled
  /// Longest horizon while the target is lost, s (not below min_s). Chosen on
  /// paper_obstacles seeds 1-5, the rendered tag on truth odometry (f5e6e62 with this
  /// option): the target behind the wall was out of view for 4.03 s in the median with 3 s
  /// (before), 3.43 s with 2 s but the 2 m/s arcs course's seed 4 lost it for 5.2 s, 3.57 s
  /// with 1.5 s and the other paper scenarios as before; with 1 s seed 1 went to hold (lost
  /// for over 4 s). Replacing the tracked horizon instead of capping it lengthened a fast
  /// target's 1 s, and walls_021 (1.1 m/s) stayed lost 0.4 s longer.
  double lost_max_s = 1.5;

  /// False, with a message naming the key, for a non-positive or non-finite value.
  bool isValid(std::string* error) const;
};

/// What the horizon depends on at a replan.
struct HorizonInputs {
  double max_s = 3.0;                ///< the planner's (longest) horizon
  double target_speed_m_s = 0.0;     ///< the estimate's |v|
  double target_turn_rate_rad_s = 0.0;  ///< the estimate's θ̇
  double tracking_height_m = 0.8;    ///< camera above the tag
  double narrow_half_fov_rad = 0.64; ///< the tag camera's smaller half field of view
  bool target_lost = false;          ///< predicted from its last sighting: at most the lost horizon
};

/// The horizon: min(max_s, max_heading_change / |θ̇|, view_fraction · height · tan(fov) / |v|),
/// and lost_max_s for a lost target, not below min(min_s, max_s). Non-finite estimates
/// (speed, turn rate, height, field of view) give max_s, capped the same when lost.
double trustedHorizon(const HorizonInputs& inputs, const HorizonOptions& options);

}  // namespace quadtrack::system
