// The person tracker (perception/person_tracker.hpp): people not reported are kept and grown at
// v_h; association by position, not by ID; far tracks forgotten, near ones kept; faults; and a
// seeded random oracle: people who walk at up to v_h while a tracker drops lists are always inside
// what the supervisor checks (points sampled on their true capsules, at the true time, lie inside
// the input capsules grown by v_h × age).
#include "perception/person_tracker.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace dynzone::perception {
namespace {

/// Six capsules of a person whose chest axis stands at (x, y): chest, head and four small limbs.
std::vector<Capsule> person_at(double x, double y) {
  const Eigen::Vector3d c(x, y, 0.0);
  auto cap = [&](Eigen::Vector3d a, Eigen::Vector3d b, double r) { return Capsule{{c + a, c + b}, r}; };
  return {cap({0, 0, 0.95}, {0, 0, 1.5}, 0.255),        cap({0, 0, 1.6}, {0, 0, 1.65}, 0.1),
          cap({0, -0.2, 1.45}, {0.1, -0.3, 1.2}, 0.06), cap({0.1, -0.3, 1.2}, {0.3, -0.3, 1.1}, 0.06),
          cap({0, 0.2, 1.45}, {0.1, 0.3, 1.2}, 0.06),   cap({0.1, 0.3, 1.2}, {0.3, 0.3, 1.1}, 0.06)};
}

std::vector<Capsule> people(const std::vector<Eigen::Vector2d>& at) {
  std::vector<Capsule> out;
  for (const Eigen::Vector2d& p : at) {
    const std::vector<Capsule> one = person_at(p.x(), p.y());
    out.insert(out.end(), one.begin(), one.end());
  }
  return out;
}

PersonTracker tracker() { return PersonTracker(PersonTrackerParams{}); }

TEST(PersonTracker, APersonNotReportedIsKeptAndGrowsAtVh) {
  PersonTracker t = tracker();
  t.update(people({{0.8, 0.0}}), 0.0, 0.03);
  t.update({}, 0.1, 0.13);  // an empty list 0.1 s later
  HumanInput in;
  t.observe(0.2, in);
  ASSERT_TRUE(in.known);
  EXPECT_EQ(in.fault, HumanFault::kNone);
  ASSERT_EQ(in.capsules.count, 6);
  EXPECT_NEAR(in.capsules.capsules[0].radius_m, 0.255 + 1.6 * 0.1, 1e-12);  // grown to the newest capture
  EXPECT_NEAR(in.age_s, 0.2 - 0.1, 1e-12);                                  // the supervisor adds v_h × age
  EXPECT_NEAR(in.gap_s, 0.2 - 0.13, 1e-12);
  EXPECT_EQ(t.summary().unseen, 1);
  // Seen again nearby: the same track, not grown.
  t.update(people({{0.85, 0.0}}), 0.2, 0.23);
  t.observe(0.23, in);
  EXPECT_EQ(in.capsules.count, 6);
  EXPECT_NEAR(in.capsules.capsules[0].radius_m, 0.255, 1e-12);
  EXPECT_EQ(t.summary().unseen, 0);
}

TEST(PersonTracker, IdentityIsPositionNotListOrder) {
  PersonTracker t = tracker();
  t.update(people({{1.0, 0.0}, {-1.0, 0.5}}), 0.0, 0.0);
  t.update(people({{-1.02, 0.5}, {1.03, 0.0}}), 0.033, 0.033);  // listed the other way round
  EXPECT_EQ(t.summary().tracked, 2);
  EXPECT_EQ(t.summary().unseen, 0);
  // Two people crossing at 1.8 m/s 0.6 m apart stay two.
  for (int i = 0; i <= 30; ++i) {
    const double x = -1.02 + 2.0 * i / 33.0;
    t.update(people({{x, 0.5}, {-x + 0.01, -0.1}}), 0.066 + i / 30.0, 0.066 + i / 30.0);
    ASSERT_EQ(t.summary().tracked, 2) << i;
    ASSERT_EQ(t.summary().unseen, 0) << i;
  }
}

TEST(PersonTracker, FarTracksAreForgottenNearOnesKept) {
  PersonTrackerParams p;
  PersonTracker far(p), near(p);
  far.update(people({{4.0, 0.0}}), 0.0, 0.0);
  near.update(people({{1.2, 0.0}}), 0.0, 0.0);
  for (int i = 1; i <= 60; ++i) {
    far.update({}, i / 30.0, i / 30.0);
    near.update({}, i / 30.0, i / 30.0);
  }
  EXPECT_EQ(far.summary().tracked, 0);
  EXPECT_EQ(far.summary().forgotten, 1);
  // 1.2 m - 0.255 m chest - 1.6 m/s * 0.5 s < r_ws: it could reach the workspace, so it stays.
  EXPECT_EQ(near.summary().tracked, 1);
  EXPECT_EQ(near.summary().forgotten, 0);
  EXPECT_NEAR(near.summary().longest_unseen_s, 2.0, 1e-9);
}

TEST(PersonTracker, ATeleportIsANewPersonAndTheOldOneStays) {
  PersonTracker t = tracker();
  t.update(people({{0.6, 0.0}}), 0.0, 0.0);
  t.update(people({{3.0, 0.0}}), 0.033, 0.033);
  EXPECT_EQ(t.summary().tracked, 2);
  EXPECT_EQ(t.summary().unseen, 1);
  EXPECT_NEAR(t.summary().nearest_unseen_m, 0.6 - 0.255, 1e-9);
}

TEST(PersonTracker, FaultsStopAndDoNotRefresh) {
  PersonTracker t = tracker();
  HumanInput in;
  t.observe(0.0, in);
  EXPECT_FALSE(in.known);
  t.update(people({{1.0, 0.0}}), 0.0, 0.0);
  // Captured after it was published.
  t.update(people({{1.0, 0.0}}), 0.05, 0.04);
  t.observe(0.05, in);
  EXPECT_EQ(in.fault, HumanFault::kBadTimestamp);
  EXPECT_NEAR(in.age_s, 0.05, 1e-12);  // from the last good list
  EXPECT_NEAR(in.gap_s, 0.01, 1e-12);
  t.update(people({{1.0, 0.0}}), 0.06, 0.07);
  t.observe(0.07, in);
  EXPECT_EQ(in.fault, HumanFault::kNone);
  // Unplaceable: flagged by the caller, no refresh.
  t.update({}, 0.1, 0.1, HumanFault::kUnplaceable);
  t.observe(0.1, in);
  EXPECT_EQ(in.fault, HumanFault::kUnplaceable);
  EXPECT_EQ(in.capsules.count, 6);
  // Out of order: captured before the newest list, ignored.
  t.update(people({{1.0, 0.0}}), 0.12, 0.13);
  t.update({}, 0.11, 0.14);
  t.observe(0.14, in);
  EXPECT_EQ(t.summary().unseen, 0);
  EXPECT_NEAR(in.gap_s, 0.01, 1e-12);
  // Eleven people.
  std::vector<Eigen::Vector2d> crowd;
  for (int i = 0; i < 11; ++i) crowd.push_back({3.0, -5.0 + i});
  t.update(people(crowd), 0.2, 0.2);
  t.observe(0.2, in);
  EXPECT_EQ(in.fault, HumanFault::kTooManyPeople);
  // Ten in one list besides the one tracked: the eleventh does not fit either.
  crowd.pop_back();
  t.update(people(crowd), 0.25, 0.25);
  t.observe(0.25, in);
  EXPECT_EQ(in.fault, HumanFault::kTooManyPeople);
}

TEST(PersonTracker, RejectsBadParameters) {
  PersonTrackerParams p;
  p.forget_after_s = 0.0;
  EXPECT_THROW(PersonTracker{p}, std::invalid_argument);
  p = {};
  p.v_human_mps = std::nan("");
  EXPECT_THROW(PersonTracker{p}, std::invalid_argument);
}

/// Is point x inside some capsule of `h`, each grown by extra_m?
bool covered(const Eigen::Vector3d& x, const HumanCapsules& h, double extra_m) {
  for (int k = 0; k < h.count; ++k)
    if (closest_point_on_segment(x, h.capsules[k].axis).distance_m <= h.capsules[k].radius_m + extra_m + 1e-9) return true;
  return false;
}

TEST(PersonTracker, RandomWalkersWithDroppedListsStayInsideWhatTheSupervisorChecks) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double v_h = 1.6, rate_hz = 30.0;
  long checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    PersonTracker t = tracker();
    const int n = 1 + static_cast<int>(rng() % 3);
    std::vector<Eigen::Vector2d> p(n), v(n);
    for (int i = 0; i < n; ++i) {
      p[i] = {0.5 + 2.5 * u(rng), -2.0 + 4.0 * u(rng)};
      const double speed = v_h * u(rng), heading = 2 * M_PI * u(rng);
      v[i] = speed * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    }
    const double drop = 0.5 * u(rng), latency_s = 0.15 * u(rng);
    for (int f = 0; f < 90; ++f) {
      const double capture = f / rate_hz, arrival = capture + latency_s;
      std::vector<Eigen::Vector2d> seen;
      for (int i = 0; i < n; ++i)
        if (f == 0 || u(rng) > drop) seen.push_back(p[i] + v[i] * capture);
      t.update(people(seen), capture, arrival);
      // Between this list and the next, the truth at the observation time lies inside.
      for (double dt : {0.0, 0.5 / rate_hz, 0.99 / rate_hz}) {
        const double now = arrival + dt;
        HumanInput in;
        t.observe(now, in);
        ASSERT_EQ(in.fault, HumanFault::kNone);
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector2d at = p[i] + v[i] * now;
          for (const Capsule& c : person_at(at.x(), at.y()))
            for (double s : {0.0, 0.5, 1.0})
              for (int dir = 0; dir < 6; ++dir) {
                Eigen::Vector3d d = Eigen::Vector3d::Zero();
                d[dir / 2] = dir % 2 ? -1.0 : 1.0;
                const Eigen::Vector3d x = c.axis.a_m + s * (c.axis.b_m - c.axis.a_m) + c.radius_m * d;
                ASSERT_TRUE(covered(x, in.capsules, v_h * in.age_s)) << "trial " << trial << " frame " << f << " person " << i;
                ++checked;
              }
        }
      }
    }
  }
  EXPECT_GT(checked, 100000);
}

}  // namespace
}  // namespace dynzone::perception
