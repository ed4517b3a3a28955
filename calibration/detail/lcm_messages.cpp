#include "calibration/detail/lcm_messages.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <bot_core/image_t.hpp>
#include <drake/lcmt_panda_status.hpp>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "lcmtypes/checked_decode.hpp"

namespace dynzone::calibration::detail {
namespace {

template <class Message>
std::string checked(std::span<const std::uint8_t> bytes, Message& message, const char* type) {
  const std::uint64_t got = lcmtypes::fingerprint_of(bytes);
  if (bytes.size() >= 8 && got != static_cast<std::uint64_t>(Message::getHash())) {
    const std::string_view name = lcmtypes::type_name_of(got);
    char text[160];
    if (name.empty()) {
      std::snprintf(text, sizeof text, "fingerprint 0x%016" PRIx64 " is no known type, not %s", got, type);
    } else {
      std::snprintf(text, sizeof text, "message is a %.*s, not %s", static_cast<int>(name.size()), name.data(), type);
    }
    return text;
  }
  return lcmtypes::decode_checked(bytes, message);
}

std::string format_name(std::int32_t format) {
  using I = bot_core::image_t;
  switch (format) {
    case I::PIXEL_FORMAT_RGBA:
      return "RGBA";
    case I::PIXEL_FORMAT_LE_GRAY16:
      return "LE_GRAY16";
    case I::PIXEL_FORMAT_INVALID:
      return "INVALID";
    default:
      return std::to_string(format);
  }
}

}  // namespace

std::string decode_robot_status(std::span<const std::uint8_t> bytes, int num_joints, RobotStatusSample& sample) {
  drake::lcmt_panda_status m;
  if (std::string why = checked(bytes, m, "drake.lcmt_panda_status"); !why.empty()) return why;
  if (m.num_joints != num_joints) {
    return "num_joints = " + std::to_string(m.num_joints) + ", the robot model has " + std::to_string(num_joints);
  }
  sample.utime_us = m.utime;
  sample.q_rad = Eigen::Map<const Eigen::VectorXd>(m.joint_position.data(), num_joints);
  sample.qd_radps = Eigen::Map<const Eigen::VectorXd>(m.joint_velocity.data(), num_joints);
  if (!sample.q_rad.allFinite() || !sample.qd_radps.allFinite()) return "joint_position or joint_velocity is not finite";
  sample.max_joint_speed_radps = sample.qd_radps.cwiseAbs().maxCoeff(&sample.fastest_joint);
  return {};
}

std::string decode_image_utime(std::span<const std::uint8_t> bytes, std::int64_t& utime_us) {
  bot_core::image_t m;
  if (std::string why = checked(bytes, m, "bot_core.image_t"); !why.empty()) return why;
  utime_us = m.utime;
  return {};
}

std::string decode_image(std::span<const std::uint8_t> bytes, GrayImage& image, std::int64_t& utime_us) {
  using I = bot_core::image_t;
  I m;
  if (std::string why = checked(bytes, m, "bot_core.image_t"); !why.empty()) return why;
  utime_us = m.utime;
  const std::string size = std::to_string(m.width) + "x" + std::to_string(m.height);
  if (m.width <= 0 || m.height <= 0) return "image size " + size + " is not positive";
  if (m.pixelformat == I::PIXEL_FORMAT_MJPEG) {
    const cv::Mat jpeg(1, static_cast<int>(m.data.size()), CV_8UC1, m.data.data());
    const cv::Mat grey = m.data.empty() ? cv::Mat() : cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) return "MJPEG data of " + std::to_string(m.data.size()) + " bytes does not decode";
    if (grey.cols != m.width || grey.rows != m.height) {
      return "MJPEG data is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + " but the message says " + size;
    }
    image = GrayImage(grey.cols, grey.rows);
    for (int row = 0; row < grey.rows; ++row) std::memcpy(&image.at(0, row), grey.ptr<std::uint8_t>(row), grey.cols);
    return {};
  }
  int channels = 0;
  if (m.pixelformat == I::PIXEL_FORMAT_GRAY) channels = 1;
  if (m.pixelformat == I::PIXEL_FORMAT_RGB || m.pixelformat == I::PIXEL_FORMAT_BGR) channels = 3;
  if (channels == 0) return "pixel format " + format_name(m.pixelformat) + " is not supported (GRAY, RGB, BGR or MJPEG)";
  const std::int64_t row_bytes = static_cast<std::int64_t>(m.width) * channels;
  if (m.row_stride < row_bytes) {
    return "row_stride " + std::to_string(m.row_stride) + " is shorter than a row of " + size + " (" + std::to_string(row_bytes) +
           " bytes)";
  }
  const std::int64_t needed = static_cast<std::int64_t>(m.row_stride) * (m.height - 1) + row_bytes;
  if (static_cast<std::int64_t>(m.data.size()) < needed) {
    return "data has " + std::to_string(m.data.size()) + " bytes, " + size + " with row_stride " + std::to_string(m.row_stride) +
           " needs " + std::to_string(needed);
  }
  const cv::Mat raw(m.height, m.width, channels == 1 ? CV_8UC1 : CV_8UC3, m.data.data(), static_cast<std::size_t>(m.row_stride));
  cv::Mat grey;
  if (channels == 1) {
    grey = raw;
  } else {
    cv::cvtColor(raw, grey, m.pixelformat == I::PIXEL_FORMAT_RGB ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  }
  image = GrayImage(m.width, m.height);
  for (int row = 0; row < m.height; ++row) std::memcpy(&image.at(0, row), grey.ptr<std::uint8_t>(row), m.width);
  return {};
}

}  // namespace dynzone::calibration::detail
