// CameraModel against OpenCV, the independent oracle: project_px equals cv::projectPoints and
// undistort inverts cv::projectPoints' distortion, for zero and strong (real) distortion.
#include "render/camera_model.hpp"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace dynzone::render {
namespace {

// OpenCV's sample calibration of left01..14.jpg (data/third_party/calibration/opencv-chessboard).
CameraModel chessboard_camera() {
  CameraModel c;
  c.fx_px = c.fy_px = 535.91573396163199;
  c.cx_px = 342.28315473308373;
  c.cy_px = 235.57082909788173;
  c.k1 = -0.26637260909660682;
  c.k2 = -0.038588898922304653;
  c.p1 = 0.0017831947042852964;
  c.p2 = -0.00028122100441115472;
  c.k3 = 0.23839153080878486;
  return c;
}

cv::Mat camera_matrix(const CameraModel& c) { return (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1); }
cv::Mat distortion(const CameraModel& c) { return (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3); }

Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 2.0;
  return X;
}

TEST(CameraModel, ProjectionEqualsOpenCvProjectPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst_px = 0;
  for (const bool distorted : {false, true}) {
    CameraModel camera = distorted ? chessboard_camera() : CameraModel{640, 480, 525, 530, 319.5, 239.5};
    for (int trial = 0; trial < 20; ++trial) {
      camera.X_BaseCamera = random_pose(rng);
      const Eigen::Isometry3d X_CameraBase = camera.X_BaseCamera.inverse();
      cv::Mat R, rvec, tvec;
      cv::eigen2cv(Eigen::Matrix3d(X_CameraBase.linear()), R);
      cv::Rodrigues(R, rvec);
      cv::eigen2cv(Eigen::Vector3d(X_CameraBase.translation()), tvec);
      std::vector<cv::Point3d> points_Base;
      std::vector<Eigen::Vector3d> eigen_points;
      while (points_Base.size() < 200) {  // points in front of the camera, within the image's field
        const Eigen::Vector3d p_C(u(rng) * 0.7, u(rng) * 0.5, 1.0);
        const Eigen::Vector3d p_Base = camera.X_BaseCamera * (p_C * (0.3 + 3 * std::abs(u(rng))));
        points_Base.emplace_back(p_Base.x(), p_Base.y(), p_Base.z());
        eigen_points.push_back(p_Base);
      }
      std::vector<cv::Point2d> expected;
      cv::projectPoints(points_Base, rvec, tvec, camera_matrix(camera), distortion(camera), expected);
      for (size_t i = 0; i < expected.size(); ++i) {
        const auto uv = camera.project_px(eigen_points[i]);
        ASSERT_TRUE(uv.has_value());
        worst_px = std::max(worst_px, std::hypot(uv->x() - expected[i].x, uv->y() - expected[i].y));
      }
    }
  }
  EXPECT_LT(worst_px, 1e-8);
  std::printf("project_px vs cv::projectPoints: worst %.2e px over 8000 points\n", worst_px);
}

TEST(CameraModel, PointsOnOrBehindTheCameraPlaneDoNotProject) {
  CameraModel camera{640, 480, 525, 525, 319.5, 239.5};
  EXPECT_FALSE(camera.project_px({0.1, 0.1, 0.0}).has_value());
  EXPECT_FALSE(camera.project_px({0.1, 0.1, -1.0}).has_value());
  EXPECT_TRUE(camera.project_px({0.1, 0.1, 1.0}).has_value());
}

TEST(CameraModel, UndistortInvertsTheDistortionOfEveryPixel) {
  const CameraModel camera = chessboard_camera();
  std::vector<cv::Point2d> pixels;
  for (int v = 0; v < 480; v += 4)
    for (int u = 0; u < 640; u += 4) pixels.emplace_back(u, v);
  std::vector<cv::Point3d> rays;
  double worst_px = 0, worst_normalized = 0;
  for (const cv::Point2d& p : pixels) {
    const Eigen::Vector2d xy_d((p.x - camera.cx_px) / camera.fx_px, (p.y - camera.cy_px) / camera.fy_px);
    const auto xy = camera.undistort(xy_d);
    ASSERT_TRUE(xy.has_value()) << "pixel " << p.x << ", " << p.y;
    worst_normalized = std::max(worst_normalized, (camera.distort(*xy) - xy_d).norm());
    rays.emplace_back(xy->x(), xy->y(), 1.0);
  }
  // Re-project the undistorted rays with OpenCV: they must land back on the pixels.
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(camera), distortion(camera), reprojected);
  for (size_t i = 0; i < pixels.size(); ++i)
    worst_px = std::max(worst_px, std::hypot(reprojected[i].x - pixels[i].x, reprojected[i].y - pixels[i].y));
  EXPECT_LT(worst_normalized, 1e-11);
  EXPECT_LT(worst_px, 1e-8);
  std::printf("undistort: worst reprojection through cv::projectPoints %.2e px\n", worst_px);
}

TEST(CameraModel, UndistortRefusesImagePointsBeyondTheFold) {
  CameraModel camera{640, 480, 300, 300, 319.5, 239.5};
  camera.k1 = -0.4;  // r_d(r) = r - 0.4 r^3 peaks at r = 0.913, r_d = 0.608: nothing maps beyond
  EXPECT_TRUE(camera.undistort({0.5, 0.0}).has_value());
  EXPECT_FALSE(camera.undistort({0.65, 0.0}).has_value());
}

void expect_invalid(const CameraModel& camera, const std::string& field) {
  try {
    camera.validate();
    ADD_FAILURE() << "no error for a bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(CameraModel, ValidateNamesTheBadField) {
  const CameraModel good{640, 480, 525, 525, 319.5, 239.5};
  EXPECT_NO_THROW(good.validate());
  CameraModel c = good;
  c.fx_px = 0;
  expect_invalid(c, "fx_px = 0");
  c = good;
  c.fy_px = -525;
  expect_invalid(c, "fy_px = -525");
  c = good;
  c.fx_px = NAN;
  expect_invalid(c, "fx_px");
  c = good;
  c.width_px = 0;
  expect_invalid(c, "width_px = 0");
  c = good;
  c.height_px = 20000;
  expect_invalid(c, "height_px = 20000");
  c = good;
  c.cx_px = 700;
  expect_invalid(c, "cx_px = 700");
  c = good;
  c.cy_px = -1;
  expect_invalid(c, "cy_px = -1");
  c = good;
  c.k2 = INFINITY;
  expect_invalid(c, "k2");
  c = good;
  c.X_BaseCamera.linear() *= 2.0;
  expect_invalid(c, "X_BaseCamera");
  c = good;
  c.X_BaseCamera.linear() = Eigen::Vector3d(1, 1, -1).asDiagonal();  // a reflection
  expect_invalid(c, "X_BaseCamera");
}

TEST(CameraModel, LookingAtPutsTheTargetOnThePrincipalPointWithUpUp) {
  CameraModel camera{640, 480, 525, 525, 319.5, 239.5};
  const Eigen::Vector3d target(0.3, -0.2, 0.5);
  camera.X_BaseCamera = X_BaseCamera_looking_at({2.0, 1.0, 1.5}, target);
  EXPECT_NO_THROW(camera.validate());
  const auto centre = camera.project_px(target);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x(), camera.cx_px, 1e-9);
  EXPECT_NEAR(centre->y(), camera.cy_px, 1e-9);
  const auto above = camera.project_px(target + Eigen::Vector3d(0, 0, 0.1));
  ASSERT_TRUE(above.has_value());
  EXPECT_LT(above->y(), centre->y());
  EXPECT_NEAR(above->x(), centre->x(), 1e-9);  // up stays vertical in the image
  EXPECT_THROW(X_BaseCamera_looking_at({1, 1, 1}, {1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(X_BaseCamera_looking_at({0, 0, 2}, {0, 0, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::render
