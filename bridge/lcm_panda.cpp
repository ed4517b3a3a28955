#include "bridge/lcm_panda.hpp"

#include "drake/lcmt_panda_command.hpp"
#include "drake/lcmt_panda_status.hpp"
#include "lcmtypes/channel.hpp"
#include "lcmtypes/checked_decode.hpp"
#include "perception/lcm_datagram.hpp"

#include <lcm/lcm.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace dynzone::bridge {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kJoints = robot::kNumJoints;
// How long a control step waits for a status newer than the one the step before used.
constexpr auto kStatusWait = std::chrono::microseconds(500);

std::string fmt(const char* f, double a = 0.0, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

bool finite7(const std::vector<double>& v) {
  return v.size() == kJoints && std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Status arrival → command published, in 1 µs bins up to 50 ms (the last bin holds the rest).
class LatencyHistogram {
 public:
  void add(double s) {
    const auto bin = static_cast<std::size_t>(std::clamp(s * 1e6, 0.0, static_cast<double>(kBins - 1)));
    ++bins_[bin];
    ++count_;
    max_s_ = std::max(max_s_, s);
  }
  [[nodiscard]] double quantile_s(double q) const {
    if (count_ == 0) return kNaN;
    const auto rank = static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_)));
    std::int64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b)
      if ((seen += bins_[b]) >= std::max<std::int64_t>(rank, 1)) return static_cast<double>(b) * 1e-6;
    return max_s_;
  }
  [[nodiscard]] double max_s() const { return count_ == 0 ? kNaN : max_s_; }

 private:
  static constexpr std::size_t kBins = 50000;
  std::vector<std::int64_t> bins_ = std::vector<std::int64_t>(kBins, 0);
  std::int64_t count_ = 0;
  double max_s_ = 0.0;
};

}  // namespace

void LcmPandaParams::validate() const {
  auto in = [](double v, double lo, double hi, const char* name) {
    if (!(v >= lo && v <= hi))
      throw std::invalid_argument(std::string(name) + " = " + std::to_string(v) + " must be in [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) + "]");
  };
  in(max_status_age_s, 0.002, 1.0, "max_status_age_s");
  in(lost_after_s, max_status_age_s, 10.0, "lost_after_s (at least max_status_age_s)");
  in(max_tracking_error_rad, 1e-3, 1.0, "max_tracking_error_rad");
  in(position_gain_per_s, 0.0, 200.0, "position_gain_per_s");
  in(filter_lead_s, 0.0, 0.1, "filter_lead_s");
  if (mode != PandaControlMode::kVelocity && mode != PandaControlMode::kPosition)
    throw std::invalid_argument("the robot over LCM is commanded in velocity or position mode");
  for (const auto& [role, name] : {std::pair{"status", &status_channel}, std::pair{"command", &command_channel}})
    if (const std::string why = lcmtypes::literal_channel_problem(*name); !why.empty())
      throw std::invalid_argument(std::string("the ") + role + " " + why);
  if (status_channel == command_channel) throw std::invalid_argument("the status and command channels must be two different names");
}

struct LcmPanda::Impl {
  const robot::Model& model;
  LcmPandaParams params;
  lcm_t* lcm = nullptr;
  std::atomic<bool> stop{false};
  std::thread thread;

  // Receiver thread only.
  drake::lcmt_panda_status decoded;
  drake::lcmt_panda_command heard;

  mutable std::mutex mutex;  // guards the block below
  std::condition_variable status_arrived;
  bool have_status = false;
  robot::Vector7d q = robot::Vector7d::Zero(), qd = robot::Vector7d::Zero(), tau = robot::Vector7d::Zero();
  std::int8_t robot_mode = 0;
  std::int64_t robot_utime = 0, restart_from_us = 0, restart_to_us = 0;
  Clock::time_point arrived;
  bool restarted = false, foreign = false;
  std::int64_t foreign_utime = 0;
  int foreign_mode = 0;
  std::array<std::int64_t, 4096> sent{};  // utimes of the newest commands sent (a ring)
  std::size_t sent_next = 0;
  LcmPandaStats stats;
  LatencyHistogram latency;

  // Session thread only.
  robot::PlantFault fault = robot::PlantFault::kNone;  // latched once it ends the session
  double fault_age_s = 0.0, fault_error_rad = 0.0;
  int fault_joint = 0;
  std::int8_t fault_robot_mode = 0;
  Clock::time_point used_arrival;  // arrival of the status this step measured
  const Clock::time_point created = Clock::now();
  drake::lcmt_panda_command command;
  std::vector<std::uint8_t> buffer;
  std::int64_t last_utime = 0;

  Impl(const robot::Model& m, const LcmPandaParams& p) : model(m), params(p) {}

  static void on_status(const lcm_recv_buf_t* rbuf, const char*, void* self) { static_cast<Impl*>(self)->handle_status(rbuf); }
  static void on_command(const lcm_recv_buf_t* rbuf, const char*, void* self) { static_cast<Impl*>(self)->handle_command(rbuf); }

  void reject(const std::string& why) {
    std::lock_guard lock(mutex);
    ++stats.statuses_rejected;
    if (stats.first_problem.empty()) stats.first_problem = why;
  }

  void handle_status(const lcm_recv_buf_t* rbuf) {
    const Clock::time_point now = Clock::now();
    const auto bytes = perception::lcm_message_bytes(rbuf->data, rbuf->data_size);
    if (!bytes) return reject("malformed datagram: liblcm reports an impossible size of " + std::to_string(rbuf->data_size) + " bytes");
    if (std::string e = lcmtypes::decode_checked(*bytes, decoded); !e.empty()) return reject(e);
    if (decoded.num_joints != kJoints) return reject("a status with " + std::to_string(decoded.num_joints) + " joints, not 7");
    if (!finite7(decoded.joint_position) || !finite7(decoded.joint_velocity) || !finite7(decoded.joint_torque))
      return reject("a status with a non-finite joint position, velocity or torque");
    std::lock_guard lock(mutex);
    ++stats.statuses;
    if (have_status && decoded.robot_utime < robot_utime && !restarted) {
      restarted = true;
      restart_from_us = robot_utime;
      restart_to_us = decoded.robot_utime;
    }
    for (int i = 0; i < kJoints; ++i) {
      q[i] = decoded.joint_position[static_cast<std::size_t>(i)];
      qd[i] = decoded.joint_velocity[static_cast<std::size_t>(i)];
      tau[i] = decoded.joint_torque[static_cast<std::size_t>(i)];
    }
    robot_mode = decoded.robot_mode;
    robot_utime = decoded.robot_utime;
    arrived = now;
    have_status = true;
    status_arrived.notify_all();
  }

  void handle_command(const lcm_recv_buf_t* rbuf) {
    const auto bytes = perception::lcm_message_bytes(rbuf->data, rbuf->data_size);
    // Anything on the command channel that is not our own command is someone else's.
    const bool decodes = bytes && lcmtypes::decode_checked(*bytes, heard).empty();
    std::lock_guard lock(mutex);
    // Newest first: our own command loops back within a millisecond or two.
    bool ours = false;
    for (std::size_t k = 0; decodes && heard.utime != 0 && k < sent.size() && !ours; ++k)
      ours = sent[(sent_next + sent.size() - 1 - k) % sent.size()] == heard.utime;
    if (ours) return;
    ++stats.foreign_commands;
    if (!foreign) {
      foreign = true;
      foreign_utime = decodes ? heard.utime : 0;
      foreign_mode = decodes ? heard.control_mode_expected : -1;
    }
  }

  void run() {
    while (!stop.load(std::memory_order_relaxed))
      if (lcm_handle_timeout(lcm, 20) < 0) break;
  }

  void latch(robot::PlantFault f) {
    if (!robot::ends_session(fault)) fault = f;
  }
};

LcmPanda::LcmPanda(const robot::Model& model, const LcmPandaParams& params) {
  params.validate();
  impl_ = std::make_unique<Impl>(model, params);
  Impl& m = *impl_;
  m.lcm = lcm_create(params.lcm_url.empty() ? nullptr : params.lcm_url.c_str());
  if (!m.lcm) throw std::runtime_error("cannot open the robot's LCM bus '" + params.lcm_url + "'");
  if (!lcm_subscribe(m.lcm, params.status_channel.c_str(), &Impl::on_status, &m) ||
      !lcm_subscribe(m.lcm, params.command_channel.c_str(), &Impl::on_command, &m)) {
    lcm_destroy(m.lcm);
    throw std::runtime_error("cannot subscribe the robot's channels '" + params.status_channel + "' and '" + params.command_channel + "'");
  }
  // One command's storage for the whole session: the mode's array has 7 entries, the others none.
  drake::lcmt_panda_command& c = m.command;
  c.num_joint_position = params.mode == PandaControlMode::kPosition ? kJoints : 0;
  c.num_joint_velocity = params.mode == PandaControlMode::kVelocity ? kJoints : 0;
  c.num_joint_torque = 0;
  c.joint_position.assign(static_cast<std::size_t>(c.num_joint_position), 0.0);
  c.joint_velocity.assign(static_cast<std::size_t>(c.num_joint_velocity), 0.0);
  c.control_mode_expected = static_cast<std::int8_t>(params.mode);
  m.buffer.resize(static_cast<std::size_t>(c.getEncodedSize()));
  m.thread = std::thread([&m] { m.run(); });
}

LcmPanda::~LcmPanda() {
  impl_->stop = true;
  impl_->thread.join();
  lcm_destroy(impl_->lcm);
}

void LcmPanda::wait_until_ready(const robot::Vector7d& q_start_rad, double timeout_s, double tolerance_rad) {
  Impl& m = *impl_;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  for (;;) {
    {
      std::lock_guard lock(m.mutex);
      if (m.have_status && Clock::now() - m.arrived < std::chrono::duration<double>(m.params.max_status_age_s)) break;
    }
    if (Clock::now() >= end) {
      const LcmPandaStats st = stats();
      throw std::runtime_error(
          "no robot status on " + m.params.status_channel + " of '" + m.params.lcm_url + "' within " + fmt("%.1f s", timeout_s) +
          " (is drake-franka-driver or `dynzone robot driver --sim` running on that bus?)" +
          (st.first_problem.empty() ? "" : "; " + std::to_string(st.statuses_rejected) + " rejected, first: " + st.first_problem));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::lock_guard lock(m.mutex);
  if (m.robot_mode != static_cast<std::int8_t>(PandaRobotMode::kMove))
    throw std::runtime_error("the robot reports mode " + to_string(static_cast<PandaRobotMode>(m.robot_mode)) +
                             ", not move: start the driver in " + to_string(m.params.mode) + " mode and clear any error first");
  for (int i = 0; i < kJoints; ++i)
    if (!(std::abs(m.q[i] - q_start_rad[i]) <= tolerance_rad))
      throw std::runtime_error(
          "the robot's joint " + std::to_string(i + 1) +
          fmt(" is at %.4f rad, %.4f rad from the task's start (tolerance %.4f rad): ", m.q[i], m.q[i] - q_start_rad[i], tolerance_rad) +
          "move it to the first way point before the session");
  if (m.foreign) throw std::runtime_error("another process already publishes on " + m.params.command_channel + ": one commander at a time");
}

void LcmPanda::measure(double, robot::PlantReading& out) {
  Impl& m = *impl_;
  const Clock::time_point now = Clock::now();
  out.measured.qdd_radps2.setZero();
  out.tau_clamped = false;
  {
    std::unique_lock lock(m.mutex);
    // The status this step answers: a new one if it comes within kStatusWait (the two loops run
    // at the same rate with some phase between them; waiting for it keeps the command close
    // behind the status), else the newest there is.
    if (m.have_status && m.arrived == m.used_arrival)
      m.status_arrived.wait_until(lock, now + kStatusWait, [&] { return m.arrived != m.used_arrival; });
    const double age_s = std::chrono::duration<double>(Clock::now() - (m.have_status ? m.arrived : m.created)).count();
    if (m.foreign)
      m.latch(robot::PlantFault::kForeignCommander);
    else if (m.restarted)
      m.latch(robot::PlantFault::kDriverRestarted);
    else if (age_s > m.params.lost_after_s) {
      m.latch(robot::PlantFault::kDriverLost);
      m.fault_age_s = age_s;
    } else if (m.have_status && m.robot_mode != static_cast<std::int8_t>(PandaRobotMode::kMove)) {
      m.latch(robot::PlantFault::kRobotError);
      m.fault_robot_mode = m.robot_mode;
    }
    if (!robot::ends_session(m.fault)) {
      if (m.have_status && age_s <= m.params.max_status_age_s)
        m.fault = robot::PlantFault::kNone;
      else {
        m.fault = robot::PlantFault::kStatusStale;
        m.fault_age_s = age_s;
      }
    }
    out.fault = m.fault;
    m.used_arrival = m.arrived;
    if (m.fault == robot::PlantFault::kNone) {
      out.measured.q_rad = m.q;
      out.measured.qd_radps = m.qd;
    } else {
      out.measured.q_rad.setConstant(kNaN);
      out.measured.qd_radps.setConstant(kNaN);
    }
    out.tau_Nm = m.have_status ? m.tau : robot::Vector7d::Constant(kNaN);
  }
}

void LcmPanda::apply(const robot::JointState& reference, robot::PlantReading& reading) {
  Impl& m = *impl_;
  if (robot::ends_session(m.fault)) return;
  const bool known = reading.fault == robot::PlantFault::kNone;
  if (known) {
    int worst = 0;
    const robot::Vector7d error = reference.q_rad - reading.measured.q_rad;
    error.cwiseAbs().maxCoeff(&worst);
    if (!(std::abs(error[worst]) <= m.params.max_tracking_error_rad)) {
      m.fault = robot::PlantFault::kOffReference;
      m.fault_joint = worst;
      m.fault_error_rad = error[worst];
      return;  // the next measure() ends the session; this step sends nothing
    }
  }
  drake::lcmt_panda_command& c = m.command;
  if (m.params.mode == PandaControlMode::kVelocity) {
    for (int i = 0; i < kJoints; ++i) {
      const double feedback = known ? m.params.position_gain_per_s * (reference.q_rad[i] - reading.measured.q_rad[i]) : 0.0;
      const double limit = m.model.limits.qd_max_radps[i];
      const double lead = m.params.filter_lead_s * reference.qdd_radps2[i];
      c.joint_velocity[static_cast<std::size_t>(i)] = std::clamp(reference.qd_radps[i] + lead + feedback, -limit, limit);
    }
  } else {
    for (int i = 0; i < kJoints; ++i) c.joint_position[static_cast<std::size_t>(i)] = reference.q_rad[i];
  }
  c.utime = std::max(wall_clock_us(), m.last_utime + 1);
  m.last_utime = c.utime;
  const int n = c.encode(m.buffer.data(), 0, static_cast<int>(m.buffer.size()));
  {
    std::lock_guard lock(m.mutex);
    m.sent[m.sent_next] = c.utime;  // before publishing: our own command may loop back at once
    m.sent_next = (m.sent_next + 1) % m.sent.size();
  }
  const int rc = n > 0 ? lcm_publish(m.lcm, m.params.command_channel.c_str(), m.buffer.data(), static_cast<unsigned>(n)) : -1;
  const Clock::time_point published = Clock::now();
  std::lock_guard lock(m.mutex);
  if (rc != 0) {
    ++m.stats.publish_errors;
    return;
  }
  ++m.stats.commands_sent;
  if (known) m.latency.add(std::chrono::duration<double>(published - m.used_arrival).count());
}

std::string LcmPanda::describe_fault() const {
  const Impl& m = *impl_;
  const std::string& status = m.params.status_channel;
  const std::string& command = m.params.command_channel;
  std::lock_guard lock(m.mutex);
  switch (m.fault) {
    case robot::PlantFault::kNone:
      return "";
    case robot::PlantFault::kStatusStale:
      return fmt("the newest status is %.3f s old, limit %.3f s (--max-status-age): the robot's state is unknown, stopping", m.fault_age_s,
                 m.params.max_status_age_s);
    case robot::PlantFault::kDriverLost:
      return "no status on " + status +
             fmt(" for %.3f s (limit %.3f s): the driver is gone; nothing more is sent (the driver turns a missing command into zero "
                 "velocity)",
                 m.fault_age_s, m.params.lost_after_s);
    case robot::PlantFault::kRobotError:
      return "the robot reports mode " + to_string(static_cast<PandaRobotMode>(m.fault_robot_mode)) +
             ", not move: it has stopped on its own (a reflex, the user stop or a rejected command); nothing more is sent, "
             "recover the robot and start a new session";
    case robot::PlantFault::kDriverRestarted:
      return "the robot's clock went back from " + std::to_string(m.restart_from_us) + " to " + std::to_string(m.restart_to_us) +
             " us: the driver restarted; nothing more is sent, start a new session";
    case robot::PlantFault::kForeignCommander:
      return "a command this session did not send arrived on " + command +
             (m.foreign_mode < 0 ? std::string(" (it did not decode)")
                                 : " (utime " + std::to_string(m.foreign_utime) + ", mode " + std::to_string(m.foreign_mode) + ")") +
             ": another process commands the robot; nothing more is sent";
    case robot::PlantFault::kOffReference:
      return "joint " + std::to_string(m.fault_joint + 1) +
             fmt(" is %.4f rad from the reference, limit %.4f rad: the robot does not follow; nothing more is sent", m.fault_error_rad,
                 m.params.max_tracking_error_rad);
  }
  return "unknown fault";
}

LcmPandaStats LcmPanda::stats() const {
  const Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  LcmPandaStats st = m.stats;
  st.latency_p50_s = m.latency.quantile_s(0.5);
  st.latency_p99_s = m.latency.quantile_s(0.99);
  st.latency_p999_s = m.latency.quantile_s(0.999);
  st.latency_max_s = m.latency.max_s();
  return st;
}

}  // namespace dynzone::bridge
