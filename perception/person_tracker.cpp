#include "perception/person_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dynzone::perception {
namespace {

Eigen::Vector3d mean_position(std::span<const Capsule> person) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Capsule& c : person) sum += c.axis.a_m + c.axis.b_m;
  return sum / (2.0 * static_cast<double>(person.size()));
}

double surface_to_axis_m(std::span<const Capsule> person) {
  double d = std::numeric_limits<double>::infinity();
  for (const Capsule& c : person) d = std::min(d, horizontal_distance_to_z_axis_m(c.axis) - c.radius_m);
  return d;
}

}  // namespace

void PersonTrackerParams::validate() const {
  auto check = [](double v, const char* name, bool zero_ok) {
    if (!std::isfinite(v) || v < 0.0 || (!zero_ok && v == 0.0))
      throw std::invalid_argument(std::string(name) + " = " + std::to_string(v) + (zero_ok ? " must be >= 0" : " must be > 0"));
  };
  check(v_human_mps, "v_human_mps", true);
  check(gate_m, "gate_m", true);
  check(forget_after_s, "forget_after_s", false);
  check(r_ws_m, "r_ws_m", false);
  check(speed_window_s, "speed_window_s", false);
}

PersonTracker::PersonTracker(const PersonTrackerParams& params) : params_(params) { params_.validate(); }

void PersonTracker::reset() {
  num_tracks_ = 0;
  any_list_ = false;
  fault_ = HumanFault::kNone;
  summary_.tracked = summary_.unseen = 0;
  summary_.longest_unseen_s = summary_.nearest_unseen_m = summary_.fastest_mps = 0.0;
}

void PersonTracker::update(std::span<const Capsule> people, double capture_s, double arrival_s, HumanFault fault) {
  ++summary_.lists;
  if (any_list_ && !(capture_s >= newest_capture_s_) && std::isfinite(capture_s) && capture_s <= arrival_s)
    return;  // captured before the newest list: out of order, nothing new
  any_list_ = true;
  newest_arrival_s_ = arrival_s;
  if (fault == HumanFault::kNone && !(std::isfinite(capture_s) && capture_s <= arrival_s)) fault = HumanFault::kBadTimestamp;
  const int n_people = static_cast<int>(people.size() / kNumHumanCapsules);
  if (fault == HumanFault::kNone && n_people > kMaxTrackedPeople) fault = HumanFault::kTooManyPeople;
  fault_ = fault;
  if (fault != HumanFault::kNone) return;  // not trusted: the tracks stay as they were

  // Candidate pairs (distance, track, person) that the person could be, nearest first.
  struct Pair {
    double d_m;
    int track, person;
  };
  std::array<Pair, kMaxTrackedPeople * kMaxTrackedPeople> pairs;
  std::array<Eigen::Vector3d, kMaxTrackedPeople> position;
  int n_pairs = 0;
  for (int j = 0; j < n_people; ++j) {
    position[j] = mean_position(people.subspan(static_cast<size_t>(j) * kNumHumanCapsules, kNumHumanCapsules));
    for (int i = 0; i < num_tracks_; ++i) {
      const double d = (position[j] - tracks_[i].position_m).norm();
      if (d <= params_.v_human_mps * (capture_s - tracks_[i].capture_s) + params_.gate_m) pairs[n_pairs++] = {d, i, j};
    }
  }
  std::sort(pairs.begin(), pairs.begin() + n_pairs, [](const Pair& a, const Pair& b) { return a.d_m < b.d_m; });
  std::array<int, kMaxTrackedPeople> person_of{}, track_of{};
  person_of.fill(-1);
  track_of.fill(-1);
  for (int p = 0; p < n_pairs; ++p)
    if (person_of[pairs[p].track] < 0 && track_of[pairs[p].person] < 0) {
      person_of[pairs[p].track] = pairs[p].person;
      track_of[pairs[p].person] = pairs[p].track;
    }

  auto sight = [&](Track& t, int j, bool fresh) {
    const std::span<const Capsule> person = people.subspan(static_cast<size_t>(j) * kNumHumanCapsules, kNumHumanCapsules);
    std::copy(person.begin(), person.end(), t.capsules.begin());
    t.position_m = position[j];
    t.capture_s = capture_s;
    t.surface_to_axis_m = surface_to_axis_m(person);
    if (fresh) {
      t.speed_anchor_m = position[j];
      t.speed_anchor_s = capture_s;
      t.speed_mps = 0.0;
    } else if (capture_s - t.speed_anchor_s >= params_.speed_window_s) {
      t.speed_mps = (position[j] - t.speed_anchor_m).norm() / (capture_s - t.speed_anchor_s);
      t.speed_anchor_m = position[j];
      t.speed_anchor_s = capture_s;
    }
  };

  // A sighting that a track left unseen could also explain is ambiguous: the person of the track
  // it refreshes may be the one not reported. That track's old state then stays as well, unless an
  // unseen track already covers it (older, and its reach, v_h × the age difference, holds the old
  // position).
  std::array<bool, kMaxTrackedPeople> ambiguous{};
  for (int p = 0; p < n_pairs; ++p) {
    const int owner = track_of[pairs[p].person], other = pairs[p].track;
    if (owner >= 0 && owner != other && person_of[other] < 0) ambiguous[owner] = true;
  }
  for (int i = 0; i < num_tracks_; ++i) {
    if (!ambiguous[i]) continue;
    for (int k = 0; k < num_tracks_ && ambiguous[i]; ++k) {
      constexpr double kTolerance_m = 0.02;
      const Track& a = tracks_[i];
      const Track& b = tracks_[k];
      if (person_of[k] < 0 && (a.position_m - b.position_m).norm() <= params_.v_human_mps * (a.capture_s - b.capture_s) + kTolerance_m)
        ambiguous[i] = false;
    }
  }

  // Refresh the tracks seen again; forget the unseen ones that left far from the robot. More
  // tracks than fit: the list is not applied (a fault, the robot stops).
  int kept = 0;
  std::array<Track, kMaxTrackedPeople> next;
  auto keep = [&](const Track& t) {
    if (kept == kMaxTrackedPeople) return false;
    next[kept++] = t;
    return true;
  };
  bool fits = true;
  for (int i = 0; i < num_tracks_ && fits; ++i) {
    Track t = tracks_[i];
    if (person_of[i] >= 0) {
      if (ambiguous[i]) fits = keep(t);
      sight(t, person_of[i], false);
    } else {
      const double unseen_s = capture_s - t.capture_s;
      if (unseen_s >= params_.forget_after_s && t.surface_to_axis_m - params_.v_human_mps * unseen_s > params_.r_ws_m) {
        ++summary_.forgotten;
        continue;
      }
    }
    fits = fits && keep(t);
  }
  for (int j = 0; j < n_people && fits; ++j) {
    if (track_of[j] >= 0) continue;
    Track t;
    sight(t, j, true);
    fits = keep(t);
  }
  if (!fits) {
    fault_ = HumanFault::kTooManyPeople;
    return;
  }
  tracks_ = next;
  num_tracks_ = kept;
  newest_capture_s_ = capture_s;

  summary_.tracked = num_tracks_;
  summary_.unseen = 0;
  summary_.longest_unseen_s = summary_.fastest_mps = 0.0;
  summary_.nearest_unseen_m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_tracks_; ++i) {
    const Track& t = tracks_[i];
    if (t.capture_s < capture_s) {
      ++summary_.unseen;
      summary_.longest_unseen_s = std::max(summary_.longest_unseen_s, capture_s - t.capture_s);
      summary_.nearest_unseen_m = std::min(summary_.nearest_unseen_m, t.surface_to_axis_m);
    } else {
      summary_.fastest_mps = std::max(summary_.fastest_mps, t.speed_mps);
    }
  }
}

void PersonTracker::observe(double t_s, HumanInput& input, HumanCapsules* sighted) const {
  input.known = any_list_;
  input.fault = fault_;
  input.capsules.count = 0;
  if (sighted) sighted->count = 0;
  if (!any_list_) {
    input.age_s = input.gap_s = 0.0;
    return;
  }
  input.age_s = t_s - newest_capture_s_;
  input.gap_s = t_s - newest_arrival_s_;
  for (int i = 0; i < num_tracks_; ++i) {
    const Track& t = tracks_[i];
    const double grow_m = params_.v_human_mps * (newest_capture_s_ - t.capture_s);
    for (const Capsule& c : t.capsules) {
      input.capsules.capsules[input.capsules.count++] = {c.axis, c.radius_m + grow_m};
      if (sighted) sighted->capsules[sighted->count++] = c;
    }
  }
}

}  // namespace dynzone::perception
