#pragma once
// From skeleton lists to the supervisor's human: the people a tracker has reported, remembered
// until they are seen again. Recorded sessions (perception/recorded_human.hpp) and live trackers
// (perception/live_human.hpp) both go through this one class, so `replay` and `live` apply the
// same rules.
//
// A person who is not reported is not gone. A skeleton tracker misses frames, loses people behind
// others and reports empty lists while somebody stands in view; none of that says the space is
// empty. So every person once seen is a track: their newest capsules and when they were captured.
// A track not refreshed by the newest list is kept, its capsules grown by v_h × (time since it was
// last seen): the set the person can have reached since. It ends only when
//  - the person is seen again: a reported person is the track whose last position (the mean of
//    the capsule end points) is nearest, among the tracks that could have got there: distance <=
//    v_h × Δt + gate_m, Δt the time between the two captures. Tracker IDs are ignored: trackers
//    swap them. Each track takes at most one person and each person at most one track (greedy,
//    nearest pairs first); a person no track can explain is a new track;
//  - or it has not been seen for forget_after_s and its reach, grown over that time, still ends
//    outside the arm's workspace cylinder (radius r_ws_m about the base's z axis): the person left
//    the tracked area far from the robot. A person lost closer than that is kept until seen again
//    (the robot stays stopped while their grown reach touches its zones);
//  - or reset() is called (a recording that loops starts a new scene).
// A source that can certify a region empty (a depth camera that sees it floor to floor) may end
// tracks there; a skeleton tracker's empty list cannot.
//
// Times. Every list carries its capture time (the camera's exposure) and its arrival time, on the
// session clock. At time t the supervisor's input has age t − capture of the newest list (its
// reach grows by v_h × age in the zones) and gap t − arrival of the newest list; kept tracks are
// grown by the rest, v_h × (newest capture − their capture), so every track's total growth is v_h
// × (t − its capture). Nothing is clipped: a list stamped as captured after it was published is a
// fault (HumanFault::kBadTimestamp) and stops the robot until a correctly stamped list arrives.
//
// Faults. A list with a person whose torso cannot be placed, or more people than the supervisor
// takes (kMaxTrackedPeople, counting kept tracks), makes the input faulty (kUnplaceable,
// kTooManyPeople): the supervisor stops until a good list arrives. Such a list does not refresh
// the tracks (it is not trusted), but it counts as an arrival for the gap.
//
// Speed. A track's speed is measured between sightings at least speed_window_s apart (position
// noise averages out); the fastest current one is reported, so a person faster than v_h (outside
// the zones' assumption) can be flagged.
//
// Real-time contract: update() and observe() do not allocate, throw or do I/O.

#include "perception/human_capsules.hpp"
#include "core/human_input.hpp"

#include <array>
#include <span>

namespace dynzone::perception {

/// The most people tracked at once: the supervisor's capsule capacity.
inline constexpr int kMaxTrackedPeople = kMaxHumanCapsules / kNumHumanCapsules;

struct PersonTrackerParams {
  double v_human_mps = 1.6;     ///< Growth of an unseen person's reach (the supervisor's v_h).
  double gate_m = 0.3;          ///< Association slack beyond v_h × Δt: tracker noise, a person bending.
  double forget_after_s = 0.5;  ///< See the top; > 0.
  double r_ws_m = 0.855;        ///< The arm's workspace cylinder (paper §4.3).
  double speed_window_s = 0.1;  ///< Speeds are measured over at least this; > 0.
  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// What a session wants to know of the tracks besides the supervisor's input.
struct TrackSummary {
  int tracked = 0;                ///< Tracks (seen in the newest list or kept).
  int unseen = 0;                 ///< Tracks not in the newest list, kept.
  double longest_unseen_s = 0.0;  ///< The longest of those, at the newest capture.
  double nearest_unseen_m = 0.0;  ///< Their nearest last-seen surface to the base's z axis.
  double fastest_mps = 0.0;       ///< The fastest measured track speed, current sightings.
  long forgotten = 0;             ///< Tracks forgotten since construction (far away, see the top).
  long lists = 0;                 ///< Lists received.
};

class PersonTracker {
 public:
  /// Throws std::invalid_argument for bad params.
  explicit PersonTracker(const PersonTrackerParams& params);

  /// A new list: `people` holds kNumHumanCapsules capsules per person in the base frame
  /// (people.size() a multiple of it), captured at capture_s, arrived at arrival_s (session
  /// clock, non-decreasing arrivals). `fault` marks a list that cannot be trusted (see the top).
  void update(std::span<const Capsule> people, double capture_s, double arrival_s, HumanFault fault = HumanFault::kNone);

  /// The supervisor's input at t_s: every track's capsules (grown as at the top), age, gap,
  /// fault. `sighted` (optional) receives the newest sighting of every track, not grown: the best
  /// estimate of where people are, for distances and contacts in metrics.
  void observe(double t_s, HumanInput& input, HumanCapsules* sighted = nullptr) const;

  /// Forgets every track (a new scene); the counters stay.
  void reset();

  [[nodiscard]] const TrackSummary& summary() const { return summary_; }

 private:
  struct Track {
    std::array<Capsule, kNumHumanCapsules> capsules{};
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // mean of the capsule end points
    double capture_s = 0.0;                                // last seen
    double surface_to_axis_m = 0.0;                        // nearest capsule surface to the base's z axis
    Eigen::Vector3d speed_anchor_m = Eigen::Vector3d::Zero();
    double speed_anchor_s = 0.0;
    double speed_mps = 0.0;
  };

  PersonTrackerParams params_;
  std::array<Track, kMaxTrackedPeople> tracks_{};
  int num_tracks_ = 0;
  bool any_list_ = false;
  double newest_capture_s_ = 0.0;
  double newest_arrival_s_ = 0.0;
  HumanFault fault_ = HumanFault::kNone;
  TrackSummary summary_;
};

}  // namespace dynzone::perception
