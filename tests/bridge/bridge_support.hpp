#pragma once
// What the bridge tests share: `dynzone robot driver --sim` as a child process, a wiretap on the
// robot's channels, a session against the driver as a child process, and small readers.
#include "bridge/lcm_panda.hpp"
#include "drake/lcmt_panda_command.hpp"
#include "drake/lcmt_panda_status.hpp"
#include "lcmtypes/checked_decode.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/lcm_bus.hpp"
#include "tests/support/panda.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

namespace dynzone::bridge::test_support {

using Clock = std::chrono::steady_clock;
using test::read_text;
using test::run_cli;
using test::TempDir;

inline const std::string kSession = test::data_path("sessions/walk_131_02.lcmlog");
inline constexpr const char* kNoMulticast = "no UDP multicast on loopback on this host (docs/sessions.md: ip route add 224.0.0.0/4 dev lo)";

/// `dynzone robot driver --sim` as a child process, ended (SIGINT) with the object.
class Driver {
 public:
  Driver(const TempDir& dir, const std::string& url, std::vector<std::string> extra = {}, const std::string& tag = "driver")
      : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
    std::vector<std::string> args = {test::dynzone_binary(), "robot", "driver", "--sim", "--lcm-url", url};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = test::spawn_process(args, out_, err_);
    ready_ = pid_ > 0 && test::wait_for_text(out_, "running, Ctrl-C ends");
  }
  ~Driver() { stop(); }
  [[nodiscard]] bool ready() const { return ready_; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  /// SIGINT, then the exit code.
  int stop() {
    if (pid_ <= 0) return code_;
    ::kill(pid_, SIGINT);
    code_ = test::wait_process(pid_);
    pid_ = -1;
    return code_;
  }
  void kill_hard() {
    ::kill(pid_, SIGKILL);
    code_ = test::wait_process(pid_);
    pid_ = -1;
  }
  [[nodiscard]] std::string out() const { return read_text(out_); }
  [[nodiscard]] std::string err() const { return read_text(err_); }

 private:
  std::string out_, err_;
  pid_t pid_ = -1;
  int code_ = -1;
  bool ready_ = false;
};

/// Listens to the robot's channels in this process and keeps what went over the wire.
class Wiretap {
 public:
  explicit Wiretap(const std::string& url) : bus_(url) {
    lcm_subscribe(bus_.getUnderlyingLCM(), kCommandChannel, &Wiretap::on_command, this);
    lcm_subscribe(bus_.getUnderlyingLCM(), kStatusChannel, &Wiretap::on_status, this);
    thread_ = std::thread([this] {
      while (!stop_) bus_.handleTimeout(20);
    });
  }
  ~Wiretap() {
    stop_ = true;
    thread_.join();
  }
  struct Status {
    Clock::time_point at;
    std::int64_t robot_utime;
    int robot_mode;
    robot::Vector7d q;
  };
  std::vector<Clock::time_point> commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  std::vector<Status> statuses() const {
    std::lock_guard lock(mutex_);
    return statuses_;
  }
  lcm::LCM& bus() { return bus_; }

 private:
  static void on_command(const lcm_recv_buf_t*, const char*, void* self) {
    auto& w = *static_cast<Wiretap*>(self);
    std::lock_guard lock(w.mutex_);
    w.commands_.push_back(Clock::now());
  }
  static void on_status(const lcm_recv_buf_t* rbuf, const char*, void* self) {
    auto& w = *static_cast<Wiretap*>(self);
    drake::lcmt_panda_status s;
    const std::span<const std::uint8_t> bytes(static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size);
    if (!lcmtypes::decode_checked(bytes, s).empty() || s.num_joints != 7) return;
    Status st{Clock::now(), s.robot_utime, s.robot_mode, robot::Vector7d::Map(s.joint_position.data())};
    std::lock_guard lock(w.mutex_);
    w.statuses_.push_back(st);
  }
  lcm::LCM bus_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<Clock::time_point> commands_;
  std::vector<Status> statuses_;
};

inline drake::lcmt_panda_command velocity_command(const robot::Vector7d& v, std::int64_t utime) {
  drake::lcmt_panda_command c;
  c.utime = utime;
  c.num_joint_position = 0;
  c.num_joint_velocity = 7;
  c.joint_velocity.assign(v.data(), v.data() + 7);
  c.num_joint_torque = 0;
  c.control_mode_expected = static_cast<std::int8_t>(PandaControlMode::kVelocity);
  return c;
}

/// A session against the driver on `url`, as a child process.
inline pid_t start_session(const TempDir& dir, const std::string& url, std::vector<std::string> extra = {}) {
  // The task takes about 11 s with this person; 30 s bounds a run whose cycles come late (the
  // sanitizer builds), where a real robot stops and waits.
  std::vector<std::string> args = {
      test::dynzone_binary(), "replay", kSession,     "--seed",     "1",  "--realtime", "--robot",  "lcm", "--lcm-url", url,
      "--telemetry",          "off",    "--no-plots", "--max-time", "30", "--out",      dir / "out"};
  args.insert(args.end(), extra.begin(), extra.end());
  return test::spawn_process(args, dir / "session.out", dir / "session.err");
}

inline nlohmann::json json_file(const std::string& path) { return nlohmann::json::parse(read_text(path)); }

inline bool any_event(const nlohmann::json& events, const std::string& kind, const std::string& text) {
  for (const auto& e : events)
    if (e["kind"] == kind && e["text"].get<std::string>().find(text) != std::string::npos) return true;
  return false;
}

}  // namespace dynzone::bridge::test_support
