#include "tests/calibration/synthetic_session.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <bot_core/image_t.hpp>
#include <drake/lcmt_panda_status.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "calibration/camera_info_file.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "perception/event_log.hpp"
#include "robot/kinematics.hpp"
#include "tests/support/panda.hpp"

namespace dynzone::calibration::testing {
namespace {

template <class Message>
std::vector<std::uint8_t> encode(const Message& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0) throw std::logic_error("LCM encode failed");
  return bytes;
}

// The board faces the camera: visible, 0.75..1.3 of the nominal distance, tilted < 50 deg.
bool board_in_view(const CameraIntrinsics& camera, const TagBoard& board, const Eigen::Isometry3d& X_CameraBoard, double distance_m) {
  const double z = X_CameraBoard.translation().z();
  if (z < 0.75 * distance_m || z > 1.3 * distance_m) return false;
  const Eigen::Vector3d n = X_CameraBoard.linear().col(2);
  if (n.dot(X_CameraBoard.translation().normalized()) < std::cos(50.0 * std::numbers::pi / 180.0)) return false;
  for (std::size_t t = 0; t < board.tags.size(); ++t) {
    for (const Eigen::Vector3d& p : board.corners_Board(t)) {
      const Eigen::Vector3d p_Camera = X_CameraBoard * (1.4 * p);  // the tags' white border and plate too
      if (p_Camera.z() <= 0.1) return false;
      const Eigen::Vector2d px = camera.project_px(p_Camera);
      if (px.x() < 20 || px.y() < 20 || px.x() > camera.width_px - 21 || px.y() > camera.height_px - 21) return false;
    }
  }
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_status(std::int64_t utime_us, const robot::Vector7d& q_rad, const robot::Vector7d& qd_radps,
                                        int num_joints) {
  drake::lcmt_panda_status m;
  m.utime = utime_us;
  m.num_joints = num_joints;
  const auto fill = [&](std::vector<double>& v, const robot::Vector7d* x) {
    v.assign(static_cast<std::size_t>(num_joints), 0.0);
    for (int i = 0; i < num_joints && i < robot::kNumJoints; ++i) v[static_cast<std::size_t>(i)] = x ? (*x)[i] : 0.0;
  };
  fill(m.joint_position, &q_rad);
  fill(m.joint_position_desired, &q_rad);
  fill(m.joint_velocity, &qd_radps);
  fill(m.joint_velocity_desired, &qd_radps);
  fill(m.joint_acceleration_desired, nullptr);
  fill(m.joint_torque, nullptr);
  fill(m.joint_torque_desired, nullptr);
  fill(m.joint_torque_external, nullptr);
  m.control_command_success_rate = 1.0;
  m.robot_mode = drake::lcmt_panda_status::kMove;
  m.robot_utime = utime_us;
  m.control_mode = 0;
  return encode(m);
}

std::vector<std::uint8_t> encode_raw_image(std::int64_t utime_us, int width, int height, int row_stride, int pixelformat,
                                           const std::vector<std::uint8_t>& data) {
  bot_core::image_t m;
  m.utime = utime_us;
  m.width = width;
  m.height = height;
  m.row_stride = row_stride;
  m.pixelformat = pixelformat;
  m.size = static_cast<int>(data.size());
  m.data = data;
  m.nmetadata = 0;
  return encode(m);
}

std::vector<std::uint8_t> encode_image(std::int64_t utime_us, const GrayImage& image, PixelFormat format) {
  using I = bot_core::image_t;
  const cv::Mat grey(image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  std::vector<std::uint8_t> data;
  switch (format) {
    case PixelFormat::kGray:
      return encode_raw_image(utime_us, image.width_px, image.height_px, image.width_px, I::PIXEL_FORMAT_GRAY, image.pixels);
    case PixelFormat::kRgb:
    case PixelFormat::kBgr: {
      cv::Mat colour;
      cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
      data.assign(colour.datastart, colour.dataend);
      return encode_raw_image(utime_us, image.width_px, image.height_px, 3 * image.width_px,
                              format == PixelFormat::kRgb ? int{I::PIXEL_FORMAT_RGB} : int{I::PIXEL_FORMAT_BGR}, data);
    }
    case PixelFormat::kMjpeg:
      if (!cv::imencode(".jpg", grey, data, {cv::IMWRITE_JPEG_QUALITY, 95})) throw std::logic_error("imencode failed");
      return encode_raw_image(utime_us, image.width_px, image.height_px, 0, I::PIXEL_FORMAT_MJPEG, data);
  }
  throw std::logic_error("unknown pixel format");
}

std::vector<std::uint8_t> SyntheticSession::log_bytes() const {
  std::vector<std::uint8_t> log;
  for (std::size_t i = 0; i < events.size(); ++i) {
    perception::append_log_event(log, static_cast<std::int64_t>(i), events[i].timestamp_us, events[i].channel, events[i].data);
  }
  return log;
}

SyntheticSession make_synthetic_session(const SessionSpec& spec) {
  const robot::Model& model = dynzone::test::panda();
  SyntheticSession s;
  s.camera = spec.camera;
  s.board = TagBoard::grid("tag36h11", 2, 2, 0.07, 0.014, 0);
  // The board on a plate on the flange, its printed face outwards (board z into the plate = -flange z).
  s.X_FlangeBoard = Eigen::Isometry3d::Identity();
  s.X_FlangeBoard.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.X_FlangeBoard.translation() = Eigen::Vector3d(0.012, -0.008, 0.015);
  // The camera looks at the board of the nominal configuration from camera_distance_m.
  robot::Vector7d q0;
  q0 << 0.1, -0.5, 0.0, -2.2, 0.0, 1.0, 0.785;
  Eigen::Isometry3d X_BoardCamera0 = Eigen::Isometry3d::Identity();
  X_BoardCamera0.linear() = rpy_deg(4.0, -3.0, 8.0);
  X_BoardCamera0.translation() = Eigen::Vector3d(0.02, -0.03, -spec.camera_distance_m);
  s.X_BaseCamera = robot::forward_kinematics(model, q0).X_BaseFlange * s.X_FlangeBoard * X_BoardCamera0;

  std::mt19937 rng(spec.seed);
  robot::Vector7d spread;
  spread << 0.25, 0.2, 0.25, 0.2, 0.6, 0.45, 0.7;
  while (static_cast<int>(s.q_rest_rad.size()) < spec.poses) {
    robot::Vector7d q = q0;
    for (int j = 0; j < robot::kNumJoints; ++j) q[j] += std::uniform_real_distribution<double>(-spread[j], spread[j])(rng);
    if ((q.array() < model.limits.q_min_rad.array() + 0.05).any() || (q.array() > model.limits.q_max_rad.array() - 0.05).any()) {
      continue;
    }
    const Eigen::Isometry3d X_BaseFlange = robot::forward_kinematics(model, q).X_BaseFlange;
    if (!board_in_view(s.camera, s.board, s.X_BaseCamera.inverse() * X_BaseFlange * s.X_FlangeBoard, spec.camera_distance_m)) {
      continue;
    }
    s.q_rest_rad.push_back(q);
    s.X_BaseFlange_true.push_back(X_BaseFlange);
  }

  std::normal_distribution<double> normal(0.0, 1.0);
  const auto noise = [&](double sigma) {
    robot::Vector7d v;
    for (int j = 0; j < robot::kNumJoints; ++j) v[j] = sigma * normal(rng);
    return v;
  };
  const double dt_s = 1.0 / spec.status_rate_hz;
  const auto us = [&](double t_s) { return spec.start_utime_us + static_cast<std::int64_t>(std::llround(t_s * 1e6)); };
  // Events are appended per segment in time order: states and images interleaved by time.
  std::vector<SessionEvent> images;
  double t_s = 0.0;
  std::int64_t status_index = 0;
  for (int k = 0; k < spec.poses; ++k) {
    const Eigen::Isometry3d X_CameraBoard = s.X_BaseCamera.inverse() * s.X_BaseFlange_true[static_cast<std::size_t>(k)] * s.X_FlangeBoard;
    const GrayImage image =
        render_board_view(s.board, s.camera, X_CameraBoard, RenderSettings{}, spec.seed * 1000u + static_cast<std::uint32_t>(k));
    const robot::Vector7d offset = noise(spec.q_offset_noise_rad);
    const robot::Vector7d& qa = s.q_rest_rad[static_cast<std::size_t>(k)];
    const double rest_end_s = t_s + spec.rest_s;
    if (spec.image_period_s > 0.0) {
      const int count = static_cast<int>(std::floor(spec.rest_s / spec.image_period_s - 1e-9));
      for (int i = 1; i <= count; ++i) {
        const double ti = t_s + i * spec.image_period_s;
        images.push_back({us(ti), spec.image_channel, encode_image(us(ti), image, spec.format)});
      }
    } else {
      images.push_back({us(rest_end_s - 0.05), spec.image_channel, encode_image(us(rest_end_s - 0.05), image, spec.format)});
    }
    const bool last = k + 1 == spec.poses;
    const double segment_end_s = rest_end_s + (last ? 0.0 : spec.move_s);
    if (!last && spec.image_while_moving) {
      const double tm = rest_end_s + 0.5 * spec.move_s;
      images.push_back({us(tm), spec.image_channel, encode_image(us(tm), image, spec.format)});
    }
    for (;; ++status_index) {
      const double ts = static_cast<double>(status_index) * dt_s;
      if (ts >= segment_end_s - 1e-9 && !last) break;
      if (ts > segment_end_s + 1e-9) break;
      robot::Vector7d q = qa + offset, qd = robot::Vector7d::Zero();
      if (!last && ts > rest_end_s) {
        const robot::Vector7d& qb = s.q_rest_rad[static_cast<std::size_t>(k + 1)];
        const double phase = (ts - rest_end_s) / spec.move_s;
        q = qa + offset + (qb - qa) * 0.5 * (1.0 - std::cos(std::numbers::pi * phase));
        qd = (qb - qa) * 0.5 * std::numbers::pi / spec.move_s * std::sin(std::numbers::pi * phase);
      }
      q += noise(spec.q_noise_rad);
      qd += noise(spec.qd_noise_radps);
      s.events.push_back({us(ts), spec.status_channel, encode_status(us(ts), q, qd)});
    }
    t_s = segment_end_s;
  }
  // Merge the images into the states by time (stable: a state first at equal times).
  std::vector<SessionEvent> merged;
  merged.reserve(s.events.size() + images.size());
  std::size_t i = 0;
  for (auto& image : images) {
    while (i < s.events.size() && s.events[i].timestamp_us <= image.timestamp_us) merged.push_back(std::move(s.events[i++]));
    merged.push_back(std::move(image));
  }
  while (i < s.events.size()) merged.push_back(std::move(s.events[i++]));
  s.events = std::move(merged);
  return s;
}

std::filesystem::path fresh_test_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(DYNZONE_BINARY_DIR) / "calibration_test_tmp" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path write_camera_yaml(const std::filesystem::path& dir, const CameraIntrinsics& camera) {
  IntrinsicsResult r;
  r.intrinsics = camera;
  r.board = "synthetic";
  write_camera_info_file(dir / "camera.yaml", r);
  return dir / "camera.yaml";
}

}  // namespace dynzone::calibration::testing
