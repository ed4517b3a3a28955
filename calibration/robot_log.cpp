#include "calibration/robot_log.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>

#include "calibration/detail/lcm_messages.hpp"
#include "perception/event_log.hpp"
#include "robot/kinematics.hpp"
#include "robot/model.hpp"

namespace dynzone::calibration {
namespace {

std::string seconds(double s, int digits = 3) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, s);
  return text;
}

struct ImageEvent {
  std::int64_t event_number = 0;
  std::int64_t log_time_us = 0;
  std::int64_t utime_us = 0;
  std::span<const std::uint8_t> data;
};

std::string channel_list(const std::map<std::string, int>& channels) {
  if (channels.empty()) return "the log has no events";
  std::string text = "channels in the log:";
  for (const auto& [name, count] : channels) text += " " + name + " (" + std::to_string(count) + ")";
  return text;
}

}  // namespace

FlangeKinematics load_flange_kinematics(const std::filesystem::path& urdf_path, const std::filesystem::path& params_path) {
  auto model = std::make_shared<const robot::Model>(robot::load_model(urdf_path.string(), params_path.string()));
  FlangeKinematics k;
  k.num_joints = robot::kNumJoints;
  k.X_BaseFlange = [model](const Eigen::VectorXd& q_rad) {
    if (q_rad.size() != robot::kNumJoints) {
      throw std::invalid_argument("flange kinematics: q has " + std::to_string(q_rad.size()) + " entries, the model " +
                                  std::to_string(robot::kNumJoints));
    }
    return robot::forward_kinematics(*model, robot::Vector7d(q_rad)).X_BaseFlange;
  };
  return k;
}

void RobotLogParams::validate() const {
  if (status_channel.empty()) throw std::invalid_argument("--status-channel must not be empty");
  if (image_channel.empty()) throw std::invalid_argument("--image-channel must not be empty");
  if (status_channel == image_channel) {
    throw std::invalid_argument("--status-channel and --image-channel are both '" + status_channel + "'");
  }
  if (!(max_time_offset_s > 0.0 && std::isfinite(max_time_offset_s))) {
    throw std::invalid_argument("max_time_offset_s = " + std::to_string(max_time_offset_s) + " must be > 0");
  }
  if (!(max_joint_speed_radps > 0.0 && std::isfinite(max_joint_speed_radps))) {
    throw std::invalid_argument("max_joint_speed_radps = " + std::to_string(max_joint_speed_radps) + " must be > 0");
  }
}

RobotLogViews read_robot_log(std::span<const std::uint8_t> log, const std::string& source, const RobotLogParams& params,
                             const FlangeKinematics& kinematics) {
  params.validate();
  if (!kinematics.X_BaseFlange) throw std::invalid_argument("read_robot_log: no flange kinematics given");
  const std::string where = "robot log '" + source + "'";
  const std::string short_name = std::filesystem::path(source).filename().string();

  perception::LogReader reader(log);
  std::vector<detail::RobotStatusSample> states;
  std::vector<ImageEvent> images;
  std::map<std::string, int> channels;
  std::int64_t first_log_time_us = 0;
  bool first = true;
  while (const auto event = reader.next()) {
    if (first) first_log_time_us = event->timestamp_us;
    first = false;
    ++channels[std::string(event->channel)];
    const std::string at = where + ", event " + std::to_string(event->event_number) + " on '" + std::string(event->channel) + "': ";
    if (event->channel == params.status_channel) {
      detail::RobotStatusSample sample;
      if (std::string why = detail::decode_robot_status(event->data, kinematics.num_joints, sample); !why.empty()) {
        throw std::runtime_error(at + why);
      }
      states.push_back(std::move(sample));
    } else if (event->channel == params.image_channel) {
      ImageEvent image{event->event_number, event->timestamp_us, 0, event->data};
      if (std::string why = detail::decode_image_utime(event->data, image.utime_us); !why.empty()) {
        throw std::runtime_error(at + why);
      }
      images.push_back(image);
    }
  }
  const perception::LogReadStats& stats = reader.stats();
  if (stats.resyncs > 0) {
    throw std::runtime_error(where + " is corrupt: " + stats.first_problem + " (" + std::to_string(stats.resyncs) + " bad headers, " +
                             std::to_string(stats.bytes_skipped) + " bytes skipped)");
  }
  RobotLogViews out;
  if (stats.truncated_tail) out.note = "the log ends inside an event (recorder stopped mid-write); that event is ignored";
  out.image_events = static_cast<int>(images.size());
  out.status_events = static_cast<int>(states.size());
  if (images.empty()) {
    throw std::runtime_error(where + " has no images on channel '" + params.image_channel + "' (" + channel_list(channels) +
                             "); set --image-channel");
  }
  if (states.empty()) {
    throw std::runtime_error(where + " has no robot state on channel '" + params.status_channel + "' (" + channel_list(channels) +
                             "); set --status-channel");
  }

  std::stable_sort(states.begin(), states.end(), [](const auto& a, const auto& b) { return a.utime_us < b.utime_us; });
  // Rest periods: maximal runs of states at rest, numbered; -1 while moving.
  std::vector<int> period(states.size(), -1);
  int periods = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i].max_joint_speed_radps >= params.max_joint_speed_radps) continue;
    if (i == 0 || period[i - 1] < 0) ++periods;
    period[i] = periods - 1;
  }

  struct Candidate {
    std::size_t image;
    std::size_t state;
  };
  std::map<int, Candidate> last_of_period;
  const auto tolerance_us = static_cast<std::int64_t>(std::llround(params.max_time_offset_s * 1e6));
  const auto by_time = [](const detail::RobotStatusSample& s, std::int64_t t) { return s.utime_us < t; };
  for (std::size_t i = 0; i < images.size(); ++i) {
    const ImageEvent& image = images[i];
    const std::string name = short_name + " event " + std::to_string(image.event_number) + " (t " +
                             seconds(1e-6 * static_cast<double>(image.log_time_us - first_log_time_us)) + " s)";
    const auto lo = std::lower_bound(states.begin(), states.end(), image.utime_us - tolerance_us, by_time);
    const auto hi = std::lower_bound(lo, states.end(), image.utime_us + tolerance_us + 1, by_time);
    if (lo == hi) {
      const auto after = std::lower_bound(states.begin(), states.end(), image.utime_us, by_time);
      double nearest_s = INFINITY;
      if (after != states.end()) nearest_s = 1e-6 * static_cast<double>(after->utime_us - image.utime_us);
      if (after != states.begin()) nearest_s = std::min(nearest_s, 1e-6 * static_cast<double>(image.utime_us - std::prev(after)->utime_us));
      out.skipped.push_back({name, "no robot state within " + seconds(1e3 * params.max_time_offset_s, 0) + " ms of the image (nearest " +
                                       seconds(nearest_s) + " s away; image utime " + std::to_string(image.utime_us) + " us, states " +
                                       std::to_string(states.front().utime_us) + ".." + std::to_string(states.back().utime_us) + " us)"});
      continue;
    }
    const auto fastest =
        std::max_element(lo, hi, [](const auto& a, const auto& b) { return a.max_joint_speed_radps < b.max_joint_speed_radps; });
    if (fastest->max_joint_speed_radps >= params.max_joint_speed_radps) {
      out.skipped.push_back({name, "robot moving: |qd| = " + seconds(fastest->max_joint_speed_radps, 4) + " rad/s at joint " +
                                       std::to_string(fastest->fastest_joint + 1) + " (at rest below " +
                                       seconds(params.max_joint_speed_radps, 4) + ")"});
      continue;
    }
    auto nearest = lo;
    for (auto it = lo; it != hi; ++it) {
      if (std::llabs(it->utime_us - image.utime_us) < std::llabs(nearest->utime_us - image.utime_us)) nearest = it;
    }
    const auto state = static_cast<std::size_t>(nearest - states.begin());
    const auto [it, inserted] = last_of_period.try_emplace(period[state], Candidate{i, state});
    if (!inserted) {
      ++out.same_pose_images;
      if (images[it->second.image].utime_us <= image.utime_us) it->second = {i, state};
    }
  }

  std::vector<Candidate> chosen;
  for (const auto& [p, c] : last_of_period) chosen.push_back(c);
  std::sort(chosen.begin(), chosen.end(), [](const Candidate& a, const Candidate& b) { return a.image < b.image; });
  for (const Candidate& c : chosen) {
    const ImageEvent& event = images[c.image];
    RobotLogView view;
    view.name = short_name + " event " + std::to_string(event.event_number) + " (t " +
                seconds(1e-6 * static_cast<double>(event.log_time_us - first_log_time_us)) + " s)";
    view.event_number = event.event_number;
    if (std::string why = detail::decode_image(event.data, view.image, view.utime_us); !why.empty()) {
      throw std::runtime_error(where + ", event " + std::to_string(event.event_number) + " on '" + params.image_channel + "': " + why);
    }
    view.q_rad = states[c.state].q_rad;
    view.X_BaseFlange = kinematics.X_BaseFlange(view.q_rad);
    view.time_offset_s = 1e-6 * static_cast<double>(std::llabs(states[c.state].utime_us - event.utime_us));
    out.views.push_back(std::move(view));
  }
  return out;
}

RobotLogViews read_robot_log_file(const std::filesystem::path& path, const RobotLogParams& params, const FlangeKinematics& kinematics) {
  // Mapped, not read: a session with a 30 Hz raw camera is gigabytes, and only one image per rest
  // period is ever decoded.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("robot log '" + path.string() + "' cannot be opened: " + std::strerror(errno));
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    throw std::runtime_error("robot log '" + path.string() + "' is not a regular file");
  }
  const auto size = static_cast<std::size_t>(info.st_size);
  void* mapped = size == 0 ? nullptr : ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (mapped == MAP_FAILED) throw std::runtime_error("robot log '" + path.string() + "' cannot be mapped: " + std::strerror(errno));
  const std::unique_ptr<void, std::function<void(void*)>> unmap(mapped, [size](void* p) {
    if (p != nullptr) ::munmap(p, size);
  });
  if (mapped != nullptr) ::madvise(mapped, size, MADV_SEQUENTIAL);
  return read_robot_log({static_cast<const std::uint8_t*>(mapped), size}, path.string(), params, kinematics);
}

}  // namespace dynzone::calibration
