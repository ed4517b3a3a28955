#pragma once
// Hand-eye views from a recorded calibration session: an LCM event log (lcm-logger's format,
// perception/event_log.hpp) holding the robot state as drake.lcmt_panda_status (drake-franka-driver,
// 1 kHz, channel PANDA_STATUS by default, [drake-franka-driver] in docs/references.md) and the camera's images as
// bot_core.image_t (GRAY, RGB, BGR or MJPEG; channel CAMERA by default).
//
// Pairing: each image is paired with the robot state nearest to it in time, comparing the
// messages' own utime fields (the image's exposure time and the driver's publish time, both host
// clock µs). The robot must be at rest: every state within ±max_time_offset_s of the image has
// max |qd| below max_joint_speed_radps, and one exists within that window. Otherwise the image is
// skipped with the reason (robot moving, no state near it). Images of one rest period (a maximal
// run of states at rest) show the same pose; only the last one is used, so a 30 Hz camera gives
// one view per robot pose rather than hundreds of identical, correlated ones. X_BaseFlange is the
// forward kinematics of the paired joint positions (the flange is panda_link8, 0.107 m along
// link 7's z).
//
// Errors (std::runtime_error naming the log and, where there is one, the event number and
// channel): a corrupt log (a bad sync word or impossible header inside it; a tail cut short by a
// recorder stopped mid-write is accepted and noted), no image or no state on the channels (the
// channels present are listed), a message on either channel that is not the expected type or does
// not decode (unknown fingerprint, wrong joint count, bad image size or stride, unsupported pixel
// format). Too few usable views is the caller's decision (the wizard makes it an error listing the
// skipped views).
//
// Setup-time code: allocates (one decoded image per rest period), not for a real-time loop. Every
// image is decoded once (checked) to read its utime; only the chosen ones are converted to grey.

#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "calibration/image.hpp"

namespace dynzone::calibration {

/// Forward kinematics to the flange, the only thing calibration needs from the robot model.
/// A value type; the function is thread-safe (it reads an immutable model).
struct FlangeKinematics {
  int num_joints = 0;  ///< Length of q the function accepts.
  /// X_BaseFlange for joint positions q [rad] of length num_joints.
  std::function<Eigen::Isometry3d(const Eigen::VectorXd& q_rad)> X_BaseFlange;
};

/// The arm of `urdf_path` + `params_path` (robot::load_model; data/robots/panda.*): forward
/// kinematics to robot::Model's flange, panda_link8. Throws what the loader throws, naming the file.
FlangeKinematics load_flange_kinematics(const std::filesystem::path& urdf_path, const std::filesystem::path& params_path);

/// How a calibration session's log is read.
struct RobotLogParams {
  std::string status_channel = "PANDA_STATUS";  ///< drake.lcmt_panda_status messages. [--status-channel]
  std::string image_channel = "CAMERA";         ///< bot_core.image_t messages. [--image-channel]
  double max_time_offset_s = 0.020;             ///< A state this close to the image must exist; all within it must be at rest.
  double max_joint_speed_radps = 0.02;          ///< "At rest": max_i |qd_i| below this (the driver's qd noise is ~1e-3).

  /// Throws std::invalid_argument naming the field: an empty channel, a non-positive tolerance.
  void validate() const;
};

/// One usable image with the robot pose at which it was taken.
struct RobotLogView {
  std::string name;               ///< "event N (t T s)", T from the log's first event; used in reports.
  std::int64_t event_number = 0;  ///< The image's event number in the log.
  std::int64_t utime_us = 0;      ///< The image's utime.
  GrayImage image;
  Eigen::VectorXd q_rad;  ///< The paired joint positions.
  Eigen::Isometry3d X_BaseFlange = Eigen::Isometry3d::Identity();
  double time_offset_s = 0.0;  ///< |image utime - paired state utime|.
};

/// What a log gave.
struct RobotLogViews {
  std::vector<RobotLogView> views;   ///< One per rest period with an image, in time order.
  std::vector<SkippedView> skipped;  ///< Images that could not be paired, with the reason.
  int image_events = 0;              ///< Images on the image channel.
  int status_events = 0;             ///< States on the status channel.
  int same_pose_images = 0;          ///< Earlier images of a rest period that has a later one (not used).
  std::string note;                  ///< E.g. a truncated tail; empty when nothing to say.
};

/// Reads a session from log bytes; `source` names the log in errors and view names.
RobotLogViews read_robot_log(std::span<const std::uint8_t> log, const std::string& source, const RobotLogParams& params,
                             const FlangeKinematics& kinematics);
/// Maps the file (read-only, so a multi-gigabyte session is not copied into memory), then
/// read_robot_log(); throws naming the file when it cannot be opened or mapped.
RobotLogViews read_robot_log_file(const std::filesystem::path& path, const RobotLogParams& params, const FlangeKinematics& kinematics);

}  // namespace dynzone::calibration
