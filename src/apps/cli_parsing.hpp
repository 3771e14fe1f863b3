#pragma once
// Parsing of the comma-separated number lists the commands take (points, intrinsics), with
// errors that name the option and show what was expected.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadtrack::apps {

/// Parses exactly `count` finite comma-separated numbers; throws common::InputError naming
/// `option` and `expected` (e.g. "X,Y,Z") otherwise.
std::vector<double> parseNumberList(const std::string& text, std::size_t count, const std::string& option,
                                    const std::string& expected);

/// Parses "X,Y,Z" (three finite numbers); throws common::InputError naming the option.
Eigen::Vector3d parsePoint(const std::string& text, const std::string& option);

}  // namespace quadtrack::apps
