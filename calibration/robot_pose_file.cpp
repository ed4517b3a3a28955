#include "calibration/robot_pose_file.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "calibration/detail/yaml_strict.hpp"

namespace dynzone::calibration {
namespace {

constexpr double kQuaternionNormTolerance = 1e-3;
constexpr double kRotationTolerance = 1e-6;

bool parse_double(const std::string& text, double& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(value);
}

std::string number_text(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

}  // namespace

std::vector<std::string> split_fields(const std::string& text) {
  std::vector<std::string> fields;
  std::string field;
  for (const char c : text) {
    if (c == ',' || std::isspace(static_cast<unsigned char>(c))) {
      if (!field.empty()) fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  if (!field.empty()) fields.push_back(field);
  return fields;
}

Eigen::Isometry3d parse_pose(const std::vector<std::string>& fields, const std::string& what) {
  if (fields.size() != 7 && fields.size() != 16) {
    throw std::invalid_argument(what + ": " + std::to_string(fields.size()) +
                                " values; a pose is 'x y z qw qx qy qz' (7) or a row-major 4x4 matrix (16)");
  }
  std::vector<double> v(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (!parse_double(fields[i], v[i])) {
      throw std::invalid_argument(what + ": value " + std::to_string(i + 1) + " '" + fields[i] + "' is not a finite number");
    }
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (v.size() == 7) {
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      throw std::invalid_argument(what + ": quaternion (qw qx qy qz) = (" + fields[3] + " " + fields[4] + " " + fields[5] + " " +
                                  fields[6] + ") has norm " + number_text(q.norm()) + "; expected a unit quaternion");
    }
    X.linear() = q.normalized().toRotationMatrix();
    X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return X;
  }
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = v[static_cast<std::size_t>(i)];
  if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12)) {
    throw std::invalid_argument(what + ": the matrix's last row must be 0 0 0 1");
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > kRotationTolerance || R.determinant() < 0.0) {
    throw std::invalid_argument(what + ": the matrix's rotation is not orthonormal with determinant +1 (max |R^T R - I| = " +
                                number_text(error) + ", det = " + number_text(R.determinant()) + ")");
  }
  X.matrix() = M;
  return X;
}

Eigen::Isometry3d parse_pose(const std::string& text, const std::string& what) { return parse_pose(split_fields(text), what); }

std::vector<RobotPoseRecord> parse_robot_poses(const std::string& text, const std::string& source) {
  std::vector<RobotPoseRecord> records;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::vector<std::string> fields = split_fields(line);
    if (fields.empty()) continue;
    RobotPoseRecord record;
    record.line = line_number;
    double unused = 0.0;
    if (!parse_double(fields.front(), unused)) {
      record.image = fields.front();
      fields.erase(fields.begin());
    }
    const std::string where = source + ":" + std::to_string(line_number);
    if (!records.empty() && records.front().image.empty() != record.image.empty()) {
      throw std::invalid_argument(where + ": rows must either all start with an image name or none (line " +
                                  std::to_string(records.front().line) + " differs)");
    }
    record.X_BaseFlange = parse_pose(fields, where);
    records.push_back(std::move(record));
  }
  return records;
}

std::vector<RobotPoseRecord> read_robot_pose_file(const std::filesystem::path& path) {
  std::vector<RobotPoseRecord> records;
  try {
    records = parse_robot_poses(detail::read_text_file(path, "robot pose file"), path.string());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (records.empty()) throw std::runtime_error("robot pose file '" + path.string() + "' holds no pose");
  return records;
}

std::vector<PosedImage> pair_images_with_poses(const std::vector<std::filesystem::path>& images, const std::vector<RobotPoseRecord>& poses,
                                               const std::string& poses_source) {
  if (poses.empty() || poses.front().image.empty()) {
    if (images.size() != poses.size()) {
      throw std::runtime_error(poses_source + " has " + std::to_string(poses.size()) + " robot poses but there are " +
                               std::to_string(images.size()) + " images; hand-eye needs exactly one pose per image");
    }
    std::vector<PosedImage> paired;
    for (std::size_t i = 0; i < images.size(); ++i) paired.push_back({images[i], poses[i].X_BaseFlange});
    return paired;
  }
  std::map<std::string, std::filesystem::path> by_name;
  for (const auto& image : images) by_name[image.filename().string()] = image;
  std::map<std::string, int> used;
  std::vector<PosedImage> paired;
  for (const auto& record : poses) {
    const auto found = by_name.find(record.image);
    if (found == by_name.end()) {
      throw std::runtime_error(poses_source + ":" + std::to_string(record.line) + ": image '" + record.image + "' is not among the " +
                               std::to_string(images.size()) + " images");
    }
    if (const auto [it, inserted] = used.emplace(record.image, record.line); !inserted) {
      throw std::runtime_error(poses_source + ":" + std::to_string(record.line) + ": image '" + record.image +
                               "' already has a pose on line " + std::to_string(it->second));
    }
    paired.push_back({found->second, record.X_BaseFlange});
  }
  if (paired.size() != images.size()) {
    std::string missing;
    for (const auto& [name, path] : by_name) {
      if (used.count(name) == 0) missing += (missing.empty() ? "'" : ", '") + name + "'";
    }
    throw std::runtime_error(poses_source + " has " + std::to_string(poses.size()) + " robot poses but there are " +
                             std::to_string(images.size()) + " images; no pose for " + missing);
  }
  return paired;
}

}  // namespace dynzone::calibration
