#include "common/file_io.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/output_error.hpp"

namespace quadtrack::common {

std::string readFile(const std::string& path, std::size_t max_bytes) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) throw InputError(fmt::format("{}: no such file", path));
  if (!std::filesystem::is_regular_file(status)) throw InputError(fmt::format("{}: not a regular file", path));
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > max_bytes) {
    throw InputError(fmt::format("{}: the file has {} bytes, more than the {} accepted", path, size, max_bytes));
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(fmt::format("{}: cannot open the file", path));
  std::string bytes;
  char buffer[65536];
  while (file.read(buffer, sizeof buffer) || file.gcount() > 0) {
    bytes.append(buffer, static_cast<std::size_t>(file.gcount()));
    if (bytes.size() > max_bytes) throw InputError(fmt::format("{}: the file is larger than {} bytes", path, max_bytes));
  }
  if (file.bad()) throw InputError(fmt::format("{}: read error", path));
  return bytes;
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  // The process id keeps two writers of the same file from sharing a temporary.
  const std::string temporary = fmt::format("{}.{}.tmp", path, static_cast<long>(::getpid()));
  std::error_code error;
  {
    errno = 0;
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw OutputError(path, "cannot create the file: " + lastSystemError());
    file.write(text.data(), static_cast<std::streamsize>(text.size()));
    file.flush();
    if (!file) {
      const std::string reason = lastSystemError();
      file.close();
      std::filesystem::remove(temporary, error);
      throw OutputError(path, "write failed: " + reason);
    }
  }
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw OutputError(path, "cannot replace the file: " + error.message());
  }
}

bool isPlainFileName(const std::string& name) {
  if (name.empty() || name[0] == '.') return false;
  for (const char c : name) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!plain) return false;
  }
  return true;
}

}  // namespace quadtrack::common
