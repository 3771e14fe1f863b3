#include "system/run_recorder.hpp"

#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"
#include "common/rotation.hpp"
#include "planning/corridor_json.hpp"

namespace quadtrack::system {
namespace {

constexpr const char* kTumHeader = "# t x y z qx qy qz qw";

std::string tumLine(double t_s, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return fmt::format("{:.4f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", t_s, p.x(), p.y(), p.z(), q.x(), q.y(),
                     q.z(), q.w());
}

Eigen::Quaterniond headingQuaternion(double heading_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()));
}

std::string vector3(const Eigen::Vector3d& v) { return fmt::format("{:.5f},{:.5f},{:.5f}", v.x(), v.y(), v.z()); }

}  // namespace

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

RunRecorder::RunRecorder(const std::string& folder, double target_height_m)
    : folder_(folder), target_height_m_(target_height_m) {
  std::error_code ec;
  std::filesystem::create_directories(folder_, ec);
  if (ec) throw common::InputError(fmt::format("--out {}: cannot create the folder: {}", folder_, ec.message()));
  timeseries_ = open("timeseries.csv",
                     "t,uav_x,uav_y,uav_z,uav_vx,uav_vy,uav_vz,uav_yaw,est_x,est_y,est_z,set_x,set_y,set_z,set_vx,set_vy,"
                     "set_vz,set_ax,set_ay,set_az,set_yaw,target_x,target_y,target_heading,target_est_x,target_est_y,"
                     "target_est_heading,tracking_error_xy,clearance,collision,target_visible");
  events_ = open("events.csv", "t,kind,detail");
  replans_ = open("replans.csv", "t,status,adopted,total_ms,astar_ms,corridor_ms,qp_ms,time_stretches,segments,snap,"
                                 "tracking,length,horizon,visibility_excess,goal_relocated,message");
  trajectories_ = open("trajectories.jsonl", "");
  uav_truth_ = open("uav_truth.tum", kTumHeader);
  uav_estimate_ = open("uav_estimate.tum", kTumHeader);
  target_truth_ = open("target_truth.tum", kTumHeader);
  target_estimate_ = open("target_estimate.tum", kTumHeader);
}

common::LineFile RunRecorder::open(const std::string& name, const std::string& header) const {
  return common::LineFile((std::filesystem::path(folder_) / name).string(), header);
}

namespace {

nlohmann::json boxJson(const common::AxisBox& box) {
  return {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}};
}

}  // namespace

void writeWorldFile(const std::string& folder, const scenario::Scenario& scenario, const RigCamera& tag_camera) {
  nlohmann::json world;
  world["scenario"] = scenario.name;
  world["bounds"] = boxJson(scenario.world.bounds);
  world["obstacles"] = nlohmann::json::array();
  for (const common::AxisBox& box : scenario.world.obstacles) world["obstacles"].push_back(boxJson(box));
  world["uav"] = {{"radius", scenario.uav.radius},
                  {"max_velocity", scenario.uav.max_velocity},
                  {"max_acceleration", scenario.uav.max_acceleration}};
  world["target"] = {{"tag_size", scenario.target.tag.size},
                     {"height", scenario.world.bounds.min.z() + scenario.target.height}};
  const common::PinholeCamera& k = tag_camera.spec.intrinsics;
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back({tag_camera.T_body_cam.matrix()(r, 0), tag_camera.T_body_cam.matrix()(r, 1),
                    tag_camera.T_body_cam.matrix()(r, 2), tag_camera.T_body_cam.matrix()(r, 3)});
  }
  world["tag_camera"] = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"width", tag_camera.spec.width},
                         {"height", tag_camera.spec.height}, {"T_body_cam", rows}};
  const std::string path = (std::filesystem::path(folder) / "world.json").string();
  std::ofstream out(path);
  out << world.dump(1) << "\n";
  if (!out.flush()) throw common::InputError(fmt::format("{}: cannot write", path));
}

void RunRecorder::onSample(const LoopSample& s) {
  const double uav_yaw = common::yawOf(s.uav_truth.q_world_body);
  std::string estimate = ",,";
  if (s.target_estimate) estimate = fmt::format("{:.5f},{:.5f},{:.5f}", s.target_estimate->x(), s.target_estimate->y(), s.target_estimate->z());
  timeseries_.write(fmt::format("{:.3f},{},{},{:.5f},{},{},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.5f},{:.5f},{:d},{:d}\n", s.t_s,
                                vector3(s.uav_truth.p_world), vector3(s.uav_truth.v_world), uav_yaw,
                                vector3(s.uav_estimate.p_world), vector3(s.setpoint.p_world), vector3(s.setpoint.v_world),
                                vector3(s.setpoint.a_world), s.setpoint.yaw_rad, s.target_truth_xy.x(), s.target_truth_xy.y(),
                                s.target_truth_heading_rad, estimate, s.tracking_error_xy_m, s.clearance_m, s.collision,
                                s.target_visible));
  uav_truth_.write(tumLine(s.t_s, s.uav_truth.p_world, s.uav_truth.q_world_body));
  uav_estimate_.write(tumLine(s.t_s, s.uav_estimate.p_world, s.uav_estimate.q_world_body));
  target_truth_.write(tumLine(s.t_s, Eigen::Vector3d(s.target_truth_xy.x(), s.target_truth_xy.y(), target_height_m_),
                              headingQuaternion(s.target_truth_heading_rad)));
  if (s.target_estimate) {
    target_estimate_.write(tumLine(s.t_s, Eigen::Vector3d(s.target_estimate->x(), s.target_estimate->y(), target_height_m_),
                                   headingQuaternion(s.target_estimate->z())));
  }
}

void RunRecorder::onEvent(const LoopEvent& event) {
  events_.write(fmt::format("{:.3f},{},{}\n", event.t_s, csvField(event.kind), csvField(event.detail)));
}

void RunRecorder::onReplan(const ReplanRecord& replan) {
  const planning::PlanResult& r = replan.result;
  replans_.write(fmt::format("{:.3f},{},{:d},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{:.6g},{:.6g},{:.6g},{:.3f},{:.4f},{:d},{}\n",
                             replan.t_s, planning::toString(r.status), replan.adopted, r.timing_ms.total,
                             r.timing_ms.astar, r.timing_ms.corridor, r.timing_ms.qp, r.time_stretches,
                             r.trajectory.segments().size(), r.cost.snap, r.cost.tracking, r.cost.length,
                             replan.horizon_s, r.visibility_excess_m, r.goal_relocated, csvField(r.message)));
  nlohmann::json line;
  line["t"] = replan.t_s;
  line["status"] = planning::toString(r.status);
  line["adopted"] = replan.adopted;
  line["corridor"] = planning::corridorToJson(r.corridor);
  line["start_time"] = r.trajectory.empty() ? replan.t_s : r.trajectory.startTime();
  line["segments"] = planning::segmentsToJson(r.trajectory, r.segment_cubes);
  // The target's predicted path the plan tracks: [t, x, y, z] rows (s, m).
  nlohmann::json target_path = nlohmann::json::array();
  for (std::size_t k = 0; k < replan.target_path.times.size(); ++k) {
    const Eigen::Vector3d& p_world = replan.target_path.positions[k];
    target_path.push_back({replan.target_path.times[k], p_world.x(), p_world.y(), p_world.z()});
  }
  line["target_path"] = std::move(target_path);
  trajectories_.write(line.dump() + "\n");
}

}  // namespace quadtrack::system
