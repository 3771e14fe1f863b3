#pragma once
// The one-line helpers behind every options struct's isValid(std::string* error).

#include <cmath>
#include <string>

namespace quadtrack::common {

/// Stores message in *error (when error is not null) and returns false, so that an
/// isValid() can say `return reportInvalid(error, "key must be > 0");`.
inline bool reportInvalid(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

/// True for a finite value > 0 (a mass, a duration, a gain).
inline bool isPositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

/// True for a finite value >= 0 (a noise density, a weight).
inline bool isNonNegativeFinite(double value) { return std::isfinite(value) && value >= 0.0; }

}  // namespace quadtrack::common
