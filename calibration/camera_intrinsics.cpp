#include "calibration/camera_intrinsics.hpp"

#include <cassert>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dynzone::calibration {

Eigen::Vector2d CameraIntrinsics::project_px(const Eigen::Vector3d& p_Camera) const {
  assert(p_Camera.z() > 0.0);
  const double x = p_Camera.x() / p_Camera.z();
  const double y = p_Camera.y() / p_Camera.z();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return {fx_px * xd + cx_px, fy_px * yd + cy_px};
}

void CameraIntrinsics::validate(const std::string& source) const {
  const auto fail = [&](const std::string& field, double value, const std::string& rule) {
    std::ostringstream msg;
    msg.precision(10);
    msg << source << ": " << field << " = " << value << " " << rule;
    throw std::invalid_argument(msg.str());
  };
  if (width_px <= 0 || width_px > kMaxImageSide_px)
    fail("image_width", width_px, "must lie in [1, " + std::to_string(kMaxImageSide_px) + "]");
  if (height_px <= 0 || height_px > kMaxImageSide_px)
    fail("image_height", height_px, "must lie in [1, " + std::to_string(kMaxImageSide_px) + "]");
  const double f_max_px = kMaxFocalLengthPerSide * std::max(width_px, height_px);
  if (!(std::isfinite(fx_px) && fx_px > 0.0 && fx_px <= f_max_px))
    fail("fx", fx_px, "must lie in (0, " + std::to_string(f_max_px) + "] px");
  if (!(std::isfinite(fy_px) && fy_px > 0.0 && fy_px <= f_max_px))
    fail("fy", fy_px, "must lie in (0, " + std::to_string(f_max_px) + "] px");
  if (!(std::isfinite(cx_px) && cx_px >= 0.0 && cx_px <= width_px)) fail("cx", cx_px, "must lie inside the image width");
  if (!(std::isfinite(cy_px) && cy_px >= 0.0 && cy_px <= height_px)) fail("cy", cy_px, "must lie inside the image height");
  for (int i = 0; i < 5; ++i) {
    if (!(std::isfinite(distortion[i]) && std::abs(distortion[i]) <= kMaxDistortion))
      fail("distortion_coefficients[" + std::to_string(i) + "]", distortion[i],
           "must be finite and within +-" + std::to_string(kMaxDistortion));
  }
}

}  // namespace dynzone::calibration
