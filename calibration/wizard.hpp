#pragma once
// The calibration wizard behind `dynzone calibrate wizard` and `dynzone calibrate extrinsics`:
// intrinsics (read or calibrated now), then X_BaseCamera by a tag at a measured pose or by
// eye-to-hand calibration, then one calibration file for `live` and the overlay renderer.
//
// Interactive mode walks a person through it at the terminal: it asks for what the flags did not
// give, reports on every view (tags found, their size in the image, reprojection error), on the
// diversity of the robot poses (largest rotation, spread of rotation axes, which axis to rotate
// about next), says when enough views are in, and ends with the expected position error at the
// workspace distance — the value the supervisor adds to ξ. Non-interactive mode takes everything
// from the configuration (flags and files) and fails with the missing flag's name instead of asking.
//
// Hand-eye views come from one of three sources: image files with a robot pose file (--images,
// --poses); a recorded calibration session, an LCM log of robot states and camera images
// (--robot-log, robot_log.hpp); or the live LCM bus (--live, live_feed.hpp). Live, the wizard
// shows the newest robot state and tag detection about once a second and takes a view when the
// person presses Enter (interactive) or by itself (--auto-capture) once the robot has been at rest
// for capture_rest_s with the board detected; one view per rest period, so the robot must move
// between views. It stops at "enough views" (auto), at 'done' (interactive), or when the bus is
// silent for live_timeout_s (an error with fewer than min_views views).
//
// The streams are parameters so tests drive the interactive mode with a script of answers.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

#include "calibration/calibration_file.hpp"
#include "calibration/extrinsics.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/robot_log.hpp"
#include "calibration/tag_detector.hpp"

namespace dynzone::calibration {

/// Everything the wizard needs. Unset optionals are asked for (interactive) or are an error naming
/// the flag (non-interactive); the flag names are in brackets.
struct WizardConfig {
  bool interactive = true;

  // Intrinsics: a camera_info file, or a folder of board images to calibrate from now.
  std::optional<std::filesystem::path> intrinsics_file;    ///< [--intrinsics]
  std::optional<std::filesystem::path> intrinsics_images;  ///< [--intrinsics-images]
  std::optional<std::string> intrinsics_board;             ///< [--intrinsics-board], e.g. chessboard:9x6:0.025
  std::optional<std::filesystem::path> intrinsics_out;     ///< [--intrinsics-out]: also write the camera_info file.
  IntrinsicsParams intrinsics_params;

  // Extrinsics.
  std::optional<std::string> method;  ///< [--method] "target" or "handeye".
  std::optional<std::string> board;   ///< [--board] tag:ID:SIZE_M or taggrid:…
  TagDetectorParams detector = [] {   ///< [--family, --decimate, …]; full resolution by default.
    TagDetectorParams p;
    p.decimate = 1.0;
    return p;
  }();
  std::optional<std::string> target_pose;          ///< [--target-pose] X_BaseBoard "x y z qw qx qy qz".
  KnownTargetParams target;                        ///< [--target-sigma-m, --target-sigma-deg]
  std::optional<std::filesystem::path> images;     ///< [--images] folder of extrinsics views.
  std::optional<std::filesystem::path> poses;      ///< [--poses] robot pose file (hand-eye).
  std::optional<std::filesystem::path> robot_log;  ///< [--robot-log] calibration session log (hand-eye).
  /// [--status-channel, --image-channel]; also the live channels and at-rest threshold.
  RobotLogParams robot_log_params;
  bool live = false;             ///< [--live] views from the LCM bus (hand-eye).
  std::string lcm_url;           ///< [--lcm-url]; empty = liblcm's default.
  bool auto_capture = false;     ///< [--auto-capture] live: take views without Enter.
  double capture_rest_s = 1.0;   ///< [--rest-time-s] live: at rest this long before a view.
  double live_timeout_s = 10.0;  ///< [--live-timeout-s] live: bus silent this long ends capture.
  /// Forward kinematics for --robot-log and --live; the app sets it from data/robots/panda.*.
  FlangeKinematics flange_kinematics;
  /// Live, interactive: true when a line can be read from `in` without blocking (the app polls
  /// stdin). Unset: `in`'s buffered characters decide (string streams in tests).
  std::function<bool()> input_ready;
  HandEyeParams hand_eye;                       ///< [--handeye-method]
  int recommended_hand_eye_views = 12;          ///< "Enough views" needs this many …
  double recommended_rotation_rad = 0.5236;     ///< … a largest relative rotation of 30° …
  double recommended_axis_spread_rad = 0.5236;  ///< … and an axis spread of 30°.
  int recommended_target_views = 3;             ///< Images of a fixed target averaged for (a).
  std::optional<double> workspace_distance_m;   ///< [--workspace-distance-m]; default ‖p_BaseCamera‖ + r_ws.
  std::optional<std::filesystem::path> output;  ///< [--out]; interactive default "calibration.yaml".

  /// Throws std::invalid_argument naming the flag for values that are set but invalid.
  void validate() const;
};

/// Runs the wizard and writes the calibration file; returns what it wrote. Prompts and reports go
/// to `out`, answers come from `in` (interactive mode only). Throws std::runtime_error on input
/// errors in non-interactive mode and when `in` ends before the wizard is done.
CameraCalibration run_wizard(const WizardConfig& config, std::istream& in, std::ostream& out);

}  // namespace dynzone::calibration
