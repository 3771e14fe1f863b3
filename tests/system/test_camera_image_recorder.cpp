// The tag camera's images for the replay page (`run --record-images`): the rate, the size and
// the index file, a folder that cannot be written, and an earlier run's images.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "common/input_error.hpp"
#include "system/camera_image_recorder.hpp"

namespace quadtrack::system {
namespace {

namespace fs = std::filesystem;

fs::path freshFolder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("quadtrack_images_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  return folder;
}

// 2 s of a 30 Hz camera from t = 0.3 s at 2 Hz: the first frame, then the first frame at or
// after each 0.5 s period, 4 in all, each half the size, in images.csv in order.
TEST(CameraImageRecorder, KeepsOneFrameAPeriodAtHalfTheSize) {
  const fs::path folder = freshFolder("rate");
  CameraImageRecorderOptions options;
  options.rate_hz = 2.0;
  CameraImageRecorder recorder(folder.string(), options);
  common::GrayImage frame(640, 480, 0);
  for (int y = 0; y < frame.height; ++y) {
    for (int x = 0; x < frame.width; ++x) frame.pixels[static_cast<std::size_t>(y * frame.width + x)] = x < 320 ? 40 : 220;
  }
  for (int k = 0; k < 60; ++k) recorder.onTagImage(300'000'000 + k * 33'333'333LL, frame);
  EXPECT_TRUE(recorder.error().empty()) << recorder.error();
  EXPECT_EQ(recorder.imagesWritten(), 4);
  std::ifstream index(folder / "images.csv");
  std::stringstream text;
  text << index.rdbuf();
  // The frame at 0.3 s, then the first at or after 0.8, 1.3, 1.8 s: k = 16, 31, 46 (frame 15
  // is 5 ns short of 0.8 s on the 33 333 333 ns grid).
  EXPECT_EQ(text.str(), "t,file\n0.3000,000000300.jpg\n0.8333,000000833.jpg\n1.3333,000001333.jpg\n1.8333,000001833.jpg\n");
  const cv::Mat decoded = cv::imread((folder / "images" / "000000833.jpg").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(decoded.cols, 320);
  EXPECT_EQ(decoded.rows, 240);
  // The picture survives: dark left half, bright right half (JPEG's error is a few levels).
  EXPECT_NEAR(decoded.at<std::uint8_t>(120, 40), 40, 6);
  EXPECT_NEAR(decoded.at<std::uint8_t>(120, 280), 220, 6);
  fs::remove_all(folder);
}

TEST(CameraImageRecorder, RefusesBadOptionsAndAFolderItCannotCreate) {
  CameraImageRecorderOptions options;
  options.rate_hz = 0.0;
  std::string error;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("--image-rate"), std::string::npos) << error;
  EXPECT_THROW(CameraImageRecorder(freshFolder("bad").string(), options), common::InputError);
  const fs::path file = freshFolder("file");
  std::ofstream(file) << "a file, not a folder";
  EXPECT_THROW(CameraImageRecorder(file.string()), common::InputError);
  fs::remove(file);
}

// images/ gone mid-run (a file in its place): the recording stops with a message naming the
// image it could not write; what it wrote before stays listed.
TEST(CameraImageRecorder, StopsWithTheFilesNameWhenAnImageCannotBeWritten) {
  const fs::path folder = freshFolder("unwritable");
  CameraImageRecorder recorder(folder.string());
  const common::GrayImage frame(64, 48, 128);
  recorder.onTagImage(0, frame);
  ASSERT_EQ(recorder.imagesWritten(), 1);
  fs::remove_all(folder / "images");
  std::ofstream(folder / "images") << "not a folder";
  recorder.onTagImage(1'000'000'000, frame);
  recorder.onTagImage(2'000'000'000, frame);
  EXPECT_EQ(recorder.imagesWritten(), 1);
  EXPECT_NE(recorder.error().find("000001000.jpg"), std::string::npos) << recorder.error();
  std::ifstream index(folder / "images.csv");
  std::stringstream text;
  text << index.rdbuf();
  EXPECT_EQ(text.str(), "t,file\n0.0000,000000000.jpg\n");
  fs::remove_all(folder);
}

// A run into a folder that held a recorded one removes that run's images (those its
// images.csv lists), not other files in images/.
TEST(CameraImageRecorder, RemovesOnlyTheImagesAnEarlierRunListed) {
  const fs::path folder = freshFolder("earlier");
  {
    CameraImageRecorder earlier(folder.string());
    earlier.onTagImage(0, common::GrayImage(64, 48, 128));
  }
  std::ofstream(folder / "images" / "mine.txt") << "a user's file";
  removeCameraImages(folder.string());
  EXPECT_FALSE(fs::exists(folder / "images.csv"));
  EXPECT_FALSE(fs::exists(folder / "images" / "000000000.jpg"));
  EXPECT_TRUE(fs::exists(folder / "images" / "mine.txt"));
  fs::remove(folder / "images" / "mine.txt");
  {
    CameraImageRecorder earlier(folder.string());
    earlier.onTagImage(0, common::GrayImage(64, 48, 128));
  }
  removeCameraImages(folder.string());
  EXPECT_FALSE(fs::exists(folder / "images"));  // emptied: removed
  fs::remove_all(folder);
}

}  // namespace
}  // namespace quadtrack::system
