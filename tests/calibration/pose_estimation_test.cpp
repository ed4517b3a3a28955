// Tag and board poses against rendered tags at known poses: both single-tag solvers, the frame
// convention of [apriltag] (apriltag_pose.h), lens distortion, and boards.
#include "calibration/pose_estimation.hpp"

#include <gtest/gtest.h>

#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration {
namespace {

using testing::pose_error;
using testing::rpy_deg;

Eigen::Isometry3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = t;
  return X;
}

TagDetection detect_one(const GrayImage& image, const std::string& family = "tag36h11") {
  TagDetectorParams params;
  params.family = family;
  params.decimate = 1.0;
  const std::vector<TagDetection> found = TagDetector(params).detect(image);
  EXPECT_EQ(found.size(), 1u);
  return found.empty() ? TagDetection{} : found.front();
}

// A 0.16 m tag at 0.6-0.8 m (about 200 px): both solvers within 2 mm and 0.5 deg, and they agree.
TEST(TagPose, AprilTagAndIppeRecoverKnownPoses) {
  const CameraIntrinsics camera = testing::hd_camera();
  const double size_m = 0.16;
  const TagBoard board = TagBoard::single("tag36h11", 42, size_m);
  const Eigen::Isometry3d truths[] = {pose(rpy_deg(20, -10, 5), {0.05, -0.02, 0.6}), pose(rpy_deg(-30, 15, 40), {-0.1, 0.05, 0.7}),
                                      pose(rpy_deg(10, 35, -20), {0.12, 0.08, 0.8})};
  std::uint32_t seed = 1;
  for (const Eigen::Isometry3d& truth : truths) {
    const TagDetection d = detect_one(testing::render_board_view(board, camera, truth, {}, seed++));
    const TargetPose a = estimate_tag_pose(d, camera, size_m, TagPoseMethod::kAprilTag);
    const TargetPose b = estimate_tag_pose(d, camera, size_m, TagPoseMethod::kIppe);
    for (const TargetPose* p : {&a, &b}) {
      const auto e = pose_error(p->X_CameraTarget, truth);
      EXPECT_LT(e.translation_m, 0.002);
      EXPECT_LT(e.rotation_deg, 0.5);
      EXPECT_LT(p->reprojection_rms_px, 0.3);
    }
    EXPECT_LT(pose_error(a.X_CameraTarget, b.X_CameraTarget).rotation_deg, 0.5);
  }
}

// [apriltag]: tag frame origin at the centre, x right, y down as printed, z into the tag. Seen head-on
// and upright, X_CameraTag is (nearly) the identity rotation, and corner 0 is the printed
// bottom-left: left of and below the centre in the image.
TEST(TagPose, FrameConventionOfTheLibrary) {
  const CameraIntrinsics camera = testing::vga_camera();
  const TagBoard board = TagBoard::single("tag36h11", 1, 0.1);
  const Eigen::Isometry3d truth = pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.5});
  const TagDetection d = detect_one(testing::render_board_view(board, camera, truth, {}, 3));
  EXPECT_LT(d.corners_px[0].x(), d.center_px.x());
  EXPECT_GT(d.corners_px[0].y(), d.center_px.y());
  EXPECT_GT(d.corners_px[2].x(), d.center_px.x());
  EXPECT_LT(d.corners_px[2].y(), d.center_px.y());
  for (const TagPoseMethod method : {TagPoseMethod::kAprilTag, TagPoseMethod::kIppe}) {
    const TargetPose p = estimate_tag_pose(d, camera, 0.1, method);
    // Head-on is the worst case for a single tag's rotation; the convention is what is tested here.
    EXPECT_LT(pose_error(p.X_CameraTarget, truth).rotation_deg, 5.0) << to_string(method);
    EXPECT_GT(p.X_CameraTarget.linear()(2, 2), 0.99) << "tag z points away from the camera";
  }
}

// Strong barrel distortion: both solvers use the coefficients (AprilTag gets undistorted corners).
TEST(TagPose, LensDistortionIsAccountedFor) {
  CameraIntrinsics camera = testing::hd_camera();
  camera.distortion << -0.25, 0.09, 0.001, -0.0005, -0.015;
  const TagBoard board = TagBoard::single("tag36h11", 5, 0.16);
  // Near the image corner, where distortion displaces the tag by tens of pixels.
  const Eigen::Isometry3d truth = pose(rpy_deg(15, -20, 10), {0.33, 0.18, 0.7});
  const TagDetection d = detect_one(testing::render_board_view(board, camera, truth, {}, 9));
  CameraIntrinsics no_distortion = camera;
  no_distortion.distortion.setZero();
  for (const TagPoseMethod method : {TagPoseMethod::kAprilTag, TagPoseMethod::kIppe}) {
    const auto e = pose_error(estimate_tag_pose(d, camera, 0.16, method).X_CameraTarget, truth);
    EXPECT_LT(e.translation_m, 0.003) << to_string(method);
    EXPECT_LT(e.rotation_deg, 1.0) << to_string(method);
    // Ignoring the distortion would be clearly wrong: the test exercises it.
    EXPECT_GT(pose_error(estimate_tag_pose(d, no_distortion, 0.16, method).X_CameraTarget, truth).translation_m, 0.01);
  }
}

TEST(BoardPose, GridOfTagsAtOneMetre) {
  const CameraIntrinsics camera = testing::hd_camera();
  const TagBoard board = TagBoard::grid("tag36h11", 3, 2, 0.06, 0.015, 20);
  const Eigen::Isometry3d truth = pose(rpy_deg(-25, 20, 15), {-0.05, 0.04, 1.0});
  TagDetectorParams params;
  params.decimate = 1.0;
  const BoardObservation obs =
      observe_tag_board(board, TagDetector(params).detect(testing::render_board_view(board, camera, truth, {}, 4)));
  ASSERT_EQ(obs.tags_found, 6);
  EXPECT_EQ(obs.points_Board.size(), 24u);
  const TargetPose p = estimate_board_pose(obs, camera);
  const auto e = pose_error(p.X_CameraTarget, truth);
  EXPECT_LT(e.translation_m, 0.002);
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_DOUBLE_EQ(p.reprojection_rms_px, reprojection_rms_px(obs, camera, p.X_CameraTarget));
  EXPECT_THROW(estimate_board_pose(BoardObservation{}, camera), std::invalid_argument);
}

TEST(TagPose, BadArguments) {
  TagDetection d;
  EXPECT_THROW(estimate_tag_pose(d, testing::vga_camera(), 0.0, TagPoseMethod::kIppe), std::invalid_argument);
  EXPECT_EQ(parse_tag_pose_method("ippe"), TagPoseMethod::kIppe);
  EXPECT_EQ(parse_tag_pose_method("apriltag"), TagPoseMethod::kAprilTag);
  EXPECT_THROW(parse_tag_pose_method("aruco"), std::invalid_argument);
}

// The plumb_bob projection equals OpenCV's (checked in intrinsics_test against cv::projectPoints);
// here: a point on the axis lands on the principal point whatever the distortion.
TEST(CameraIntrinsics, PrincipalPointAndValidation) {
  CameraIntrinsics k = testing::vga_camera();
  k.distortion << -0.3, 0.1, 0.01, 0.01, 0.0;
  EXPECT_TRUE(k.project_px({0.0, 0.0, 2.0}).isApprox(Eigen::Vector2d(k.cx_px, k.cy_px)));
  k.validate("test");
  CameraIntrinsics bad = k;
  bad.fx_px = -1.0;
  try {
    bad.validate("camera.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera.yaml: fx = -1"), std::string::npos) << e.what();
  }
  bad = k;
  bad.cx_px = 700.0;
  EXPECT_THROW(bad.validate("x"), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::calibration
