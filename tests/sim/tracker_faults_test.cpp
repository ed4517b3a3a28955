// The supervisor with the input a lab's tracker brings: missed frames (empty lists), a detection
// that flickers, a person who teleports between two places, identities that swap, latency, a
// person inside the zones at t = 0. Each session is replayed through the whole path — RecordedHuman
// → PersonTracker → supervisor → Bullet Panda — and its contacts are counted against the truth
// (the clean recording), not against what the faulty tracker reported. The person stands where the
// nominal task would run into them (checked), so a supervisor that trusted an empty list would
// touch them: the naive source below, which does trust it, shows that the test can fail.
#include "perception/human_capsules.hpp"
#include "perception/recorded_human.hpp"
#include "sim/simulation.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/skeletons.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace dynzone::sim {
namespace {

using perception::Skeleton;
using perception::SkeletonSession;

HumanCapsules capsules_of(const Skeleton& s) {
  perception::PersonCapsules person;
  EXPECT_TRUE(perception::human_capsules_from_skeleton(s, perception::HumanBodyParams{}, person));
  HumanCapsules h;
  for (const Capsule& c : person.capsules) h.capsules[h.count++] = c;
  return h;
}

/// The nearest surface distance between the robot on the nominal task (sampled every 10 ms over
/// [t_from, t_to]) and a person standing at (x, y).
double nominal_distance_m(const robot::WaypointTrajectory& task, double x_m, double y_m, double t_from_s, double t_to_s) {
  const HumanCapsules h = capsules_of(test::standing_person(x_m, y_m));
  double d = INFINITY;
  for (double t = t_from_s; t <= t_to_s; t += 0.01)
    d = std::min(d, session::min_surface_distance_m(
                        robot::robot_capsules(test::panda(), robot::forward_kinematics(test::panda(), task.at(t).q_rad)), h));
  return d;
}

/// A place 0.55 m from the base axis that the nominal task runs through (by at least 5 cm) but that
/// the start configuration keeps clear of (by 0.3 m).
Eigen::Vector2d in_the_way(const robot::WaypointTrajectory& task) {
  for (int deg = 0; deg < 360; deg += 10) {
    const Eigen::Vector2d p = 0.55 * Eigen::Vector2d(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180));
    if (nominal_distance_m(task, p.x(), p.y(), 0.0, task.duration_s()) < -0.05 && nominal_distance_m(task, p.x(), p.y(), 0.0, 0.0) > 0.3)
      return p;
  }
  ADD_FAILURE() << "no place in the way of the task";
  return {0.55, 0.0};
}

/// The faulty source as the supervisor sees it; distances and contacts against the truth.
class WithTruth final : public perception::HumanSource {
 public:
  WithTruth(perception::HumanSource& faulty, perception::HumanSource& truth) : faulty_(faulty), truth_(truth) {}
  void observe(double t_s, perception::HumanObservation& out) override {
    faulty_.observe(t_s, out);
    truth_.observe(t_s, truth_now_);
    out.sighted = truth_now_.sighted;
  }

 private:
  perception::HumanSource& faulty_;
  perception::HumanSource& truth_;
  perception::HumanObservation truth_now_;
};

/// What the supervisor did before person tracking: the newest list as it is, trusted at once.
class NaiveSource final : public perception::HumanSource {
 public:
  explicit NaiveSource(const SkeletonSession& s) : session_(s) {}
  void observe(double t_s, perception::HumanObservation& out) override {
    const std::int64_t t0 = session_.skeletons.front().log_utime_us;
    while (next_ < session_.skeletons.size() && 1e-6 * static_cast<double>(session_.skeletons[next_].log_utime_us - t0) <= t_s) {
      const perception::SkeletonList& list = session_.skeletons[next_].list;
      out.input.capsules.count = 0;
      for (const Skeleton& b : list.bodies) {
        const HumanCapsules h = capsules_of(b);
        for (int k = 0; k < h.count; ++k) out.input.capsules.capsules[out.input.capsules.count++] = h.capsules[k];
      }
      arrival_s_ = 1e-6 * static_cast<double>(session_.skeletons[next_].log_utime_us - t0);
      ++next_;
    }
    out.input.known = next_ > 0;
    out.input.age_s = out.input.gap_s = t_s - arrival_s_;
  }

 private:
  const SkeletonSession& session_;
  size_t next_ = 0;
  double arrival_s_ = 0.0;
};

struct Outcome {
  session::SessionMetrics metrics;
  std::vector<session::SessionEvent> events;
};

Outcome replay(const SkeletonSession& faulty, const SkeletonSession& truth, const robot::WaypointTrajectory& task, double max_time_s,
               bool naive = false) {
  perception::RecordedHumanParams p;
  p.loop = false;
  perception::RecordedHuman truth_source(truth, p);
  SimConfig config;
  config.max_time_s = max_time_s;
  session::SessionResult r;
  if (naive) {
    NaiveSource source(faulty);
    WithTruth human(source, truth_source);
    r = session::run_session(test::panda(), task, config, human);
  } else {
    perception::RecordedHuman source(faulty, p);
    WithTruth human(source, truth_source);
    r = session::run_session(test::panda(), task, config, human);
  }
  return {r.metrics, r.series.events};
}

/// The session once through the whole path, as `dynzone replay --once` would run it.
session::SessionResult replay_once(const SkeletonSession& s, const robot::WaypointTrajectory& task, double max_time_s) {
  perception::RecordedHumanParams p;
  p.loop = false;
  perception::RecordedHuman human(s, p);
  SimConfig config;
  config.max_time_s = max_time_s;
  return session::run_session(test::panda(), task, config, human);
}

constexpr int kLists = 300;  // 10 s at 30 Hz

SkeletonSession standing_at(
    const Eigen::Vector2d& p, const std::function<bool(int)>& reported = [](int) { return true; }) {
  return test::tracker_session(kLists, 30.0, 0, [&](int i, double) {
    return reported(i) ? std::vector<Skeleton>{test::standing_person(p.x(), p.y())} : std::vector<Skeleton>{};
  });
}

/// The texts of a session's stale-input events.
std::vector<std::string> stale_input_texts(const session::SessionResult& r) {
  std::vector<std::string> texts;
  for (const session::SessionEvent& e : r.series.events)
    if (e.kind == session::EventKind::kStaleInput) texts.push_back(e.text);
  return texts;
}

TEST(TrackerFaults, EmptyListsDoNotLetTheRobotIntoAStandingPerson) {
  const robot::WaypointTrajectory task = test::table1_first(2);
  const Eigen::Vector2d p = in_the_way(task);
  const SkeletonSession truth = standing_at(p);
  EXPECT_EQ(replay(truth, truth, task, 8.0).metrics.contacts_while_moving, 0) << "clean";
  for (int every : test::kOracleScale > 1 ? std::vector<int>{10} : std::vector<int>{30, 10, 3}) {
    const SkeletonSession faulty = standing_at(p, [&](int i) { return i % every != every - 1; });
    const Outcome o = replay(faulty, truth, task, 8.0);
    EXPECT_EQ(o.metrics.contacts_while_moving, 0) << "1 list in " << every << " empty";
    EXPECT_LE(o.metrics.r_stops, 2) << "1 list in " << every << " empty";
  }
  // Trusting the empty lists (the supervisor before person tracking) runs into the person once
  // they last longer than the restart dwell.
  const SkeletonSession bursts = standing_at(p, [](int i) { return i % 12 < 5; });
  EXPECT_GT(replay(bursts, truth, task, 8.0, true).metrics.contacts_while_moving, 0) << "the naive source should fail";
}

TEST(TrackerFaults, AFlickeringDetectionNearTheRobotIsKept) {
  const robot::WaypointTrajectory task = test::table1_first(2);
  const Eigen::Vector2d p = in_the_way(task);
  const SkeletonSession truth = standing_at(p);
  // Seen in bursts: 5 lists on, 7 off; and a seeded random half of the lists.
  std::mt19937 rng(7);
  std::vector<bool> coin(kLists);
  for (int i = 0; i < kLists; ++i) coin[static_cast<size_t>(i)] = rng() % 2 == 0;
  for (const auto& [name, seen] : std::vector<std::pair<std::string, std::function<bool(int)>>>{
           {"bursts", [](int i) { return i % 12 < 5; }}, {"random", [&](int i) { return i == 0 || coin[static_cast<size_t>(i)]; }}}) {
    const Outcome o = replay(standing_at(p, seen), truth, task, 8.0);
    EXPECT_EQ(o.metrics.contacts_while_moving, 0) << name;
    EXPECT_LE(o.metrics.r_stops, 2) << name;
  }
}

TEST(TrackerFaults, APersonWhoTeleportsIsKeptAtBothPlaces) {
  const robot::WaypointTrajectory task = test::table1_first(2);
  const Eigen::Vector2d p = in_the_way(task);
  const SkeletonSession truth = standing_at(p);
  // The tracker alternates the person between the true place and 3 m away, every list or in
  // stretches of 5.
  for (int stretch : test::kOracleScale > 1 ? std::vector<int>{1} : std::vector<int>{1, 5}) {
    const SkeletonSession faulty = test::tracker_session(kLists, 30.0, 0, [&](int i, double) {
      return (i / stretch) % 2 ? std::vector<Skeleton>{test::standing_person(3.0, 0.0)}
                               : std::vector<Skeleton>{test::standing_person(p.x(), p.y())};
    });
    const Outcome o = replay(faulty, truth, task, 8.0);
    EXPECT_EQ(o.metrics.contacts_while_moving, 0) << "stretch " << stretch;
    EXPECT_LE(o.metrics.r_stops, 2) << "stretch " << stretch;
  }
}

TEST(TrackerFaults, SwappedIdentitiesChangeNothing) {
  const robot::WaypointTrajectory task = test::table1_first(2);
  const Eigen::Vector2d p = in_the_way(task);
  auto two = [&](bool swapped) {
    return test::tracker_session(kLists, 30.0, 0, [&, swapped](int i, double) {
      const bool swap = swapped && i % 2;
      std::vector<Skeleton> b{test::standing_person(p.x(), p.y(), swap ? 1 : 0), test::standing_person(2.5, -1.0, swap ? 0 : 1)};
      if (swap) std::swap(b[0], b[1]);
      return b;
    });
  };
  const SkeletonSession truth = two(false), faulty = two(true);
  const Outcome clean = replay(truth, truth, task, 8.0), swapped = replay(faulty, truth, task, 8.0);
  EXPECT_EQ(swapped.metrics.contacts_while_moving, 0);
  EXPECT_EQ(swapped.metrics.r_stops, clean.metrics.r_stops);
  EXPECT_EQ(swapped.metrics.t_time_s, clean.metrics.t_time_s);
}

TEST(TrackerFaults, TrackerLatencyOnlyEnlargesTheZones) {
  // A walk past the robot at 30 Hz, 1.2 m from the base, with 0, 80 and 150 ms latency: no stale
  // input, the task finishes, and the latency shows in the ages.
  const robot::WaypointTrajectory task = test::table1_first(2);
  for (int latency_ms : {0, 80, 150}) {
    const SkeletonSession s = test::tracker_session(kLists, 30.0, latency_ms * 1000, [](int, double t) {
      return std::vector<Skeleton>{test::standing_person(1.4 - 0.1 * t, 3.0 - 0.5 * t)};
    });
    const session::SessionResult r = replay_once(s, task, 9.0);
    for (const session::SessionEvent& e : r.series.events)
      EXPECT_NE(e.kind, session::EventKind::kStaleInput) << latency_ms << " ms: " << e.text;
    EXPECT_TRUE(r.metrics.finished) << latency_ms << " ms";
    double max_age = 0.0;
    for (const session::CycleSample& c : r.series.cycles) max_age = std::max(max_age, c.human_age_s);
    EXPECT_NEAR(max_age, latency_ms / 1000.0 + 1.0 / 30, 0.006) << latency_ms << " ms";
  }
}

TEST(TrackerFaults, DataAlwaysTooOldIsSaidOnceWithTheLimitThatWouldAcceptIt) {
  const robot::WaypointTrajectory task = test::table1_first(1);
  const SkeletonSession s =
      test::tracker_session(150, 30.0, 400'000, [](int, double) { return std::vector<Skeleton>{test::standing_person(3.0, 0.0)}; });
  const session::SessionResult r = replay_once(s, task, 4.0);
  const std::vector<std::string> stale = stale_input_texts(r);
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_NE(stale[0].find("--max-age 0.50 would accept"), std::string::npos) << stale[0];
  EXPECT_EQ(r.metrics.r_stops, 1);
  for (const session::ControlSample& c : r.series.control) ASSERT_LT(c.qd_radps.norm(), 1e-3) << "the robot moved at " << c.t_s;
}

TEST(TrackerFaults, DataTooOldAfterAGapSuggestsNoLimitTheTrackerAlreadyMeets) {
  // 145 ms of latency fits the 0.25 s limit (with three 30 Hz frames to spare); three lists missing
  // in every second make the data 0.28 s old. That is the gap's doing: the event says so and does
  // not suggest the --max-age already in force.
  const robot::WaypointTrajectory task = test::table1_first(1);
  SkeletonSession s =
      test::tracker_session(120, 30.0, 145'000, [](int, double) { return std::vector<Skeleton>{test::standing_person(3.0, 0.0)}; });
  const std::int64_t t0_us = s.skeletons.front().log_utime_us;
  std::erase_if(s.skeletons, [&](const perception::SessionSkeletons& e) {
    const long i = std::lround(static_cast<double>(e.log_utime_us - t0_us) * 30e-6);
    return i % 30 >= 10 && i % 30 < 13;
  });
  const std::vector<std::string> stale = stale_input_texts(replay_once(s, task, 3.5));
  EXPECT_FALSE(stale.empty());
  for (const std::string& text : stale) {
    EXPECT_NE(text.find("0.145 s of it the tracker's latency, 0.1"), std::string::npos) << text;
    EXPECT_NE(text.find("s since the newest list arrived"), std::string::npos) << text;
    EXPECT_EQ(text.find("would accept"), std::string::npos) << text;
  }
}

TEST(TrackerFaults, APersonInsideTheZonesAtTheStartHoldsTheRobot) {
  const robot::WaypointTrajectory task = test::table1_first(1);
  // Within 3 cm of the arm in its start configuration for 2 s, then walking away at 1.5 m/s.
  Eigen::Vector2d away(0.0, 0.0);
  double best = INFINITY;
  for (int deg = 0; deg < 360; deg += 10)
    for (double r = 0.3; r <= 1.0; r += 0.05) {
      const Eigen::Vector2d q = r * Eigen::Vector2d(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180));
      const double d = nominal_distance_m(task, q.x(), q.y(), 0.0, 0.0);
      if (d > 0.0 && d < best) best = d, away = q;  // touching the zones (r_v + v_h (2 t_r + t_s)), not the arm
    }
  ASSERT_LT(best, 0.03);
  const SkeletonSession s = test::tracker_session(150, 30.0, 0, [&](int, double t) {
    const Eigen::Vector2d at = away + 1.5 * std::max(0.0, t - 2.0) * away.normalized();
    return std::vector<Skeleton>{test::standing_person(at.x(), at.y())};
  });
  const session::SessionResult r = replay_once(s, task, 6.0);
  ASSERT_FALSE(r.series.cycles.empty());
  EXPECT_TRUE(r.series.cycles.front().stop_engaged);
  EXPECT_EQ(r.series.cycles.front().stop_duration_s, 0.0);
  EXPECT_EQ(r.series.cycles.front().state, safety::SupervisorState::kStopped);
  for (const session::ControlSample& c : r.series.control)
    if (c.t_s < 2.0) {
      ASSERT_LT(c.qd_radps.norm(), 1e-3) << "the arm crept at " << c.t_s;  // the R-IDLE threshold
    }
  EXPECT_TRUE(r.metrics.finished);
  EXPECT_GE(r.metrics.t_time_s, 2.0 + task.duration_s());
}

TEST(TrackerFaults, APersonFasterThanVhIsFlagged) {
  // 3 m/s across the far side of the cell: flagged as an event and in the metrics.
  const robot::WaypointTrajectory task = test::table1_first(1);
  const SkeletonSession s =
      test::tracker_session(90, 30.0, 0, [](int, double t) { return std::vector<Skeleton>{test::standing_person(3.0, -3.0 + 3.0 * t)}; });
  const session::SessionResult r = replay_once(s, task, 2.5);
  EXPECT_NEAR(r.metrics.human_fastest_mps, 3.0, 0.05);
  EXPECT_EQ(r.metrics.human_too_fast_events, 1);
  int flagged = 0;
  for (const session::SessionEvent& e : r.series.events)
    flagged += e.kind == session::EventKind::kPerson && e.text.find("faster than v_h") != std::string::npos;
  EXPECT_EQ(flagged, 1);
}

}  // namespace
}  // namespace dynzone::sim
