#include "app/session_setup.hpp"

#include "app/scenario.hpp"
#include "app/session_video.hpp"
#include "safety/task_generator.hpp"

#include <cstdio>
#include <stdexcept>

namespace dynzone::app {

safety::Approach parse_approach(const std::string& text) {
  if (text == "1") return safety::Approach::kOptimized;
  if (text == "2") return safety::Approach::kTentative;
  if (text == "3") return safety::Approach::kStaticIso;
  throw std::runtime_error("--approach '" + text + "' is not an approach (1, 2 or 3)");
}

safety::StopSolver parse_solver(const std::string& text) {
  if (text == "exact") return safety::StopSolver::kExact;
  if (text == "ipopt") return safety::StopSolver::kIpopt;
  throw std::runtime_error("--solver '" + text + "' is not a solver (exact or ipopt)");
}

void add_video_options(CLI::App& cmd, SessionVideoOptions& o) {
  cmd.add_flag("--video", o.video, "render the session overlay (robot, zones, person) into OUT/session.mp4");
  cmd.add_option("--stream-images", o.stream_url, "publish the overlay as JPEG bot_core.image_t on OVERLAY_IMAGE at this LCM URL");
  cmd.add_option("--stream-rate", o.stream_rate_hz, "images per second of session time on the stream")->capture_default_str();
}

std::string TaskChoice::describe() const {
  return seed >= 0 ? "random task seed " + std::to_string(seed) : "scenario '" + task + "'";
}

TaskChoice choose_task(const robot::Model& model, const std::string& scenario_path, std::uint64_t seed, int num_waypoints) {
  TaskChoice c;
  if (!scenario_path.empty()) {
    const Scenario s = load_scenario(scenario_path, model);
    c.waypoints = s.waypoints_rad;
    c.t_wp_s = s.t_wp_s;
    c.task = s.name;
    return c;
  }
  if (num_waypoints < 1) throw std::runtime_error("--waypoints = " + std::to_string(num_waypoints) + " must be >= 1");
  safety::TaskGeneratorParams params;
  params.num_waypoints = num_waypoints;
  const safety::GeneratedTask task = safety::generate_random_task(model, seed, params);
  c.waypoints = task.waypoints;
  c.t_wp_s = task.t_wp_s;
  c.task = "random";
  c.seed = static_cast<std::int64_t>(seed);
  return c;
}

void write_session_files(const std::string& dir, const sim::SimResult& result, const sim::RunInfo& info) {
  sim::write_time_series_csv(result.series, dir);
  const std::string path = dir + "/metrics.json";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  const std::string json = sim::metrics_to_json(info, result.metrics);
  const bool ok = std::fputs(json.c_str(), f) >= 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace dynzone::app
