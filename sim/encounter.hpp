#pragma once
// Adversarial encounters (`dynzone campaign --encounters N`): the arm on a random task and a person
// who comes close, seen through a tracker that fails the way real ones do. Each encounter is
// one seeded scene, a pure function of its seed:
//
//  - the task: a random task (safety/task_generator.hpp) of the scene's seed;
//  - the person: walks in from 2.5–3.5 m at a random bearing, stops 0.35–1.2 m from the base axis,
//    stands, may reach towards the arm with one or both arms, steps back, comes again from another
//    bearing, stands and reaches again, and walks away. Every point of the body moves at up to
//    v_h (1.6 m/s: each motion's duration is chosen from a bound on its fastest point, and the
//    scene measures it on a 1 ms grid) — except in the "fast" scenes (1 in 20), whose person
//    approaches once at 1.9–2.6 m/s: outside the zones' assumption, reported apart;
//  - sometimes a bystander standing 2.2–3.5 m away (identities to swap);
//  - the tracker: skeleton lists at 15 or 30 Hz with latency 0–150 ms (plus jitter), and faults
//    drawn per scene: keypoint noise, empty lists (1 in N), dropouts (0.1–1 s: lists without the
//    person), silences (no list at all), identities that swap, teleports (the person reported far
//    from where they are), lists with a NaN keypoint (the skeleton check rejects them whole, as
//    live does) and keypoints missing;
//  - the cycle: late cycles (a real-time thread's jitter), some beyond the lateness allowance.
//
// The truth. Contacts are counted against where the person really is (the capsules of their
// clean skeleton at each 1 ms step, perception/human_capsules.hpp), not against what the faulty
// tracker reported; a contact within 1 s of the true person moving faster than v_h is outside
// the assumption (metrics' contacts_fast_human).
//
// Noise and ξ. Keypoint noise is bounded (a uniform ball of radius noise_m). The capsules built
// from noisy keypoints are off by at most keypoint_noise_capsule_error_m(noise_m) (the forearm
// amplifies it: its cap lies beyond the wrist along elbow → wrist), so the scene's ξ is that bound:
// what a user of a tracker with that error must configure.

#include "perception/human_capsules.hpp"
#include "perception/skeleton_session.hpp"
#include "robot/model.hpp"
#include "safety/supervisor.hpp"
#include "safety/task_generator.hpp"
#include "perception/human_source.hpp"
#include "session/metrics.hpp"
#include "perception/recorded_human.hpp"
#include "sim/simulation.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace dynzone::sim {

/// One pose of a scripted person: the chest axis on the floor, the facing direction and how far
/// each arm reaches forward (0: the working posture, forearms forward; 1: stretched out level).
struct ScriptPose {
  Eigen::Vector2d p_Base_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double reach_left = 0.0, reach_right = 0.0;
};

/// A person's motion: poses reached at given times, joined by quintic smoothsteps (at rest at
/// every key pose); before the first and after the last the person stands.
class ScriptedPerson {
 public:
  struct Key {
    double t_s = 0.0;
    ScriptPose pose;
  };
  ScriptedPerson() = default;
  /// Keys in increasing time. Throws std::invalid_argument otherwise or for non-finite values.
  explicit ScriptedPerson(std::vector<Key> keys);

  [[nodiscard]] ScriptPose pose(double t_s) const;
  /// Every COCO-18 keypoint (confidence 1) of the person at t_s, base frame.
  [[nodiscard]] perception::Skeleton skeleton(double t_s, std::int32_t body_id) const;
  [[nodiscard]] const std::vector<Key>& keys() const { return keys_; }

  /// An upper bound on the speed of every capsule point over a motion from `from` to `to` that
  /// takes `duration_s` (the smoothstep's peak rate times the largest displacement).
  static double speed_bound_mps(const ScriptPose& from, const ScriptPose& to, double duration_s);
  /// The duration that keeps that bound at `speed_mps`.
  static double duration_for_s(const ScriptPose& from, const ScriptPose& to, double speed_mps);

 private:
  std::vector<Key> keys_;
};

/// The tracker faults of one scene (see the top).
struct TrackerFaults {
  double rate_hz = 30.0;
  double latency_s = 0.0;         ///< Capture → publication.
  double latency_jitter_s = 0.0;  ///< Added per list, uniform in [0, this].
  double noise_m = 0.0;           ///< Keypoint noise: uniform in a ball of this radius.
  int empty_one_in = 0;           ///< A list is empty with probability 1 / this (0: never).
  struct Span {
    double begin_s = 0.0, end_s = 0.0;
  };
  std::vector<Span> dropouts;         ///< Lists arrive without the person.
  std::vector<Span> silences;         ///< No list arrives.
  double swap_probability = 0.0;      ///< Per list: the two people's identities are exchanged.
  double teleport_probability = 0.0;  ///< Per list: the person is reported 2.5–4 m from the base instead.
  double nan_probability = 0.0;       ///< Per list: a keypoint is NaN (the list is rejected whole).
  double missing_probability = 0.0;   ///< Per list and keypoint of the person: the keypoint is missing.
};

/// Late supervisor cycles (see SessionOptions::cycle_lateness_s).
struct LateCycles {
  double probability = 0.0;  ///< Per cycle.
  double max_late_s = 0.0;   ///< A late cycle is late by a uniform [0, this].
};

struct EncounterParams {
  int num_waypoints = 3;         ///< Way points of the random task.
  double v_human_mps = 1.6;      ///< The supervisor's v_h: the person's speed limit in normal scenes.
  double fast_one_in = 20.0;     ///< One scene in this many has a person faster than v_h (0: none).
  double after_script_s = 10.0;  ///< The tracker keeps reporting this long after the person has left.
  void validate() const;
};

struct EncounterScene {
  std::uint64_t seed = 0;
  std::vector<robot::Vector7d> waypoints;  ///< The task; waypoints[0] is the start.
  double t_wp_s = 2.0;
  ScriptedPerson person;
  bool has_bystander = false;
  ScriptedPerson bystander;
  TrackerFaults faults;
  LateCycles late;
  bool fast = false;                ///< The person moves faster than v_h at some point (max_true_speed_mps).
  double script_end_s = 0.0;        ///< The person has left by then.
  double duration_s = 0.0;          ///< The tracker's lists end here (the session ends at the latest then).
  double xi_m = 0.0;                ///< ξ covering the keypoint noise (see the top).
  double max_true_speed_mps = 0.0;  ///< Fastest capsule end point of the person (1 ms grid).
};

/// The scene of `seed` (deterministic). Throws std::runtime_error if no random task can be drawn.
EncounterScene make_encounter(const robot::Model& model, std::uint64_t seed, const EncounterParams& params = {});

/// The capsule error that keypoint noise of radius noise_m can cause: the forearm's cap, which lies
/// beyond the wrist along elbow → wrist, moves most (3.1 × noise_m for 15 mm on the scripted skeleton).
double keypoint_noise_capsule_error_m(double noise_m);

/// What the scene's tracker published, faults applied, after the skeleton check (rejected lists
/// are gone, as in `live`); the session's log times are the arrivals.
struct TrackerOutput {
  perception::SkeletonSession session;
  int lists_published = 0;
  int lists_rejected = 0;        ///< By check_skeletons (NaN keypoints).
  int lists_without_person = 0;  ///< Of the lists kept: without the person (empty lists, dropouts).
};
TrackerOutput tracker_output(const EncounterScene& scene);

/// The encounter's human source: the faulty lists through the recorded-human path (person
/// tracker and all) for the supervisor; the truth for distances, contacts and speed.
class EncounterHuman final : public perception::HumanSource {
 public:
  /// `scene` must outlive the source; `lists` is copied.
  EncounterHuman(const EncounterScene& scene, const perception::SkeletonSession& lists);
  void observe(double t_s, perception::HumanObservation& out) override;
  [[nodiscard]] double end_time_s() const override;

 private:
  const EncounterScene& scene_;
  perception::RecordedHuman faulty_;
  perception::HumanBodyParams body_;
  HumanCapsules previous_truth_;
  double previous_t_s_ = -1.0;
};

/// The scene's description for a run file: seed, speeds, the tracker's faults, late cycles, ξ.
std::string encounter_json(const EncounterScene& scene);

/// How late cycle n of the scene starts [s] (deterministic; SessionOptions::cycle_lateness_s).
double late_cycle_s(const EncounterScene& scene, long cycle);

/// The session configuration of a scene for one approach and stop end: the default supervisor
/// with ξ of the scene, a 10 ms lateness allowance and late cycles judged by their lateness.
SimConfig encounter_config(const EncounterScene& scene, safety::Approach approach, robot::StopEnd stop_end);

/// Runs a scene: run_session() with its human and its late cycles.
session::SessionResult run_encounter(const robot::Model& model, const EncounterScene& scene, const SimConfig& config);

}  // namespace dynzone::sim
