// The robot over drake-franka-driver's LCM protocol, end to end with real processes: sessions
// (`dynzone replay --realtime --robot lcm`) against `dynzone robot driver --sim` on a UDP multicast
// bus of their own on loopback (skipped, with the reason, where the host has none), and the
// session's plant (bridge/lcm_panda.hpp) on memq:// in this process.
//  - the driver's rules: expired commands, wrong modes and sizes;
//  - fail closed across the wire: stale status, the driver killed, restarted, in an error state, a
//    second commander, a robot away from the start, garbage on the status channel.
#include "tests/bridge/bridge_support.hpp"

namespace dynzone::bridge {
namespace {

using namespace test_support;

TEST(Bridge, LiveWithoutSkeletonsHoldsTheRealRobotStill) {
  const std::string url = test::multicast_url(7731);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_bridge_live");
  Driver driver(dir, url, {"--seed", "1"});
  ASSERT_TRUE(driver.ready()) << driver.err();
  const pid_t live = test::spawn_process({test::dynzone_binary(), "live", "--robot", "lcm", "--lcm-url", url, "--telemetry", "off",
                                          "--seed", "1", "--duration", "2", "--no-plots", "--out", dir / "out"},
                                         dir / "live.out", dir / "live.err");
  ASSERT_EQ(test::wait_process(live), 0) << read_text(dir / "live.err");
  const std::string out = read_text(dir / "live.out");
  EXPECT_NE(out.find("dynzone live: a Panda over LCM"), std::string::npos) << out;
  EXPECT_NE(out.find("robot: "), std::string::npos) << out;
  const nlohmann::json events = json_file(dir / "out/events.json");
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0]["text"], "no human data: human unknown");
  EXPECT_EQ(driver.stop(), 0) << driver.err();
  // Held at its start: commanded (zero velocity plus position feedback), never moved.
  EXPECT_NE(driver.out().find("joint travel 0.0000 rad"), std::string::npos) << driver.out();
}

// ---- the driver's rules ------------------------------------------------------------------------

TEST(Driver, MovesOnFreshCommandsOnlyAndAWrongModeIsItsErrorState) {
  const std::string url = test::multicast_url(7722);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_driver_rules");
  Driver driver(dir, url);
  ASSERT_TRUE(driver.ready()) << driver.err();
  Wiretap tap(url);
  robot::Vector7d v = robot::Vector7d::Zero();
  v[0] = 0.2;
  auto send_for = [&](double seconds, auto make) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) {
      const drake::lcmt_panda_command c = make();
      tap.bus().publish(kCommandChannel, &c);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the filtered velocity decays
  };
  auto q1 = [&] { return tap.statuses().back().q[0]; };
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_FALSE(tap.statuses().empty());
  const double start = q1();
  // Commands 0.2 s old are past the 0.1 s expiry: zero velocity.
  send_for(0.3, [&] { return velocity_command(v, wall_clock_us() - 200'000); });
  EXPECT_NEAR(q1(), start, 1e-4);
  // Fresh ones move joint 1 at 0.2 rad/s, for 0.3 s and then 0.1 s more until the last one expires
  // (the driver keeps the newest command until then): about 0.08 rad.
  send_for(0.3, [&] { return velocity_command(v, wall_clock_us()); });
  const double moved = q1();
  EXPECT_NEAR(moved - start, 0.08, 0.01);
  EXPECT_EQ(tap.statuses().back().robot_mode, static_cast<int>(PandaRobotMode::kMove));
  // A velocity command with six velocities: the robot goes into reflex and stays where it is.
  send_for(0.2, [&] {
    drake::lcmt_panda_command c = velocity_command(v, wall_clock_us());
    c.num_joint_velocity = 6;
    c.joint_velocity.resize(6);
    return c;
  });
  EXPECT_EQ(tap.statuses().back().robot_mode, static_cast<int>(PandaRobotMode::kReflex));
  send_for(0.2, [&] { return velocity_command(v, wall_clock_us()); });
  // From the first status in reflex on, through good commands too, the arm does not move at all.
  const auto st = tap.statuses();
  const auto reflex = std::find_if(st.begin(), st.end(), [](const Wiretap::Status& s) { return s.robot_mode == 4; });
  ASSERT_NE(reflex, st.end());
  EXPECT_NEAR(reflex->q[0], moved, 1e-6);
  for (auto it = reflex; it != st.end(); ++it) {
    EXPECT_EQ(it->q, reflex->q);
    EXPECT_EQ(it->robot_mode, static_cast<int>(PandaRobotMode::kReflex));
  }
  // Its status runs at 1 kHz.
  const double span_s = std::chrono::duration<double>(st.back().at - st.front().at).count();
  EXPECT_NEAR(static_cast<double>(st.size() - 1) / span_s, 1000.0, 50.0);
  EXPECT_EQ(driver.stop(), 1);
  EXPECT_NE(driver.err().find("error state (robot_mode reflex): a velocity command with 0 positions, 6 velocities and 0 torques"),
            std::string::npos)
      << driver.err();
}

TEST(Driver, RejectsBadOptions) {
  EXPECT_NE(run_cli({"robot", "driver"}).err.find("robot driver needs --sim"), std::string::npos);
  EXPECT_NE(run_cli({"robot", "driver", "--sim", "--expire-sec", "0"}).err.find("--expire-sec 0 must be in (0, 10] s"), std::string::npos);
  EXPECT_NE(run_cli({"robot", "driver", "--sim", "--control-mode", "torque"}).err.find("--control-mode 'torque' is not a control mode"),
            std::string::npos);
  EXPECT_NE(run_cli({"robot", "driver", "--sim", "--q0", "0 0 0 9 0 1 0"}).err.find("--q0[4] = 9 rad is outside joint 4's range"),
            std::string::npos);
  EXPECT_NE(run_cli({"robot", "driver", "--sim", "--lcm-url", "nonsense://x"}).err.find("cannot open the LCM bus 'nonsense://x'"),
            std::string::npos);
  EXPECT_NE(run_cli({"robot", "driver", "--sim", "--lcm-url", "memq://", "--status-channel", "PANDA_COMMAND"}).err.find("two different"),
            std::string::npos);
  EXPECT_NE(run_cli({"robot", "driver", "--sim", "--lcm-url", "memq://", "--command-channel", "("})
                .err.find("the command channel '(' is not a literal channel name"),
            std::string::npos);
}

// ---- fail closed across the wire ----------------------------------------------------------------

TEST(Bridge, TheDriverKilledEndsTheSessionAndNothingMoreIsSent) {
  const std::string url = test::multicast_url(7723);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_bridge_killed");
  Driver driver(dir, url, {"--seed", "1"});
  ASSERT_TRUE(driver.ready()) << driver.err();
  Wiretap tap(url);
  const pid_t session = start_session(dir, url);
  ASSERT_TRUE(test::wait_for_text(dir / "session.out", "velocity commands on")) << read_text(dir / "session.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  driver.kill_hard();
  const auto killed = Clock::now();
  EXPECT_EQ(test::wait_process(session), 1);
  const std::string err = read_text(dir / "session.err");
  EXPECT_NE(err.find("no status on PANDA_STATUS for 0."), std::string::npos) << err;
  EXPECT_NE(err.find(" s (limit 0.250 s): the driver is gone; nothing more is sent"), std::string::npos) << err;
  // Commands stop once the status is 0.25 s old (a little more for the last datagrams in flight,
  // and for a control step of the sanitizer builds, several ms).
#ifdef DYNZONE_SANITIZE
  constexpr double kSlack_s = 0.25;
#else
  constexpr double kSlack_s = 0.1;
#endif
  const std::vector<Clock::time_point> commands = tap.commands();
  ASSERT_FALSE(commands.empty());
  EXPECT_LT(std::chrono::duration<double>(commands.back() - killed).count(), 0.25 + kSlack_s);
  // What ran is written, and says why it ended.
  const nlohmann::json metrics = json_file(dir / "out/metrics.json");
  EXPECT_EQ(metrics["end_reason"], "robot_fault");
  EXPECT_FALSE(metrics["finished"].get<bool>());
  const nlohmann::json events = json_file(dir / "out/events.json");
  EXPECT_TRUE(any_event(events, "error", "robot: the newest status is")) << events.dump(1);  // stale first: a stop
  EXPECT_TRUE(any_event(events, "error", "robot: no status on PANDA_STATUS")) << events.dump(1);
}

TEST(Bridge, ARestartedDriverGetsNoMotionAndTheSessionEnds) {
  const std::string url = test::multicast_url(7725);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_bridge_restart");
  auto first = std::make_unique<Driver>(dir, url, std::vector<std::string>{"--seed", "1"});
  ASSERT_TRUE(first->ready()) << first->err();
  Wiretap tap(url);
  // The session waits up to 5 s for a status before it calls the driver gone.
  const pid_t session = start_session(dir, url, {"--robot-lost-after", "5"});
  ASSERT_TRUE(test::wait_for_text(dir / "session.out", "velocity commands on")) << read_text(dir / "session.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  first->kill_hard();
  Driver second(dir, url, {"--seed", "1"}, "second");
  ASSERT_TRUE(second.ready()) << second.err();
  EXPECT_EQ(test::wait_process(session), 1);
  const std::string err = read_text(dir / "session.err");
  EXPECT_NE(err.find("the driver restarted; nothing more is sent"), std::string::npos) << err;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // The second driver's arm has not moved: every status since its clock restarted shows the same q.
  const std::vector<Wiretap::Status> st = tap.statuses();
  std::size_t restart = 0;
  for (std::size_t i = 1; i < st.size(); ++i)
    if (st[i].robot_utime < st[i - 1].robot_utime) restart = i;
  ASSERT_GT(restart, 0u);
  double moved = 0.0;
  for (std::size_t i = restart; i < st.size(); ++i) moved = std::max(moved, (st[i].q - st[restart].q).cwiseAbs().maxCoeff());
  EXPECT_LT(moved, 1e-9);
  EXPECT_EQ(second.stop(), 0);
  EXPECT_NE(second.out().find("joint travel 0.0000 rad"), std::string::npos) << second.out();
}

TEST(Bridge, TheRobotInItsErrorStateEndsTheSession) {
  const std::string url = test::multicast_url(7726);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_bridge_reflex");
  // A driver in position mode, a session in velocity mode: the first command is the wrong mode.
  Driver driver(dir, url, {"--seed", "1", "--control-mode", "position"});
  ASSERT_TRUE(driver.ready()) << driver.err();
  const pid_t session = start_session(dir, url);
  EXPECT_EQ(test::wait_process(session), 1);
  const std::string err = read_text(dir / "session.err");
  EXPECT_NE(err.find("the robot reports mode reflex, not move"), std::string::npos) << err;
  EXPECT_EQ(driver.stop(), 1);
  EXPECT_NE(driver.err().find("a command for control_mode_expected 2; this driver runs position mode (1)"), std::string::npos)
      << driver.err();
  EXPECT_NE(driver.out().find("joint travel 0.0000 rad"), std::string::npos) << driver.out();
}

TEST(Bridge, ASecondCommanderIsDetectedAndTheSessionEnds) {
  const std::string url = test::multicast_url(7727);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_bridge_foreign");
  Driver driver(dir, url, {"--seed", "1"});
  ASSERT_TRUE(driver.ready()) << driver.err();
  Wiretap tap(url);
  const pid_t session = start_session(dir, url);
  ASSERT_TRUE(test::wait_for_text(dir / "session.out", "velocity commands on")) << read_text(dir / "session.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const drake::lcmt_panda_command other = velocity_command(robot::Vector7d::Zero(), wall_clock_us());
  tap.bus().publish(kCommandChannel, &other);
  EXPECT_EQ(test::wait_process(session), 1);
  const std::string err = read_text(dir / "session.err");
  EXPECT_NE(err.find("a command this session did not send arrived on PANDA_COMMAND (utime " + std::to_string(other.utime) + ", mode 2)"),
            std::string::npos)
      << err;
}

TEST(Bridge, ARobotAwayFromTheTaskStartIsRefused) {
  const std::string url = test::multicast_url(7728);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  TempDir dir("dynzone_bridge_away");
  Driver driver(dir, url);  // at Table 1's start, not the random task's
  ASSERT_TRUE(driver.ready()) << driver.err();
  const pid_t session = start_session(dir, url);
  EXPECT_EQ(test::wait_process(session), 1);
  const std::string err = read_text(dir / "session.err");
  EXPECT_NE(err.find("from the task's start (tolerance 0.0100 rad): move it to the first way point before the session"), std::string::npos)
      << err;
  EXPECT_NE(driver.out(), "");
  EXPECT_EQ(driver.stop(), 0);
  EXPECT_NE(driver.out().find("0 commands received"), std::string::npos) << driver.out();
}

TEST(Bridge, SessionOptionsAreChecked) {
  TempDir dir("dynzone_bridge_options");
  const std::vector<std::string> base = {"replay", kSession, "--out", dir / "out", "--no-plots"};
  auto err_of = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    const test::CliResult r = run_cli(args);
    EXPECT_EQ(r.code, 1) << r.out;
    return r.err;
  };
  EXPECT_NE(err_of({"--robot", "lcm"}).find("--robot lcm drives a robot in real time: add --realtime"), std::string::npos);
  EXPECT_NE(err_of({"--robot", "franka", "--realtime"}).find("--robot 'franka' is not a robot: sim or lcm"), std::string::npos);
  EXPECT_NE(err_of({"--robot", "lcm", "--realtime", "--robot-mode", "torque"}).find("--robot-mode 'torque' is not a control mode"),
            std::string::npos);
  EXPECT_NE(err_of({"--robot", "lcm", "--realtime", "--max-status-age", "0"}).find("--max-status-age 0"), std::string::npos);
  EXPECT_NE(err_of({"--robot", "lcm", "--realtime", "--max-status-age", "0.01", "--robot-lost-after", "0.001"}).find("--robot-lost-after"),
            std::string::npos);
  EXPECT_NE(err_of({"--robot", "lcm", "--realtime", "--lcm-url", "memq://", "--status-channel", "PANDA_COMMAND"}).find("two different"),
            std::string::npos);
  EXPECT_NE(err_of({"--robot", "lcm", "--realtime", "--lcm-url", "memq://", "--command-channel", "("})
                .find("the command channel '(' is not a literal channel name"),
            std::string::npos);
  // Nobody on the bus: a named error within the 5 s wait, nothing run, and nothing of an earlier
  // session's outputs in the folder touched.
  const std::filesystem::path out = dir.path() / "out";
  std::filesystem::create_directories(out);
  for (const char* f : {"cycles.csv", "control.csv", "metrics.json"}) std::ofstream(out / f) << "an earlier session's\n";
  const std::string none = err_of({"--robot", "lcm", "--realtime", "--lcm-url", "memq://"});
  EXPECT_NE(
      none.find(
          "no robot status on PANDA_STATUS of 'memq://' within 5.0 s (is drake-franka-driver or `dynzone robot driver --sim` running"),
      std::string::npos)
      << none;
  for (const char* f : {"cycles.csv", "control.csv", "metrics.json"}) EXPECT_EQ(read_text(out / f), "an earlier session's\n") << f;
}

// ---- the plant on memq://, in this process ------------------------------------------------------

TEST(LcmPanda, ItsOwnCommandsAreNotAForeignCommanderAndSilenceIsStaleThenLost) {
  LcmPandaParams p;
  p.lcm_url = "memq://";
  LcmPanda plant(test::panda(), p);
  robot::PlantReading reading;
  robot::JointState ref;
  plant.measure(0.0, reading);
  EXPECT_EQ(reading.fault, robot::PlantFault::kStatusStale);
  EXPECT_TRUE(reading.measured.q_rad.array().isNaN().all());
  for (int i = 0; i < 50; ++i) {
    plant.measure(0.001 * i, reading);
    plant.apply(ref, reading);  // open loop while the state is unknown: the reference's velocity
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // memq delivers them to our own subscription
  LcmPandaStats st = plant.stats();
  EXPECT_EQ(st.commands_sent, 50);
  EXPECT_EQ(st.foreign_commands, 0);
  EXPECT_TRUE(std::isnan(st.latency_p50_s));  // no status: no latency to measure
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  plant.measure(1.0, reading);
  EXPECT_EQ(reading.fault, robot::PlantFault::kDriverLost);
  EXPECT_NE(plant.describe_fault().find("no status on PANDA_STATUS for 0.3"), std::string::npos) << plant.describe_fault();
  plant.apply(ref, reading);  // a fault that ends the session: nothing more is sent
  EXPECT_EQ(plant.stats().commands_sent, 50);
}

TEST(LcmPanda, GarbageOnTheStatusChannelIsCountedAndNeverTrusted) {
  const std::string url = test::multicast_url(7729);
  if (url.empty()) GTEST_SKIP() << kNoMulticast;
  LcmPandaParams p;
  p.lcm_url = url;
  LcmPanda plant(test::panda(), p);
  lcm::LCM peer(url);
  drake::lcmt_panda_status good;
  good.num_joints = 7;
  for (auto* v : {&good.joint_position, &good.joint_position_desired, &good.joint_velocity, &good.joint_velocity_desired,
                  &good.joint_acceleration_desired, &good.joint_torque, &good.joint_torque_desired, &good.joint_torque_external})
    v->assign(7, 0.1);
  good.robot_mode = static_cast<std::int8_t>(PandaRobotMode::kMove);
  std::vector<std::vector<std::uint8_t>> bad;
  auto encoded = [](drake::lcmt_panda_status s) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(s.getEncodedSize()));
    s.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  };
  drake::lcmt_panda_status six = good;
  six.num_joints = 6;
  for (auto* v : {&six.joint_position, &six.joint_position_desired, &six.joint_velocity, &six.joint_velocity_desired,
                  &six.joint_acceleration_desired, &six.joint_torque, &six.joint_torque_desired, &six.joint_torque_external})
    v->resize(6);
  drake::lcmt_panda_status nan = good;
  nan.joint_position[3] = NAN;
  bad.push_back(encoded(six));
  bad.push_back(encoded(nan));
  std::vector<std::uint8_t> truncated = encoded(good);
  truncated.resize(100);
  bad.push_back(truncated);
  std::vector<std::uint8_t> flipped = encoded(good);
  flipped[0] ^= 0xff;  // another fingerprint
  bad.push_back(flipped);
  bad.push_back(std::vector<std::uint8_t>(100'000, 0x5a));  // huge noise
  for (const auto& b : bad) peer.publish(kStatusChannel, b.data(), static_cast<unsigned>(b.size()));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  robot::PlantReading reading;
  plant.measure(0.0, reading);
  EXPECT_EQ(reading.fault, robot::PlantFault::kStatusStale);  // nothing trusted yet
  LcmPandaStats st = plant.stats();
  EXPECT_EQ(st.statuses, 0);
  EXPECT_EQ(st.statuses_rejected, 5);
  EXPECT_EQ(st.first_problem, "a status with 6 joints, not 7");
  // A good status is trusted.
  good.utime = wall_clock_us();
  peer.publish(kStatusChannel, &good);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  plant.measure(0.001, reading);
  EXPECT_EQ(plant.stats().statuses, 1);
  // (It may already be older than the 10 ms limit on a loaded machine; if fresh, it is the state.)
  if (reading.fault == robot::PlantFault::kNone) {
    EXPECT_EQ(reading.measured.q_rad, robot::Vector7d::Constant(0.1));
  }
}

}  // namespace
}  // namespace dynzone::bridge
