#pragma once
// The paper's figures for one run, as SVG files in the run's folder:
//   trajectory_3d.svg, trajectory_top.svg  UAV and target paths with the obstacles (Fig. 7/9)
//   tracking_error.svg                     ‖e_xy(t)‖ with the run's events (Fig. 7/9)
//   position_xyz.svg                       desired and flown UAV position per axis (Fig. 10)
//   odometry_top.svg, odometry_error.svg   the estimate flown on against the truth, top view,
//                                          and its error over time (when it is not the truth)

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/decimating_series.hpp"
#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// The series of the figures, as columns of equal length, and the run's events.
struct PlotSeries {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> uav_world;
  std::vector<Eigen::Vector3d> uav_estimate_world;  ///< the odometry the loop flew on
  std::vector<Eigen::Vector3d> setpoint_world;
  std::vector<Eigen::Vector2d> target_xy;  ///< target (UGV) truth, m
  std::vector<double> tracking_error_xy_m;
  std::vector<LoopEvent> events;
};

/// Collects the series the figures need at 20 Hz (every fifth control step at 100 Hz) up to
/// kMaxPoints points (13.6 min), then a uniform subsample of them: an hour's figures have a
/// point every 0.4 s, and the memory of 13.6 minutes'.
class RunPlotData : public LoopObserver {
 public:
  void onSample(const LoopSample& sample) override;
  void onEvent(const LoopEvent& event) override;
  void onReplan(const ReplanRecord&) override {}

  /// The points kept so far, as columns, and every event.
  PlotSeries series() const;

  static constexpr std::size_t kMaxPoints = 1 << 14;  ///< 13.6 min at 20 Hz

 private:
  struct Point {
    double t_s;
    Eigen::Vector3d uav_world;
    Eigen::Vector3d uav_estimate_world;
    Eigen::Vector3d setpoint_world;
    Eigen::Vector2d target_xy;
    double tracking_error_xy_m;
  };
  common::DecimatingSeries<Point> points_{kMaxPoints};
  std::vector<LoopEvent> events_;
  double next_t_s_ = 0.0;
};

/// Writes the figures into folder (each file complete or absent).
void writeRunPlots(const std::string& folder, const scenario::Scenario& scenario, const RunPlotData& data);

}  // namespace quadtrack::system
