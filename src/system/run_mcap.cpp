#include "system/run_mcap.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/input_error.hpp"
#include "common/validation.hpp"
#include "common/base64.hpp"
#include "common/version.hpp"
#include "system/rate_gate.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {
namespace {
// Named, so that the unity batches of this target keep these apart from other files' helpers.
namespace foxglove_json {

using nlohmann::json;

// The minimal JSON schemas of the fields written here, titled with Foxglove's names; the
// tests check every message against @foxglove/schemas' complete ones.
json numberSchema() { return {{"type", "number"}}; }
json objectSchema(const std::string& title, json properties) {
  json required = json::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  return {{"title", title}, {"type", "object"}, {"properties", std::move(properties)}, {"required", std::move(required)}};
}
json vectorSchema(const std::string& title) {
  return objectSchema(title, {{"x", numberSchema()}, {"y", numberSchema()}, {"z", numberSchema()}});
}
json quaternionSchema() {
  return objectSchema("foxglove.Quaternion",
                      {{"x", numberSchema()}, {"y", numberSchema()}, {"z", numberSchema()}, {"w", numberSchema()}});
}
json timeSchema(const std::string& title) {
  return objectSchema(title, {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                              {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}});
}
json poseSchema() {
  return objectSchema("foxglove.Pose", {{"position", vectorSchema("foxglove.Vector3")}, {"orientation", quaternionSchema()}});
}
json colorSchema() {
  return objectSchema("foxglove.Color",
                      {{"r", numberSchema()}, {"g", numberSchema()}, {"b", numberSchema()}, {"a", numberSchema()}});
}
json arrayOf(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
json anyArray() { return {{"type", "array"}}; }

json sceneUpdateSchema() {
  const json cube = objectSchema("foxglove.CubePrimitive",
                                 {{"pose", poseSchema()}, {"size", vectorSchema("foxglove.Vector3")}, {"color", colorSchema()}});
  const json line = objectSchema("foxglove.LinePrimitive",
                                 {{"type", {{"type", "integer"}, {"minimum", 0}, {"maximum", 2}}},
                                  {"pose", poseSchema()},
                                  {"thickness", numberSchema()},
                                  {"scale_invariant", {{"type", "boolean"}}},
                                  {"points", arrayOf(vectorSchema("foxglove.Point3"))},
                                  {"color", colorSchema()},
                                  {"colors", arrayOf(colorSchema())},
                                  {"indices", arrayOf({{"type", "integer"}, {"minimum", 0}})}});
  const json key_value = objectSchema("foxglove.KeyValuePair", {{"key", {{"type", "string"}}}, {"value", {{"type", "string"}}}});
  const json entity = objectSchema("foxglove.SceneEntity", {{"timestamp", timeSchema("time")},
                                                            {"frame_id", {{"type", "string"}}},
                                                            {"id", {{"type", "string"}}},
                                                            {"lifetime", timeSchema("duration")},
                                                            {"frame_locked", {{"type", "boolean"}}},
                                                            {"metadata", arrayOf(key_value)},
                                                            {"arrows", anyArray()},
                                                            {"cubes", arrayOf(cube)},
                                                            {"spheres", anyArray()},
                                                            {"cylinders", anyArray()},
                                                            {"lines", arrayOf(line)},
                                                            {"triangles", anyArray()},
                                                            {"texts", anyArray()},
                                                            {"models", anyArray()}});
  return objectSchema("foxglove.SceneUpdate", {{"deletions", anyArray()}, {"entities", arrayOf(entity)}});
}

json frameTransformsSchema() {
  const json transform = objectSchema("foxglove.FrameTransform", {{"timestamp", timeSchema("time")},
                                                                  {"parent_frame_id", {{"type", "string"}}},
                                                                  {"child_frame_id", {{"type", "string"}}},
                                                                  {"translation", vectorSchema("foxglove.Vector3")},
                                                                  {"rotation", quaternionSchema()}});
  return objectSchema("foxglove.FrameTransforms", {{"transforms", arrayOf(transform)}});
}

json posesInFrameSchema() {
  return objectSchema("foxglove.PosesInFrame",
                      {{"timestamp", timeSchema("time")}, {"frame_id", {{"type", "string"}}}, {"poses", arrayOf(poseSchema())}});
}

json compressedImageSchema() {
  return objectSchema("foxglove.CompressedImage", {{"timestamp", timeSchema("time")},
                                                   {"frame_id", {{"type", "string"}}},
                                                   {"data", {{"type", "string"}, {"contentEncoding", "base64"}}},
                                                   {"format", {{"type", "string"}}}});
}

json trackingErrorSchema() {
  return objectSchema("quadtrack.TrackingError", {{"timestamp", timeSchema("time")},
                                                  {"t", numberSchema()},
                                                  {"error_xy", numberSchema()},
                                                  {"clearance", numberSchema()},
                                                  {"estimate_error", numberSchema()},
                                                  {"target_visible", {{"type", "boolean"}}},
                                                  {"target_tracked", {{"type", "boolean"}}},
                                                  {"collision", {{"type", "boolean"}}}});
}

json eventSchema() {
  return objectSchema("quadtrack.Event", {{"timestamp", timeSchema("time")},
                                          {"t", numberSchema()},
                                          {"kind", {{"type", "string"}}},
                                          {"detail", {{"type", "string"}}}});
}

// Values rounded to 0.01 mm (1e-6 for unit quaternions): JSON's shortest round-trip digits
// then stay short, which halves the file against full doubles.
double metres(double value) { return std::round(value * 1e5) / 1e5; }
double unit(double value) { return std::round(value * 1e6) / 1e6; }

json time(std::uint64_t ns) { return {{"sec", ns / 1'000'000'000u}, {"nsec", ns % 1'000'000'000u}}; }
json vector3(const Eigen::Vector3d& v) { return {{"x", metres(v.x())}, {"y", metres(v.y())}, {"z", metres(v.z())}}; }
json quaternion(const Eigen::Quaterniond& q) {
  return {{"x", unit(q.x())}, {"y", unit(q.y())}, {"z", unit(q.z())}, {"w", unit(q.w())}};
}
json pose(const Eigen::Isometry3d& T_world_frame) {
  return {{"position", vector3(T_world_frame.translation())},
          {"orientation", quaternion(Eigen::Quaterniond(T_world_frame.rotation()))}};
}
json color(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

// An entity of the world frame with every primitive list Foxglove's schema requires;
// lifetime 0 keeps it until an entity of the same id replaces it.
json entity(std::uint64_t log_ns, const std::string& id) {
  return {{"timestamp", time(log_ns)}, {"frame_id", "world"},      {"id", id},          {"lifetime", time(0)},
          {"frame_locked", false},     {"metadata", json::array()}, {"arrows", json::array()}, {"cubes", json::array()},
          {"spheres", json::array()},  {"cylinders", json::array()}, {"lines", json::array()}, {"triangles", json::array()},
          {"texts", json::array()},    {"models", json::array()}};
}

json cube(const common::AxisBox& box, const json& rgba) {
  return {{"pose", pose(Eigen::Isometry3d(Eigen::Translation3d(box.center())))}, {"size", vector3(box.size())}, {"color", rgba}};
}

// Foxglove's LinePrimitive types.
constexpr int kLineStrip = 0;
constexpr int kLineList = 2;

json line(int type, const std::vector<Eigen::Vector3d>& points, double thickness_m, const json& rgba) {
  json out = {{"type", type},         {"pose", pose(Eigen::Isometry3d::Identity())},
              {"thickness", thickness_m}, {"scale_invariant", false},
              {"points", json::array()}, {"color", rgba},
              {"colors", json::array()}, {"indices", json::array()}};
  for (const Eigen::Vector3d& p : points) out["points"].push_back(vector3(p));
  return out;
}

// The 12 edges of a box as a line list.
std::vector<Eigen::Vector3d> boxEdges(const common::AxisBox& box) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d corner[2] = {box.min, box.max};
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) {
        Eigen::Vector3d from = box.min;
        from[u] = corner[a][u];
        from[v] = corner[b][v];
        Eigen::Vector3d to = from;
        to[axis] = box.max[axis];
        points.push_back(from);
        points.push_back(to);
      }
    }
  }
  return points;
}

json frameTransform(std::uint64_t log_ns, const std::string& parent, const std::string& child,
                    const Eigen::Isometry3d& T_parent_child) {
  return {{"timestamp", time(log_ns)},
          {"parent_frame_id", parent},
          {"child_frame_id", child},
          {"translation", vector3(T_parent_child.translation())},
          {"rotation", quaternion(Eigen::Quaterniond(T_parent_child.rotation()))}};
}

Eigen::Isometry3d isometry(const Eigen::Vector3d& p_world, const Eigen::Quaterniond& q_world_frame) {
  Eigen::Isometry3d T_world_frame = Eigen::Isometry3d::Identity();
  T_world_frame.linear() = q_world_frame.normalized().toRotationMatrix();
  T_world_frame.translation() = p_world;
  return T_world_frame;
}

Eigen::Isometry3d groundPose(double x, double y, double z, double heading_rad) {
  return isometry(Eigen::Vector3d(x, y, z), Eigen::Quaterniond(Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ())));
}


}  // namespace foxglove_json
}  // namespace

bool McapRecorderOptions::isValid(std::string* error) const {
  if (!common::isNonNegativeFinite(image_rate_hz)) return common::reportInvalid(error, "image_rate_hz must be >= 0");
  if (jpeg_quality < 1 || jpeg_quality > 100) return common::reportInvalid(error, "jpeg_quality must be within [1, 100]");
  if (!common::isPositiveFinite(transform_rate_hz)) return common::reportInvalid(error, "transform_rate_hz must be > 0");
  if (!common::isPositiveFinite(path_rate_hz)) return common::reportInvalid(error, "path_rate_hz must be > 0");
  if (!common::isPositiveFinite(path_pose_rate_hz)) return common::reportInvalid(error, "path_pose_rate_hz must be > 0");
  if (!common::isPositiveFinite(path_window_s)) return common::reportInvalid(error, "path_window_s must be > 0");
  if (!common::isPositiveFinite(trajectory_sample_s)) return common::reportInvalid(error, "trajectory_sample_s must be > 0");
  std::string writer_error;
  if (!writer.isValid(&writer_error)) return common::reportInvalid(error, "writer: " + writer_error);
  return true;
}

McapRecorder::McapRecorder(const std::string& path, const scenario::Scenario& scenario, McapRecorderOptions options)
    : path_(path), options_(std::move(options)) {
  std::string error;
  if (!options_.isValid(&error)) throw common::InputError(fmt::format("{}: MCAP recorder options: {}", path_, error));
  options_.writer.library = fmt::format("quadtrack {}", common::kVersion);
  T_body_cam_ = sensorRigFor(scenario).tag_camera.T_body_cam;
  target_z_m_ = scenario.world.bounds.min.z() + scenario.target.height;
  try {
    writer_ = std::make_unique<mcap::McapWriter>(path_, options_.writer);
  } catch (const common::InputError& e) {
    error_ = e.what();
    fmt::print(stderr, "warning: {}; the run goes on without it\n", error_);
    return;
  }
  guarded([&] {
    openChannels();
    writeWorld(scenario);
  });
}

McapRecorder::~McapRecorder() { close(); }

template <typename Action>
void McapRecorder::guarded(Action&& action) {
  if (!writer_) return;
  const auto start = std::chrono::steady_clock::now();
  try {
    action();
    busy_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bytes_written_ = writer_->bytesWritten();
    message_count_ = writer_->messageCount();
  } catch (const std::exception& e) {
    // A full disk or a vanished folder (InputError), zstd or the JPEG encoder failing: the
    // recording ends, the run (and its CSV files) go on.
    error_ = e.what();
    fmt::print(stderr, "warning: {}; run.mcap ends here, the run and its other files go on\n", error_);
    writer_.reset();
  }
}

void McapRecorder::close() {
  guarded([&] { writer_->close(); });
  writer_.reset();
}

void McapRecorder::openChannels() {
  using namespace foxglove_json;
  mcap::McapWriter& w = *writer_;
  const auto schema = [&](const json& text) {
    return w.addSchema(text["title"].get<std::string>(), "jsonschema", text.dump());
  };
  const std::uint16_t scene = schema(sceneUpdateSchema());
  transforms_schema_ = schema(frameTransformsSchema());
  const std::uint16_t poses = schema(posesInFrameSchema());
  const std::uint16_t image = schema(compressedImageSchema());
  const std::uint16_t tracking_error = schema(trackingErrorSchema());
  const std::uint16_t event = schema(eventSchema());
  channels_.world = w.addChannel(scene, "/world", "json");
  channels_.corridor = w.addChannel(scene, "/planning/corridor", "json");
  channels_.trajectory = w.addChannel(scene, "/planning/trajectory", "json");
  channels_.uav_path = w.addChannel(poses, "/uav/path", "json");
  channels_.uav_path_estimate = w.addChannel(poses, "/uav/path_estimate", "json");
  channels_.target_path = w.addChannel(poses, "/target/path", "json");
  channels_.target_path_estimate = w.addChannel(poses, "/target/path_estimate", "json");
  channels_.image = w.addChannel(image, "/tag_camera/image/compressed", "json");
  channels_.tracking_error = w.addChannel(tracking_error, "/tracking_error", "json");
  channels_.events = w.addChannel(event, "/events", "json");
}

void McapRecorder::onSensorClock(std::int64_t mission_start_ns) {
  mission_start_ns_ = mission_start_ns;
  guarded([&] { openTransformChannel(); });
}

void McapRecorder::openTransformChannel() {
  if (transforms_open_) return;
  channels_.tf = writer_->addChannel(transforms_schema_, "/tf", "json", {{"mission_start_ns", std::to_string(mission_start_ns_)}});
  transforms_open_ = true;
}

std::uint64_t McapRecorder::logTime(std::int64_t mission_t_ns) const {
  // The sensors' clock; nothing precedes its start, but a time before it is kept at 0.
  return static_cast<std::uint64_t>(std::max<std::int64_t>(0, mission_t_ns + mission_start_ns_));
}

void McapRecorder::write(std::uint16_t channel, std::uint64_t log_ns, const std::string& json) {
  writer_->write(channel, log_ns, log_ns, json);
}

void McapRecorder::writeWorld(const scenario::Scenario& scenario) {
  using namespace foxglove_json;
  // At the file's first instant, on its own topic: a replay seeking anywhere finds it as the
  // topic's last message, which is how Foxglove shows latched data.
  json room = entity(0, "room");
  room["lines"].push_back(line(kLineList, boxEdges(scenario.world.bounds), 0.02, color(0.6, 0.6, 0.6, 1.0)));
  json obstacles = entity(0, "obstacles");
  for (const common::AxisBox& box : scenario.world.obstacles) {
    obstacles["cubes"].push_back(cube(box, color(0.55, 0.45, 0.35, 0.8)));
  }
  write(channels_.world, 0, json{{"deletions", json::array()}, {"entities", {room, obstacles}}}.dump());
}

void McapRecorder::onSample(const LoopSample& s) {
  using namespace foxglove_json;
  const auto t_ns = static_cast<std::int64_t>(std::llround(s.t_s * 1e9));
  const std::uint64_t log_ns = logTime(t_ns);
  guarded([&] {
    const json error = {{"timestamp", time(log_ns)},
                        {"t", s.t_s},
                        {"error_xy", metres(s.tracking_error_xy_m)},
                        {"clearance", metres(s.clearance_m)},
                        {"estimate_error", metres((s.uav_estimate.p_world - s.uav_truth.p_world).norm())},
                        {"target_visible", s.target_visible},
                        {"target_tracked", s.target_estimate.has_value()},
                        {"collision", s.collision}};
    write(channels_.tracking_error, log_ns, error.dump());
    if (dueAt(t_ns, options_.transform_rate_hz, &next_transform_ns_)) writeTransforms(log_ns, s);
    recordPaths(t_ns, log_ns, s);
  });
}

void McapRecorder::writeTransforms(std::uint64_t log_ns, const LoopSample& s) {
  using namespace foxglove_json;
  openTransformChannel();  // a loop that never told the sensors' clock: its start is 0
  json transforms = json::array();
  transforms.push_back(frameTransform(log_ns, "world", "body", isometry(s.uav_truth.p_world, s.uav_truth.q_world_body)));
  transforms.push_back(frameTransform(log_ns, "body", "tag_camera", T_body_cam_));
  transforms.push_back(frameTransform(log_ns, "world", "body_estimate",
                                      isometry(s.uav_estimate.p_world, s.uav_estimate.q_world_body)));
  transforms.push_back(frameTransform(
      log_ns, "world", "target",
      groundPose(s.target_truth_xy.x(), s.target_truth_xy.y(), target_z_m_, s.target_truth_heading_rad)));
  if (s.target_estimate) {
    const Eigen::Vector3d& z = *s.target_estimate;
    transforms.push_back(frameTransform(log_ns, "world", "target_estimate", groundPose(z.x(), z.y(), target_z_m_, z.z())));
  }
  write(channels_.tf, log_ns, json{{"transforms", std::move(transforms)}}.dump());
}

void McapRecorder::recordPaths(std::int64_t t_ns, std::uint64_t log_ns, const LoopSample& s) {
  using namespace foxglove_json;
  const auto window_ns = static_cast<std::int64_t>(std::llround(options_.path_window_s * 1e9));
  const auto append = [&](PathHistory& history, const Eigen::Isometry3d& T_world_frame) {
    history.t_ns.push_back(t_ns);
    history.poses.push_back(T_world_frame);
    std::size_t old = 0;
    while (old < history.t_ns.size() && history.t_ns[old] < t_ns - window_ns) ++old;
    history.t_ns.erase(history.t_ns.begin(), history.t_ns.begin() + static_cast<std::ptrdiff_t>(old));
    history.poses.erase(history.poses.begin(), history.poses.begin() + static_cast<std::ptrdiff_t>(old));
  };
  if (dueAt(t_ns, options_.path_pose_rate_hz, &next_path_pose_ns_)) {
    append(uav_path_, isometry(s.uav_truth.p_world, s.uav_truth.q_world_body));
    append(uav_path_estimate_, isometry(s.uav_estimate.p_world, s.uav_estimate.q_world_body));
    append(target_path_, groundPose(s.target_truth_xy.x(), s.target_truth_xy.y(), target_z_m_, s.target_truth_heading_rad));
    if (s.target_estimate) {
      const Eigen::Vector3d& z = *s.target_estimate;
      append(target_path_estimate_, groundPose(z.x(), z.y(), target_z_m_, z.z()));
    }
  }
  if (!dueAt(t_ns, options_.path_rate_hz, &next_path_ns_)) return;
  const auto publish = [&](std::uint16_t channel, const PathHistory& history) {
    json poses = json::array();
    for (const Eigen::Isometry3d& T_world_frame : history.poses) poses.push_back(pose(T_world_frame));
    write(channel, log_ns, json{{"timestamp", time(log_ns)}, {"frame_id", "world"}, {"poses", std::move(poses)}}.dump());
  };
  publish(channels_.uav_path, uav_path_);
  publish(channels_.uav_path_estimate, uav_path_estimate_);
  publish(channels_.target_path, target_path_);
  publish(channels_.target_path_estimate, target_path_estimate_);
}

void McapRecorder::onEvent(const LoopEvent& event) {
  using namespace foxglove_json;
  const std::uint64_t log_ns = logTime(static_cast<std::int64_t>(std::llround(event.t_s * 1e9)));
  guarded([&] {
    write(channels_.events, log_ns,
          json{{"timestamp", time(log_ns)}, {"t", event.t_s}, {"kind", event.kind}, {"detail", event.detail}}.dump());
  });
}

void McapRecorder::onReplan(const ReplanRecord& replan) {
  using namespace foxglove_json;
  const std::uint64_t log_ns = logTime(static_cast<std::int64_t>(std::llround(replan.t_s * 1e9)));
  const planning::PlanResult& r = replan.result;
  guarded([&] {
    const json metadata = json::array({json{{"key", "status"}, {"value", planning::toString(r.status)}},
                                       json{{"key", "adopted"}, {"value", replan.adopted ? "true" : "false"}}});
    json corridor = entity(log_ns, "corridor");
    corridor["metadata"] = metadata;
    for (const planning::CorridorBox& box : r.corridor.boxes) corridor["cubes"].push_back(cube(box.box, color(0.2, 0.6, 1.0, 0.12)));
    write(channels_.corridor, log_ns, json{{"deletions", json::array()}, {"entities", {corridor}}}.dump());

    json trajectory = entity(log_ns, "trajectory");
    trajectory["metadata"] = metadata;
    if (!r.trajectory.empty()) {
      std::vector<Eigen::Vector3d> points;
      for (double t = r.trajectory.startTime(); t < r.trajectory.endTime(); t += options_.trajectory_sample_s) {
        points.push_back(r.trajectory.evaluate(t));
      }
      points.push_back(r.trajectory.evaluate(r.trajectory.endTime()));
      trajectory["lines"].push_back(line(kLineStrip, points, 0.03,
                                         replan.adopted ? color(1.0, 0.55, 0.0, 1.0) : color(0.7, 0.7, 0.7, 0.6)));
    }
    write(channels_.trajectory, log_ns, json{{"deletions", json::array()}, {"entities", {trajectory}}}.dump());
  });
}

void McapRecorder::onTagImage(std::int64_t t_ns, const common::GrayImage& image) {
  using namespace foxglove_json;
  if (image.empty() || !dueAt(t_ns, options_.image_rate_hz, &next_image_ns_)) return;
  const std::uint64_t log_ns = logTime(t_ns);
  guarded([&] {
    const cv::Mat view(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", view, jpeg, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality});
    write(channels_.image, log_ns,
          json{{"timestamp", time(log_ns)}, {"frame_id", "tag_camera"}, {"data", common::base64Encode(jpeg)}, {"format", "jpeg"}}.dump());
  });
}

}  // namespace quadtrack::system
