#include "vio/kalibr_calibration.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iostream>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/yaml_reader.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxKalibrYamlBytes = 1 << 20;
/// How far from a rigid transform (RᵀR − I, det R, the last row) a T_cam_imu may be:
/// Kalibr writes 17 digits, hand-edited files 8 or more.
constexpr double kRigidTolerance = 1e-6;
/// How far T_cn_cnm1 may differ from what the two T_cam_imu's imply (per matrix entry).
constexpr double kChainTolerance = 1e-6;

// ---- reading ---------------------------------------------------------------------------

/// A parsed file: the checked reader's root, and yaml-cpp's tree of the same text, which
/// lists the keys of a mapping (for the warnings about the ones not read).
struct KalibrDocument {
  common::YamlMap root;
  YAML::Node tree;
  std::string source;
};

KalibrDocument parseKalibrFile(const fs::path& file) {
  const std::string source = file.string();
  std::string text = common::readFile(source, kMaxKalibrYamlBytes);
  // OpenCV's "%YAML:1.0" first line (OpenVINS's files have it) is not YAML 1.2: blank it,
  // keeping the lines numbered as in the file.
  if (text.rfind("%YAML:", 0) == 0) text[0] = '#';
  common::YamlMap root = common::parseYamlDocument(text, source);
  YAML::Node tree;
  try {
    tree = YAML::Load(text);  // parsed once already: cannot fail
  } catch (const YAML::Exception& error) {
    throw common::InputError(fmt::format("{}: not valid YAML: {}", source, error.msg));
  }
  return {std::move(root), tree, source};
}

/// Consumes every key of `map` (at `path`, its node `node`) not in `known`, with a warning
/// each; keys that are not plain names are left for finish() to reject.
void ignoreUnknownKeys(common::YamlMap& map, const YAML::Node& node, const std::set<std::string>& known,
                       const std::string& path, const std::string& source, std::vector<std::string>* warnings) {
  for (const auto& entry : node) {
    if (!entry.first.IsScalar() || known.count(entry.first.Scalar()) != 0) continue;
    const std::string& key = entry.first.Scalar();
    const YAML::Mark mark = entry.first.Mark();
    warnings->push_back(fmt::format("{}:{}: key '{}' ignored (not a key quadtrack reads)", source,
                                    mark.is_null() ? 0 : mark.line + 1, path.empty() ? key : path + "." + key));
    (void)map.optional(key);
  }
}

/// Exactly `count` finite numbers.
std::vector<double> readNumbers(const common::YamlValue& value, std::size_t count) {
  const std::vector<common::YamlValue> items = value.asSequence();
  if (items.size() != count) value.fail(fmt::format("expected {} numbers, got {}", count, items.size()));
  std::vector<double> numbers;
  for (const common::YamlValue& item : items) numbers.push_back(item.asDouble());
  return numbers;
}

/// A 4 × 4 matrix as Kalibr writes it (a list of 4 rows of 4 numbers), checked to be a
/// rigid transform within kRigidTolerance.
Eigen::Isometry3d readTransform(const common::YamlValue& value) {
  const std::vector<common::YamlValue> rows = value.asSequence();
  if (rows.size() != 4) value.fail(fmt::format("expected a 4 × 4 matrix as a list of 4 rows, got {} rows", rows.size()));
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    const std::vector<double> row = readNumbers(rows[static_cast<std::size_t>(r)], 4);
    for (int c = 0; c < 4; ++c) M(r, c) = row[static_cast<std::size_t>(c)];
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double last_row = (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (!(orthogonality <= kRigidTolerance) || !(R.determinant() > 0.0) || !(last_row <= kRigidTolerance)) {
    value.fail(fmt::format("not a rigid transform within {:g} (|RᵀR − I| = {:.3g}, det R = {:.6g}, last row off by {:.3g})",
                           kRigidTolerance, orthogonality, R.determinant(), last_row));
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

/// A finite number >= min.
double readAtLeast(const common::YamlValue& value, double min) {
  const double number = value.asDouble();
  if (!(number >= min)) value.fail(fmt::format("expected a number >= {:g}, got {:.17g}", min, number));
  return number;
}

/// A whole number in [min, max].
std::int64_t readWholeNumber(const common::YamlValue& value, std::int64_t min, std::int64_t max) {
  const std::int64_t number = value.asInt64();
  if (number < min || number > max) value.fail(fmt::format("expected a whole number in [{}, {}], got {}", min, max, number));
  return number;
}

/// camera_model: only pinhole (Kalibr's omni, ds, eucm need another projection).
void readCameraModel(common::YamlMap& map) {
  const common::YamlValue model = map.required("camera_model");
  const std::string name = model.asString();
  if (name != "pinhole") {
    model.fail(fmt::format("camera model '{}' is not supported: quadtrack reads camera_model: pinhole, with "
                           "distortion_model radtan, equidistant or none (not omni, ds, eucm or others)",
                           name));
  }
}

/// distortion_model and distortion_coeffs into the intrinsics.
void readDistortion(common::YamlMap& map, common::PinholeCamera* intrinsics) {
  const common::YamlValue model = map.required("distortion_model");
  const std::string name = model.asString();
  if (name == "none") {
    // No distortion: Kalibr writes an empty list; zeros mean the same.
    if (const std::optional<common::YamlValue> coeffs = map.optional("distortion_coeffs")) {
      for (const common::YamlValue& item : coeffs->asSequence()) {
        if (item.asDouble() != 0.0) coeffs->fail("distortion_model none takes no coefficients (or zeros)");
      }
    }
    return;
  }
  if (name != "radtan" && name != "equidistant") {
    model.fail(fmt::format("distortion model '{}' is not supported: expected radtan, equidistant or none", name));
  }
  const std::vector<double> d = readNumbers(map.required("distortion_coeffs"), 4);
  intrinsics->k1 = d[0];
  intrinsics->k2 = d[1];
  if (name == "equidistant") {
    intrinsics->distortion_model = common::DistortionModel::kEquidistant;
    intrinsics->k3 = d[2];
    intrinsics->k4 = d[3];
  } else {
    intrinsics->p1 = d[2];
    intrinsics->p2 = d[3];
  }
}

const std::set<std::string> kCameraKeys = {"T_cam_imu",  "T_cn_cnm1", "camera_model", "intrinsics",
                                           "distortion_model", "distortion_coeffs", "resolution",
                                           "timeshift_cam_imu", "rostopic", "cam_overlaps"};

/// One camN mapping. T_cn_cnm1 is checked against the previous camera's T_cam_imu.
KalibrCamera readCamera(const common::YamlValue& value, const YAML::Node& node, const std::string& name,
                        const std::optional<Eigen::Isometry3d>& T_previous_imu, std::size_t camera_count,
                        const std::string& source, std::vector<std::string>* warnings) {
  common::YamlMap map = value.asMap();
  ignoreUnknownKeys(map, node, kCameraKeys, name, source, warnings);
  KalibrCamera kalibr;
  EurocCamera& camera = kalibr.camera;
  camera.name = name;
  camera.rate_hz = 0.0;  // a camchain has no rate: unknown
  camera.comment = fmt::format("{} of Kalibr's {}", name, fs::path(source).filename().string());
  readCameraModel(map);
  const common::YamlValue intrinsics = map.required("intrinsics");
  const std::vector<double> k = readNumbers(intrinsics, 4);  // fu, fv, pu, pv
  if (!(k[0] > 0.0) || !(k[1] > 0.0)) intrinsics.fail("the focal lengths fu, fv must be > 0");
  camera.intrinsics.fx = k[0], camera.intrinsics.fy = k[1], camera.intrinsics.cx = k[2], camera.intrinsics.cy = k[3];
  readDistortion(map, &camera.intrinsics);
  const common::YamlValue resolution = map.required("resolution");
  const std::vector<common::YamlValue> size = resolution.asSequence();
  if (size.size() != 2) resolution.fail(fmt::format("expected [width, height], got {} numbers", size.size()));
  camera.width = static_cast<int>(readWholeNumber(size[0], 1, 16384));
  camera.height = static_cast<int>(readWholeNumber(size[1], 1, 16384));
  const Eigen::Isometry3d T_cam_imu = readTransform(map.required("T_cam_imu"));
  camera.T_body_cam = T_cam_imu.inverse();
  if (const std::optional<common::YamlValue> chained = map.optional("T_cn_cnm1")) {
    if (!T_previous_imu) chained->fail("cam0 has no previous camera to be relative to");
    const Eigen::Isometry3d T_cn_cnm1 = readTransform(*chained);
    const Eigen::Matrix4d implied = (T_cam_imu * T_previous_imu->inverse()).matrix();
    const double difference = (T_cn_cnm1.matrix() - implied).cwiseAbs().maxCoeff();
    if (!(difference <= kChainTolerance)) {
      chained->fail(fmt::format("inconsistent with the T_cam_imu of this camera and the previous one: differs from "
                                "T_cam_imu · T_cam_imu(previous)⁻¹ by {:.3g} (more than {:g})",
                                difference, kChainTolerance));
    }
  }
  if (const std::optional<common::YamlValue> shift = map.optional("timeshift_cam_imu")) {
    camera.timeshift_cam_imu_s = shift->asDouble();
  }
  if (const std::optional<common::YamlValue> topic = map.optional("rostopic")) kalibr.rostopic = topic->asString();
  if (const std::optional<common::YamlValue> overlaps = map.optional("cam_overlaps")) {
    for (const common::YamlValue& other : overlaps->asSequence()) {
      (void)readWholeNumber(other, 0, static_cast<std::int64_t>(camera_count) - 1);
    }
  }
  map.finish();
  std::string error;
  if (!camera.isValid(&error)) value.fail(error);
  return kalibr;
}

/// The index N of a key camN (N in decimal without leading zeros), or nullopt.
std::optional<std::size_t> cameraIndex(const std::string& key) {
  if (key.size() < 4 || key.rfind("cam", 0) != 0 || (key[3] == '0' && key.size() > 4)) return std::nullopt;
  std::size_t index = 0;
  const auto [end, error] = std::from_chars(key.data() + 3, key.data() + key.size(), index);
  if (error != std::errc() || end != key.data() + key.size()) return std::nullopt;
  return index;
}

void printWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& warning : warnings) std::cerr << "warning: " << warning << '\n';
}

const std::set<std::string> kImuKeys = {"accelerometer_noise_density", "accelerometer_random_walk",
                                        "gyroscope_noise_density",     "gyroscope_random_walk",
                                        "update_rate",                 "rostopic",
                                        "T_i_b",                       "model",
                                        "time_offset"};

/// The IMU's keys in `map`.
KalibrImu readImuKeys(common::YamlMap& map, const common::YamlValue* where, const std::string& source) {
  KalibrImu kalibr;
  EurocImu& imu = kalibr.imu;
  imu.comment = fmt::format("IMU of Kalibr's {}", fs::path(source).filename().string());
  imu.accelerometer_noise_density = readAtLeast(map.required("accelerometer_noise_density"), 0.0);
  imu.accelerometer_random_walk = readAtLeast(map.required("accelerometer_random_walk"), 0.0);
  imu.gyroscope_noise_density = readAtLeast(map.required("gyroscope_noise_density"), 0.0);
  imu.gyroscope_random_walk = readAtLeast(map.required("gyroscope_random_walk"), 0.0);
  const common::YamlValue rate = map.required("update_rate");
  imu.rate_hz = rate.asDouble();
  if (!(imu.rate_hz > 0.0)) rate.fail("expected a rate > 0 Hz");
  kalibr.rostopic = map.required("rostopic").asString();
  if (const std::optional<common::YamlValue> T = map.optional("T_i_b")) {
    // The reference IMU's own frame is the body frame of Kalibr's chain: another IMU's
    // offset from it would need the camchain to say which IMU it is relative to.
    if (!((readTransform(*T).matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() <= kRigidTolerance)) {
      T->fail("only the reference IMU (T_i_b the identity) is supported: the camchain's T_cam_imu are relative to it");
    }
  }
  if (const std::optional<common::YamlValue> model = map.optional("model")) {
    const std::string name = model->asString();
    if (name != "calibrated" && name != "scale-misalignment" && name != "scale-misalignment-size-effect") {
      model->fail(fmt::format("unknown IMU model '{}': expected calibrated, scale-misalignment or "
                              "scale-misalignment-size-effect",
                              name));
    }
  }
  if (const std::optional<common::YamlValue> offset = map.optional("time_offset")) {
    if (offset->asDouble() != 0.0) {
      offset->fail("only 0 is supported: the IMU is the time reference (a camera's offset is its timeshift_cam_imu)");
    }
  }
  map.finish();
  std::string error;
  if (!imu.isValid(&error)) {
    if (where != nullptr) where->fail(error);
    throw common::InputError(fmt::format("{}: {}", source, error));
  }
  return kalibr;
}

// ---- writing ---------------------------------------------------------------------------

/// A number as YAML 1.1 readers (PyYAML, Kalibr's) take for a float: 17 significant digits,
/// and a '.' in the mantissa ("1e+20" would be a string to PyYAML).
std::string yamlNumber(double value) {
  std::string text = fmt::format("{:.17g}", value);
  if (text.find('.') != std::string::npos) return text;
  const std::size_t exponent = text.find('e');
  if (exponent == std::string::npos) return text + ".0";
  text.insert(exponent, ".0");
  return text;
}

/// A topic written as a plain YAML scalar: ROS names are letters, digits, '_', '/' and '~'.
std::string topicName(const std::string& topic, const std::string& fallback, const fs::path& file) {
  if (topic.empty()) return fallback;
  const bool plain = std::all_of(topic.begin(), topic.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/' || c == '~';
  });
  if (!plain) throw common::InputError(fmt::format("{}: rostopic '{}' is not a ROS topic name", file.string(), topic));
  return topic;
}

std::string numberList(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i == 0 ? "" : ", ") + yamlNumber(values[i]);
  return text + "]";
}

/// A 4 × 4 matrix as a list of rows, indented under its key by four spaces (OpenCV's
/// FileStorage, which OpenVINS reads these with, rejects rows at the key's own indentation).
std::string matrixRows(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix();
  std::string text;
  for (int r = 0; r < 4; ++r) text += "    - " + numberList({M(r, 0), M(r, 1), M(r, 2), M(r, 3)}) + "\n";
  return text;
}

/// The cameras (other than `self`) whose optical axis is within 90° of its own: for
/// Kalibr's cam_overlaps (which cameras share a view), a stereo pair overlaps.
std::vector<std::size_t> overlappingCameras(const KalibrCameraChain& chain, std::size_t self) {
  std::vector<std::size_t> overlaps;
  const Eigen::Vector3d axis_self = chain.cameras[self].camera.T_body_cam.linear().col(2);
  for (std::size_t other = 0; other < chain.cameras.size(); ++other) {
    const Eigen::Vector3d axis_other = chain.cameras[other].camera.T_body_cam.linear().col(2);
    if (other != self && axis_self.dot(axis_other) > 0.0) overlaps.push_back(other);
  }
  return overlaps;
}

/// Kalibr's name and coefficients of the camera's distortion.
std::pair<const char*, std::vector<double>> kalibrDistortion(const common::PinholeCamera& k) {
  if (k.distortion_model == common::DistortionModel::kEquidistant) return {"equidistant", {k.k1, k.k2, k.k3, k.k4}};
  return {"radtan", {k.k1, k.k2, k.p1, k.p2}};
}

/// One camera's block; cam0's has no T_cn_cnm1.
std::string cameraBlock(const KalibrCameraChain& chain, std::size_t index, const std::vector<Eigen::Isometry3d>& T_cam_imu,
                        const fs::path& file) {
  const EurocCamera& camera = chain.cameras[index].camera;
  const common::PinholeCamera& k = camera.intrinsics;
  std::string text = fmt::format("cam{}:\n  T_cam_imu:\n{}", index, matrixRows(T_cam_imu[index]));
  if (index > 0) text += "  T_cn_cnm1:\n" + matrixRows(T_cam_imu[index] * T_cam_imu[index - 1].inverse());
  std::string overlaps;
  for (const std::size_t other : overlappingCameras(chain, index)) overlaps += (overlaps.empty() ? "" : ", ") + std::to_string(other);
  const auto [model, coefficients] = kalibrDistortion(k);
  const std::string topic = topicName(chain.cameras[index].rostopic, fmt::format("/cam{}/image_raw", index), file);
  text += fmt::format(
      "  cam_overlaps: [{}]\n  camera_model: pinhole\n  distortion_coeffs: {}\n  distortion_model: {}\n"
      "  intrinsics: {}\n  resolution: [{}, {}]\n  rostopic: {}\n  timeshift_cam_imu: {}\n",
      overlaps, numberList(coefficients), model, numberList({k.fx, k.fy, k.cx, k.cy}), camera.width, camera.height,
      topic, yamlNumber(camera.timeshift_cam_imu_s));
  return text;
}

/// "%YAML 1.0" and "---" first: PyYAML (Kalibr), yaml-cpp and OpenCV's FileStorage
/// (OpenVINS, which needs a %YAML line) all read that; OpenCV's own "%YAML:1.0" is not YAML.
constexpr const char* kYamlHeader = "%YAML 1.0\n---\n";

}  // namespace

KalibrCameraChain readKalibrCameraChain(const fs::path& file, std::vector<std::string>* warnings) {
  KalibrDocument document = parseKalibrFile(file);
  const YAML::Node& tree = document.tree;
  std::size_t count = 0;
  while (tree[fmt::format("cam{}", count)]) ++count;
  std::set<std::string> known;
  for (std::size_t k = 0; k < count; ++k) known.insert(fmt::format("cam{}", k));
  for (const auto& entry : tree) {
    if (!entry.first.IsScalar()) continue;
    const std::optional<std::size_t> index = cameraIndex(entry.first.Scalar());
    if (index && *index >= count) {
      const YAML::Mark mark = entry.first.Mark();
      throw common::InputError(fmt::format("{}:{}: key '{}': cameras must be named cam0, cam1, ... without a gap (no cam{})",
                                           document.source, mark.is_null() ? 0 : mark.line + 1, entry.first.Scalar(), count));
    }
  }
  if (count == 0) document.root.fail("no camera: expected cam0, cam1, ... (a Kalibr camchain-imucam.yaml)");
  ignoreUnknownKeys(document.root, document.tree, known, "", document.source, warnings);
  KalibrCameraChain chain;
  std::optional<Eigen::Isometry3d> T_previous_imu;
  for (std::size_t k = 0; k < count; ++k) {
    const std::string name = fmt::format("cam{}", k);
    chain.cameras.push_back(readCamera(document.root.required(name), tree[name], name, T_previous_imu, count,
                                       document.source, warnings));
    T_previous_imu = chain.cameras.back().camera.T_body_cam.inverse();
  }
  document.root.finish();
  return chain;
}

KalibrCameraChain readKalibrCameraChain(const fs::path& file) {
  std::vector<std::string> warnings;
  KalibrCameraChain chain = readKalibrCameraChain(file, &warnings);
  printWarnings(warnings);
  return chain;
}

KalibrImu readKalibrImu(const fs::path& file, std::vector<std::string>* warnings) {
  KalibrDocument document = parseKalibrFile(file);
  const YAML::Node& tree = document.tree;
  if (!tree["imu0"]) {
    ignoreUnknownKeys(document.root, document.tree, kImuKeys, "", document.source, warnings);
    return readImuKeys(document.root, nullptr, document.source);
  }
  // Kalibr's output and OpenVINS's imu chain: the IMUs under imu0, imu1, ...; the
  // reference imu0 is the one the camchain is relative to.
  ignoreUnknownKeys(document.root, document.tree, {"imu0"}, "", document.source, warnings);
  const common::YamlValue imu0 = document.root.required("imu0");
  common::YamlMap map = imu0.asMap();
  ignoreUnknownKeys(map, tree["imu0"], kImuKeys, "imu0", document.source, warnings);
  KalibrImu imu = readImuKeys(map, &imu0, document.source);
  document.root.finish();
  return imu;
}

KalibrImu readKalibrImu(const fs::path& file) {
  std::vector<std::string> warnings;
  KalibrImu imu = readKalibrImu(file, &warnings);
  printWarnings(warnings);
  return imu;
}

void writeKalibrCameraChain(const fs::path& file, const KalibrCameraChain& chain, const Eigen::Isometry3d& T_body_imu) {
  if (chain.cameras.empty()) throw common::InputError(fmt::format("{}: a camera chain needs a camera", file.string()));
  std::vector<Eigen::Isometry3d> T_cam_imu;
  for (std::size_t k = 0; k < chain.cameras.size(); ++k) {
    std::string error;
    if (!chain.cameras[k].camera.isValid(&error)) throw common::InputError(fmt::format("{}: cam{}: {}", file.string(), k, error));
    T_cam_imu.push_back(chain.cameras[k].camera.T_body_cam.inverse() * T_body_imu);
  }
  std::string text = std::string(kYamlHeader) +
                     "# Kalibr camchain-imucam.yaml written by quadtrack: T_cam_imu maps IMU coordinates into the "
                     "camera's,\n# T_cn_cnm1 the previous camera's into this one's; t_imu = t_cam + timeshift_cam_imu.\n";
  for (std::size_t k = 0; k < chain.cameras.size(); ++k) text += cameraBlock(chain, k, T_cam_imu, file);
  common::writeFileAtomic(file.string(), text);
}

void writeKalibrCameraChain(const fs::path& file, const KalibrCameraChain& chain) {
  writeKalibrCameraChain(file, chain, Eigen::Isometry3d::Identity());
}

void writeKalibrImu(const fs::path& file, const KalibrImu& kalibr, KalibrImuLayout layout) {
  const EurocImu& imu = kalibr.imu;
  std::string error;
  if (!imu.isValid(&error)) throw common::InputError(fmt::format("{}: {}", file.string(), error));
  const bool chained = layout == KalibrImuLayout::kImuChain;
  const std::string indent = chained ? "  " : "";
  std::string text = std::string(kYamlHeader) + "# Kalibr imu.yaml written by quadtrack (continuous-time densities)\n";
  if (chained) text += "imu0:\n  T_i_b:\n" + matrixRows(Eigen::Isometry3d::Identity());
  const std::array<std::pair<const char*, std::string>, 6> entries = {{
      {"accelerometer_noise_density", yamlNumber(imu.accelerometer_noise_density) + "  # m/s²/√Hz"},
      {"accelerometer_random_walk", yamlNumber(imu.accelerometer_random_walk) + "  # m/s³/√Hz"},
      {"gyroscope_noise_density", yamlNumber(imu.gyroscope_noise_density) + "  # rad/s/√Hz"},
      {"gyroscope_random_walk", yamlNumber(imu.gyroscope_random_walk) + "  # rad/s²/√Hz"},
      {"rostopic", topicName(kalibr.rostopic, "/imu0", file)},
      {"update_rate", yamlNumber(imu.rate_hz) + "  # Hz"},
  }};
  for (const auto& [key, value] : entries) {
    text += fmt::format("{}{}: {}\n", indent, key, value);
    if (chained && std::string_view(key) == "gyroscope_random_walk") text += "  model: calibrated\n";
    if (chained && std::string_view(key) == "rostopic") text += "  time_offset: 0.0\n";
  }
  common::writeFileAtomic(file.string(), text);
}

void writeKalibrImu(const fs::path& file, const KalibrImu& imu) { writeKalibrImu(file, imu, KalibrImuLayout::kImuChain); }

}  // namespace quadtrack::vio
