#include "render/camera_model.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dynzone::render {
namespace {

constexpr int kMaxImageSide_px = 16384;  // OSMesa's maximum viewport on Mesa 22 (GL_MAX_VIEWPORT_DIMS)

[[noreturn]] void bad(const std::string& field, double value, const std::string& rule) {
  std::ostringstream out;
  out << "camera model: " << field << " = " << value << " " << rule;
  throw std::invalid_argument(out.str());
}

}  // namespace

void CameraModel::validate() const {
  if (width_px <= 0 || width_px > kMaxImageSide_px) bad("width_px", width_px, "must be in [1, 16384]");
  if (height_px <= 0 || height_px > kMaxImageSide_px) bad("height_px", height_px, "must be in [1, 16384]");
  if (!(std::isfinite(fx_px) && fx_px > 0)) bad("fx_px", fx_px, "must be finite and > 0");
  if (!(std::isfinite(fy_px) && fy_px > 0)) bad("fy_px", fy_px, "must be finite and > 0");
  if (!(std::isfinite(cx_px) && cx_px >= 0 && cx_px <= width_px)) bad("cx_px", cx_px, "must lie in [0, width_px]");
  if (!(std::isfinite(cy_px) && cy_px >= 0 && cy_px <= height_px)) bad("cy_px", cy_px, "must lie in [0, height_px]");
  const double coefficients[] = {k1, k2, p1, p2, k3};
  const char* names[] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i)
    if (!std::isfinite(coefficients[i])) bad(names[i], coefficients[i], "must be finite");
  if (!X_BaseCamera.matrix().allFinite()) bad("X_BaseCamera", NAN, "must be finite");
  const Eigen::Matrix3d R = X_BaseCamera.linear();
  const double orthonormality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orthonormality > 1e-6 || R.determinant() < 0)
    bad("X_BaseCamera rotation |R^T R - I|", orthonormality,
        "(det " + std::to_string(R.determinant()) + ") must be a rotation (|R^T R - I| <= 1e-6, det +1)");
}

bool CameraModel::has_distortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

std::optional<Eigen::Vector2d> CameraModel::undistort(const Eigen::Vector2d& xy_distorted) const {
  Eigen::Vector2d xy = xy_distorted;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    Eigen::Matrix2d J;
    J << radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x, 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y,
        2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y, radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
    const double det = J.determinant();
    if (!(det > 0)) return std::nullopt;
    const Eigen::Vector2d residual = distort(xy) - xy_distorted;
    if (residual.norm() < 1e-12) return xy;
    xy -= J.inverse() * residual;
    if (!xy.allFinite()) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> CameraModel::project_px(const Eigen::Vector3d& p_BaseP_Base_m) const {
  const Eigen::Vector3d p_CameraP_Camera = X_BaseCamera.inverse() * p_BaseP_Base_m;
  if (!(p_CameraP_Camera.z() > 0)) return std::nullopt;
  const Eigen::Vector2d xy_d = distort(p_CameraP_Camera.head<2>() / p_CameraP_Camera.z());
  return Eigen::Vector2d(fx_px * xy_d.x() + cx_px, fy_px * xy_d.y() + cy_px);
}

Eigen::Isometry3d X_BaseCamera_looking_at(const Eigen::Vector3d& p_BaseEye_Base_m, const Eigen::Vector3d& p_BaseTarget_Base_m,
                                          const Eigen::Vector3d& up_Base) {
  const Eigen::Vector3d z_Base = p_BaseTarget_Base_m - p_BaseEye_Base_m;
  if (!(z_Base.norm() > 1e-9)) throw std::invalid_argument("X_BaseCamera_looking_at: eye and target coincide");
  const Eigen::Vector3d z = z_Base.normalized();
  const Eigen::Vector3d x_unnormalized = z.cross(up_Base);  // image right = forward x up
  if (!(x_unnormalized.norm() > 1e-9)) throw std::invalid_argument("X_BaseCamera_looking_at: viewing direction is parallel to up_Base");
  const Eigen::Vector3d x = x_unnormalized.normalized();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  X_BaseCamera.linear() << x, y, z;
  X_BaseCamera.translation() = p_BaseEye_Base_m;
  return X_BaseCamera;
}

}  // namespace dynzone::render
