#pragma once
// The one-line helper behind every options struct's isValid(std::string* error).

#include <string>

namespace quadtrack::common {

/// Stores message in *error (when error is not null) and returns false, so that an
/// isValid() can say `return reportInvalid(error, "key must be > 0");`.
inline bool reportInvalid(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

}  // namespace quadtrack::common
