// Loading recorded sessions (perception/skeleton_session.hpp): a log with every kind of bad
// message mixed into valid ones; each is skipped and counted, the valid ones all arrive.
#include "perception/skeleton_session.hpp"

#include "drake/lcmt_panda_status.hpp"
#include "perception/skeleton_lcm.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace dynzone::perception {
namespace {

SkeletonList person(std::int64_t t_us, double x_m) {
  SkeletonList l;
  l.utime_us = t_us;
  l.capture_utime_us = t_us - 30'000;
  l.frame_id = "panda_link0";
  Skeleton s;
  s.body_id = 0;
  for (std::size_t k = 0; k < kNumCoco18; ++k) {
    s.p_m[k] = Eigen::Vector3d(x_m, 0.2, 0.08 * static_cast<double>(k));
    s.confidence[k] = 1.0;
  }
  l.bodies.push_back(s);
  return l;
}

TEST(SkeletonSession, BadMessagesAreSkippedAndCounted) {
  std::vector<std::uint8_t> log;
  std::int64_t n = 0;
  const auto add = [&](std::int64_t t_us, std::string_view channel, const std::vector<std::uint8_t>& data) {
    append_log_event(log, n++, t_us, channel, data);
  };
  add(1000, "HUMAN_SKELETONS", encode_skeleton_list(person(1000, 2.0)));
  add(1500, "ROBOT_STATE", {1, 2, 3});  // other channel
  drake::lcmt_panda_status status{};
  std::vector<std::uint8_t> status_bytes(static_cast<std::size_t>(status.getEncodedSize()));
  status.encode(status_bytes.data(), 0, static_cast<int>(status_bytes.size()));
  add(2000, "HUMAN_SKELETONS", status_bytes);                                         // known type, wrong channel
  add(2500, "HUMAN_SKELETONS", {0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef, 0});  // unknown fingerprint
  std::vector<std::uint8_t> cut = encode_skeleton_list(person(3000, 1.9));
  cut.resize(cut.size() - 10);
  add(3000, "HUMAN_SKELETONS", cut);  // truncated message
  SkeletonList nan = person(3500, 1.8);
  nan.bodies[0].p_m[4].x() = NAN;
  add(3500, "HUMAN_SKELETONS", encode_skeleton_list(nan));  // NaN keypoint
  SkeletonList far = person(4000, 25.0);
  add(4000, "HUMAN_SKELETONS", encode_skeleton_list(far));  // > 20 m
  SkeletonList crowd = person(4500, 1.7);
  crowd.bodies.resize(11, crowd.bodies[0]);
  add(4500, "HUMAN_SKELETONS", encode_skeleton_list(crowd));  // too many bodies
  const std::size_t corrupt_at = log.size();
  add(5000, "HUMAN_SKELETONS", encode_skeleton_list(person(5000, 1.6)));
  log[corrupt_at] = 0;  // bad sync word
  add(5500, "HUMAN_SKELETONS", encode_skeleton_list(person(5500, 1.5)));
  const std::vector<std::uint8_t> last = encode_skeleton_list(person(6000, 1.4));
  add(6000, "HUMAN_SKELETONS", last);
  log.resize(log.size() - 5);  // truncated tail

  const SkeletonSession s = load_skeleton_session(log, "HUMAN_SKELETONS", SkeletonLimits{});
  ASSERT_EQ(s.skeletons.size(), 2u);
  EXPECT_EQ(s.skeletons[0].log_utime_us, 1000);
  EXPECT_EQ(s.skeletons[1].log_utime_us, 5500);
  EXPECT_NEAR(s.skeletons[1].list.bodies[0].p_m[0].x(), 1.5, 1e-6);
  const SessionLoadStats& st = s.stats;
  EXPECT_EQ(st.other_channel_events, 1);
  EXPECT_EQ(st.unknown_fingerprints, 2);
  EXPECT_EQ(st.decode_errors, 1);
  EXPECT_EQ(st.rejected.count(SkeletonReject::kNonFinite), 1);
  EXPECT_EQ(st.rejected.count(SkeletonReject::kTooFar), 1);
  EXPECT_EQ(st.rejected.count(SkeletonReject::kTooManyBodies), 1);
  EXPECT_EQ(st.skipped(), 6);
  EXPECT_EQ(st.log.resyncs, 1);
  EXPECT_TRUE(st.log.truncated_tail);
  EXPECT_FALSE(st.clean());
  EXPECT_EQ(st.first_problem,
            "event 2 at byte 422: fingerprint 0x19571cdf4d82fae6 (drake.lcmt_panda_status) is not hrc.human_skeleton_list_t");
}

TEST(SkeletonSession, CleanLogIsClean) {
  std::vector<std::uint8_t> log;
  for (int i = 0; i < 5; ++i) append_log_event(log, i, 1000 * i, "HUMAN_SKELETONS", encode_skeleton_list(person(1000 * i, 2.0)));
  const SkeletonSession s = load_skeleton_session(log, "HUMAN_SKELETONS", SkeletonLimits{});
  EXPECT_EQ(s.skeletons.size(), 5u);
  EXPECT_TRUE(s.stats.clean());
  EXPECT_EQ(load_skeleton_session(log, "OTHER", SkeletonLimits{}).stats.other_channel_events, 5);
}

}  // namespace
}  // namespace dynzone::perception
