#include "calibration/calibration_file.hpp"

#include <cmath>
#include <ctime>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "calibration/detail/yaml_strict.hpp"

namespace dynzone::calibration {
namespace {

constexpr double kRotationTolerance = 1e-6;
constexpr char kFormat[] = "dynzone-camera-calibration";
constexpr int kVersion = 1;

double to_deg(double rad) { return rad * 180.0 / std::numbers::pi; }
double to_rad(double deg) { return deg * std::numbers::pi / 180.0; }

std::string number_text(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

Eigen::Matrix3d read_rotation(detail::StrictMap& parent, const std::string& key) {
  const YAML::Node rows = parent.required(key);
  const std::string name = parent.name(key);
  if (!rows.IsSequence() || rows.size() != 3) throw std::runtime_error(name + " must be a list of 3 rows of 3 numbers");
  Eigen::Matrix3d R;
  for (std::size_t r = 0; r < 3; ++r) {
    if (!rows[r].IsSequence() || rows[r].size() != 3) {
      throw std::runtime_error(name + " row " + std::to_string(r) + " must hold 3 numbers");
    }
    for (std::size_t c = 0; c < 3; ++c) {
      try {
        R(static_cast<int>(r), static_cast<int>(c)) = rows[r][c].as<double>();
      } catch (const YAML::Exception&) {
        throw std::runtime_error(name + "[" + std::to_string(r) + "][" + std::to_string(c) + "] = '" + YAML::Dump(rows[r][c]) +
                                 "' is not a number");
      }
    }
  }
  return R;
}

}  // namespace

double PoseUncertainty::position_error_bound_m(double distance_m) const {
  return 3.0 * (sigma_translation_m + distance_m * sigma_rotation_rad);
}

void CameraCalibration::validate(const std::string& source) const {
  const auto fail = [&](const std::string& what) { throw std::invalid_argument(source + ": " + what); };
  const Eigen::Matrix3d R = X_BaseCamera.linear();
  if (!R.allFinite() || !X_BaseCamera.translation().allFinite()) fail("X_BaseCamera has a non-finite value");
  const double orthonormality_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality_error > kRotationTolerance) {
    fail("X_BaseCamera.rotation is not orthonormal: max |R^T R - I| = " + number_text(orthonormality_error) + " (tolerance " +
         number_text(kRotationTolerance) + ")");
  }
  if (R.determinant() < 0.0)
    fail("X_BaseCamera.rotation has determinant " + number_text(R.determinant()) + " (a reflection, not a rotation)");
  const Eigen::Vector3d t = X_BaseCamera.translation();
  if (t.stableNorm() > kMaxCameraDistance_m) {
    fail("X_BaseCamera.translation_m = [" + number_text(t.x()) + ", " + number_text(t.y()) + ", " + number_text(t.z()) +
         "] puts the camera " + number_text(t.stableNorm()) + " m from the robot base, more than the plausible " +
         number_text(kMaxCameraDistance_m) + " m");
  }
  try {
    intrinsics.validate(source + ": intrinsics");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(e.what());
  }
  if (!(std::isfinite(uncertainty.sigma_translation_m) && uncertainty.sigma_translation_m >= 0.0 &&
        uncertainty.sigma_translation_m <= kMaxPositionError_m)) {
    fail("expected_error.sigma_translation_m = " + number_text(uncertainty.sigma_translation_m) + " must lie in [0, " +
         number_text(kMaxPositionError_m) + "] m");
  }
  if (!(std::isfinite(uncertainty.sigma_rotation_rad) && uncertainty.sigma_rotation_rad >= 0.0 &&
        to_deg(uncertainty.sigma_rotation_rad) <= kMaxRotationSigma_deg)) {
    fail("expected_error.sigma_rotation_deg = " + number_text(to_deg(uncertainty.sigma_rotation_rad)) + " must lie in [0, " +
         number_text(kMaxRotationSigma_deg) + "] deg");
  }
  if (!(std::isfinite(workspace_distance_m) && workspace_distance_m > 0.0 &&
        workspace_distance_m <= kMaxCameraDistance_m + kWorkspaceRadius_m)) {
    fail("expected_error.workspace_distance_m = " + number_text(workspace_distance_m) + " must lie in (0, " +
         number_text(kMaxCameraDistance_m + kWorkspaceRadius_m) + "] m");
  }
  if (expected_position_error_m > kMaxPositionError_m) {
    fail("expected_error.position_error_m = " + number_text(expected_position_error_m) + " m exceeds the plausible " +
         number_text(kMaxPositionError_m) + " m (recalibrate)");
  }
  // The stated error may be raised by hand (more conservative) but never below what the sigmas imply.
  const double bound_m = uncertainty.position_error_bound_m(workspace_distance_m);
  if (!(std::isfinite(expected_position_error_m) && expected_position_error_m >= bound_m * (1.0 - 1e-9))) {
    fail("expected_error.position_error_m = " + number_text(expected_position_error_m) +
         " must be >= 3 (sigma_translation_m + workspace_distance_m * sigma_rotation) = " + number_text(bound_m));
  }
  if (provenance.views < 1) fail("provenance.views = " + std::to_string(provenance.views) + " must be >= 1");
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string calibration_yaml(const CameraCalibration& calibration) {
  calibration.validate("calibration to write");
  const Eigen::Matrix3d R = calibration.X_BaseCamera.linear();
  const Eigen::Vector3d t = calibration.X_BaseCamera.translation();
  const CameraIntrinsics& k = calibration.intrinsics;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("dynzone camera calibration; see docs/calibration.md") << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "version" << YAML::Value << kVersion;
  out << YAML::Key << "X_BaseCamera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rotation" << YAML::Value << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) out << YAML::Flow << std::vector<double>{R(r, 0), R(r, 1), R(r, 2)};
  out << YAML::EndSeq;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow << std::vector<double>{t.x(), t.y(), t.z()};
  out << YAML::EndMap;
  out << YAML::Key << "intrinsics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "image_width_px" << YAML::Value << k.width_px;
  out << YAML::Key << "image_height_px" << YAML::Value << k.height_px;
  out << YAML::Key << "fx_px" << YAML::Value << k.fx_px << YAML::Key << "fy_px" << YAML::Value << k.fy_px;
  out << YAML::Key << "cx_px" << YAML::Value << k.cx_px << YAML::Key << "cy_px" << YAML::Value << k.cy_px;
  out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  out << YAML::Key << "distortion_coefficients" << YAML::Value << YAML::Flow
      << std::vector<double>(k.distortion.data(), k.distortion.data() + 5);
  out << YAML::EndMap;
  out << YAML::Key << "expected_error" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "position_error_m" << YAML::Value << calibration.expected_position_error_m;
  out << YAML::Key << "workspace_distance_m" << YAML::Value << calibration.workspace_distance_m;
  out << YAML::Key << "sigma_translation_m" << YAML::Value << calibration.uncertainty.sigma_translation_m;
  out << YAML::Key << "sigma_rotation_deg" << YAML::Value << to_deg(calibration.uncertainty.sigma_rotation_rad);
  out << YAML::EndMap;
  out << YAML::Key << "provenance" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "method" << YAML::Value << calibration.provenance.method;
  out << YAML::Key << "views" << YAML::Value << calibration.provenance.views;
  out << YAML::Key << "date_utc" << YAML::Value << calibration.provenance.date_utc;
  out << YAML::Key << "details" << YAML::Value << calibration.provenance.details;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void write_calibration_file(const std::filesystem::path& path, const CameraCalibration& calibration) {
  detail::write_text_file(path, calibration_yaml(calibration), "calibration file");
}

CameraCalibration parse_calibration(const std::string& text, const std::string& source) {
  detail::StrictMap top(detail::parse_yaml(text, source), source);
  const std::string format = top.text("format");
  if (format != kFormat) throw std::runtime_error(top.name("format") + " = '" + format + "', expected '" + kFormat + "'");
  const int version = top.integer("version");
  if (version != kVersion) {
    throw std::runtime_error(top.name("version") + " = " + std::to_string(version) + " is not supported (expected " +
                             std::to_string(kVersion) + ")");
  }
  CameraCalibration cal;

  detail::StrictMap pose = top.map("X_BaseCamera");
  cal.X_BaseCamera.linear() = read_rotation(pose, "rotation");
  const std::vector<double> t = pose.numbers("translation_m", 3);
  cal.X_BaseCamera.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  pose.finish();

  detail::StrictMap intr = top.map("intrinsics");
  cal.intrinsics.width_px = intr.integer("image_width_px");
  cal.intrinsics.height_px = intr.integer("image_height_px");
  cal.intrinsics.fx_px = intr.number("fx_px");
  cal.intrinsics.fy_px = intr.number("fy_px");
  cal.intrinsics.cx_px = intr.number("cx_px");
  cal.intrinsics.cy_px = intr.number("cy_px");
  const std::string model = intr.text("distortion_model");
  if (model != "plumb_bob") {
    throw std::runtime_error(intr.name("distortion_model") + " = '" + model + "' is not supported (only plumb_bob)");
  }
  const std::vector<double> d = intr.numbers("distortion_coefficients", 5);
  for (int i = 0; i < 5; ++i) cal.intrinsics.distortion[i] = d[i];
  intr.finish();

  detail::StrictMap err = top.map("expected_error");
  cal.expected_position_error_m = err.number("position_error_m");
  cal.workspace_distance_m = err.number("workspace_distance_m");
  cal.uncertainty.sigma_translation_m = err.number("sigma_translation_m");
  cal.uncertainty.sigma_rotation_rad = to_rad(err.number("sigma_rotation_deg"));
  err.finish();

  detail::StrictMap prov = top.map("provenance");
  cal.provenance.method = prov.text("method");
  cal.provenance.views = prov.integer("views");
  cal.provenance.date_utc = prov.text("date_utc");
  cal.provenance.details = prov.text("details");
  prov.finish();
  top.finish();

  try {
    cal.validate(source);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return cal;
}

CameraCalibration read_calibration_file(const std::filesystem::path& path) {
  return parse_calibration(detail::read_text_file(path, "calibration file"), path.string());
}

double xi_with_calibration_m(double xi_m, const CameraCalibration& calibration) {
  if (!(std::isfinite(xi_m) && xi_m >= 0.0)) {
    throw std::invalid_argument("xi_m = " + std::to_string(xi_m) + " must be finite and >= 0");
  }
  calibration.validate("calibration");
  return xi_m + calibration.expected_position_error_m;
}

double xi_with_calibration_file_m(double xi_m, const std::filesystem::path& path) {
  return xi_with_calibration_m(xi_m, read_calibration_file(path));
}

}  // namespace dynzone::calibration
