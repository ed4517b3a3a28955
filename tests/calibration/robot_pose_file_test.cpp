// Robot pose files and typed poses: both row forms, pairing with images, and every bad input.
#include "tests/support/error_of.hpp"
#include "calibration/robot_pose_file.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <sstream>

namespace dynzone::calibration {
namespace {

using test::error_of;

TEST(RobotPoseFile, QuaternionAndMatrixRowsAgree) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Matrix3d R = q.toRotationMatrix();
  std::ostringstream text;
  text.precision(17);
  text << "# x y z qw qx qy qz\n0.4, -0.1, 0.5, " << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << "\n\n";
  text << R(0, 0) << " " << R(0, 1) << " " << R(0, 2) << " 0.4  " << R(1, 0) << " " << R(1, 1) << " " << R(1, 2) << " -0.1  " << R(2, 0)
       << " " << R(2, 1) << " " << R(2, 2) << " 0.5   0 0 0 1  # same pose as a matrix\n";
  const std::vector<RobotPoseRecord> records = parse_robot_poses(text.str(), "poses.csv");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].line, 2);
  EXPECT_EQ(records[1].line, 4);
  EXPECT_TRUE(records[0].X_BaseFlange.isApprox(records[1].X_BaseFlange, 1e-12));
  EXPECT_TRUE(records[0].X_BaseFlange.translation().isApprox(Eigen::Vector3d(0.4, -0.1, 0.5)));
  EXPECT_TRUE(records[0].image.empty());
}

TEST(RobotPoseFile, PairingByOrderAndByName) {
  const std::vector<std::filesystem::path> images = {"/d/a.png", "/d/b.png", "/d/c.png"};
  const auto by_order = parse_robot_poses("0 0 0 1 0 0 0\n1 0 0 1 0 0 0\n2 0 0 1 0 0 0\n", "p.csv");
  const auto paired = pair_images_with_poses(images, by_order, "p.csv");
  ASSERT_EQ(paired.size(), 3u);
  EXPECT_EQ(paired[2].image, "/d/c.png");
  EXPECT_DOUBLE_EQ(paired[2].X_BaseFlange.translation().x(), 2.0);

  const auto by_name = parse_robot_poses("c.png 2 0 0 1 0 0 0\na.png 0 0 0 1 0 0 0\nb.png,1,0,0,1,0,0,0\n", "p.csv");
  const auto named = pair_images_with_poses(images, by_name, "p.csv");
  EXPECT_EQ(named[0].image, "/d/c.png");
  EXPECT_DOUBLE_EQ(named[0].X_BaseFlange.translation().x(), 2.0);
}

TEST(RobotPoseFile, CountMismatchAndUnknownImagesAreErrors) {
  const std::vector<std::filesystem::path> images = {"/d/a.png", "/d/b.png", "/d/c.png"};
  const auto two = parse_robot_poses("0 0 0 1 0 0 0\n1 0 0 1 0 0 0\n", "p.csv");
  EXPECT_NE(error_of([&] { pair_images_with_poses(images, two, "p.csv"); }).find("p.csv has 2 robot poses but there are 3 images"),
            std::string::npos);
  const auto named = parse_robot_poses("a.png 0 0 0 1 0 0 0\nx.png 1 0 0 1 0 0 0\n", "p.csv");
  EXPECT_NE(error_of([&] { pair_images_with_poses(images, named, "p.csv"); }).find("p.csv:2: image 'x.png' is not among"),
            std::string::npos);
  const auto twice = parse_robot_poses("a.png 0 0 0 1 0 0 0\na.png 1 0 0 1 0 0 0\nb.png 1 0 0 1 0 0 0\n", "p.csv");
  EXPECT_NE(error_of([&] { pair_images_with_poses(images, twice, "p.csv"); }).find("already has a pose on line 1"), std::string::npos);
  const auto missing = parse_robot_poses("a.png 0 0 0 1 0 0 0\nb.png 1 0 0 1 0 0 0\n", "p.csv");
  EXPECT_NE(error_of([&] { pair_images_with_poses(images, missing, "p.csv"); }).find("no pose for 'c.png'"), std::string::npos);
}

TEST(RobotPoseFile, BadRowsNameTheLine) {
  const auto expect_error = [](const std::string& text, const std::string& fragment) {
    const std::string message = error_of([&] { parse_robot_poses(text, "p.csv"); });
    EXPECT_NE(message.find(fragment), std::string::npos) << "got: " << message;
  };
  expect_error("0 0 0 1 0 0 0\n0 0 0 2 0 0 0\n", "p.csv:2: quaternion (qw qx qy qz) = (2 0 0 0) has norm 2");
  expect_error("0 0 0 1 0 0\n", "p.csv:1: 6 values");
  expect_error("0 0 zero 1 0 0 0\n", "p.csv:1: value 3 'zero' is not a finite number");
  expect_error("0 0 0 1 0 0 0\na.png 0 0 0 1 0 0 0\n", "p.csv:2: rows must either all start with an image name or none");
  expect_error("1 0 0 0  0 1 0 0  0 0 1 0  0 0 1 1\n", "p.csv:1: the matrix's last row must be 0 0 0 1");
  expect_error("1 0 0 0  0 2 0 0  0 0 1 0  0 0 0 1\n", "p.csv:1: the matrix's rotation is not orthonormal");
  expect_error("-1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1\n", "det = -1");
  EXPECT_NE(error_of([] { read_robot_pose_file("/nonexistent/poses.csv"); }).find("'/nonexistent/poses.csv'"), std::string::npos);
}

TEST(ParsePose, TypedPose) {
  const Eigen::Isometry3d X = parse_pose("0.1, 0.2 0.3  0.7071068 0 0 0.7071068", "--target-pose");
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  EXPECT_NE(error_of([] { parse_pose("1 2 3", "--target-pose"); }).find("--target-pose: 3 values"), std::string::npos);
  EXPECT_NE(error_of([] { parse_pose("1 2 3 1 0 0 nan", "--target-pose"); }).find("value 7 'nan' is not a finite number"),
            std::string::npos);
}

}  // namespace
}  // namespace dynzone::calibration
