#include "system/tracking_horizon.hpp"

#include <algorithm>
#include <cmath>

#include "common/validation.hpp"

namespace quadtrack::system {

bool HorizonOptions::isValid(std::string* error) const {
  if (!common::isPositiveFinite(min_s)) return common::reportInvalid(error, "planner.min_horizon must be > 0");
  if (!common::isPositiveFinite(max_heading_change_rad)) {
    return common::reportInvalid(error, "planner.max_heading_change must be > 0");
  }
  if (!common::isPositiveFinite(view_fraction)) return common::reportInvalid(error, "planner.view_fraction must be > 0");
  if (!common::isPositiveFinite(lost_max_s)) return common::reportInvalid(error, "planner.lost_horizon must be > 0");
  return true;
}

double trustedHorizon(const HorizonInputs& in, const HorizonOptions& options) {
  const bool finite = std::isfinite(in.target_speed_m_s) && std::isfinite(in.target_turn_rate_rad_s) &&
                      std::isfinite(in.tracking_height_m) && std::isfinite(in.narrow_half_fov_rad);
  double horizon = in.max_s;
  if (finite) {
    const double turn_rate = std::abs(in.target_turn_rate_rad_s);
    if (turn_rate > 0.0) horizon = std::min(horizon, options.max_heading_change_rad / turn_rate);
    const double speed = std::abs(in.target_speed_m_s);
    const double half_width = std::max(0.0, in.tracking_height_m) * std::tan(in.narrow_half_fov_rad);
    if (speed > 0.0) horizon = std::min(horizon, options.view_fraction * half_width / speed);
  }
  if (in.target_lost) horizon = std::min(horizon, options.lost_max_s);
  return std::max(horizon, std::min(options.min_s, in.max_s));
}

}  // namespace quadtrack::system
