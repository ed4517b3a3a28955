#include "bridge/driver_sim.hpp"

#include "drake/lcmt_panda_command.hpp"
#include "drake/lcmt_panda_status.hpp"
#include "lcmtypes/channel.hpp"
#include "lcmtypes/checked_decode.hpp"
#include "perception/lcm_datagram.hpp"
#include "robot/bullet_panda.hpp"
#include "robot/dynamics.hpp"
#include "robot/tracking_controller.hpp"

#include <lcm/lcm.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace dynzone::bridge {
namespace {

constexpr int kJoints = robot::kNumJoints;
using Clock = std::chrono::steady_clock;

struct Inbox {
  drake::lcmt_panda_command decoded, newest;
  bool have = false;
  std::int64_t received = 0, undecodable = 0;

  static void on_command(const lcm_recv_buf_t* rbuf, const char*, void* self) {
    Inbox& in = *static_cast<Inbox*>(self);
    ++in.received;
    const auto bytes = perception::lcm_message_bytes(rbuf->data, rbuf->data_size);
    if (!bytes || !lcmtypes::decode_checked(*bytes, in.decoded).empty()) {
      ++in.undecodable;  // as lcm-cpp's typed handler does: a message that does not decode is dropped
      return;
    }
    std::swap(in.newest, in.decoded);
    in.have = true;
  }
};

// Why a command cannot be executed in `mode`, or "" when it can, in the real driver's order: the
// mode and the other modes' sizes first; only a command that has not expired is checked further.
std::string size_problem(const drake::lcmt_panda_command& c, PandaControlMode mode);

std::string mode_problem(const drake::lcmt_panda_command& c, PandaControlMode mode) {
  const int expected = static_cast<int>(mode);
  if (c.control_mode_expected != expected)
    return "a command for control_mode_expected " + std::to_string(c.control_mode_expected) + "; this driver runs " + to_string(mode) +
           " mode (" + std::to_string(expected) + ")";
  const bool position = mode == PandaControlMode::kPosition;
  if ((position ? c.num_joint_velocity : c.num_joint_position) != 0 || c.num_joint_torque != 0) return size_problem(c, mode);
  return "";
}

std::string size_problem(const drake::lcmt_panda_command& c, PandaControlMode mode) {
  const int np = mode == PandaControlMode::kPosition ? kJoints : 0, nv = mode == PandaControlMode::kVelocity ? kJoints : 0;
  if (c.num_joint_position != np || c.num_joint_velocity != nv || c.num_joint_torque != 0)
    return "a " + std::string(to_string(mode)) + " command with " + std::to_string(c.num_joint_position) + " positions, " +
           std::to_string(c.num_joint_velocity) + " velocities and " + std::to_string(c.num_joint_torque) + " torques (expected " +
           std::to_string(np) + ", " + std::to_string(nv) + ", 0)";
  const std::vector<double>& v = mode == PandaControlMode::kPosition ? c.joint_position : c.joint_velocity;
  if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) return "a command with a number that is not finite";
  return "";
}

void fill7(std::vector<double>& out, const robot::Vector7d& v) {
  for (int i = 0; i < kJoints; ++i) out[static_cast<std::size_t>(i)] = v[i];
}

}  // namespace

void DriverSimParams::validate(const robot::Model& model) const {
  if (!(expire_s > 0.0 && expire_s <= 10.0))
    throw std::invalid_argument("expire_s = " + std::to_string(expire_s) + " must be in (0, 10] s");
  if (!(low_pass_hz > 0.0 && low_pass_hz <= 1000.0))
    throw std::invalid_argument("low_pass_hz = " + std::to_string(low_pass_hz) + " must be in (0, 1000] Hz");
  if (!(tick_s >= 1e-4 && tick_s <= 0.1)) throw std::invalid_argument("tick_s = " + std::to_string(tick_s) + " must be in [0.1, 100] ms");
  if (mode != PandaControlMode::kVelocity && mode != PandaControlMode::kPosition)
    throw std::invalid_argument("the simulated driver runs velocity or position mode");
  for (const auto& [role, name] : {std::pair{"status", &status_channel}, std::pair{"command", &command_channel}})
    if (const std::string why = lcmtypes::literal_channel_problem(*name); !why.empty())
      throw std::invalid_argument(std::string("the ") + role + " " + why);
  if (status_channel == command_channel) throw std::invalid_argument("the status and command channels must be two different names");
  for (int i = 0; i < kJoints; ++i)
    if (!(q0_rad[i] >= model.limits.q_min_rad[i] && q0_rad[i] <= model.limits.q_max_rad[i]))
      throw std::invalid_argument("the start position of joint " + std::to_string(i + 1) + ", " + std::to_string(q0_rad[i]) +
                                  " rad, is outside its limits");
}

DriverSimStats run_driver_sim(const robot::Model& model, const DriverSimParams& p, const std::atomic<bool>& stop,
                              const std::function<void()>& on_ready) {
  p.validate(model);
  lcm_t* lcm = lcm_create(p.lcm_url.empty() ? nullptr : p.lcm_url.c_str());
  if (!lcm) throw std::runtime_error("cannot open the LCM bus '" + p.lcm_url + "'");
  Inbox inbox;
  if (!lcm_subscribe(lcm, p.command_channel.c_str(), &Inbox::on_command, &inbox)) {
    lcm_destroy(lcm);
    throw std::runtime_error("cannot subscribe the command channel '" + p.command_channel + "'");
  }

  robot::BulletPanda panda(model);
  panda.set_state(p.q0_rad, robot::Vector7d::Zero());
  const robot::TrackingController controller(model);
  const double dt = p.tick_s;
  const double gain = dt / (dt + 1.0 / (2.0 * std::numbers::pi * p.low_pass_hz));
  const robot::Vector7d& qd_max = model.limits.qd_max_radps;

  drake::lcmt_panda_status status;
  status.num_joints = kJoints;
  for (std::vector<double>* v :
       {&status.joint_position, &status.joint_position_desired, &status.joint_velocity, &status.joint_velocity_desired,
        &status.joint_acceleration_desired, &status.joint_torque, &status.joint_torque_desired, &status.joint_torque_external})
    v->assign(kJoints, 0.0);
  status.control_mode = 0;
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(status.getEncodedSize()));

  DriverSimStats st;
  robot::JointState desired;  // q_d, dq_d, ddq_d: the filtered command
  desired.q_rad = p.q0_rad;
  robot::Vector7d q_filtered = p.q0_rad, q_target = p.q0_rad, tau = robot::Vector7d::Zero();
  std::array<bool, 100> fresh_history{};
  int fresh_count = 0;
  bool error = false;
  robot::Vector7d q_last = p.q0_rad;

  const auto start = Clock::now();
  auto due = start;
  const auto tick = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
  for (std::int64_t k = 0; !stop.load(std::memory_order_relaxed); ++k) {
    std::this_thread::sleep_until(due);
    const auto now = Clock::now();
    std::int64_t steps = 1;  // physics steps of this tick: more when the process fell behind
    if (now - due > 10 * tick) {
      const auto behind = (now - due) / tick;
      st.skipped_ticks += behind;
      due += behind * tick;
      steps += behind;
    }
    due += tick;
    ++st.ticks;

    // The state of this tick, published first (libfranka hands the driver the state, then asks for the command).
    const robot::Vector7d q = panda.q_rad(), qd = panda.qd_radps();
    st.travel_rad += (q - q_last).cwiseAbs().sum();
    q_last = q;
    status.utime = wall_clock_us();
    status.robot_utime = static_cast<std::int64_t>(std::llround(static_cast<double>(st.ticks - 1 + st.skipped_ticks) * dt * 1e6));
    fill7(status.joint_position, q);
    fill7(status.joint_velocity, qd);
    fill7(status.joint_position_desired, desired.q_rad);
    fill7(status.joint_velocity_desired, desired.qd_radps);
    fill7(status.joint_acceleration_desired, desired.qdd_radps2);
    fill7(status.joint_torque, tau);
    fill7(status.joint_torque_desired, tau - robot::gravity_torque(model, q));
    status.control_command_success_rate = static_cast<double>(fresh_count) / static_cast<double>(fresh_history.size());
    status.robot_mode = static_cast<std::int8_t>(error ? PandaRobotMode::kReflex : PandaRobotMode::kMove);
    const int n = status.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    if (n > 0) lcm_publish(lcm, p.status_channel.c_str(), buffer.data(), static_cast<unsigned>(n));
    if (k == 0 && on_ready) on_ready();

    // The newest command of this tick.
    while (lcm_handle_timeout(lcm, 0) > 0) {
    }
    bool fresh = false;
    robot::Vector7d v_cmd = robot::Vector7d::Zero();
    if (!error && inbox.have) {
      const bool expired = std::abs(static_cast<double>(wall_clock_us() - inbox.newest.utime)) * 1e-6 > p.expire_s;
      std::string problem = mode_problem(inbox.newest, p.mode);
      if (problem.empty() && !expired) problem = size_problem(inbox.newest, p.mode);
      if (!problem.empty()) {
        // The brakes: the arm stays where it is.
        error = true;
        st.error = problem;
        panda.set_state(q, robot::Vector7d::Zero());
        desired.q_rad = q_filtered = q;
        desired.qd_radps.setZero();
        desired.qdd_radps2.setZero();
        tau = robot::gravity_torque(model, q);
      } else if (!expired) {
        fresh = true;
        for (int i = 0; i < kJoints; ++i) {
          const auto j = static_cast<std::size_t>(i);
          if (p.mode == PandaControlMode::kVelocity)
            v_cmd[i] = inbox.newest.joint_velocity[j];
          else
            q_target[i] = inbox.newest.joint_position[j];
        }
      }
    }
    if (!fresh && !error) ++st.expired_ticks;  // velocity: zero velocity; position: the last target held
    fresh_count += (fresh ? 1 : 0) - (fresh_history[static_cast<std::size_t>(k % 100)] ? 1 : 0);
    fresh_history[static_cast<std::size_t>(k % 100)] = fresh;

    if (error) continue;
    // The arm moves on for the whole time elapsed, as a real one does while its driver stalls.
    for (std::int64_t step = 0; step < steps; ++step) {
      robot::Vector7d v;
      if (p.mode == PandaControlMode::kVelocity) {
        v = (desired.qd_radps + gain * (v_cmd - desired.qd_radps)).cwiseMax(-qd_max).cwiseMin(qd_max);
      } else {
        q_filtered += gain * (q_target - q_filtered);
        v = ((q_filtered - desired.q_rad) / dt).cwiseMax(-qd_max).cwiseMin(qd_max);
      }
      desired.qdd_radps2 = (v - desired.qd_radps) / dt;
      desired.qd_radps = v;
      desired.q_rad = (desired.q_rad + v * dt).cwiseMax(model.limits.q_min_rad).cwiseMin(model.limits.q_max_rad);
      tau = controller.torque(desired, panda.q_rad(), panda.qd_radps()).tau_Nm;
      panda.step(tau, dt);
    }
  }
  st.commands = inbox.received;
  st.undecodable = inbox.undecodable;
  lcm_destroy(lcm);
  return st;
}

}  // namespace dynzone::bridge
