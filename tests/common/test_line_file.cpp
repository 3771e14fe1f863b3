// LineFile: whole lines, each flushed; a line that cannot be written is taken back and
// reported with the file and the reason.

#include <gtest/gtest.h>

#include <filesystem>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/line_file.hpp"
#include "common/output_error.hpp"

namespace quadtrack::common {
namespace {

TEST(LineFile, WritesTheHeaderAndEveryLineAtOnce) {
  const std::string path = ::testing::TempDir() + "quadtrack_line_file.csv";
  LineFile file(path, "t,x");
  EXPECT_EQ(readFile(path, 1024), "t,x\n");  // flushed: a reader sees it before the file closes
  file.write("0,1\n");
  file.write("1,2\n2,3\n");
  EXPECT_EQ(readFile(path, 1024), "t,x\n0,1\n1,2\n2,3\n");
  std::filesystem::remove(path);
}

TEST(LineFile, AFullDiskIsAnOutputErrorNamingTheFileAndTheReason) {
  // /dev/full takes the open and fails every write with ENOSPC.
  LineFile file("/dev/full", "");
  try {
    file.write("0,1\n");
    ADD_FAILURE() << "a write to /dev/full succeeded";
  } catch (const OutputError& error) {
    EXPECT_EQ(error.path(), "/dev/full");
    EXPECT_NE(std::string(error.what()).find("No space left on device"), std::string::npos) << error.what();
  }
}

TEST(LineFile, AFileThatCannotBeCreatedIsBadInput) {
  try {
    LineFile file("/nonexistent/folder/x.csv", "t");
    ADD_FAILURE() << "no error for a missing folder";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/folder/x.csv"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace quadtrack::common
