// The adversarial encounters (sim/encounter.hpp), each part against an independent oracle:
//  - the scripted person's speed bound against finite differences of its capsules on a 1 ms grid;
//  - the scenes' persons within v_h (and the fast ones beyond it), deterministic per seed;
//  - the tracker's lists: their rate, latency, empty lists, dropouts, silences, teleports and NaN
//    keypoints, read back from the lists themselves;
//  - the noise bound against random noise applied to the skeleton (a dense random oracle);
//  - the late cycles' share and size;
//  - the campaign's contact count has teeth: the same scenes seen by a blind tracker touch the true
//    person while moving, and through the faulty tracker they do not.
#include "perception/human_capsules.hpp"
#include "perception/skeleton_check.hpp"
#include "sim/encounter.hpp"
#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dynzone::sim {
namespace {

perception::PersonCapsules capsules(const perception::Skeleton& s) {
  perception::PersonCapsules c;
  EXPECT_TRUE(perception::human_capsules_from_skeleton(s, perception::HumanBodyParams{}, c));
  return c;
}

double fastest_end_point_mps(const ScriptedPerson& p, double from_s, double to_s) {
  double fastest = 0.0;
  perception::PersonCapsules before = capsules(p.skeleton(from_s, 1));
  for (double t = from_s + 1e-3; t <= to_s; t += 1e-3) {
    const perception::PersonCapsules now = capsules(p.skeleton(t, 1));
    for (int c = 0; c < perception::kNumHumanCapsules; ++c)
      fastest = std::max({fastest, (now.capsules[c].axis.a_m - before.capsules[c].axis.a_m).norm() / 1e-3,
                          (now.capsules[c].axis.b_m - before.capsules[c].axis.b_m).norm() / 1e-3});
    before = now;
  }
  return fastest;
}

TEST(Encounter, TheSpeedBoundHoldsForRandomMotions) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    ScriptPose a, b;
    a.p_Base_m = {2.0 * u(rng), 2.0 * u(rng)};
    b.p_Base_m = trial % 4 == 0 ? a.p_Base_m : Eigen::Vector2d(2.0 * u(rng), 2.0 * u(rng));
    a.heading_rad = 3.0 * u(rng);
    b.heading_rad = a.heading_rad + (trial % 3 == 0 ? 0.0 : u(rng));
    a.reach_left = 0.5 + 0.5 * u(rng), b.reach_left = 0.5 + 0.5 * u(rng);
    a.reach_right = 0.5 + 0.5 * u(rng), b.reach_right = trial % 2 ? b.reach_left : 0.0;
    const double speed = 0.5 + 1.2 * (0.5 + 0.5 * u(rng));
    const double T = ScriptedPerson::duration_for_s(a, b, speed);
    ASSERT_NEAR(ScriptedPerson::speed_bound_mps(a, b, T), speed, 1e-9);
    const ScriptedPerson p({{0.0, a}, {T, b}});
    const double measured = fastest_end_point_mps(p, 0.0, T);
    EXPECT_LE(measured, speed * (1.0 + 1e-6)) << "trial " << trial;
    // A pure walk is exactly at the bound: the chest translates with the smoothstep's peak rate.
    if (a.heading_rad == b.heading_rad && a.reach_left == b.reach_left && a.reach_right == b.reach_right && a.p_Base_m != b.p_Base_m) {
      EXPECT_NEAR(measured, speed, 0.01 * speed) << "trial " << trial;
    }
  }
}

TEST(Encounter, ScenesAreDeterministicAndTheirPeopleWithinVhExceptTheFastOnes) {
  EncounterParams params;
  int fast = 0;
#ifdef DYNZONE_SANITIZE
  constexpr std::uint64_t kScenes = 20;  // the sanitizers look for memory errors, not for statistics
#else
  constexpr std::uint64_t kScenes = 60;
#endif
  for (std::uint64_t seed = 1; seed <= kScenes; ++seed) {
    const EncounterScene s = make_encounter(test::panda(), seed, params);
    // The scene measured its own truth; check it with an independent grid (offset by 0.5 ms).
    const double measured = fastest_end_point_mps(s.person, 0.0005, s.script_end_s);
    EXPECT_NEAR(measured, s.max_true_speed_mps, 0.02 * s.max_true_speed_mps) << "seed " << seed;
    if (s.fast) {
      ++fast;
      EXPECT_GT(s.max_true_speed_mps, params.v_human_mps) << "seed " << seed;
    } else {
      EXPECT_LE(s.max_true_speed_mps, params.v_human_mps) << "seed " << seed;
    }
    // The person comes within 1.2 m of the base axis (chest) and ends far away.
    double nearest = INFINITY;
    for (double t = 0.0; t < s.script_end_s; t += 0.05) nearest = std::min(nearest, s.person.pose(t).p_Base_m.norm());
    EXPECT_LE(nearest, 1.2 + 1e-9) << "seed " << seed;
    EXPECT_GE(s.person.pose(s.duration_s).p_Base_m.norm(), 3.5 - 1e-9);
    EXPECT_NEAR(s.xi_m, s.faults.noise_m > 0 ? keypoint_noise_capsule_error_m(s.faults.noise_m) : 0.0, 1e-15);
  }
  EXPECT_GE(fast, kScenes == 60 ? 1 : 0) << "1 scene in 20 is fast";
  EXPECT_LE(fast, 10);
  const EncounterScene a = make_encounter(test::panda(), 5, params), b = make_encounter(test::panda(), 5, params);
  EXPECT_EQ(encounter_json(a), encounter_json(b));
  EXPECT_EQ(a.waypoints, b.waypoints);
  const TrackerOutput la = tracker_output(a), lb = tracker_output(b);
  ASSERT_EQ(la.session.skeletons.size(), lb.session.skeletons.size());
  for (size_t i = 0; i < la.session.skeletons.size(); ++i) {
    ASSERT_EQ(la.session.skeletons[i].list.capture_utime_us, lb.session.skeletons[i].list.capture_utime_us);
    ASSERT_EQ(la.session.skeletons[i].list.bodies.size(), lb.session.skeletons[i].list.bodies.size());
  }
  EXPECT_NE(encounter_json(a), encounter_json(make_encounter(test::panda(), 6, params)));
}

TEST(Encounter, TheTrackerListsCarryTheFaultsOfTheScene) {
  EncounterScene s = make_encounter(test::panda(), 3);
  s.has_bystander = true;
  TrackerFaults& f = s.faults;
  f = TrackerFaults{};
  f.rate_hz = 30.0;
  f.latency_s = 0.08;
  f.latency_jitter_s = 0.01;
  f.empty_one_in = 10;
  f.dropouts = {{2.0, 2.5}};
  f.silences = {{4.0, 4.3}};
  f.teleport_probability = 0.05;
  f.nan_probability = 0.05;
  f.swap_probability = 0.1;
  const TrackerOutput out = tracker_output(s);
  const std::int64_t t0 = out.session.skeletons.front().log_utime_us;
  int with_person = 0, without = 0, teleported = 0, in_dropout = 0, swaps = 0;
  std::int32_t last_bystander_id = -1;
  for (const perception::SessionSkeletons& e : out.session.skeletons) {
    const double arrival = 1e-6 * static_cast<double>(e.log_utime_us - t0);
    const double capture = 1e-6 * static_cast<double>(e.list.capture_utime_us - t0);
    EXPECT_GE(arrival - capture, 0.08 - 1e-6);
    EXPECT_LE(arrival - capture, 0.09 + 1e-6);
    EXPECT_FALSE(arrival >= 4.0 && arrival < 4.3) << "a list inside the silence, at " << arrival;
    EXPECT_TRUE(perception::check_skeletons(e.list, perception::SkeletonLimits{}).ok()) << "a rejected list was kept";
    // The person is the body nearer their true place (the bystander stands still, 2.2 m or more out).
    const Eigen::Vector2d truth = s.person.pose(capture).p_Base_m, bystander = s.bystander.pose(0).p_Base_m;
    bool person = false;
    for (const perception::Skeleton& b : e.list.bodies) {
      const Eigen::Vector2d at = b.at(perception::Coco18::kNeck).head<2>();
      if ((at - bystander).norm() < 1e-4) {
        swaps += last_bystander_id >= 0 && b.body_id != last_bystander_id;
        last_bystander_id = b.body_id;
      } else if ((at - truth).norm() < 1e-4) {  // capture times are whole microseconds
        person = true;
      } else {
        ++teleported;
        EXPECT_GE(at.norm(), 2.5 - 0.3) << "a teleport lands 2.5-4 m from the base";
      }
    }
    if (capture >= 2.0 && capture < 2.5) in_dropout += person;
    person ? ++with_person : ++without;
  }
  const double n = static_cast<double>(out.lists_published);
  EXPECT_NEAR(n, 30.0 * s.duration_s + 1.0 - 0.3 * 30.0, 2.0) << "30 Hz over the scene, less the silence";
  EXPECT_EQ(in_dropout, 0) << "the person was reported inside the dropout";
  EXPECT_GT(without, 15 + 0.05 * n) << "dropout (0.5 s) and 1 in 10 empty lists";
  EXPECT_LT(without, 15 + 0.2 * n);
  EXPECT_NEAR(out.lists_rejected, 0.05 * n, 4.0 * std::sqrt(0.05 * n) + 1.0) << "NaN lists are rejected whole";
  EXPECT_GT(teleported, 0);
  EXPECT_GT(swaps, 0);
  EXPECT_EQ(out.lists_without_person, without - teleported) << "teleports report the person, elsewhere";
}

TEST(Encounter, TheNoiseBoundCoversRandomNoise) {
  const EncounterScene s = make_encounter(test::panda(), 2);
  const double noise = 0.015, bound = keypoint_noise_capsule_error_m(noise);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double t = 0.5 * (1.0 + u(rng)) * s.script_end_s;
    const perception::Skeleton clean = s.person.skeleton(t, 1);
    perception::Skeleton noisy = clean;
    for (Eigen::Vector3d& p : noisy.p_m) {
      Eigen::Vector3d v;
      do v = Eigen::Vector3d(u(rng), u(rng), u(rng));
      while (v.squaredNorm() > 1.0);
      // Push most draws to the ball's surface: the worst case is there.
      p += noise * (trial % 2 ? v : v.normalized());
    }
    const perception::PersonCapsules a = capsules(clean), b = capsules(noisy);
    for (int c = 0; c < perception::kNumHumanCapsules; ++c) {
      const double shift =
          std::max((a.capsules[c].axis.a_m - b.capsules[c].axis.a_m).norm(), (a.capsules[c].axis.b_m - b.capsules[c].axis.b_m).norm()) +
          std::abs(a.capsules[c].radius_m - b.capsules[c].radius_m);
      worst = std::max(worst, shift);
    }
  }
  EXPECT_LE(worst, bound);
  // The worst case by construction: elbow and wrist pushed apart across the forearm turn it most.
  perception::Skeleton clean = s.person.skeleton(0.0, 1), worst_case = clean;
  const int elbow = perception::index(perception::Coco18::kLeftElbow), wrist = perception::index(perception::Coco18::kLeftWrist);
  const Eigen::Vector3d along = (clean.p_m[wrist] - clean.p_m[elbow]).normalized();
  const Eigen::Vector3d across = along.cross(Eigen::Vector3d::UnitZ()).normalized();
  worst_case.p_m[elbow] -= noise * across;
  worst_case.p_m[wrist] += noise * across;
  const Capsule a = capsules(clean)[perception::HumanPart::kLeftForearm], b = capsules(worst_case)[perception::HumanPart::kLeftForearm];
  const double shift = std::max((a.axis.a_m - b.axis.a_m).norm(), (a.axis.b_m - b.axis.b_m).norm());
  EXPECT_LE(shift, bound);
  EXPECT_GE(shift, 0.75 * bound) << "the bound is not needlessly loose";
  EXPECT_GE(worst, 0.3 * bound);
  EXPECT_THROW(keypoint_noise_capsule_error_m(-0.01), std::invalid_argument);
  EXPECT_THROW(keypoint_noise_capsule_error_m(0.2), std::invalid_argument);
}

TEST(Encounter, LateCyclesHaveTheSceneShareAndSize) {
  EncounterScene s = make_encounter(test::panda(), 4);
  s.late.probability = 0.05;
  s.late.max_late_s = 0.02;
  int late = 0;
  const int n = 40000;
  for (long c = 0; c < n; ++c) {
    const double l = late_cycle_s(s, c);
    ASSERT_GE(l, 0.0);
    ASSERT_LE(l, 0.02 + 1e-12);
    ASSERT_NEAR(l * 1e3, std::round(l * 1e3), 1e-9) << "whole milliseconds";
    late += l > 0.0;
    ASSERT_EQ(l, late_cycle_s(s, c)) << "deterministic";
  }
  EXPECT_NEAR(late, 0.05 * n * (1.0 - 1.0 / 40.0), 4.0 * std::sqrt(0.05 * n));  // a draw of 0 ms is on time
  s.late.probability = 0.0;
  EXPECT_EQ(late_cycle_s(s, 17), 0.0);
}

TEST(Encounter, ContactsAreCountedAgainstTheTruthAndTheCampaignHasTeeth) {
  // Scenes in which the person comes within reach of the arm's path.
  int teeth = 0, stops = 0;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const EncounterScene scene = make_encounter(test::panda(), seed);
    SimConfig real = encounter_config(scene, safety::Approach::kOptimized, robot::StopEnd::kMinimumJerk);
    const session::SessionResult r = run_encounter(test::panda(), scene, real);
    if (!scene.fast) {
      EXPECT_EQ(r.metrics.contacts_while_moving, 0) << "seed " << seed;
    }
    stops += r.metrics.r_stops;
    // The same scene seen by a blind tracker (every list empty): the robot does not know the
    // person, the truth still counts the contacts.
    TrackerOutput blind = tracker_output(scene);
    for (perception::SessionSkeletons& e : blind.session.skeletons) e.list.bodies.clear();
    EncounterHuman human(scene, blind.session);
    session::SessionOptions options;
    options.cycle_lateness_s = [&scene](long cycle) { return late_cycle_s(scene, cycle); };
    const session::SessionResult s =
        session::run_session(test::panda(), robot::WaypointTrajectory(scene.waypoints, scene.t_wp_s), real, human, options);
    teeth += s.metrics.contacts_while_moving + s.metrics.contacts_fast_human;
  }
  EXPECT_GT(stops, 0) << "the person comes close: the robot must stop";
  EXPECT_GT(teeth, 0) << "a supervisor that underestimates the person never touched them: the count cannot fail";
}

}  // namespace
}  // namespace dynzone::sim
