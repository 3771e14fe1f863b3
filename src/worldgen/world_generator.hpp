#pragma once
// Random worlds for tracking studies (`quadtrack generate`): a room of one of four kinds
// (pillars, walls with doorways and UGV-only holes, shelf aisles, furniture) and a UGV
// route planned on its floor that the UGV can drive: the corners it cuts at its speed and
// turn-rate limit keep its body clear of every obstacle, and the UAV above it, at the
// tracking height, clear of the tall ones. Everything derives from (kind, seed, ranges):
// the same inputs give the same world on every machine (draws from mt19937_64's bits, no
// std::*_distribution, whose algorithms the standard leaves to each library).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace quadtrack::worldgen {

/// The kinds of world.
enum class WorldKind { kForest, kWalls, kAisles, kRoom };

/// "forest", "walls", "aisles", "room".
const char* toString(WorldKind kind);
/// The kind of a name, nullopt for an unknown one.
std::optional<WorldKind> worldKindFromString(const std::string& name);
/// Every kind, in the order above.
std::vector<WorldKind> allWorldKinds();

/// What to generate.
struct GeneratorOptions {
  WorldKind kind = WorldKind::kForest;
  std::uint64_t seed = 1;
  double min_speed = 0.2;   ///< m/s; the UGV's cruise speed is drawn uniformly in [min, max]
  double max_speed = 2.0;
  double min_height = 0.8;  ///< m; the tracking height (UAV above the tag) drawn in [min, max]
  double max_height = 2.0;
  /// m/s², the UGV's lateral acceleration in its corners: its turn-rate limit is
  /// min(kMaxTurnRate, this / speed), so corners are arcs of radius speed² / this.
  double max_lateral_acceleration = 2.0;
  double max_acceleration = 1.5;  ///< m/s² along its path (speeding up, braking)
  double max_duration = 60.0;     ///< s; the route is about as long as the UGV drives in 2/3 of it
  int max_attempts = 400;         ///< layouts and routes tried before giving up

  /// False, with a message naming the option, for an empty or negative range, a speed
  /// above 2.5 m/s or a height outside [0.5, 2.5] m.
  bool isValid(std::string* error) const;
};

/// A generated world.
struct GeneratedWorld {
  scenario::Scenario scenario;
  std::string description;  ///< one line: kind, seed, room, obstacles, speed, height, route length
  double route_length_m = 0.0;
  int attempts = 0;         ///< layouts and routes tried
};

/// Generates a world, or nullopt with a message when the options are invalid or no layout
/// within max_attempts had a drivable route.
std::optional<GeneratedWorld> generateWorld(const GeneratorOptions& options, std::string* error);

}  // namespace quadtrack::worldgen
