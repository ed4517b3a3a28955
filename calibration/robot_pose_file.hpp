#pragma once
// Robot flange poses for hand-eye calibration, one per image, read from a small text file (a
// recorded robot-state log exported as X_BaseFlange rows), and the parsing of a single pose typed
// on the command line.
//
// File format: one pose per line; '#' starts a comment; blank lines are ignored; fields are
// separated by commas and/or white space. A row is
//     [IMAGE] x y z qw qx qy qz        translation in metres, unit quaternion (Hamilton, w first)
//     [IMAGE] m00 m01 … m33            the 4x4 homogeneous matrix, row-major
// The optional IMAGE is the image's file name: with names, images are paired with poses by name;
// without, by order (images sorted by file name). A file either names every row or none.

#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <vector>

namespace dynzone::calibration {

/// One row of a robot pose file.
struct RobotPoseRecord {
  std::string image;  ///< Image file name, or empty when the file pairs by order.
  Eigen::Isometry3d X_BaseFlange = Eigen::Isometry3d::Identity();
  int line = 0;  ///< 1-based line number in the file, for messages.
};

/// Parses "x y z qw qx qy qz" or 16 row-major matrix values. `what` names the value in errors
/// (e.g. "--target-pose" or "poses.csv:4"). Throws std::invalid_argument when a field is not a
/// number, the count is neither 7 nor 16, the quaternion norm differs from 1 by more than 1e-3, or
/// the matrix's rotation is not orthonormal (1e-6) or its last row is not 0 0 0 1.
Eigen::Isometry3d parse_pose(const std::vector<std::string>& fields, const std::string& what);
/// Splits `text` at commas and white space, then parse_pose().
Eigen::Isometry3d parse_pose(const std::string& text, const std::string& what);

/// Parses a whole pose file's text; errors name `source` and the line.
std::vector<RobotPoseRecord> parse_robot_poses(const std::string& text, const std::string& source);
/// Reads and parses a pose file; throws naming the file when it cannot be read or holds no pose.
std::vector<RobotPoseRecord> read_robot_pose_file(const std::filesystem::path& path);

/// An image and the flange pose at which it was taken.
struct PosedImage {
  std::filesystem::path image;
  Eigen::Isometry3d X_BaseFlange = Eigen::Isometry3d::Identity();
};

/// Pairs images with poses (by name when the records name images, else by order). Throws
/// std::runtime_error naming `poses_source` when the numbers differ, a named image is not among
/// `images`, or an image is named twice.
std::vector<PosedImage> pair_images_with_poses(const std::vector<std::filesystem::path>& images, const std::vector<RobotPoseRecord>& poses,
                                               const std::string& poses_source);

/// Splits at commas and white space, dropping empty fields.
std::vector<std::string> split_fields(const std::string& text);

}  // namespace dynzone::calibration
