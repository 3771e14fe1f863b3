#pragma once
// Writes a run's time series as it goes (design, "Run output"), each line flushed, so that
// a run stopped by Ctrl-C or killed keeps everything up to its last control step:
//   timeseries.csv     per control step: UAV truth, estimate and setpoint, target truth and
//                      estimate, tracking error, clearance, visibility
//   events.csv         t, kind, detail
//   replans.csv        per replan: status, timings, cost terms
//   trajectories.jsonl per replan: the corridor, the trajectory's control points and the
//                      target path it was planned against
//   world.json         the room, its obstacles, the UAV's radius and limits, the tag and
//                      the tag camera (writeWorldFile), for a replay to draw the scene
//   uav_truth.tum, uav_estimate.tum, target_truth.tum, target_estimate.tum (TUM format)

#include <string>

#include "common/line_file.hpp"
#include "scenario/scenario.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// world.json of a run in `folder` (which exists): the scenario's bounds and obstacles
/// ({"min": [x, y, z], "max": [...]}, m), the UAV's radius and per-axis limits, the tag's
/// size and the height of its centre, and the tag camera's intrinsics, size and T_body_cam
/// (4 × 4, rows). Throws common::InputError naming the file when it cannot be written.
void writeWorldFile(const std::string& folder, const scenario::Scenario& scenario, const RigCamera& tag_camera);

/// Records the loop's output into a folder (created if needed). A line that cannot be
/// written (a full disk, a file-size limit) throws common::OutputError naming the file and
/// the reason; the lines before it stay in the files, each file ending on a whole line.
class RunRecorder : public LoopObserver {
 public:
  /// Opens every file; throws common::InputError naming the folder or file when it cannot.
  /// `target_height_m` is the tag centre's height, the z of the target's TUM poses.
  RunRecorder(const std::string& folder, double target_height_m);

  void onSample(const LoopSample& sample) override;
  void onEvent(const LoopEvent& event) override;
  void onReplan(const ReplanRecord& replan) override;

  const std::string& folder() const { return folder_; }

 private:
  common::LineFile open(const std::string& name, const std::string& header) const;

  std::string folder_;
  double target_height_m_;
  common::LineFile timeseries_;
  common::LineFile events_;
  common::LineFile replans_;
  common::LineFile trajectories_;
  common::LineFile uav_truth_;
  common::LineFile uav_estimate_;
  common::LineFile target_truth_;
  common::LineFile target_estimate_;
};

/// `text` quoted for a CSV field when it holds a comma, a quote or a line break.
std::string csvField(const std::string& text);

}  // namespace quadtrack::system
