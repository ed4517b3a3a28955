// `dynzone sim` (one simulation of the paper's §4 test bed) and `dynzone campaign` (the paper's
// comparison: many simulations in worker processes, sharding, merging, the summary and plots).
// The simulation itself lives in sim/; this file parses options and prints.
#include "app/cli.hpp"
#include "app/session_setup.hpp"
#include "app/session_outputs.hpp"
#include "app/session_video.hpp"
#include "sim/campaign.hpp"
#include "sim/plots.hpp"
#include "sim/simulation.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <climits>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace dynzone::app {
namespace {

std::vector<double> parse_numbers(const std::string& text, size_t count, const std::string& option) {
  std::istringstream in(text);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(token, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != token.size() || !std::isfinite(v)) throw std::runtime_error(option + ": '" + token + "' is not a finite number");
    values.push_back(v);
  }
  if (values.size() != count)
    throw std::runtime_error(option + " needs " + std::to_string(count) + " numbers, got " + std::to_string(values.size()) + " ('" + text +
                             "')");
  return values;
}

/// Options shared by `sim` and `campaign`: the solver, the task size, the time limit and the human.
struct CommonOptions {
  std::string solver = "exact";
  int waypoints = 5;
  double max_time_s = 300.0;
  bool no_plots = false;
  std::string human_centre, human_yaw, human_start, arm_posture, arm_swing;

  void add_to(CLI::App& cmd) {
    cmd.add_option("--solver", solver, "Approach 1's stop-time solver: exact or ipopt")->capture_default_str();
    cmd.add_option("--waypoints", waypoints, "way points per random task (paper: 5)")->capture_default_str();
    cmd.add_option("--max-time", max_time_s, "simulated-time limit of a run [s]")->capture_default_str();
    cmd.add_flag("--no-plots", no_plots, "skip the gnuplot figures");
    cmd.add_option("--human-centre", human_centre, "centre of the human's rectangle in the base frame, \"x y\" [m] (default \"1.145 0\")");
    cmd.add_option("--human-yaw", human_yaw, "rotation of the rectangle's long side from the base x axis [rad] (default 0)");
    cmd.add_option("--human-start", human_start, "time into the human's lap at t = 0 [s] (default 0: the far corner)");
    cmd.add_option("--arm-posture", arm_posture, "arm posture \"flexion abduction rotation elbow\" [rad] (default \"0.2 0.15 0 0.5\")");
    cmd.add_option("--arm-swing", arm_swing, "arm swing amplitude, same order [rad] (default none; see docs/simulation.md)");
  }

  sim::HumanParams human() const {
    sim::HumanParams h;
    if (!human_centre.empty()) {
      const auto c = parse_numbers(human_centre, 2, "--human-centre");
      h.path.centre_Base_m = {c[0], c[1]};
    }
    if (!human_yaw.empty()) h.path.yaw_rad = parse_numbers(human_yaw, 1, "--human-yaw")[0];
    if (!human_start.empty()) h.path.start_time_s = parse_numbers(human_start, 1, "--human-start")[0];
    auto angles = [](const std::string& text, const char* option) {
      const auto a = parse_numbers(text, 4, option);
      return sim::ArmAngles{a[0], a[1], a[2], a[3]};
    };
    if (!arm_posture.empty()) h.arms.posture = angles(arm_posture, "--arm-posture");
    if (!arm_swing.empty()) h.arms.swing_amplitude = angles(arm_swing, "--arm-swing");
    h.validate();
    return h;
  }
};

std::string self_executable() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the dynzone executable (/proc/self/exe) to start campaign workers");
  return std::string(buf, static_cast<size_t>(n));
}

void print_sim_summary(const session::SessionMetrics& m, const std::string& out) {
  std::printf("  T-TIME %.3f s%s, R-IDLE %.1f %%, C-ACT-WS %.1f %%, R-STOPS %d\n", m.t_time_s,
              m.finished ? "" : " (time limit: unfinished)", m.r_idle_pct, m.c_act_ws_pct, m.r_stops);
  std::printf("  RMS stop time %.4f s, RMS zone radii %.3f / %.3f / %.3f / %.3f m\n", m.t_stop_rms_s, m.r_sz_rms_m[0], m.r_sz_rms_m[1],
              m.r_sz_rms_m[2], m.r_sz_rms_m[3]);
  std::printf("  max |tau| while braking [Nm]:");
  for (int i = 0; i < robot::kNumJoints; ++i) std::printf(" %.1f", m.tau_stop_max_Nm[i]);
  std::printf("\n  min human-robot distance %.3f m, contacts while moving %d, tracking error RMS %.2e rad (max %.2e)\n", m.min_distance_m,
              m.contacts_while_moving, m.tracking_rms_rad, m.tracking_max_rad);
  std::printf("  wrote %s/{control.csv, cycles.csv, events.json, metrics.json}\n", out.c_str());
}

}  // namespace

void add_sim_commands(CLI::App& app) {
  struct SimOptions {
    CommonOptions common;
    std::string approach = "1";
    std::int64_t seed = 1;
    std::string scenario;
    std::string out = "sim_out";
    SessionVideoOptions video;
    RuleOptions rules;
  };
  auto opt = std::make_shared<SimOptions>();
  CLI::App* sim_cmd = app.add_subcommand("sim", "One simulation of the paper's test bed: Bullet Panda, simulated human, supervisor");
  sim_cmd->add_option("--approach", opt->approach, "1 (optimised stop time), 2 (tentative stop times) or 3 (static ISO zones)")
      ->capture_default_str();
  CLI::Option* seed = sim_cmd->add_option("--seed", opt->seed, "seed of the random task")->capture_default_str();
  CLI::Option* scenario =
      sim_cmd->add_option("--scenario", opt->scenario, "way-point scenario instead of a random task (e.g. data/scenarios/table1.yaml)");
  seed->excludes(scenario);
  sim_cmd->add_option("--out", opt->out, "output folder")->capture_default_str();
  opt->common.add_to(*sim_cmd);
  opt->rules.add_to(*sim_cmd);
  add_video_options(*sim_cmd, opt->video);
  sim_cmd->callback([opt] {
    const robot::Model model = robot::load_model(default_urdf_path(), default_params_path());
    sim::SimConfig config;
    config.supervisor.approach = parse_approach(opt->approach);
    config.supervisor.solver = parse_solver(opt->common.solver);
    opt->rules.apply(config.supervisor);
    if (opt->seed < 0) throw std::runtime_error("--seed " + std::to_string(opt->seed) + " must be >= 0");
    check_video_options(opt->video);
    config.human = opt->common.human();
    config.max_time_s = opt->common.max_time_s;
    session::RunInfo info;
    info.approach = static_cast<int>(config.supervisor.approach);
    info.solver = safety::to_string(config.supervisor.solver);
    info.stop_end = robot::to_string(config.supervisor.stop_time.stop_end);
    const TaskChoice choice = choose_task(model, opt->scenario, static_cast<std::uint64_t>(opt->seed), opt->common.waypoints);
    info.task = choice.task;
    info.seed = choice.seed;
    const std::vector<robot::Vector7d>& waypoints = choice.waypoints;
    const robot::WaypointTrajectory task(waypoints, choice.t_wp_s);
    SessionOutputPlan plan;
    plan.dir = opt->out;
    plan.plots = !opt->common.no_plots;
    plan.video = opt->video;
    plan.approach_label = std::to_string(info.approach) + " (" + info.solver + ")";
    plan.r_ws_m = config.metrics.r_ws_m;
    SessionOutputs outputs(model, plan);
    std::printf("dynzone sim: approach %d (%s), %s, %zu way points, nominal %.1f s\n", info.approach, info.solver.c_str(),
                choice.describe().c_str(), waypoints.size() - 1, task.duration_s());
    outputs.start();
    session::SessionResult result = sim::run_simulation(model, task, config);
    const SessionOutputReport report = outputs.finish(result, info);
    print_sim_summary(result.metrics, opt->out);
    std::printf("  simulated %.2f s in %.2f s wall (%.1f x real time)\n", result.metrics.t_time_s, result.wall_time_s,
                result.metrics.t_time_s / result.wall_time_s);
    if (report.plots_written) std::printf("  plots %s/fig7.png, %s/fig8.png\n", opt->out.c_str(), opt->out.c_str());
    std::fputs(report.video_lines.c_str(), stdout);
    if (!report.error.empty()) throw std::runtime_error(report.error);
  });

  struct CampaignCliOptions {
    CommonOptions common;
    int runs = 100;
    std::string approaches = "1,2,3";
    int jobs = static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
    std::int64_t seed = 1;
    std::string shard = "1/1";
    std::string out = "campaign_out";
    std::vector<std::string> merge_dirs;
    std::string merge_out;
    bool merge_no_plots = false;
    std::string worker_dir;
    std::string stop_end = "free";
    int encounters = 0;
  };
  auto copt = std::make_shared<CampaignCliOptions>();
  CLI::App* campaign = app.add_subcommand(
      "campaign", "The paper's comparison (random tasks for every approach) or adversarial encounters, in worker processes");
  CLI::Option* runs_option = campaign->add_option("--runs", copt->runs, "random tasks (each run by every approach)")->capture_default_str();
  CLI::Option* encounters_option =
      campaign
          ->add_option("--encounters", copt->encounters,
                       "instead of the comparison: N adversarial encounters (a person coming close, a faulty tracker, late cycles), "
                       "each scene run by every approach and stop end")
          ->excludes(runs_option);
  campaign->add_option("--approaches", copt->approaches, "comma-separated approaches")->capture_default_str();
  campaign->add_option("--jobs", copt->jobs, "worker processes")->capture_default_str();
  campaign->add_option("--seed", copt->seed, "run r uses the random task of seed S + r")->capture_default_str();
  campaign->add_option("--shard", copt->shard, "run only shard i of N (i/N, 1 <= i <= N); combine with `campaign merge`")
      ->capture_default_str();
  campaign->add_option("--out", copt->out, "campaign folder (re-running the same command resumes it)")->capture_default_str();
  copt->common.add_to(*campaign);
  CLI::Option* stop_end_option = campaign
                                     ->add_option("--stop-end", copt->stop_end,
                                                  "where a stop ends: free (minimum-jerk free end) or initial (the paper's q_s,f = q_s,i); "
                                                  "encounters: both unless given")
                                     ->capture_default_str();
  campaign->require_subcommand(0, 1);

  CLI::App* merge = campaign->add_subcommand("merge", "Combine the run files of campaign folders (shards) and write the summary");
  merge->add_option("dirs", copt->merge_dirs, "campaign folders")->required();
  merge->add_option("--out", copt->merge_out, "folder to merge into (default: the first folder)");
  merge->add_flag("--no-plots", copt->merge_no_plots, "skip the gnuplot figures");
  merge->callback([copt] {
    const robot::Model model = robot::load_model(default_urdf_path(), default_params_path());
    const std::string out = copt->merge_out.empty() ? copt->merge_dirs.front() : copt->merge_out;
    const sim::MergeReport r = sim::merge_campaigns(model, copt->merge_dirs, out, !copt->merge_no_plots);
    std::printf("merged %zu folders into %s: %d runs (%d copied)%s\n", copt->merge_dirs.size(), out.c_str(), r.runs, r.copied,
                r.complete ? "" : ", INCOMPLETE");
    if (!r.plot_warning.empty()) std::fprintf(stderr, "dynzone: warning: %s\n", r.plot_warning.c_str());
    std::printf("wrote %s/summary.json, %s/summary.md\n", out.c_str(), out.c_str());
  });

  CLI::App* worker = campaign->add_subcommand("worker", "");  // internal: a worker process of `campaign`
  worker->group("");
  worker->add_option("dir", copt->worker_dir)->required();
  worker->callback([copt] {
    const robot::Model model = robot::load_model(default_urdf_path(), default_params_path());
    sim::run_campaign_worker(model, copt->worker_dir, STDIN_FILENO, STDOUT_FILENO);
  });

  campaign->callback([campaign, copt, stop_end_option, encounters_option] {
    if (!campaign->get_subcommands().empty()) return;  // merge or worker ran
    sim::CampaignOptions o;
    o.plan.runs = copt->runs;
    o.plan.approaches = sim::parse_approaches(copt->approaches);
    if (copt->seed < 0) throw std::runtime_error("--seed " + std::to_string(copt->seed) + " must be >= 0");
    o.plan.seed = static_cast<std::uint64_t>(copt->seed);
    o.plan.solver = parse_solver(copt->common.solver);
    o.plan.stop_end = parse_stop_end(copt->stop_end);
    o.plan.num_waypoints = copt->common.waypoints;
    o.plan.max_time_s = copt->common.max_time_s;
    o.plan.human = copt->common.human();
    o.plan.encounters = copt->encounters;
    if (encounters_option->count() > 0 && (copt->encounters < 1 || copt->encounters > sim::kMaxEncounters))
      throw std::runtime_error("--encounters " + std::to_string(copt->encounters) + " must be in [1, " +
                               std::to_string(sim::kMaxEncounters) + "]");
    if (stop_end_option->count() > 0) o.plan.stop_ends = {o.plan.stop_end};
    o.shard = sim::Shard::parse(copt->shard);
    o.jobs = copt->jobs;
    o.out_dir = copt->out;
    o.plots = !copt->common.no_plots;
    o.worker_argv = {self_executable(), "campaign", "worker"};
    o.validate();
    const robot::Model model = robot::load_model(default_urdf_path(), default_params_path());
    const sim::CampaignReport r = sim::run_campaign(model, o);
    std::printf("campaign %s: shard %d/%d, %d simulations (%d already done, %d run now, %zu failed)\n", o.out_dir.c_str(), o.shard.index,
                o.shard.count, r.jobs_in_shard, r.already_done, r.finished, r.failures.size());
    if (r.finished > 0)
      std::printf("simulated %.1f s in %.1f s wall with %d workers: %.1f simulated s per wall s per core\n", r.simulated_time_s,
                  r.wall_time_s, std::min(o.jobs, r.finished), r.simulated_time_s / r.wall_time_s / std::min(o.jobs, r.finished));
    if (!r.plot_warning.empty()) std::fprintf(stderr, "dynzone: warning: %s\n", r.plot_warning.c_str());
    if (r.interrupted)
      throw std::runtime_error("interrupted: " + std::to_string(r.already_done + r.finished) + " of " + std::to_string(r.jobs_in_shard) +
                               " simulations of this shard are finished and kept in '" + o.out_dir +
                               "'; run the same command again to resume, or `dynzone campaign merge` the folders");
    for (const std::string& f : r.failures) std::fprintf(stderr, "dynzone: failed: %s\n", f.c_str());
    if (!r.failures.empty()) throw std::runtime_error(std::to_string(r.failures.size()) + " simulations failed (listed above)");
    const std::vector<session::RunRecord> runs = sim::load_runs(o.out_dir, o.plan);
    std::printf("\n%s\nwrote %s/summary.json, %s/summary.md%s\n", sim::summary_markdown(o.plan, runs).c_str(), o.out_dir.c_str(),
                o.out_dir.c_str(),
                !o.plots || !r.plot_warning.empty() ? ""
                : o.plan.is_encounters()            ? ", encounters.png"
                                                    : ", fig10.png, fig11.png");
  });
}

}  // namespace dynzone::app
