#pragma once
// The paper's figures for one run, as SVG files in the run's folder:
//   trajectory_3d.svg, trajectory_top.svg  UAV and target paths with the obstacles (Fig. 7/9)
//   tracking_error.svg                     ‖e_xy(t)‖ with the run's events (Fig. 7/9)
//   position_xyz.svg                       desired and flown UAV position per axis (Fig. 10)
//   odometry_top.svg, odometry_error.svg   the estimate flown on against the truth, top view,
//                                          and its error over time (when it is not the truth)

#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// The series the figures need, kept at 20 Hz (every fifth control step at 100 Hz).
class RunPlotData : public LoopObserver {
 public:
  void onSample(const LoopSample& sample) override;
  void onEvent(const LoopEvent& event) override;
  void onReplan(const ReplanRecord&) override {}

  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> uav_world;
  std::vector<Eigen::Vector3d> uav_estimate_world;  ///< the odometry the loop flew on
  std::vector<Eigen::Vector3d> setpoint_world;
  std::vector<Eigen::Vector2d> target_xy;  ///< target (UGV) truth, m
  std::vector<double> tracking_error_xy_m;
  std::vector<LoopEvent> events;

 private:
  double next_t_s_ = 0.0;
};

/// Writes the figures into folder (each file complete or absent).
void writeRunPlots(const std::string& folder, const scenario::Scenario& scenario, const RunPlotData& data);

}  // namespace quadtrack::system
