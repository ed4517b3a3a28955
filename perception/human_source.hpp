#pragma once
// Where the session runner's human comes from. `sim` uses the simulated human of the paper's
// §4.3, `replay` a recorded session (perception/recorded_human.hpp), `live` skeletons arriving over LCM
// (perception/live_human.hpp); the runner and the supervisor do not know which.
//
// Contract: observe() is called once per control step with non-decreasing session times, from
// the runner's thread only; it must not allocate or throw (the runner calls it between
// supervisor cycles at 1 kHz).

#include "perception/person_tracker.hpp"
#include "core/human_input.hpp"

#include <Eigen/Core>

#include <limits>

namespace dynzone::perception {

/// The human at one instant, as the supervisor sees it, and what the time series records of it.
struct HumanObservation {
  HumanInput input;  ///< What the supervisor checks: capsules (base frame), age, gap, fault.
  /// Where the people are as best known, for distances and contacts in the metrics: the newest
  /// sighting of every tracked person, not grown (the simulated human: the truth).
  HumanCapsules sighted;
  perception::TrackSummary tracks;  ///< Sources that track people (recorded, live).
  /// The fastest point of the true person [m/s], for sources that know the truth (encounters);
  /// NaN otherwise (the tracks' measured speed stands in).
  double true_speed_mps = std::numeric_limits<double>::quiet_NaN();
  bool has_floor_pose = false;                         ///< The floor pose below is known (simulated human).
  Eigen::Vector2d p_Base_m = Eigen::Vector2d::Zero();  ///< Chest axis on the floor.
  double heading_rad = 0.0;
};

class HumanSource {
 public:
  virtual ~HumanSource() = default;
  /// The human at session time t_s (non-decreasing across calls).
  virtual void observe(double t_s, HumanObservation& out) = 0;
  /// Session time after which the source has nothing more to deliver (a recording that ended);
  /// the runner ends the session there. +infinity for endless sources.
  [[nodiscard]] virtual double end_time_s() const { return std::numeric_limits<double>::infinity(); }
};

}  // namespace dynzone::perception
