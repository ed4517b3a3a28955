// Telemetry on LCM (telemetry/telemetry.hpp), through LCM's own file provider: the publisher
// writes into an event log via liblcm (file://...?mode=w), which we read back with our reader and
// decode with the checked decoders. Checks every channel's content, that a full ring drops and
// counts instead of blocking, and bad parameters.
#include "telemetry/telemetry.hpp"

#include "hrc/event_t.hpp"
#include "hrc/human_capsules_list_t.hpp"
#include "hrc/metrics_t.hpp"
#include "hrc/robot_state_t.hpp"
#include "hrc/zones_t.hpp"
#include "lcmtypes/checked_decode.hpp"
#include "perception/event_log.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <random>

namespace dynzone::telemetry {
namespace {

std::string temp_log(const std::string& tag) {
  return (std::filesystem::temp_directory_path() / ("dynzone_telemetry_" + tag + "_" + std::to_string(::getpid()) + ".lcmlog")).string();
}

std::map<std::string, std::vector<std::vector<std::uint8_t>>> read_log(const std::string& path) {
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(path);
  perception::LogReader reader(bytes);
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> by_channel;
  while (auto e = reader.next()) by_channel[std::string(e->channel)].emplace_back(e->data.begin(), e->data.end());
  EXPECT_TRUE(reader.stats().clean()) << reader.stats().first_problem;
  return by_channel;
}

CycleSnapshot random_cycle(std::mt19937_64& rng, std::int64_t utime_us) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CycleSnapshot c;
  c.utime_us = utime_us;
  c.q_rad = robot::Vector7d::NullaryExpr([&] { return u(rng); });
  c.qd_radps = robot::Vector7d::NullaryExpr([&] { return u(rng); });
  c.tau_Nm = robot::Vector7d::NullaryExpr([&] { return 10 * u(rng); });
  c.reference.q_rad = robot::Vector7d::NullaryExpr([&] { return u(rng); });
  c.state = safety::SupervisorState::kStopping;
  c.approach = safety::Approach::kTentative;
  c.t_stop_s = 0.1 + 0.1 * u(rng);
  c.solver_iterations = 12;
  for (auto& z : c.zones) {
    z.zone = {{Eigen::Vector3d::NullaryExpr([&] { return u(rng); }), Eigen::Vector3d::NullaryExpr([&] { return u(rng); })}, 0.3};
    z.r_v_m = 0.1;
    z.r_sz_m = 0.3;
  }
  c.human.count = 6;
  for (int h = 0; h < 6; ++h)
    c.human.capsules[h] = {{Eigen::Vector3d(2 + u(rng), u(rng), 1), Eigen::Vector3d(2 + u(rng), u(rng), 1.5)}, 0.1};
  return c;
}

TEST(Telemetry, PublishesEveryChannel) {
  const std::string path = temp_log("channels");
  std::mt19937_64 rng(7);
  std::vector<CycleSnapshot> sent;
  {
    TelemetryParams p;
    p.lcm_url = "file://" + path + "?mode=w";
    p.queue_capacity = 4096;
    TelemetryPublisher t(p);
    for (int k = 0; k < 50; ++k) {
      sent.push_back(random_cycle(rng, 1'000'000 + 5000 * k));
      ASSERT_TRUE(t.publish_cycle(sent.back()));
    }
    ASSERT_TRUE(t.publish_event(1'100'000, hrc::event_t::KIND_STOP, "stop: zone 2 meets human capsule 1"));
    MetricsSnapshot m;
    m.utime_us = 1'250'000;
    m.num_stops = 3;
    m.r_sz_rms_m = {0.1, 0.2, 0.3, 0.4};
    ASSERT_TRUE(t.publish_metrics(m));
    t.close();
    EXPECT_EQ(t.stats().published, 50 * 3 + 2);
    EXPECT_EQ(t.stats().dropped, 0);
  }
  auto log = read_log(path);
  std::filesystem::remove(path);
  ASSERT_EQ(log[kRobotStateChannel].size(), 50u);
  ASSERT_EQ(log[kZonesChannel].size(), 50u);
  ASSERT_EQ(log[kHumanCapsulesChannel].size(), 50u);
  for (size_t k = 0; k < 50; ++k) {
    hrc::robot_state_t s;
    ASSERT_EQ(lcmtypes::decode_checked(log[kRobotStateChannel][k], s), "");
    EXPECT_EQ(s.utime, sent[k].utime_us);
    for (int i = 0; i < 7; ++i) {
      EXPECT_EQ(s.q_rad[i], sent[k].q_rad[i]);
      EXPECT_EQ(s.tau_Nm[i], sent[k].tau_Nm[i]);
      EXPECT_EQ(s.q_ref_rad[i], sent[k].reference.q_rad[i]);
    }
    EXPECT_EQ(s.supervisor_state, hrc::robot_state_t::STATE_STOPPING);
    hrc::zones_t z;
    ASSERT_EQ(lcmtypes::decode_checked(log[kZonesChannel][k], z), "");
    EXPECT_EQ(z.approach, 2);
    EXPECT_EQ(z.t_stop_s, sent[k].t_stop_s);
    ASSERT_EQ(z.num_zones, 4);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(z.zones[i].a_m[2], sent[k].zones[i].zone.axis.a_m.z());
      // Oracle for the distance: a dense scan along both capsule axes.
      double brute = 1e9;
      for (int h = 0; h < 6; ++h)
        for (int a = 0; a <= 400; ++a)
          for (int b = 0; b <= 400; ++b) {
            const Segment& zs = sent[k].zones[i].zone.axis;
            const Segment& hs = sent[k].human.capsules[h].axis;
            const Eigen::Vector3d p = zs.a_m + (a / 400.0) * (zs.b_m - zs.a_m), q = hs.a_m + (b / 400.0) * (hs.b_m - hs.a_m);
            brute = std::min(brute, (p - q).norm() - 0.3 - 0.1);
          }
      EXPECT_NEAR(z.zones[i].distance_to_human_m, brute, 2e-3);
      EXPECT_EQ(z.zones[i].intersects != 0, brute <= 0.0);
      if (k > 2) break;  // the scan is slow; three cycles suffice
    }
    hrc::human_capsules_list_t h;
    ASSERT_EQ(lcmtypes::decode_checked(log[kHumanCapsulesChannel][k], h), "");
    ASSERT_EQ(h.num_bodies, 1);
    EXPECT_EQ(h.frame_id, "panda_link0");
    EXPECT_EQ(h.bodies[0].capsules[5].a_m[0], sent[k].human.capsules[5].axis.a_m.x());
  }
  ASSERT_EQ(log[kEventsChannel].size(), 1u);
  hrc::event_t e;
  ASSERT_EQ(lcmtypes::decode_checked(log[kEventsChannel][0], e), "");
  EXPECT_EQ(e.kind, hrc::event_t::KIND_STOP);
  EXPECT_EQ(e.text, "stop: zone 2 meets human capsule 1");
  ASSERT_EQ(log[kMetricsChannel].size(), 1u);
  hrc::metrics_t m;
  ASSERT_EQ(lcmtypes::decode_checked(log[kMetricsChannel][0], m), "");
  EXPECT_EQ(m.num_stops, 3);
  ASSERT_EQ(m.num_zones, 4);
  EXPECT_EQ(m.r_sz_rms_m[3], 0.4);
}

TEST(Telemetry, AFullRingDropsAndCountsInsteadOfBlocking) {
  const std::string path = temp_log("drops");
  std::mt19937_64 rng(3);
  const CycleSnapshot c = random_cycle(rng, 0);
  TelemetryParams p;
  p.lcm_url = "file://" + path + "?mode=w";
  p.queue_capacity = 2;
  int accepted = 0;
  const int offered = 20000;
  TelemetryStats s;
  {
    TelemetryPublisher t(p);
    for (int k = 0; k < offered; ++k) accepted += t.publish_cycle(c) ? 1 : 0;
    t.close();
    s = t.stats();
  }  // the LCM file provider writes the log out when the bus closes
  EXPECT_GT(s.dropped, 0) << "20000 back-to-back snapshots into a ring of 2 should overflow it";
  EXPECT_EQ(s.queued, accepted);
  EXPECT_EQ(s.queued + s.dropped, offered);
  EXPECT_EQ(s.published, 3 * s.queued);  // everything accepted was published by close()
  EXPECT_EQ(read_log(path)[kRobotStateChannel].size(), static_cast<size_t>(s.queued));
  std::filesystem::remove(path);
}

TEST(Telemetry, RejectsBadParameters) {
  TelemetryParams p;
  p.lcm_url = "nonsense://x";
  try {
    TelemetryPublisher t(p);
    FAIL() << "a bad LCM URL was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nonsense://x"), std::string::npos) << e.what();
  }
  p.lcm_url = "memq://";
  p.queue_capacity = 1;
  EXPECT_THROW(TelemetryPublisher{p}, std::invalid_argument);
  p.lcm_url = "";
  p.queue_capacity = 16;
  EXPECT_THROW(TelemetryPublisher{p}, std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::telemetry
