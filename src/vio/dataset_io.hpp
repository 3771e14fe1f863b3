#pragma once
// The two seams between a dataset's content and its container (an ASL folder, a ROS 1 bag):
// where a dataset's images are loaded from, and what a dataset is written into. The VIO and
// the renderer see only these; src/ros implements them for bags.

#include <cstddef>
#include <cstdint>

#include "common/gray_image.hpp"
#include "common/imu_sample.hpp"

namespace quadtrack::vio {

struct GroundTruthState;

/// Loads a dataset's images on demand (a long recording does not fit in memory). Not
/// thread-safe: a bag's source reads its file; load from one thread.
class ImageSource {
 public:
  virtual ~ImageSource() = default;
  /// Camera `camera`'s image number `index` (in EurocDataset::images) as 8-bit grey; throws
  /// common::InputError, naming the container and the image, when it cannot be decoded.
  virtual common::GrayImage load(std::size_t camera, std::size_t index) const = 0;
};

/// Receives a recording as it is produced: every stream in time order, each item written
/// (and flushed where the container allows) as it comes, so that an interrupted run leaves
/// valid data.
class DatasetWriter {
 public:
  virtual ~DatasetWriter() = default;
  /// Camera `camera`'s image at t_ns; times must increase per camera.
  virtual void addImage(std::size_t camera, std::int64_t t_ns, const common::GrayImage& image) = 0;
  /// An IMU sample; times must increase.
  virtual void addImu(const common::ImuSample& sample) = 0;
  /// A ground-truth state of the body; times must increase.
  virtual void addGroundTruth(const GroundTruthState& state) = 0;
  /// Images written so far by camera `camera`.
  virtual std::size_t imagesWritten(std::size_t camera) const = 0;
};

}  // namespace quadtrack::vio
