#pragma once
// Campaigns: the paper's comparison (§4.4) as many simulations — the same random tasks for every
// approach — run in worker processes, sharded over machines if needed, summarised as the paper's
// Table 2 and Figs. 10 and 11. Or adversarial encounters (`--encounters N`, sim/encounter.hpp):
// the same machinery, summarised per (approach, stop end) group with the contacts while moving.
//
// A campaign is its plan (CampaignPlan: everything that determines the results) and a folder:
//   DIR/campaign.json              the plan; every shard and every resume must match it
//   DIR/runs/a<A>/run_<NNNN>.json  one finished simulation (metrics.json format), written
//                                  atomically (temporary file + rename); for encounters
//                                  DIR/runs/a<A>_<free|initial>/scene_<NNNNN>.json, with the
//                                  scene's description under "encounter"
//   DIR/summary.json, summary.md   per approach (encounters: per group): mean, std, min and max
//                                  over the runs present
//   DIR/runs.csv, fig10.png, fig11.png (encounters: encounters.png)
// Job j of the plan is run j / |approaches| with approach approaches[j % |approaches|]; run r uses
// the random task of seed plan.seed + r (so `dynzone sim --seed <seed + r>` reproduces it). Shard
// i/N owns the jobs with j mod N = i - 1.
//
// Simulations run in worker processes (Ipopt with MUMPS is not thread-safe): `jobs` workers,
// started with posix_spawn from worker_argv (the dynzone binary's hidden `campaign worker DIR`),
// fed job numbers one at a time over a pipe. An interrupted campaign (SIGINT or SIGTERM to the
// runner) stops its workers and keeps every simulation that has finished; running the same
// campaign again skips them (resume), and merge_campaigns() combines shards.
//
// Determinism: a simulation is a pure function of its plan and job, and the summary is computed
// from the run files in job order, so summary.json is the same byte for byte whatever `jobs`, the
// sharding or the interruptions were.

#include "robot/model.hpp"
#include "safety/supervisor.hpp"
#include "sim/encounter.hpp"
#include "session/metrics.hpp"
#include "sim/simulation.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace dynzone::sim {

/// The most encounters one campaign plans (a week of this machine's two cores).
inline constexpr int kMaxEncounters = 1'000'000;

struct CampaignPlan {
  int runs = 100;  ///< Random tasks; every approach runs each of them.
  std::vector<int> approaches{1, 2, 3};
  std::uint64_t seed = 1;  ///< Run r uses the task of seed + r.
  safety::StopSolver solver = safety::StopSolver::kExact;
  robot::StopEnd stop_end = robot::StopEnd::kMinimumJerk;  ///< `--stop-end free` (default) or `initial`.
  int num_waypoints = 5;                                   ///< Way points per random task (paper: 5).
  double max_time_s = 300.0;                               ///< Simulated-time limit of each run.
  HumanParams human;

  /// > 0: an encounter campaign (`--encounters N`, sim/encounter.hpp) of N simulations instead of
  /// the comparison. Its groups are the (approach, stop end) pairs of approaches × stop_ends
  /// (approach-major); job j is scene j / G (seed + scene) run by group j % G, so every group
  /// meets the same scenes. `runs`, `stop_end`, `num_waypoints`, `max_time_s` and `human` are
  /// the comparison's and unused here.
  int encounters = 0;
  std::vector<robot::StopEnd> stop_ends{robot::StopEnd::kMinimumJerk, robot::StopEnd::kInitial};
  EncounterParams encounter;

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
  bool is_encounters() const { return encounters > 0; }
  int num_groups() const { return static_cast<int>(approaches.size() * (is_encounters() ? stop_ends.size() : 1)); }
  int num_jobs() const { return is_encounters() ? encounters : runs * num_groups(); }
  int run_of(int job) const { return job / num_groups(); }
  int group_of(int job) const { return job % num_groups(); }
  int approach_of(int job) const { return approaches[static_cast<size_t>(group_of(job)) / (is_encounters() ? stop_ends.size() : 1)]; }
  robot::StopEnd stop_end_of(int job) const {
    return is_encounters() ? stop_ends[static_cast<size_t>(group_of(job)) % stop_ends.size()] : stop_end;
  }
  std::uint64_t task_seed(int run) const { return seed + static_cast<std::uint64_t>(run); }

  std::string to_json() const;
  /// Throws std::runtime_error naming `where` and the field.
  static CampaignPlan from_json(const std::string& text, const std::string& where);
};

/// The simulation configuration of one approach of a plan.
SimConfig sim_config(const CampaignPlan& plan, int approach);

/// "i/N", 1 <= i <= N.
struct Shard {
  int index = 1;
  int count = 1;
  /// Throws std::invalid_argument for anything but two integers i/N with 1 <= i <= N.
  static Shard parse(const std::string& spec);
  bool owns(int job) const { return job % count == index - 1; }
};

/// Parses "1,2,3" into approaches; throws std::invalid_argument naming a bad or repeated entry.
std::vector<int> parse_approaches(const std::string& list);

struct CampaignOptions {
  CampaignPlan plan;
  Shard shard;
  int jobs = 1;  ///< Worker processes.
  std::string out_dir;
  std::vector<std::string> worker_argv;  ///< The worker command; the runner appends out_dir.
  bool plots = true;
  void validate() const;
};

struct CampaignReport {
  int jobs_in_shard = 0;
  int already_done = 0;               ///< Found finished (resume).
  int finished = 0;                   ///< Finished by this invocation.
  std::vector<std::string> failures;  ///< One message per failed job.
  bool interrupted = false;
  bool complete = false;  ///< Every job of the plan is in the folder.
  double wall_time_s = 0.0;
  double simulated_time_s = 0.0;  ///< Sum over the jobs finished by this invocation.
  std::string plot_warning;       ///< Why the plots are missing, if they are.
};

/// Runs (or resumes) the shard's jobs and writes the summary over every run in the folder. Setup
/// problems (a folder that cannot be written, a folder holding another plan) throw
/// std::runtime_error; failed jobs and interruptions are reported.
CampaignReport run_campaign(const robot::Model& model, const CampaignOptions& options);

/// The worker's loop: reads job numbers from in_fd, runs each and writes its run file, and answers
/// "ok <job> <simulated_s>" or "error <job> <message>" on out_fd. Returns at end of input.
void run_campaign_worker(const robot::Model& model, const std::string& dir, int in_fd, int out_fd);

/// The run files of `dir` that belong to its plan, in job order.
std::vector<session::RunRecord> load_runs(const std::string& dir, const CampaignPlan& plan);
CampaignPlan load_plan(const std::string& dir);

/// summary.json: the plan, completeness and, per approach, the statistics (see the top).
std::string summary_json(const CampaignPlan& plan, const std::vector<session::RunRecord>& runs);
/// summary.md: the paper's Table 2 layout, then the safety figures.
std::string summary_markdown(const CampaignPlan& plan, const std::vector<session::RunRecord>& runs);

/// Writes summary.json, summary.md, runs.csv and (if `plots`) the box plots; returns a warning
/// when gnuplot could not make them. The model gives fig11 its torque limits.
std::string write_summary(const std::string& dir, const robot::Model& model, const CampaignPlan& plan,
                          const std::vector<session::RunRecord>& runs, bool plots);

struct MergeReport {
  int runs = 0;
  int copied = 0;
  bool complete = false;
  std::string plot_warning;
};
/// Copies the run files of every folder into out_dir (which may be one of them) and writes the
/// summary. The plans must be equal, and a run present in two folders must be identical.
MergeReport merge_campaigns(const robot::Model& model, const std::vector<std::string>& dirs, const std::string& out_dir, bool plots);

}  // namespace dynzone::sim
