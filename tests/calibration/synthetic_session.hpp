#pragma once
// Test support: a synthetic hand-eye calibration session as an LCM event log, the ground truth for
// the --robot-log and --live paths. The robot (the shipped Panda model) visits joint
// configurations chosen so that a 2x2 tag board on its flange faces a fixed camera; at each it
// rests, between them it moves on a cosine blend in joint space. drake.lcmt_panda_status carries
// q and qd at status_rate_hz (with joint noise), bot_core.image_t the board rendered through the
// known camera (synthetic_scene.hpp: blur, sensor noise) at the true flange pose.
//
// Oracle: X_BaseCamera and X_FlangeBoard are chosen first; images come from the true joint
// positions, statuses report them with noise, so the log path must give X_BaseCamera back.

#include "tests/support/error_of.hpp"
#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "calibration/board.hpp"
#include "calibration/camera_intrinsics.hpp"
#include "calibration/image.hpp"
#include "robot/model.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration::testing {

enum class PixelFormat { kGray, kRgb, kBgr, kMjpeg };

struct SessionSpec {
  int poses = 15;
  std::uint32_t seed = 1;
  CameraIntrinsics camera = hd_camera();
  double camera_distance_m = 1.0;  ///< Camera to board at the nominal configuration.
  std::string status_channel = "PANDA_STATUS";
  std::string image_channel = "CAMERA";
  double status_rate_hz = 1000.0;
  double rest_s = 0.6;             ///< Each rest period.
  double move_s = 0.4;             ///< Each motion between rests.
  double image_period_s = 0.0;     ///< > 0: images every this long during rests; 0: one at the end of each rest.
  bool image_while_moving = true;  ///< One image in the middle of each motion (must be skipped).
  PixelFormat format = PixelFormat::kGray;
  double q_offset_noise_rad = 1e-4;  ///< Per-rest offset of the reported q (repeatability, elasticity).
  double q_noise_rad = 1e-5;         ///< White noise of every reported q.
  double qd_noise_radps = 1e-3;      ///< White noise of every reported qd.
  std::int64_t start_utime_us = 1'765'000'000'000'000;
};

/// One log event.
struct SessionEvent {
  std::int64_t timestamp_us = 0;
  std::string channel;
  std::vector<std::uint8_t> data;
};

struct SyntheticSession {
  Eigen::Isometry3d X_BaseCamera;
  Eigen::Isometry3d X_FlangeBoard;
  TagBoard board;
  CameraIntrinsics camera;
  std::vector<robot::Vector7d> q_rest_rad;           ///< True configurations, one per pose.
  std::vector<Eigen::Isometry3d> X_BaseFlange_true;  ///< Their flange poses.
  std::vector<SessionEvent> events;                  ///< Time order.

  /// The events in the LCM log format.
  std::vector<std::uint8_t> log_bytes() const;
};

SyntheticSession make_synthetic_session(const SessionSpec& spec);

/// Encoders for hand-made messages in tests (the generated encode; never used to decode).
std::vector<std::uint8_t> encode_status(std::int64_t utime_us, const robot::Vector7d& q_rad, const robot::Vector7d& qd_radps,
                                        int num_joints = robot::kNumJoints);
std::vector<std::uint8_t> encode_image(std::int64_t utime_us, const GrayImage& image, PixelFormat format);
/// An image_t with the given header fields and data, for malformed-image tests.
std::vector<std::uint8_t> encode_raw_image(std::int64_t utime_us, int width, int height, int row_stride, int pixelformat,
                                           const std::vector<std::uint8_t>& data);

/// An empty folder under the build tree's calibration_test_tmp/.
std::filesystem::path fresh_test_dir(const std::string& name);
/// camera.yaml (camera_info) in `dir` with these intrinsics; returns its path.
std::filesystem::path write_camera_yaml(const std::filesystem::path& dir, const CameraIntrinsics& camera);
/// The what() of the exception `f` throws, or "" when it does not throw.
using dynzone::test::error_of;

}  // namespace dynzone::calibration::testing
