// A recorded session as the human source (perception/recorded_human.hpp): delivery times, age from the
// capture time, looping, frames, unplaceable people; and, through the session runner, the
// freshness watchdog: a gap in the recording longer than max_human_gap_s stops the robot with a
// stale-input event, and the robot restarts once skeletons flow again.
#include "perception/recorded_human.hpp"

#include "sim/simulation.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/skeletons.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace dynzone::perception {
namespace {

using perception::Coco18;
using perception::SessionSkeletons;
using perception::Skeleton;
using perception::SkeletonSession;

Skeleton standing(double x_m, double y_m) { return test::standing_person(x_m, y_m); }

/// Lists at 30 Hz, the person at x(t); `latency_us` between capture and log.
SkeletonSession session(int n, double (*x_of_t)(double), std::int64_t latency_us, const std::string& frame = "panda_link0") {
  return test::tracker_session(
      n, 30.0, latency_us, [&](int, double t) { return std::vector<Skeleton>{standing(x_of_t(t), 0.0)}; }, frame);
}

double at_two_m(double) { return 2.0; }
double walking(double t) { return 3.0 - t; }

TEST(RecordedHuman, DeliversTheNewestListWithItsAge) {
  RecordedHuman h(session(30, walking, 60'000), RecordedHumanParams{});
  EXPECT_EQ(h.num_lists(), 30);
  EXPECT_NEAR(h.duration_s(), 29 / 30.0, 1e-6);
  HumanObservation o;
  h.observe(0.050, o);  // list 1 (log time 33.3 ms) is the newest
  ASSERT_TRUE(o.input.known);
  ASSERT_EQ(o.input.capsules.count, 6);
  EXPECT_NEAR(o.input.age_s, 0.050 - (1 / 30.0 - 0.060), 1e-6);
  const double chest_x = 0.5 * (o.input.capsules.capsules[0].axis.a_m.x() + o.input.capsules.capsules[0].axis.b_m.x());
  EXPECT_NEAR(chest_x, walking(1 / 30.0), 1e-9);
  h.observe(0.0666, o);  // list 2 arrives at 66.666 ms: still list 1
  EXPECT_NEAR(o.input.age_s, 0.0666 - (1 / 30.0 - 0.060), 1e-6);
  h.observe(0.0667, o);
  EXPECT_NEAR(o.input.age_s, 0.0667 - (2 / 30.0 - 0.060), 1e-6);
}

TEST(RecordedHuman, LoopsWithItsPeriodOrEndsOnce) {
  const SkeletonSession s = session(10, walking, 0);
  RecordedHuman looped(s, RecordedHumanParams{});
  EXPECT_NEAR(looped.period_s(), 10 / 30.0, 1e-6);
  EXPECT_TRUE(std::isinf(looped.end_time_s()));
  HumanObservation a, b;
  looped.observe(0.1, a);
  looped.observe(0.1 + 3 * looped.period_s(), b);
  EXPECT_EQ(a.input.capsules.capsules[0].axis.a_m, b.input.capsules.capsules[0].axis.a_m);
  EXPECT_NEAR(a.input.age_s, b.input.age_s, 1e-9);
  RecordedHumanParams once;
  once.loop = false;
  RecordedHuman single(s, once);
  EXPECT_NEAR(single.end_time_s(), single.period_s(), 1e-12);
  single.observe(1.0, b);  // past the end: the last list, ageing
  EXPECT_NEAR(b.input.age_s, 1.0 - 9 / 30.0, 1e-6);
}

TEST(RecordedHuman, CameraFrameNeedsACalibrationAndIsTransformed) {
  try {
    RecordedHuman h(session(3, at_two_m, 0, "camera_color_optical_frame"), RecordedHumanParams{});
    FAIL() << "a camera-frame session without X_BaseCamera was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera_color_optical_frame"), std::string::npos) << e.what();
  }
  // Oracle: transform the keypoints first, then build the capsules in the base frame.
  const Eigen::Isometry3d X_BaseCamera =
      Eigen::Translation3d(0.3, -1.2, 1.1) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  RecordedHumanParams p;
  p.X_BaseCamera = X_BaseCamera;
  RecordedHuman h(session(3, at_two_m, 0, "camera_color_optical_frame"), p);
  HumanObservation o;
  h.observe(0.0, o);
  Skeleton in_base = standing(2.0, 0.0);
  for (auto& point : in_base.p_m) point = X_BaseCamera * point;
  perception::PersonCapsules expected;
  ASSERT_TRUE(perception::human_capsules_from_skeleton(in_base, perception::HumanBodyParams{}, expected));
  for (int c = 0; c < 6; ++c) {
    EXPECT_LT((o.input.capsules.capsules[c].axis.a_m - expected.capsules[c].axis.a_m).norm(), 1e-12) << c;
    EXPECT_LT((o.input.capsules.capsules[c].axis.b_m - expected.capsules[c].axis.b_m).norm(), 1e-12) << c;
    EXPECT_EQ(o.input.capsules.capsules[c].radius_m, expected.capsules[c].radius_m);
  }
}

TEST(RecordedHuman, AnUnplaceablePersonIsAFault) {
  SkeletonSession s = session(3, at_two_m, 0);
  Skeleton& torn = s.skeletons[1].list.bodies[0];
  for (Coco18 k : {Coco18::kNeck, Coco18::kRightShoulder, Coco18::kLeftShoulder}) torn.confidence[perception::index(k)] = 0.0;
  RecordedHuman h(s, RecordedHumanParams{});
  EXPECT_EQ(h.unplaceable_lists(), 1);
  HumanObservation o;
  h.observe(0.0, o);
  EXPECT_EQ(o.input.fault, HumanFault::kNone);
  h.observe(0.04, o);
  EXPECT_EQ(o.input.fault, HumanFault::kUnplaceable);
  EXPECT_EQ(o.input.capsules.count, 6);  // the person seen before is kept
  h.observe(0.07, o);
  EXPECT_EQ(o.input.fault, HumanFault::kNone);
}

TEST(RecordedHuman, RejectsAnEmptySessionAndTimeGoingBack) {
  EXPECT_THROW(RecordedHuman(SkeletonSession{}, RecordedHumanParams{}), std::invalid_argument);
  SkeletonSession s = session(3, at_two_m, 0);
  s.skeletons[2].log_utime_us = s.skeletons[0].log_utime_us - 1;
  EXPECT_THROW(RecordedHuman(s, RecordedHumanParams{}), std::invalid_argument);
  // Time stamps whose differences would overflow (an INT64_MIN log time, a capture in 2300).
  for (int which = 0; which < 2; ++which) {
    SkeletonSession t = session(3, at_two_m, 0);
    if (which == 0)
      t.skeletons[0].log_utime_us = std::numeric_limits<std::int64_t>::min();
    else
      t.skeletons[1].list.capture_utime_us = perception::kLatestLogTime_us + 1;
    try {
      RecordedHuman h(t, RecordedHumanParams{});
      ADD_FAILURE() << "accepted case " << which;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("outside 1970 to 2200"), std::string::npos) << e.what();
    }
  }
}

// The watchdog end to end: a person 0.6 m in front of the robot, recorded at 30 Hz, with the
// lists between 2.0 s and 2.5 s missing. The supervisor must see the human go stale (gap above
// max_human_gap_s) within one cycle of 2.0 s + that gap, stop, and restart after the lists come back.
double close_by(double) { return 0.9; }

TEST(RecordedHuman, AGapInTheRecordingStopsTheRobot) {
  SkeletonSession s = session(150, close_by, 0);
  std::erase_if(s.skeletons, [&](const SessionSkeletons& e) {
    const double t = 1e-6 * static_cast<double>(e.log_utime_us - s.skeletons.front().log_utime_us);
    return t > 2.0 && t < 2.5;
  });
  RecordedHumanParams p;
  p.loop = false;
  RecordedHuman human(s, p);
  const robot::WaypointTrajectory task = test::table1_first(2);
  sim::SimConfig config;
  config.max_time_s = 4.5;
  const session::SessionResult r = session::run_session(test::panda(), task, config, human);
  const auto stale = std::find_if(r.series.events.begin(), r.series.events.end(),
                                  [](const session::SessionEvent& e) { return e.kind == session::EventKind::kStaleInput; });
  ASSERT_NE(stale, r.series.events.end());
  const double max_gap_s = config.supervisor.max_human_gap_s;
  EXPECT_GT(stale->t_s, 2.0 + max_gap_s - 0.034);
  EXPECT_LE(stale->t_s, 2.0 + max_gap_s + 0.005);
  EXPECT_NE(stale->text.find("--max-gap"), std::string::npos) << stale->text;
  const auto stop =
      std::find_if(stale, r.series.events.end(), [](const session::SessionEvent& e) { return e.kind == session::EventKind::kStop; });
  ASSERT_NE(stop, r.series.events.end());
  EXPECT_EQ(stop->t_s, stale->t_s);
  EXPECT_NE(stop->text.find("human_stale"), std::string::npos) << stop->text;
  // Every cycle's recorded age is the time since the newest list's capture.
  for (const session::CycleSample& c : r.series.cycles) {
    ASSERT_TRUE(std::isfinite(c.human_age_s));
    EXPECT_LT(c.human_age_s, c.t_s > 2.0 && c.t_s < 2.55 ? 0.6 : 0.034 + 1e-9) << c.t_s;
  }
}

}  // namespace
}  // namespace dynzone::perception
