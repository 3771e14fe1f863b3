#include "vio/euroc_dataset.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/validation.hpp"
#include "common/yaml_reader.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxSensorYamlBytes = 1 << 16;
// IMU and ground-truth CSVs of long sequences are large (EuRoC's: a few MB).
constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;
// The largest image side read from a sensor.yaml (as Kalibr's reader allows).
constexpr double kMaxResolution = 16384.0;

bool isRigid(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  return T.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

// ---- writing ---------------------------------------------------------------------------

std::string matrixYaml(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix();
  std::string rows;
  for (int r = 0; r < 4; ++r) {
    rows += fmt::format("{}{:.17g}, {:.17g}, {:.17g}, {:.17g}", r == 0 ? "" : ",\n         ", M(r, 0), M(r, 1), M(r, 2),
                        M(r, 3));
  }
  return fmt::format("T_BS:\n  cols: 4\n  rows: 4\n  data: [{}]\n", rows);
}

// The four distortion_coefficients of the camera's model: k1, k2, p1, p2 (radial-tangential)
// or k1, k2, k3, k4 (equidistant), as OpenVINS and Basalt read them.
std::array<double, 4> distortionCoefficients(const common::PinholeCamera& k) {
  if (k.distortion_model == common::DistortionModel::kEquidistant) return {k.k1, k.k2, k.k3, k.k4};
  return {k.k1, k.k2, k.p1, k.p2};
}

// "%YAML:1.0" first: OpenCV's FileStorage, which OpenVINS and VINS-Fusion read these with,
// requires it (our reader skips it).
std::string cameraYaml(const EurocCamera& c) {
  const common::PinholeCamera& k = c.intrinsics;
  const std::array<double, 4> d = distortionCoefficients(k);
  return fmt::format(
      "%YAML:1.0\nsensor_type: camera\ncomment: {}\n{}rate_hz: {:.17g}\nresolution: [{}, {}]\ncamera_model: pinhole\n"
      "intrinsics: [{:.17g}, {:.17g}, {:.17g}, {:.17g}] # fu, fv, cu, cv\ndistortion_model: {}\n"
      "distortion_coefficients: [{:.17g}, {:.17g}, {:.17g}, {:.17g}]\n",
      c.comment.empty() ? "quadtrack camera" : c.comment, matrixYaml(c.T_body_cam), c.rate_hz, c.width, c.height, k.fx,
      k.fy, k.cx, k.cy, common::distortionModelName(k.distortion_model), d[0], d[1], d[2], d[3]) +
         (c.timeshift_cam_imu_s != 0.0 ? fmt::format("timeshift_cam_imu: {:.17g}\n", c.timeshift_cam_imu_s) : "");
}

std::string imuYaml(const EurocImu& imu) {
  return fmt::format(
      "%YAML:1.0\nsensor_type: imu\ncomment: {}\n{}rate_hz: {:.17g}\n"
      "gyroscope_noise_density: {:.17g}     # [ rad / s / sqrt(Hz) ]\n"
      "gyroscope_random_walk: {:.17g}       # [ rad / s^2 / sqrt(Hz) ]\n"
      "accelerometer_noise_density: {:.17g} # [ m / s^2 / sqrt(Hz) ]\n"
      "accelerometer_random_walk: {:.17g}   # [ m / s^3 / sqrt(Hz) ]\n",
      imu.comment.empty() ? "quadtrack IMU" : imu.comment, matrixYaml(imu.T_body_imu), imu.rate_hz,
      imu.gyroscope_noise_density, imu.gyroscope_random_walk, imu.accelerometer_noise_density,
      imu.accelerometer_random_walk);
}

std::string groundTruthYaml() {
  return "%YAML:1.0\nsensor_type: visual-inertial\ncomment: quadtrack simulator ground truth of the body frame\n" +
         matrixYaml(Eigen::Isometry3d::Identity());
}

void createFolder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw common::InputError(fmt::format("{}: cannot create the folder: {}", folder.string(), ec.message()));
}

// ---- reading ---------------------------------------------------------------------------

// The YAML of a sensor.yaml, with OpenCV's "%YAML:1.0" line (not YAML 1.2) blanked so
// that line numbers in errors stay those of the file.
common::YamlMap readSensorYaml(const fs::path& file) {
  std::string text = common::readFile(file.string(), kMaxSensorYamlBytes);
  if (text.rfind("%YAML:", 0) == 0) text[0] = '#';
  return common::parseYamlDocument(text, file.string());
}

Eigen::Isometry3d readTransform(common::YamlMap& map) {
  const common::YamlValue value = map.required("T_BS");
  common::YamlMap t = value.asMap();
  const std::int64_t rows = t.required("rows").asInt64();
  const std::int64_t cols = t.required("cols").asInt64();
  const common::YamlValue data_value = t.required("data");
  const std::vector<common::YamlValue> data = data_value.asSequence();
  t.finish();
  if (rows != 4 || cols != 4 || data.size() != 16) data_value.fail("expected a 4 × 4 matrix (16 numbers)");
  Eigen::Matrix4d M;
  for (int k = 0; k < 16; ++k) M(k / 4, k % 4) = data[static_cast<std::size_t>(k)].asDouble();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = M.topLeftCorner<3, 3>();
  T.translation() = M.topRightCorner<3, 1>();
  if (!isRigid(T) || (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) value.fail("not a rigid transform");
  return T;
}

std::vector<double> readNumbers(common::YamlMap& map, const std::string& key, std::size_t count) {
  const common::YamlValue value = map.required(key);
  const std::vector<common::YamlValue> items = value.asSequence();
  if (items.size() != count) value.fail(fmt::format("expected {} numbers, got {}", count, items.size()));
  std::vector<double> numbers;
  for (const common::YamlValue& item : items) numbers.push_back(item.asDouble());
  return numbers;
}

// Keys EuRoC and Kalibr files carry that quadtrack does not use.
void consumeOptional(common::YamlMap& map, std::initializer_list<const char*> keys) {
  for (const char* key : keys) (void)map.optional(key);
}

EurocCamera readCamera(const fs::path& folder, const std::string& name) {
  const fs::path file = folder / "sensor.yaml";
  common::YamlMap map = readSensorYaml(file);
  EurocCamera c;
  c.name = name;
  if (const auto comment = map.optional("comment")) c.comment = comment->asString();
  consumeOptional(map, {"sensor_type"});
  c.T_body_cam = readTransform(map);
  c.rate_hz = map.required("rate_hz").asDouble();
  // Whole pixels, checked before the conversion to int: a double beyond int's range made it
  // undefined (fuzz_euroc_dataset: resolution [1e300, 480]), and 480.5 read as 480.
  const common::YamlValue resolution_value = map.required("resolution");
  const std::vector<common::YamlValue> resolution = resolution_value.asSequence();
  if (resolution.size() != 2) resolution_value.fail(fmt::format("expected [width, height], got {} numbers", resolution.size()));
  const auto pixels = [](const common::YamlValue& value) {
    const double number = value.asDouble();
    if (!(number >= 1.0 && number <= kMaxResolution && number == std::floor(number))) {
      value.fail(fmt::format("expected a whole number of pixels in [1, {:g}], got {:g}", kMaxResolution, number));
    }
    return static_cast<int>(number);
  };
  c.width = pixels(resolution[0]);
  c.height = pixels(resolution[1]);
  const common::YamlValue model = map.required("camera_model");
  if (model.asString() != "pinhole") model.fail("only camera_model: pinhole is supported");
  const std::vector<double> k = readNumbers(map, "intrinsics", 4);
  c.intrinsics.fx = k[0], c.intrinsics.fy = k[1], c.intrinsics.cx = k[2], c.intrinsics.cy = k[3];
  const common::YamlValue distortion_model = map.required("distortion_model");
  const std::string model_name = distortion_model.asString();
  if (model_name != "radial-tangential" && model_name != "equidistant") {
    distortion_model.fail("expected radial-tangential or equidistant");
  }
  const std::vector<double> d = readNumbers(map, "distortion_coefficients", 4);
  if (model_name == "equidistant") {
    c.intrinsics.distortion_model = common::DistortionModel::kEquidistant;
    c.intrinsics.k1 = d[0], c.intrinsics.k2 = d[1], c.intrinsics.k3 = d[2], c.intrinsics.k4 = d[3];
  } else {
    c.intrinsics.k1 = d[0], c.intrinsics.k2 = d[1], c.intrinsics.p1 = d[2], c.intrinsics.p2 = d[3];
  }
  if (const auto shift = map.optional("timeshift_cam_imu")) c.timeshift_cam_imu_s = shift->asDouble();
  map.finish();
  std::string error;
  if (!c.isValid(&error)) throw common::InputError(fmt::format("{}: {}", file.string(), error));
  return c;
}

EurocImu readImu(const fs::path& folder) {
  const fs::path file = folder / "sensor.yaml";
  common::YamlMap map = readSensorYaml(file);
  EurocImu imu;
  if (const auto comment = map.optional("comment")) imu.comment = comment->asString();
  consumeOptional(map, {"sensor_type"});
  imu.T_body_imu = readTransform(map);
  imu.rate_hz = map.required("rate_hz").asDouble();
  imu.gyroscope_noise_density = map.required("gyroscope_noise_density").asDouble();
  imu.gyroscope_random_walk = map.required("gyroscope_random_walk").asDouble();
  imu.accelerometer_noise_density = map.required("accelerometer_noise_density").asDouble();
  imu.accelerometer_random_walk = map.required("accelerometer_random_walk").asDouble();
  map.finish();
  std::string error;
  if (!imu.isValid(&error)) throw common::InputError(fmt::format("{}: {}", file.string(), error));
  return imu;
}

// Splits a CSV data line into fields (no quoting in these files); spaces after commas
// are allowed, as EuRoC's ground truth has them.
std::vector<std::string_view> splitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string_view field = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!field.empty() && (field.front() == ' ' || field.front() == '\t')) field.remove_prefix(1);
    while (!field.empty() && (field.back() == ' ' || field.back() == '\t' || field.back() == '\r')) field.remove_suffix(1);
    fields.push_back(field);
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// Calls row(fields, line_number) for each data line (comments '#' and blank lines skipped).
template <typename RowHandler>
void forEachCsvRow(const fs::path& file, std::size_t expected_fields, RowHandler row) {
  const std::string text = common::readFile(file.string(), kMaxCsvBytes);
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line(text.data() + start, end - start);
    ++line_number;
    start = end + 1;
    if (line.empty() || line.front() == '#' || line == "\r") continue;
    const std::vector<std::string_view> fields = splitFields(line);
    if (fields.size() != expected_fields) {
      throw common::InputError(
          fmt::format("{}:{}: expected {} comma-separated fields, got {}", file.string(), line_number, expected_fields, fields.size()));
    }
    row(fields, line_number);
  }
}

template <typename Number>
Number parseField(std::string_view field, const fs::path& file, std::size_t line, std::size_t column) {
  Number value{};
  const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (error != std::errc() || end != field.data() + field.size()) {
    throw common::InputError(fmt::format("{}:{}: field {} is not a number: '{}'", file.string(), line, column + 1, field));
  }
  if constexpr (std::is_floating_point_v<Number>) {
    if (!std::isfinite(value)) throw common::InputError(fmt::format("{}:{}: field {} is not finite", file.string(), line, column + 1));
  }
  return value;
}

// Times must increase strictly down a stream.
void checkIncreasing(std::int64_t previous, std::int64_t t_ns, bool first, const fs::path& file, std::size_t line) {
  if (!first && t_ns <= previous) {
    throw common::InputError(fmt::format("{}:{}: timestamp {} does not increase (previous {})", file.string(), line, t_ns, previous));
  }
}

Eigen::Vector3d parseVector3(const std::vector<std::string_view>& f, std::size_t first, const fs::path& file, std::size_t line) {
  return {parseField<double>(f[first], file, line, first), parseField<double>(f[first + 1], file, line, first + 1),
          parseField<double>(f[first + 2], file, line, first + 2)};
}

std::vector<common::ImuSample> readImuSamples(const fs::path& file) {
  std::vector<common::ImuSample> samples;
  forEachCsvRow(file, 7, [&](const std::vector<std::string_view>& f, std::size_t line) {
    common::ImuSample s;
    s.t_ns = parseField<std::int64_t>(f[0], file, line, 0);
    checkIncreasing(samples.empty() ? 0 : samples.back().t_ns, s.t_ns, samples.empty(), file, line);
    s.gyro_imu = parseVector3(f, 1, file, line);
    s.accel_imu = parseVector3(f, 4, file, line);
    samples.push_back(s);
  });
  return samples;
}

}  // namespace

std::vector<GroundTruthState> readEurocGroundTruth(const fs::path& file) {
  std::vector<GroundTruthState> states;
  forEachCsvRow(file, 17, [&](const std::vector<std::string_view>& f, std::size_t line) {
    GroundTruthState s;
    s.t_ns = parseField<std::int64_t>(f[0], file, line, 0);
    checkIncreasing(states.empty() ? 0 : states.back().t_ns, s.t_ns, states.empty(), file, line);
    s.p_world_body = parseVector3(f, 1, file, line);
    const Eigen::Vector4d q(parseField<double>(f[4], file, line, 4), parseField<double>(f[5], file, line, 5),
                            parseField<double>(f[6], file, line, 6), parseField<double>(f[7], file, line, 7));
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw common::InputError(fmt::format("{}:{}: the quaternion is not a unit quaternion (norm {})", file.string(), line, q.norm()));
    }
    s.q_world_body = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    s.v_world = parseVector3(f, 8, file, line);
    s.gyroscope_bias = parseVector3(f, 11, file, line);
    s.accelerometer_bias = parseVector3(f, 14, file, line);
    states.push_back(s);
  });
  return states;
}

namespace {

std::vector<EurocImage> readImageList(const fs::path& folder, std::size_t& missing) {
  const fs::path file = folder / "data.csv";
  std::vector<EurocImage> images;
  missing = 0;
  forEachCsvRow(file, 2, [&](const std::vector<std::string_view>& f, std::size_t line) {
    EurocImage image;
    image.t_ns = parseField<std::int64_t>(f[0], file, line, 0);
    checkIncreasing(images.empty() ? 0 : images.back().t_ns, image.t_ns, images.empty(), file, line);
    image.path = folder / "data" / std::string(f[1]);
    std::error_code ec;
    if (!fs::is_regular_file(image.path, ec)) {
      ++missing;
      return;
    }
    images.push_back(image);
  });
  return images;
}

}  // namespace

bool EurocCamera::isValid(std::string* error) const {
  if (name.empty() || name.find('/') != std::string::npos) return common::reportInvalid(error, "camera name must be a folder name");
  if (width <= 0 || height <= 0) return common::reportInvalid(error, "camera resolution must be positive");
  // 0: unknown (a Kalibr camchain has no rate); nothing in the VIO reads it.
  if (!(rate_hz >= 0.0) || !std::isfinite(rate_hz)) return common::reportInvalid(error, "camera rate_hz must be >= 0 (0: unknown)");
  if (!isRigid(T_body_cam)) return common::reportInvalid(error, "camera T_BS must be a rigid transform");
  if (!(std::abs(timeshift_cam_imu_s) <= 0.1)) return common::reportInvalid(error, "camera timeshift_cam_imu must be in [-0.1, 0.1] s");
  return intrinsics.isValid(error);
}

bool EurocImu::isValid(std::string* error) const {
  const double densities[] = {gyroscope_noise_density, gyroscope_random_walk, accelerometer_noise_density,
                              accelerometer_random_walk};
  for (const double d : densities) {
    if (!(d >= 0.0) || !std::isfinite(d)) return common::reportInvalid(error, "IMU noise densities must be finite and >= 0");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return common::reportInvalid(error, "IMU rate_hz must be > 0");
  if (!isRigid(T_body_imu)) return common::reportInvalid(error, "IMU T_BS must be a rigid transform");
  return true;
}

EurocDataset readEurocDataset(const fs::path& folder) {
  const fs::path mav0 = folder / "mav0";
  std::error_code ec;
  if (!fs::is_directory(mav0, ec)) throw common::InputError(fmt::format("{}: no mav0 folder (not a EuRoC dataset)", folder.string()));
  EurocDataset dataset;
  dataset.folder = folder;
  for (int k = 0; fs::is_directory(mav0 / fmt::format("cam{}", k), ec); ++k) {
    const std::string name = fmt::format("cam{}", k);
    dataset.cameras.push_back(readCamera(mav0 / name, name));
    std::size_t missing = 0;
    dataset.images.push_back(readImageList(mav0 / name, missing));
    dataset.missing_images.push_back(missing);
  }
  dataset.imu = readImu(mav0 / "imu0");
  dataset.imu_samples = readImuSamples(mav0 / "imu0" / "data.csv");
  const fs::path truth = mav0 / "state_groundtruth_estimate0" / "data.csv";
  if (fs::is_regular_file(truth, ec)) dataset.ground_truth = readEurocGroundTruth(truth);
  return dataset;
}

common::GrayImage loadEurocImage(const EurocImage& image) {
  const cv::Mat mat = cv::imread(image.path.string(), cv::IMREAD_GRAYSCALE);
  if (mat.empty()) throw common::InputError(fmt::format("{}: not a readable image", image.path.string()));
  common::GrayImage grey(mat.cols, mat.rows);
  for (int r = 0; r < mat.rows; ++r) std::copy_n(mat.ptr<std::uint8_t>(r), mat.cols, grey.data() + static_cast<std::size_t>(r) * mat.cols);
  return grey;
}

common::GrayImage loadDatasetImage(const EurocDataset& dataset, std::size_t camera, std::size_t index) {
  if (dataset.image_source) return dataset.image_source->load(camera, index);
  return loadEurocImage(dataset.images.at(camera).at(index));
}

// One CSV file being appended to, and the last time written to it.
struct EurocWriter::Stream {
  fs::path path;
  std::ofstream out;
  std::int64_t last_t_ns = 0;
  std::size_t rows = 0;

  Stream(fs::path file, const std::string& header) : path(std::move(file)), out(path, std::ios::binary | std::ios::trunc) {
    if (!out) throw common::InputError(fmt::format("{}: cannot write", path.string()));
    out << header << '\n' << std::flush;
  }
  void checkTime(std::int64_t t_ns) const {
    if (rows > 0 && t_ns <= last_t_ns) {
      throw std::invalid_argument(fmt::format("{}: timestamp {} does not increase (previous {})", path.string(), t_ns, last_t_ns));
    }
  }
  void append(std::int64_t t_ns, const std::string& line) {
    out << line << '\n' << std::flush;
    if (!out) throw common::InputError(fmt::format("{}: write failed", path.string()));
    last_t_ns = t_ns;
    ++rows;
  }
};

EurocWriter::EurocWriter(const fs::path& folder, std::vector<EurocCamera> cameras, EurocImu imu)
    : mav0_(folder / "mav0"), cameras_(std::move(cameras)) {
  std::string error;
  for (const EurocCamera& camera : cameras_) {
    if (!camera.isValid(&error)) throw common::InputError(fmt::format("camera {}: {}", camera.name, error));
  }
  if (!imu.isValid(&error)) throw common::InputError("imu: " + error);
  for (const EurocCamera& camera : cameras_) {
    createFolder(mav0_ / camera.name / "data");
    common::writeFileAtomic((mav0_ / camera.name / "sensor.yaml").string(), cameraYaml(camera));
    camera_streams_.push_back(std::make_unique<Stream>(mav0_ / camera.name / "data.csv", "#timestamp [ns],filename"));
  }
  createFolder(mav0_ / "imu0");
  common::writeFileAtomic((mav0_ / "imu0" / "sensor.yaml").string(), imuYaml(imu));
  imu_stream_ = std::make_unique<Stream>(
      mav0_ / "imu0" / "data.csv",
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
      "a_RS_S_z [m s^-2]");
  createFolder(mav0_ / "state_groundtruth_estimate0");
  common::writeFileAtomic((mav0_ / "state_groundtruth_estimate0" / "sensor.yaml").string(), groundTruthYaml());
  ground_truth_stream_ = std::make_unique<Stream>(mav0_ / "state_groundtruth_estimate0" / "data.csv",
                                                  "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                                                  "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m "
                                                  "s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
                                                  "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]");
}

EurocWriter::~EurocWriter() = default;

void EurocWriter::addImage(std::size_t camera, std::int64_t t_ns, const common::GrayImage& image) {
  Stream& stream = *camera_streams_.at(camera);
  stream.checkTime(t_ns);
  const EurocCamera& calibration = cameras_[camera];
  if (image.width != calibration.width || image.height != calibration.height) {
    throw std::invalid_argument(fmt::format("{}: image is {} × {}, the calibration says {} × {}", calibration.name,
                                            image.width, image.height, calibration.width, calibration.height));
  }
  const std::string name = fmt::format("{}.png", t_ns);
  const cv::Mat mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
  const fs::path file = mav0_ / calibration.name / "data" / name;
  if (!cv::imwrite(file.string(), mat)) throw common::InputError(fmt::format("{}: cannot write the image", file.string()));
  stream.append(t_ns, fmt::format("{},{}", t_ns, name));
}

void EurocWriter::addImu(const common::ImuSample& s) {
  imu_stream_->checkTime(s.t_ns);
  imu_stream_->append(s.t_ns, fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", s.t_ns, s.gyro_imu.x(),
                                          s.gyro_imu.y(), s.gyro_imu.z(), s.accel_imu.x(), s.accel_imu.y(), s.accel_imu.z()));
}

void EurocWriter::addGroundTruth(const GroundTruthState& s) {
  ground_truth_stream_->checkTime(s.t_ns);
  const Eigen::Quaterniond& q = s.q_world_body;
  ground_truth_stream_->append(
      s.t_ns, fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
                          "{:.17g},{:.17g},{:.17g}",
                          s.t_ns, s.p_world_body.x(), s.p_world_body.y(), s.p_world_body.z(), q.w(), q.x(), q.y(), q.z(),
                          s.v_world.x(), s.v_world.y(), s.v_world.z(), s.gyroscope_bias.x(), s.gyroscope_bias.y(),
                          s.gyroscope_bias.z(), s.accelerometer_bias.x(), s.accelerometer_bias.y(), s.accelerometer_bias.z()));
}

std::size_t EurocWriter::imagesWritten(std::size_t camera) const { return camera_streams_.at(camera)->rows; }

}  // namespace quadtrack::vio
