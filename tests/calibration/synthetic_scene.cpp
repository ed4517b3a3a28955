#include "tests/calibration/synthetic_scene.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "calibration/tag_detector.hpp"

namespace dynzone::calibration::testing {
namespace {

struct TagBitmap {
  GrayImage bitmap;
  double module_m;
  Eigen::Vector2d origin_Board;  // Board coordinates of the bitmap's top-left module corner.
};

// Normalised undistorted coordinates of a distorted pixel (inverse of plumb_bob by fixed point).
Eigen::Vector2d undistort(const CameraIntrinsics& k, double u, double v) {
  const double xd = (u - k.cx_px) / k.fx_px, yd = (v - k.cy_px) / k.fy_px;
  if (k.distortion.isZero(0.0)) return {xd, yd};
  const double k1 = k.distortion[0], k2 = k.distortion[1], p1 = k.distortion[2], p2 = k.distortion[3], k3 = k.distortion[4];
  double x = xd, y = yd;
  for (int i = 0; i < 30; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

}  // namespace

GrayImage render_board_view(const TagBoard& board, const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_CameraBoard,
                            const RenderSettings& settings, std::uint32_t seed) {
  const TagFamilyInfo info = tag_family_info(board.family);
  std::vector<TagBitmap> tags;
  Eigen::Vector2d plate_min = Eigen::Vector2d::Constant(1e9), plate_max = Eigen::Vector2d::Constant(-1e9);
  for (const auto& tag : board.tags) {
    const double module_m = tag.size_m / info.width_at_border_modules;
    const double half_m = 0.5 * info.total_width_modules * module_m;
    tags.push_back({render_tag(board.family, tag.id), module_m, tag.p_BoardTag_Board - Eigen::Vector2d::Constant(half_m)});
    const double margin_m = half_m + settings.plate_margin_modules * module_m;
    plate_min = plate_min.cwiseMin(tag.p_BoardTag_Board - Eigen::Vector2d::Constant(margin_m));
    plate_max = plate_max.cwiseMax(tag.p_BoardTag_Board + Eigen::Vector2d::Constant(margin_m));
  }

  // Rays (x, y, 1) meet the board plane where (bx, by, 1) ∝ [r1 r2 t]⁻¹ (x, y, 1).
  Eigen::Matrix3d plane;
  plane.col(0) = X_CameraBoard.linear().col(0);
  plane.col(1) = X_CameraBoard.linear().col(1);
  plane.col(2) = X_CameraBoard.translation();
  const Eigen::Matrix3d G = plane.inverse();

  // Only pixels near the plate's image need ray casting.
  int col_min = intrinsics.width_px, col_max = -1, row_min = intrinsics.height_px, row_max = -1;
  for (const Eigen::Vector2d& corner :
       {plate_min, Eigen::Vector2d(plate_max.x(), plate_min.y()), plate_max, Eigen::Vector2d(plate_min.x(), plate_max.y())}) {
    const Eigen::Vector3d p_Camera = X_CameraBoard * Eigen::Vector3d(corner.x(), corner.y(), 0.0);
    const Eigen::Vector2d px = intrinsics.project_px(p_Camera);
    col_min = std::min(col_min, static_cast<int>(std::floor(px.x())) - 3);
    col_max = std::max(col_max, static_cast<int>(std::ceil(px.x())) + 3);
    row_min = std::min(row_min, static_cast<int>(std::floor(px.y())) - 3);
    row_max = std::max(row_max, static_cast<int>(std::ceil(px.y())) + 3);
  }
  col_min = std::max(col_min, 0);
  row_min = std::max(row_min, 0);
  col_max = std::min(col_max, intrinsics.width_px - 1);
  row_max = std::min(row_max, intrinsics.height_px - 1);

  cv::Mat image(intrinsics.height_px, intrinsics.width_px, CV_32F, cv::Scalar(settings.background));
  const int S = settings.supersample;
  for (int row = row_min; row <= row_max; ++row) {
    for (int col = col_min; col <= col_max; ++col) {
      double sum = 0.0;
      for (int a = 0; a < S; ++a) {
        for (int b = 0; b < S; ++b) {
          const Eigen::Vector2d xy = undistort(intrinsics, col - 0.5 + (b + 0.5) / S, row - 0.5 + (a + 0.5) / S);
          const Eigen::Vector3d h = G * Eigen::Vector3d(xy.x(), xy.y(), 1.0);
          double value = settings.background;
          if (h.z() > 0.0) {
            const Eigen::Vector2d p_Board(h.x() / h.z(), h.y() / h.z());
            if ((p_Board.array() >= plate_min.array()).all() && (p_Board.array() <= plate_max.array()).all()) value = 255.0;
            for (const auto& tag : tags) {
              const Eigen::Vector2d m = (p_Board - tag.origin_Board) / tag.module_m;
              const int mx = static_cast<int>(std::floor(m.x())), my = static_cast<int>(std::floor(m.y()));
              if (mx >= 0 && my >= 0 && mx < tag.bitmap.width_px && my < tag.bitmap.height_px) {
                value = tag.bitmap.at(mx, my);
                break;
              }
            }
          }
          sum += value;
        }
      }
      image.at<float>(row, col) = static_cast<float>(sum / (S * S));
    }
  }
  if (settings.blur_sigma_px > 0.0) cv::GaussianBlur(image, image, cv::Size(0, 0), settings.blur_sigma_px);
  if (settings.noise_sigma_grey > 0.0) {
    cv::Mat noise(image.size(), CV_32F);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, settings.noise_sigma_grey);
    image += noise;
  }
  cv::Mat grey;
  image.convertTo(grey, CV_8U);  // Rounds and saturates.
  GrayImage out(grey.cols, grey.rows);
  for (int row = 0; row < grey.rows; ++row) std::copy_n(grey.ptr<std::uint8_t>(row), grey.cols, &out.at(0, row));
  return out;
}

CameraIntrinsics hd_camera() {
  CameraIntrinsics k;
  k.width_px = 1280;
  k.height_px = 720;
  k.fx_px = k.fy_px = 920.0;
  k.cx_px = 641.3;
  k.cy_px = 362.7;
  return k;
}

CameraIntrinsics vga_camera() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = k.fy_px = 615.0;
  k.cx_px = 319.5;
  k.cy_px = 239.5;
  return k;
}

HandEyeScene make_hand_eye_scene(int views, std::uint32_t seed, bool render, double max_yaw_deg, const CameraIntrinsics& camera) {
  HandEyeScene scene;
  // The camera looks from the side and above at the working area, its y axis down.
  const Eigen::Vector3d p_BaseCamera(1.35, 0.55, 0.85);
  const Eigen::Vector3d p_BaseLookAt(0.45, 0.05, 0.35);
  const Eigen::Vector3d z = (p_BaseLookAt - p_BaseCamera).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  scene.X_BaseCamera = Eigen::Isometry3d::Identity();
  scene.X_BaseCamera.linear() << x, z.cross(x), z;
  scene.X_BaseCamera.translation() = p_BaseCamera;
  // The board faces away from the flange: its z (into the board) is the flange's -z.
  scene.X_FlangeBoard = Eigen::Isometry3d::Identity();
  scene.X_FlangeBoard.linear() = rpy_deg(180.0, 0.0, 12.0);
  scene.X_FlangeBoard.translation() = Eigen::Vector3d(0.012, -0.006, 0.045);
  scene.board = TagBoard::grid("tag36h11", 2, 2, 0.07, 0.014, 0);
  scene.camera = camera;

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double robot_translation_sigma_m = 1e-4, robot_rotation_sigma_rad = 0.02 * std::numbers::pi / 180.0;
  for (int i = 0; i < views; ++i) {
    Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
    X_CameraBoard.linear() = rpy_deg(35.0 * unit(rng), 35.0 * unit(rng), max_yaw_deg * unit(rng));
    X_CameraBoard.translation() = Eigen::Vector3d(0.15 * unit(rng), 0.1 * unit(rng), 1.0 + 0.1 * unit(rng));
    scene.X_CameraBoard.push_back(X_CameraBoard);
    Eigen::Isometry3d X_BaseFlange = scene.X_BaseCamera * X_CameraBoard * scene.X_FlangeBoard.inverse();
    // Robot pose noise (3D RMS): Panda repeatability is about 0.1 mm.
    X_BaseFlange.translation() += robot_translation_sigma_m / std::sqrt(3.0) * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d w = robot_rotation_sigma_rad / std::sqrt(3.0) * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    X_BaseFlange.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * X_BaseFlange.linear();
    scene.X_BaseFlange_measured.push_back(X_BaseFlange);
    if (render) scene.images.push_back(render_board_view(scene.board, camera, X_CameraBoard, {}, rng()));
  }
  return scene;
}

Eigen::Matrix3d rpy_deg(double roll, double pitch, double yaw) {
  const double d = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(yaw * d, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch * d, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll * d, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  return {(estimate.translation() - truth.translation()).norm(),
          Eigen::AngleAxisd(estimate.linear().transpose() * truth.linear()).angle() * 180.0 / std::numbers::pi};
}

}  // namespace dynzone::calibration::testing
