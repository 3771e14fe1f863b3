#pragma once
// run.mcap: a run as Foxglove and Lichtblick replay it, with Foxglove's well-known schemas in
// JSON encoding (schema encoding "jsonschema", message encoding "json"):
//   /world                        foxglove.SceneUpdate      room edges and obstacle boxes, once (latched)
//   /planning/corridor            foxglove.SceneUpdate      each replan's corridor cubes
//   /planning/trajectory          foxglove.SceneUpdate      each replan's planned trajectory
//   /tf                           foxglove.FrameTransforms  world→body, body→tag_camera, world→target,
//                                                           world→body_estimate, world→target_estimate
//   /uav/path, /uav/path_estimate, /target/path, /target/path_estimate
//                                 foxglove.PosesInFrame     the trajectories so far (truth, estimate)
//   /tag_camera/image/compressed  foxglove.CompressedImage  the tag camera's JPEG images, at a reduced rate
//   /tracking_error               quadtrack.TrackingError   the error of the design's summary, per control step
//   /events                       quadtrack.Event           the loop's events (events.csv)
// Log times are the simulated sensors' clock (system::LoopObserver::onSensorClock): 0 at the
// start of the VIO's warm-up (at the mission's start without one), so the warm-up's events,
// at negative mission times, keep their place; /tf's channel metadata "mission_start_ns" says
// where the mission starts on that clock. A file that cannot be written (unwritable,
// disk full) ends the MCAP recording with a message naming it; the run and its CSV files go on.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mcap/mcap_writer.hpp"
#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// What run.mcap holds, and how often.
struct McapRecorderOptions {
  /// Tag-camera images per simulated second, JPEG-encoded (0: none). 5 Hz keeps the file and
  /// the cost small: every camera frame (30 Hz) would be 6x both.
  double image_rate_hz = 5.0;
  int jpeg_quality = 80;               ///< 1-100
  double transform_rate_hz = 50.0;     ///< /tf messages per simulated second
  double path_rate_hz = 1.0;           ///< PosesInFrame messages per simulated second and topic
  double path_pose_rate_hz = 5.0;      ///< poses per simulated second in each path
  /// Paths hold this much of the most recent history, s; each message repeats it, so a long
  /// run's paths grow no further.
  double path_window_s = 120.0;
  double trajectory_sample_s = 0.05;   ///< spacing of the planned trajectory's drawn points
  mcap::McapWriterOptions writer;      ///< chunks and compression

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Writes run.mcap as the loop runs (design, "Run output": the replay of a run).
class McapRecorder : public LoopObserver {
 public:
  /// Opens `path` and writes the schemas, channels and the world. Throws common::InputError
  /// for invalid options; a file that cannot be created is reported by error() instead.
  McapRecorder(const std::string& path, const scenario::Scenario& scenario, McapRecorderOptions options = {});
  ~McapRecorder() override;

  /// Opens /tf with the mission's start on the log clock as its channel metadata
  /// ("mission_start_ns"), so that readers can return to the run's mission times.
  void onSensorClock(std::int64_t mission_start_ns) override;
  void onSample(const LoopSample& sample) override;
  void onEvent(const LoopEvent& event) override;
  void onReplan(const ReplanRecord& replan) override;
  void onTagImage(std::int64_t t_ns, const common::GrayImage& image) override;

  /// Writes the last chunk, the summary and the footer (idempotent); failures go to error().
  void close();
  /// The file's path.
  const std::string& path() const { return path_; }
  /// Bytes written so far (the file's size once closed).
  std::uint64_t bytesWritten() const { return bytes_written_; }
  /// Messages written so far.
  std::uint64_t messageCount() const { return message_count_; }
  /// Wall-clock seconds spent in this recorder (encoding, compressing, writing): its cost to the run.
  double busySeconds() const { return busy_s_; }
  /// Why recording stopped (names the file), or "" while all is well.
  const std::string& error() const { return error_; }

 private:
  struct Channels {
    std::uint16_t world = 0, corridor = 0, trajectory = 0, tf = 0, image = 0, tracking_error = 0, events = 0;
    std::uint16_t uav_path = 0, uav_path_estimate = 0, target_path = 0, target_path_estimate = 0;
  };
  // A trajectory's recent poses, for its PosesInFrame topic.
  struct PathHistory {
    std::vector<std::int64_t> t_ns;
    std::vector<Eigen::Isometry3d> poses;
  };

  void openChannels();
  void openTransformChannel();
  void writeWorld(const scenario::Scenario& scenario);
  void writeTransforms(std::uint64_t log_ns, const LoopSample& sample);
  void recordPaths(std::int64_t t_ns, std::uint64_t log_ns, const LoopSample& sample);
  void write(std::uint16_t channel, std::uint64_t log_ns, const std::string& json);
  std::uint64_t logTime(std::int64_t mission_t_ns) const;
  template <typename Action>
  void guarded(Action&& action);

  std::string path_;
  McapRecorderOptions options_;
  std::unique_ptr<mcap::McapWriter> writer_;
  std::string error_;
  Channels channels_;
  std::uint16_t transforms_schema_ = 0;
  bool transforms_open_ = false;  ///< /tf is opened at the sensors' clock (onSensorClock)
  Eigen::Isometry3d T_body_cam_ = Eigen::Isometry3d::Identity();
  double target_z_m_ = 0.0;
  std::int64_t mission_start_ns_ = 0;
  std::int64_t next_transform_ns_ = 0, next_image_ns_ = 0, next_path_pose_ns_ = 0, next_path_ns_ = 0;
  PathHistory uav_path_, uav_path_estimate_, target_path_, target_path_estimate_;
  std::uint64_t bytes_written_ = 0, message_count_ = 0;
  double busy_s_ = 0.0;
};

}  // namespace quadtrack::system
