#pragma once
// Kalibr's calibration files, as VINS-Fusion and OpenVINS users calibrate a rig:
// camchain-imucam.yaml (the cameras: cam0, cam1, ..., each with T_cam_imu, a pinhole model
// with radtan or equidistant distortion, its resolution and time shift) and imu.yaml (the
// IMU's four continuous-time noise densities and its rate).
//
// Frames: Kalibr's files have no body frame; the body frame they are read into is the
// IMU's (T_body_cam = T_cam_imu⁻¹, T_body_imu = identity). The writers take the cameras and
// the IMU in any body frame: T_cam_imu = T_body_cam⁻¹ · T_body_imu.
//
// Reading checks every key: a missing key, a wrong length, a non-finite number, a T_cam_imu
// that is not a rigid transform within 1e-6, a T_cn_cnm1 that disagrees with the T_cam_imu's
// by more than 1e-6, a camera model other than pinhole, cameras not named cam0, cam1, ...
// without gaps: each a common::InputError naming the file, the key and its line.
//
// Unknown keys are ignored, with a warning naming the file, the line and the key: Kalibr's
// files are written by other tools that add their own (OpenVINS's IMU intrinsics Tw, Ta, ...,
// a rolling shutter's line_delay), and refusing a calibration a user cannot edit easily helps
// no one; a misspelt optional key then shows in the warnings. The keys read, optional ones
// included: cam_overlaps, T_cn_cnm1, timeshift_cam_imu, rostopic; T_i_b, model, time_offset.
//
// The camera rate: a camchain has none, so KalibrCamera::camera.rate_hz is 0 ("unknown",
// which EurocCamera::isValid accepts and the VIO never reads; a reader of the data that
// knows the rate may set it).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vio/euroc_dataset.hpp"

namespace quadtrack::vio {

/// One camera of a Kalibr camchain-imucam.yaml; the body frame is the IMU's (T_body_cam = T_cam_imu⁻¹).
struct KalibrCamera {
  EurocCamera camera;    ///< name camN, rate_hz 0 (unknown), comment naming the source
  std::string rostopic;  ///< empty when the file has none (EuRoC's /camN/image_raw is then usual)
};

/// A Kalibr camchain-imucam.yaml: cam0, cam1, ... in order.
struct KalibrCameraChain {
  std::vector<KalibrCamera> cameras;
};

/// A Kalibr imu.yaml (with or without the top-level `imu0:` key).
struct KalibrImu {
  EurocImu imu;          ///< T_body_imu identity (the body frame is the IMU's)
  std::string rostopic;
};

/// How writeKalibrImu lays the IMU out.
enum class KalibrImuLayout {
  /// Under a top-level `imu0:` with T_i_b, model and time_offset: Kalibr's imu-camchain
  /// output and OpenVINS's kalibr_imu_chain.yaml.
  kImuChain,
  /// The keys at the top level: the imu.yaml kalibr_calibrate_imu_camera --imu takes.
  kFlat,
};

/// Reads a camchain-imucam.yaml; unknown keys are ignored with a warning on stderr. Throws
/// common::InputError naming the file, the key and its line for anything malformed.
KalibrCameraChain readKalibrCameraChain(const std::filesystem::path& file);
/// The same, the warnings about ignored keys ("file:line: key 'cam0.x' ignored ...")
/// appended to *warnings instead of printed.
KalibrCameraChain readKalibrCameraChain(const std::filesystem::path& file, std::vector<std::string>* warnings);

/// Reads an imu.yaml (flat, or under `imu0:`); unknown keys are ignored with a warning on
/// stderr. T_i_b must be the identity and time_offset 0 (the reference IMU, whose frame and
/// clock the camchain refers to). Throws common::InputError as readKalibrCameraChain does.
KalibrImu readKalibrImu(const std::filesystem::path& file);
/// The same, the warnings appended to *warnings instead of printed.
KalibrImu readKalibrImu(const std::filesystem::path& file, std::vector<std::string>* warnings);

/// Writes the chain as Kalibr does (17 significant digits), its cameras' body frame taken as
/// the IMU's (T_cam_imu = T_body_cam⁻¹). Throws common::InputError for an invalid camera or
/// an unwritable file.
void writeKalibrCameraChain(const std::filesystem::path& file, const KalibrCameraChain& chain);
/// The same with the cameras in a body frame where the IMU is at T_body_imu:
/// T_cam_imu = T_body_cam⁻¹ · T_body_imu (EuRoC's sensor.yaml T_BS of the camera and the IMU).
void writeKalibrCameraChain(const std::filesystem::path& file, const KalibrCameraChain& chain,
                            const Eigen::Isometry3d& T_body_imu);

/// Writes the IMU under `imu0:` (Kalibr's output, OpenVINS's input), T_i_b the identity: its
/// T_body_imu belongs in the camchain (writeKalibrCameraChain's T_body_imu). Throws
/// common::InputError for an invalid IMU or an unwritable file.
void writeKalibrImu(const std::filesystem::path& file, const KalibrImu& imu);
/// The same in the given layout.
void writeKalibrImu(const std::filesystem::path& file, const KalibrImu& imu, KalibrImuLayout layout);

}  // namespace quadtrack::vio
