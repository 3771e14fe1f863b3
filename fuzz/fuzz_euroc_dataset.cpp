// vio::readEurocDataset, the only reader of an ASL folder's sensor.yaml files and its
// cam0/data.csv and imu0/data.csv: a folder of fixed valid files in the scratch folder, of
// which the input's first byte (mod 4) picks the one that holds the rest of the input, the
// valid file put back afterwards. Documented error: common::InputError.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "vio/euroc_dataset.hpp"

namespace {

constexpr std::string_view kCameraYaml = R"(%YAML:1.0
sensor_type: camera
comment: quadtrack simulated camera
T_BS:
  cols: 4
  rows: 4
  data: [0, 0, 1, 0.08,
         -1, 0, 0, 0.025,
         0, -1, 0, 0,
         0, 0, 0, 1]
rate_hz: 30
resolution: [640, 480]
camera_model: pinhole
intrinsics: [381.6, 382.9, 319.5, 239.0] # fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [0, 0, 0, 0]
timeshift_cam_imu: -0.003
)";

constexpr std::string_view kImageCsv = "#timestamp [ns],filename\n1003000000,1003000000.png\n1036333333,1036333333.png\n";

constexpr std::string_view kImuYaml = R"(%YAML:1.0
sensor_type: imu
comment: quadtrack simulated IMU
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0,
         0, 1, 0, 0,
         0, 0, 1, 0,
         0, 0, 0, 1]
rate_hz: 200
gyroscope_noise_density: 0.000244     # [ rad / s / sqrt(Hz) ]
gyroscope_random_walk: 3.0e-05       # [ rad / s^2 / sqrt(Hz) ]
accelerometer_noise_density: 0.00147 # [ m / s^2 / sqrt(Hz) ]
accelerometer_random_walk: 0.0045   # [ m / s^3 / sqrt(Hz) ]
)";

constexpr std::string_view kImuCsv =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
    "a_RS_S_z [m s^-2]\n"
    "1000000000,-0.014,-0.112,0.047,-0.489,0.394,10.39\n"
    "1005000000,0.027,0.088,-0.020,-0.254,-0.362,9.05\n";

struct DatasetFile {
  const char* path;  // under the dataset folder
  std::string_view valid;
};

constexpr std::array<DatasetFile, 4> kFiles = {{{"dataset/mav0/cam0/sensor.yaml", kCameraYaml},
                                                {"dataset/mav0/cam0/data.csv", kImageCsv},
                                                {"dataset/mav0/imu0/sensor.yaml", kImuYaml},
                                                {"dataset/mav0/imu0/data.csv", kImuCsv}}};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const DatasetFile& file : kFiles) quadtrack::fuzz::writeScratchFile(file.path, file.valid);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const DatasetFile& file = kFiles[data[0] % kFiles.size()];
  quadtrack::fuzz::writeScratchFile(file.path, quadtrack::fuzz::asText(data + 1, size - 1));
  try {
    (void)quadtrack::vio::readEurocDataset(quadtrack::fuzz::scratchFolder() / "dataset");
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  quadtrack::fuzz::writeScratchFile(file.path, file.valid);
  return 0;
}
