#pragma once
// A simulation of the paper's §4.3: a session (session/session.hpp) with the simulated human of
// sim/simulated_human.hpp as its human source, on the simulated clock. What `dynzone sim` and the
// campaigns run.

#include "robot/model.hpp"
#include "robot/trajectory.hpp"
#include "session/session.hpp"
#include "sim/simulated_human.hpp"

namespace dynzone::sim {

/// A session's configuration and the simulated human's.
struct SimConfig : session::SessionConfig {
  HumanParams human;

  /// Throws std::invalid_argument naming the first field out of range (the session's and the
  /// human's).
  void validate() const;
};

/// Runs one simulation: session::run_session() with the simulated human of config.human. Throws
/// std::invalid_argument as run_session() does, and for a simulated human with a point faster
/// than the supervisor's v_h.
session::SessionResult run_simulation(const robot::Model& model, const robot::WaypointTrajectory& task, const SimConfig& config);

}  // namespace dynzone::sim
