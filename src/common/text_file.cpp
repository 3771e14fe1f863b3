#include "common/text_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "common/input_error.hpp"

namespace quadtrack::common {

void writeTextFileAtomic(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw InputError(fmt::format("{}: cannot create the file", path));
    file.write(text.data(), static_cast<std::streamsize>(text.size()));
    file.flush();
    if (!file) throw InputError(fmt::format("{}: write failed", path));
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw InputError(fmt::format("{}: cannot replace the file: {}", path, error.message()));
  }
}

}  // namespace quadtrack::common
