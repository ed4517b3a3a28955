#pragma once
// Private to dynzone_calibration's .cpp files: the two LCM messages of a calibration session,
// decoded from untrusted bytes through lcmtypes/checked_decode.hpp only, into our own types.
//  - drake.lcmt_panda_status ([drake-franka-driver], [drake-lcmtypes]): time, q, qd.
//  - bot_core.image_t: GRAY, RGB and BGR raw rows (any row_stride) and MJPEG (one JPEG per
//    message, OpenCV imdecode), converted to grey.
// Both return an empty string on success and a one-line reason otherwise; neither throws.

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string>

#include "calibration/image.hpp"

namespace dynzone::calibration::detail {

/// One robot state sample.
struct RobotStatusSample {
  std::int64_t utime_us = 0;  ///< The message's utime (host clock at publish), µs.
  Eigen::VectorXd q_rad;
  Eigen::VectorXd qd_radps;
  /// max_i |qd_i| and the joint (0-based) where it occurs.
  double max_joint_speed_radps = 0.0;
  int fastest_joint = 0;
};

/// Decodes a drake.lcmt_panda_status; `num_joints` is what the robot model expects. A different
/// type (named when lcmtypes knows its fingerprint), a different joint count or a non-finite q or
/// qd is a reason.
std::string decode_robot_status(std::span<const std::uint8_t> bytes, int num_joints, RobotStatusSample& sample);

/// Reads only the checked utime of a bot_core.image_t (full checked decode, no pixel conversion).
std::string decode_image_utime(std::span<const std::uint8_t> bytes, std::int64_t& utime_us);

/// Decodes a bot_core.image_t into a grey image. Reasons: another type, a non-positive size, a
/// row_stride shorter than a row, fewer data bytes than height rows need, an unsupported pixel
/// format (named), a JPEG that does not decode or whose size differs from width x height.
std::string decode_image(std::span<const std::uint8_t> bytes, GrayImage& image, std::int64_t& utime_us);

}  // namespace dynzone::calibration::detail
