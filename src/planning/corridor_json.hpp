#pragma once
// JSON form of paths and corridors, as written by `quadtrack corridor --json` and read back
// by tools and tests: boxes as {"min": [x, y, z], "max": [..], "path_range": [begin, end]}.

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "planning/corridor.hpp"

namespace quadtrack::planning {

/// Points as [[x, y, z], ...].
nlohmann::json pointsToJson(const std::vector<Eigen::Vector3d>& points);
/// The corridor's boxes as a JSON array.
nlohmann::json corridorToJson(const Corridor& corridor);
/// Reads corridorToJson's output back (world boxes and path ranges; voxel ranges are not
/// stored and come back zero). Throws common::InputError naming what is malformed.
Corridor corridorFromJson(const nlohmann::json& boxes);

}  // namespace quadtrack::planning
