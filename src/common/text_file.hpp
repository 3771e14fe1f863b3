#pragma once
// Whole-file text output that never leaves a half-written file behind.

#include <string>

namespace quadtrack::common {

/// Writes text to path through a temporary file in the same folder and a rename, so a
/// reader sees the old file or the new one, never a torn one. Throws InputError on failure.
void writeTextFileAtomic(const std::string& path, const std::string& text);

}  // namespace quadtrack::common
