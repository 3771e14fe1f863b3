#pragma once
// The one exception type for bad input (files, YAML keys, command-line values). It is
// thrown by loaders and caught at the command line, which prints it and exits 2.

#include <stdexcept>
#include <string>

namespace quadtrack::common {

/// Bad input: the message names the file, the line or key, and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace quadtrack::common
