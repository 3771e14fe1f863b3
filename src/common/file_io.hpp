#pragma once
// Whole-file input with a size limit, and output that never leaves a half-written file.

#include <cstddef>
#include <string>

namespace quadtrack::common {

/// The bytes of a regular file of at most max_bytes; throws InputError naming the file
/// when it is missing, not a regular file (a folder, a device), too large or unreadable.
std::string readFile(const std::string& path, std::size_t max_bytes);

/// Whether `name` is a plain file or folder name (letters, digits, '.', '_', '-', not starting
/// with '.'): safe to join to a folder (no separator, no "..").
bool isPlainFileName(const std::string& name);

/// Writes text to path through a temporary file in the same folder and a rename, so a
/// reader sees the old file or the new one, never a torn one; the temporary is removed on
/// failure. Throws OutputError naming the file and the reason on failure.
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace quadtrack::common
