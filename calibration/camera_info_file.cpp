#include "calibration/camera_info_file.hpp"

#include <cmath>
#include <stdexcept>

#include "calibration/detail/yaml_strict.hpp"

namespace dynzone::calibration {
namespace {

void emit_matrix(YAML::Emitter& out, const std::string& key, int rows, int cols, const std::vector<double>& data) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
  out << YAML::Key << "data" << YAML::Value << YAML::Flow << data;
  out << YAML::EndMap;
}

std::vector<double> read_matrix(detail::StrictMap& parent, const std::string& key, int rows, int cols) {
  detail::StrictMap m = parent.map(key);
  const int r = m.integer("rows"), c = m.integer("cols");
  if (r * c != rows * cols) {
    throw std::runtime_error(m.name("rows") + " x cols = " + std::to_string(r) + " x " + std::to_string(c) + ", expected " +
                             std::to_string(rows) + " x " + std::to_string(cols));
  }
  std::vector<double> data = m.numbers("data", rows * cols);
  m.finish();
  return data;
}

}  // namespace

std::string camera_info_yaml(const IntrinsicsResult& result, const std::string& camera_name) {
  const CameraIntrinsics& k = result.intrinsics;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("Written by dynzone calibrate intrinsics (ROS camera_info compatible)") << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << k.width_px;
  out << YAML::Key << "image_height" << YAML::Value << k.height_px;
  out << YAML::Key << "camera_name" << YAML::Value << camera_name;
  emit_matrix(out, "camera_matrix", 3, 3, {k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0});
  out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  emit_matrix(out, "distortion_coefficients", 1, 5, std::vector<double>(k.distortion.data(), k.distortion.data() + 5));
  emit_matrix(out, "rectification_matrix", 3, 3, {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0});
  emit_matrix(out, "projection_matrix", 3, 4, {k.fx_px, 0.0, k.cx_px, 0.0, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0});
  out << YAML::Key << "board" << YAML::Value << result.board;
  out << YAML::Key << "rms_reprojection_error_px" << YAML::Value << result.rms_px;
  out << YAML::Key << "sigma_fx_fy_cx_cy_px" << YAML::Value << YAML::Flow
      << std::vector<double>(result.sigma_fx_fy_cx_cy_px.data(), result.sigma_fx_fy_cx_cy_px.data() + 4);
  out << YAML::Key << "per_view_reprojection_errors_px" << YAML::Value << YAML::BeginMap;
  for (const auto& v : result.views) out << YAML::Key << v.view << YAML::Value << v.rms_px;
  out << YAML::EndMap;
  out << YAML::Key << "skipped_views" << YAML::Value << YAML::BeginMap;
  for (const auto& s : result.skipped) out << YAML::Key << s.view << YAML::Value << s.reason;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void write_camera_info_file(const std::filesystem::path& path, const IntrinsicsResult& result, const std::string& camera_name) {
  detail::write_text_file(path, camera_info_yaml(result, camera_name), "camera_info file");
}

CameraIntrinsics parse_camera_info(const std::string& text, const std::string& source) {
  detail::StrictMap top(detail::parse_yaml(text, source), source);
  CameraIntrinsics k;
  k.width_px = top.integer("image_width");
  k.height_px = top.integer("image_height");
  const std::vector<double> K = read_matrix(top, "camera_matrix", 3, 3);
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    throw std::runtime_error(top.name("camera_matrix") + " must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew, last row 0 0 1)");
  }
  k.fx_px = K[0];
  k.cx_px = K[2];
  k.fy_px = K[4];
  k.cy_px = K[5];
  const std::string model = top.text("distortion_model");
  if (model != "plumb_bob") {
    throw std::runtime_error(top.name("distortion_model") + " = '" + model + "' is not supported (only plumb_bob)");
  }
  const std::vector<double> d = read_matrix(top, "distortion_coefficients", 1, 5);
  for (int i = 0; i < 5; ++i) k.distortion[i] = d[i];
  // Keys of ROS tools and of our own writer that carry nothing the intrinsics need.
  for (const char* key : {"camera_name", "rectification_matrix", "projection_matrix", "board", "rms_reprojection_error_px",
                          "sigma_fx_fy_cx_cy_px", "per_view_reprojection_errors_px", "skipped_views"}) {
    top.allow(key);
  }
  top.finish();
  try {
    k.validate(source);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return k;
}

CameraIntrinsics read_camera_info_file(const std::filesystem::path& path) {
  return parse_camera_info(detail::read_text_file(path, "camera_info file"), path.string());
}

}  // namespace dynzone::calibration
