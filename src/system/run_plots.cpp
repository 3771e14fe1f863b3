#include "system/run_plots.hpp"

#include <algorithm>
#include <filesystem>

#include "plot/line_plot.hpp"
#include "plot/scene_plot.hpp"
#include "plot/svg_file.hpp"

namespace quadtrack::system {
namespace {

constexpr double kPlotPeriod_s = 0.05;

std::string inFolder(const std::string& folder, const std::string& name) {
  return (std::filesystem::path(folder) / name).string();
}

// The events worth marking on a time axis.
std::vector<std::pair<double, std::string>> eventMarkers(const std::vector<LoopEvent>& events) {
  std::vector<std::pair<double, std::string>> markers;
  for (const LoopEvent& event : events) {
    if (event.kind.rfind("target_", 0) == 0 || event.kind == "hold" || event.kind.rfind("plan_", 0) == 0 ||
        event.kind.rfind("vio_", 0) == 0 || event.kind == "odometry_hold") {
      markers.emplace_back(event.t_s, event.kind);
    }
  }
  return markers;
}

std::vector<plot::Box3> obstacleBoxes(const scenario::Scenario& scenario) {
  std::vector<plot::Box3> boxes;
  for (const common::AxisBox& box : scenario.world.obstacles) boxes.push_back({box.min, box.max, "#999999", 0.85});
  return boxes;
}

// One quantity over time, with the run's events marked.
void writeTimeSeries(const std::string& path, const std::string& title, const std::string& y_label,
                     const std::string& name, const PlotSeries& data, const std::vector<double>& values) {
  plot::LinePlotOptions options;
  options.title = title;
  options.x_label = "t [s]";
  options.y_label = y_label;
  options.x_markers = eventMarkers(data.events);
  plot::writeSvgFile(path, plot::linePlotSvg({{name, data.t_s, values, "", false, 1.5}}, options));
}

void writeScenes(const std::string& folder, const scenario::Scenario& scenario, const PlotSeries& data) {
  std::vector<Eigen::Vector3d> target_world;
  const double tag_z = scenario.world.bounds.min.z() + scenario.target.height;
  for (const Eigen::Vector2d& p : data.target_xy) target_world.emplace_back(p.x(), p.y(), tag_z);
  const std::vector<plot::Polyline3> lines = {
      {"UAV", data.uav_world, "#0072b2", false, 2.0},
      {"setpoint", data.setpoint_world, "#56b4e9", true, 1.2},
      {"target (tag)", target_world, "#d55e00", false, 2.0},
  };
  const std::vector<plot::Box3> boxes = obstacleBoxes(scenario);
  plot::ScenePlotOptions view;
  view.title = scenario.name + ": UAV and target";
  plot::writeSvgFile(inFolder(folder, "trajectory_3d.svg"), plot::scenePlotSvg(lines, boxes, view));
  view.azimuth_deg = 0.0;
  view.elevation_deg = 90.0;
  view.title = scenario.name + ": UAV and target, top view";
  plot::writeSvgFile(inFolder(folder, "trajectory_top.svg"), plot::scenePlotSvg(lines, boxes, view));
}

void writeTrackingError(const std::string& folder, const scenario::Scenario& scenario, const PlotSeries& data) {
  writeTimeSeries(inFolder(folder, "tracking_error.svg"), scenario.name + ": horizontal tracking error", "‖e_xy‖ [m]",
                  "‖e_xy‖", data, data.tracking_error_xy_m);
}

void writePositions(const std::string& folder, const scenario::Scenario& scenario, const PlotSeries& data) {
  std::vector<std::vector<plot::Series>> panels;
  std::vector<plot::LinePlotOptions> options;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> desired;
    std::vector<double> flown;
    for (std::size_t k = 0; k < data.t_s.size(); ++k) {
      desired.push_back(data.setpoint_world[k][axis]);
      flown.push_back(data.uav_world[k][axis]);
    }
    const std::string name(1, "xyz"[axis]);
    panels.push_back({{name + " desired", data.t_s, desired, "", true, 1.5}, {name + " flown", data.t_s, flown, "", false, 1.5}});
    plot::LinePlotOptions panel;
    panel.y_label = name + " [m]";
    panel.x_label = "t [s]";
    panel.height_px = 220;
    panel.x_markers = eventMarkers(data.events);
    options.push_back(panel);
  }
  plot::writeSvgFile(inFolder(folder, "position_xyz.svg"),
                     plot::stackedLinePlotsSvg(panels, options, scenario.name + ": desired and flown UAV position"));
}

// The odometry against the truth: paths from above, and the position error over time.
void writeOdometry(const std::string& folder, const scenario::Scenario& scenario, const PlotSeries& data) {
  std::vector<double> error_m;
  double largest_m = 0.0;
  for (std::size_t k = 0; k < data.t_s.size(); ++k) {
    error_m.push_back((data.uav_estimate_world[k] - data.uav_world[k]).norm());
    largest_m = std::max(largest_m, error_m.back());
  }
  if (largest_m == 0.0) return;  // flown on the truth: nothing to show
  const std::vector<plot::Polyline3> lines = {
      {"truth", data.uav_world, "#0072b2", false, 2.0},
      {"estimate", data.uav_estimate_world, "#d55e00", true, 1.5},
  };
  plot::ScenePlotOptions view;
  view.azimuth_deg = 0.0;
  view.elevation_deg = 90.0;
  view.title = scenario.name + ": UAV odometry against the truth, top view";
  plot::writeSvgFile(inFolder(folder, "odometry_top.svg"), plot::scenePlotSvg(lines, obstacleBoxes(scenario), view));
  writeTimeSeries(inFolder(folder, "odometry_error.svg"), scenario.name + ": odometry position error",
                  "‖p_est − p_true‖ [m]", "position error", data, error_m);
}

}  // namespace

void RunPlotData::onSample(const LoopSample& sample) {
  if (sample.t_s + 1e-9 < next_t_s_) return;
  next_t_s_ = sample.t_s + kPlotPeriod_s;
  points_.push({sample.t_s, sample.uav_truth.p_world, sample.uav_estimate.p_world, sample.setpoint.p_world,
                sample.target_truth_xy, sample.tracking_error_xy_m});
}

void RunPlotData::onEvent(const LoopEvent& event) { events_.push_back(event); }

PlotSeries RunPlotData::series() const {
  PlotSeries series;
  for (const Point& point : points_.values()) {
    series.t_s.push_back(point.t_s);
    series.uav_world.push_back(point.uav_world);
    series.uav_estimate_world.push_back(point.uav_estimate_world);
    series.setpoint_world.push_back(point.setpoint_world);
    series.target_xy.push_back(point.target_xy);
    series.tracking_error_xy_m.push_back(point.tracking_error_xy_m);
  }
  series.events = events_;
  return series;
}

void writeRunPlots(const std::string& folder, const scenario::Scenario& scenario, const RunPlotData& plot_data) {
  const PlotSeries data = plot_data.series();
  writeScenes(folder, scenario, data);
  writeTrackingError(folder, scenario, data);
  writePositions(folder, scenario, data);
  writeOdometry(folder, scenario, data);
}

}  // namespace quadtrack::system
