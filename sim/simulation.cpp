#include "sim/simulation.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

namespace dynzone::sim {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void SimConfig::validate() const {
  session::SessionConfig::validate();
  human.validate();
}

session::SessionResult run_simulation(const robot::Model& model, const robot::WaypointTrajectory& task, const SimConfig& config) {
  config.validate();
  const SimulatedHuman human(config.human);
  const double v_h = config.supervisor.separation.v_human_mps;
  if (human.max_point_speed_mps() > v_h + 1e-6)
    throw std::invalid_argument("the simulated human's " + std::string(human_capsule_name(human.max_speed_capsule())) + " moves at " +
                                num(human.max_point_speed_mps()) + " m/s (lap time " + num(human.max_speed_time_s()) +
                                " s), faster than the supervisor's v_h = " + num(v_h) + " m/s");
  SimulatedHumanSource source(human);
  return session::run_session(model, task, config, source);
}

}  // namespace dynzone::sim
