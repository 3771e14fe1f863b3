#include "sim/ugv.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "common/angles.hpp"
#include "common/validation.hpp"

namespace quadtrack::sim {
namespace {

using common::reportInvalid;

// Waypoints closer than this are one point: no heading is defined between them.
constexpr double kDuplicateDistance_m = 1e-9;
// Turns smaller than this (rad) are straight through: no fillet.
constexpr double kStraightTurn_rad = 1e-12;

// The straight segments between consecutive distinct waypoints.
struct Segment {
  Eigen::Vector2d start;
  Eigen::Vector2d direction;  // unit
  double length_m = 0.0;
  double heading_rad = 0.0;
};

// A fillet at the corner between two segments.
struct Fillet {
  double turn_rad = 0.0;          // signed heading change Δ
  double radius_m = 0.0;          // 0: turn in place at the waypoint
  double tangent_length_m = 0.0;  // r·tan(|Δ|/2), taken from each adjacent segment
};

std::vector<Eigen::Vector2d> mergeDuplicates(const std::vector<Eigen::Vector2d>& waypoints) {
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector2d& w : waypoints) {
    if (out.empty() || (w - out.back()).norm() > kDuplicateDistance_m) out.push_back(w);
  }
  return out;
}

std::vector<Segment> segmentsOf(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Segment> segments;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    Segment s;
    s.start = points[i];
    const Eigen::Vector2d d = points[i + 1] - points[i];
    s.length_m = d.norm();
    s.direction = d / s.length_m;
    s.heading_rad = std::atan2(d.y(), d.x());
    segments.push_back(s);
  }
  return segments;
}

// The fillet between segments k − 1 and k, or a turn in place at the waypoint (radius 0)
// when the nominal fillet's tangent points would not fit on the segments.
Fillet filletAt(const std::vector<Segment>& segments, std::size_t k, double nominal_radius_m) {
  Fillet f;
  f.turn_rad = common::angleDifference(segments[k].heading_rad, segments[k - 1].heading_rad);
  if (std::abs(f.turn_rad) < kStraightTurn_rad) return f;
  // An inner segment is shared by two corners, so each corner may use half of it.
  const double available_in = k - 1 == 0 ? segments[k - 1].length_m : 0.5 * segments[k - 1].length_m;
  const double available_out = k + 1 == segments.size() ? segments[k].length_m : 0.5 * segments[k].length_m;
  const double tangent_length_m = nominal_radius_m * std::tan(0.5 * std::abs(f.turn_rad));
  if (tangent_length_m <= std::min(available_in, available_out)) {
    f.radius_m = nominal_radius_m;
    f.tangent_length_m = tangent_length_m;
  }
  return f;
}

bool checkWaypoints(const std::vector<Eigen::Vector2d>& waypoints, std::string* error) {
  if (waypoints.empty()) return reportInvalid(error, "the UGV path needs at least one waypoint");
  for (const Eigen::Vector2d& w : waypoints) {
    if (!w.allFinite()) return reportInvalid(error, "UGV waypoints must be finite");
  }
  return true;
}

// The speed through the corner at the start of segment k (k = segments.size(): the end):
// cruise through a fillet or straight on, zero at a turn in place, the start and the stop.
double cornerSpeed(const std::vector<Fillet>& fillets, std::size_t k, std::size_t segment_count, double v) {
  if (k == 0 || k == segment_count) return 0.0;
  const Fillet& f = fillets[k];
  return std::abs(f.turn_rad) < kStraightTurn_rad || f.radius_m > 0.0 ? v : 0.0;
}

double lineLength(const std::vector<Segment>& segments, const std::vector<Fillet>& fillets, std::size_t k) {
  return std::max(0.0, segments[k].length_m - fillets[k].tangent_length_m - fillets[k + 1].tangent_length_m);
}

// With an acceleration limit, a line from a standstill into a fillet (or out of one into a
// stop) must be long enough to change between 0 and cruise speed; where it is not, that
// fillet becomes a turn in place (one at a time, since each change lengthens its lines).
void fitFilletsToAcceleration(const std::vector<Segment>& segments, std::vector<Fillet>& fillets, const UgvOptions& options) {
  const double v = options.speed_m_s;
  const double speed_change_m = v * v / (2.0 * options.max_acceleration_m_s2);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t k = 0; k < segments.size() && !changed; ++k) {
      const double v_in = cornerSpeed(fillets, k, segments.size(), v);
      const double v_out = cornerSpeed(fillets, k + 1, segments.size(), v);
      if (v_in == v_out || lineLength(segments, fillets, k) >= speed_change_m) continue;
      Fillet& fillet = v_in > v_out ? fillets[k] : fillets[k + 1];
      fillet.radius_m = 0.0;
      fillet.tangent_length_m = 0.0;
      changed = true;
    }
  }
}

// A straight piece of length L from speed v_in to v_out at cruise speed v: instant speed
// changes without an acceleration limit, else accelerate, cruise and brake at the limit (a
// triangle when L is too short to reach v).
void addLine(const Eigen::Vector2d& start, const Segment& s, double L, double v_in, double v_out, const UgvOptions& options,
             const std::function<void(UgvPathPiece)>& add) {
  const double v = options.speed_m_s;
  const double a = options.max_acceleration_m_s2;
  if (!std::isfinite(a)) {
    add({0.0, L / v, start, s.heading_rad, v, 0.0, 0.0});
    return;
  }
  const double peak = std::min(v, std::sqrt(a * L + 0.5 * (v_in * v_in + v_out * v_out)));
  const double up_m = (peak * peak - v_in * v_in) / (2.0 * a);
  const double down_m = (peak * peak - v_out * v_out) / (2.0 * a);
  const double cruise_m = std::max(0.0, L - up_m - down_m);
  if (up_m > 0.0) add({0.0, (peak - v_in) / a, start, s.heading_rad, v_in, 0.0, a});
  if (cruise_m > 0.0) add({0.0, cruise_m / peak, start + up_m * s.direction, s.heading_rad, peak, 0.0, 0.0});
  if (down_m > 0.0) add({0.0, (peak - v_out) / a, start + (up_m + cruise_m) * s.direction, s.heading_rad, peak, 0.0, -a});
}

// Straight pieces along the segments, minus the tangent lengths of the fillets at their
// ends, and a fillet or turn in place at every corner, in driving order with start times.
std::vector<UgvPathPiece> buildPieces(const std::vector<Eigen::Vector2d>& points, const std::vector<Segment>& segments,
                                      const UgvOptions& options) {
  const double v = options.speed_m_s;
  const double w_max = options.max_turn_rate_rad_s;
  std::vector<Fillet> fillets(segments.size() + 1);  // fillets[k]: corner at the start of segment k
  for (std::size_t k = 1; k < segments.size(); ++k) fillets[k] = filletAt(segments, k, v / w_max);
  if (std::isfinite(options.max_acceleration_m_s2)) fitFilletsToAcceleration(segments, fillets, options);

  std::vector<UgvPathPiece> pieces;
  double t = 0.0;
  const std::function<void(UgvPathPiece)> add = [&pieces, &t](UgvPathPiece piece) {
    piece.t_start_s = t;
    t += piece.duration_s;
    pieces.push_back(piece);
  };
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const Segment& s = segments[k];
    const double line_length_m = lineLength(segments, fillets, k);
    if (line_length_m > 0.0) {
      // Tangent points computed from the geometry, so every straight piece lies exactly on
      // its segment whatever rounding the arcs before it had.
      addLine(s.start + fillets[k].tangent_length_m * s.direction, s, line_length_m,
              cornerSpeed(fillets, k, segments.size(), v), cornerSpeed(fillets, k + 1, segments.size(), v), options, add);
    }
    const Fillet& f = fillets[k + 1];
    if (std::abs(f.turn_rad) < kStraightTurn_rad) continue;
    // A fillet is driven at cruise speed, where |θ̇| = v/r = ω_max; a turn in place at 0.
    const double arc_speed = f.radius_m > 0.0 ? v : 0.0;
    add({0.0, std::abs(f.turn_rad) / w_max, points[k + 1] - f.tangent_length_m * s.direction, s.heading_rad, arc_speed,
         std::copysign(w_max, f.turn_rad), 0.0});
  }
  return pieces;
}

}  // namespace

bool UgvOptions::isValid(std::string* error) const {
  if (!std::isfinite(speed_m_s) || speed_m_s < 0.0) return reportInvalid(error, "speed_m_s must be finite and >= 0");
  if (!std::isfinite(max_turn_rate_rad_s) || max_turn_rate_rad_s <= 0.0)
    return reportInvalid(error, "max_turn_rate_rad_s must be finite and > 0");
  if (!(max_acceleration_m_s2 > 0.0)) return reportInvalid(error, "max_acceleration_m_s2 must be > 0 (infinity: no limit)");
  return true;
}

UgvState UgvPathPiece::at(double tau_s) const {
  UgvState s;
  s.speed_m_s = speed_m_s + acceleration_m_s2 * tau_s;
  s.turn_rate_rad_s = turn_rate_rad_s;
  const Eigen::Vector2d heading_start(std::cos(heading_start_rad), std::sin(heading_start_rad));
  if (turn_rate_rad_s == 0.0) {
    s.p_world_xy = p_start_world_xy + (speed_m_s + 0.5 * acceleration_m_s2 * tau_s) * tau_s * heading_start;
    s.heading_rad = common::wrapAngle(heading_start_rad);
    return s;
  }
  // Circle of signed radius v/ω: p(τ) = p₀ + (v/ω)(sin θ − sin θ₀, cos θ₀ − cos θ).
  const double heading_rad = heading_start_rad + turn_rate_rad_s * tau_s;
  const double signed_radius_m = speed_m_s / turn_rate_rad_s;
  s.p_world_xy = p_start_world_xy + signed_radius_m * Eigen::Vector2d(std::sin(heading_rad) - heading_start.y(),
                                                                      heading_start.x() - std::cos(heading_rad));
  s.heading_rad = common::wrapAngle(heading_rad);
  return s;
}

std::optional<UgvPath> UgvPath::create(const std::vector<Eigen::Vector2d>& waypoints_world_xy,
                                       const UgvOptions& options, std::string* error) {
  if (!options.isValid(error) || !checkWaypoints(waypoints_world_xy, error)) return std::nullopt;
  const std::vector<Eigen::Vector2d> points = mergeDuplicates(waypoints_world_xy);
  const std::vector<Segment> segments = segmentsOf(points);
  UgvPath path;
  path.start_.p_world_xy = points.front();
  path.end_.p_world_xy = points.back();
  if (segments.empty() || options.speed_m_s == 0.0) {
    // Nothing to drive (one point or zero speed): the UGV stays at the first waypoint.
    path.end_ = path.start_;
    return path;
  }
  path.start_.heading_rad = segments.front().heading_rad;
  path.end_.heading_rad = segments.back().heading_rad;
  path.pieces_ = buildPieces(points, segments, options);
  path.duration_s_ = path.pieces_.back().t_start_s + path.pieces_.back().duration_s;
  return path;
}

UgvState UgvPath::sample(double t_s) const {
  if (pieces_.empty() || !(t_s >= 0.0)) return start_;  // also for a NaN time
  if (t_s >= duration_s_) return end_;
  // The last piece starting at or before t_s.
  const auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t_s,
                                   [](double t, const UgvPathPiece& p) { return t < p.t_start_s; });
  const UgvPathPiece& piece = *(it - 1);
  return piece.at(std::min(t_s - piece.t_start_s, piece.duration_s));
}

const UgvState& Ugv::step(double dt_s) {
  if (std::isfinite(dt_s) && dt_s > 0.0) time_s_ += dt_s;
  state_ = path_.sample(time_s_);
  return state_;
}

}  // namespace quadtrack::sim
