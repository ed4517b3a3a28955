// Campaign bookkeeping without processes: the summary's statistics against a hand computation,
// the box-plot statistics, the plan's JSON, shards, the approach list, and the worker loop driven
// over pipes in-process. (The process pool, determinism across --jobs and shards, and SIGINT are
// tested through the binary in sim_cli_test.cpp.)
#include "sim/campaign.hpp"
#include "sim/plots.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace dynzone::sim {
namespace {

session::RunRecord record(int approach, int run, double t_time_s, double c_act_ws_pct, int stops) {
  session::RunRecord r;
  r.info.approach = approach;
  r.info.run = run;
  r.info.seed = 1 + run;
  r.metrics.finished = true;
  r.metrics.t_time_s = t_time_s;
  r.metrics.c_act_ws_pct = c_act_ws_pct;
  r.metrics.r_stops = stops;
  r.metrics.tau_stop_max_Nm.setConstant(stops > 0 ? 10.0 * stops : std::nan(""));
  return r;
}

TEST(Campaign, SummaryStatisticsMatchAHandComputation) {
  CampaignPlan plan;
  plan.runs = 3;
  plan.approaches = {2};
  const std::vector<session::RunRecord> runs = {record(2, 0, 10.0, 50.0, 0), record(2, 1, 12.0, std::nan(""), 2),
                                                record(2, 2, 17.0, 70.0, 4)};
  const nlohmann::json j = nlohmann::json::parse(summary_json(plan, runs));
  const nlohmann::json& a = j["approaches"][0];
  EXPECT_EQ(a["approach"], 2);
  EXPECT_EQ(a["runs"], 3);
  // T-TIME 10, 12, 17: mean 13, sample std sqrt(((-3)^2 + (-1)^2 + 4^2) / 2) = sqrt(13).
  EXPECT_DOUBLE_EQ(a["t_time_s"]["mean"].get<double>(), 13.0);
  EXPECT_DOUBLE_EQ(a["t_time_s"]["std"].get<double>(), std::sqrt(13.0));
  EXPECT_DOUBLE_EQ(a["t_time_s"]["min"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(a["t_time_s"]["max"].get<double>(), 17.0);
  // An undefined C-ACT-WS (the human never entered) is left out: mean of 50 and 70.
  EXPECT_EQ(a["c_act_ws_pct"]["n"], 2);
  EXPECT_DOUBLE_EQ(a["c_act_ws_pct"]["mean"].get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(a["r_stops"]["mean"].get<double>(), 2.0);
  EXPECT_EQ(a["tau_stop_max_Nm"][0]["n"], 2);  // the run without a stop has no braking torque
  EXPECT_DOUBLE_EQ(a["tau_stop_max_Nm"][0]["max"].get<double>(), 40.0);
  EXPECT_EQ(a["r_sz_m"].size(), 4u);
  EXPECT_EQ(j["complete"], true);
  EXPECT_EQ(j["plan"]["runs"], 3);

  const std::string md = summary_markdown(plan, runs);
  EXPECT_NE(md.find("| Approach | t_s [s] | r_sz,1 [m] | r_sz,2 [m] | r_sz,3 [m] | r_sz,4 [m] | T-TIME [s] | R-IDLE [%] | "
                    "C-ACT-WS [%] | R-STOPS [no.] |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 13.00 ± 3.61 (10.00, 17.00) |"), std::string::npos) << md;

  const nlohmann::json partial = nlohmann::json::parse(summary_json(plan, {runs[0]}));
  EXPECT_EQ(partial["complete"], false);
  EXPECT_DOUBLE_EQ(partial["approaches"][0]["t_time_s"]["std"].get<double>(), 0.0);
}

TEST(Campaign, BoxStatisticsMatchAHandComputation) {
  // Sorted: 1 2 3 4 5 6 7 8 100 (n = 9): q1 at position 2 = 3, median 5, q3 at position 6 = 7;
  // IQR 4, fences -3 and 13: 100 is an outlier, the upper whisker ends at 8.
  const BoxStats b = box_stats({5, 1, 100, 3, 2, 4, std::nan(""), 8, 6, 7});
  EXPECT_EQ(b.n, 9);
  EXPECT_DOUBLE_EQ(b.q1, 3.0);
  EXPECT_DOUBLE_EQ(b.median, 5.0);
  EXPECT_DOUBLE_EQ(b.q3, 7.0);
  EXPECT_DOUBLE_EQ(b.whisker_low, 1.0);
  EXPECT_DOUBLE_EQ(b.whisker_high, 8.0);
  ASSERT_EQ(b.outliers.size(), 1u);
  EXPECT_DOUBLE_EQ(b.outliers[0], 100.0);
  // Interpolation between order statistics: 1 2 3 4 -> q1 at 0.75 = 1.75.
  EXPECT_DOUBLE_EQ(box_stats({4, 3, 2, 1}).q1, 1.75);
  // Repeated outliers are drawn once.
  EXPECT_EQ(box_stats({1, 1, 1, 1, 1, 1, 9, 9}).outliers.size(), 1u);
}

TEST(Campaign, PlanJsonRoundTripAndStrictReading) {
  CampaignPlan p;
  p.runs = 7;
  p.approaches = {3, 1};
  p.seed = 99;
  p.solver = safety::StopSolver::kIpopt;
  p.human.path.yaw_rad = 0.1 + 0.2;
  const std::string text = p.to_json();
  EXPECT_EQ(CampaignPlan::from_json(text, "x").to_json(), text);
  EXPECT_EQ(p.num_jobs(), 14);
  EXPECT_EQ(p.approach_of(0), 3);
  EXPECT_EQ(p.approach_of(1), 1);
  EXPECT_EQ(p.run_of(5), 2);
  EXPECT_EQ(p.task_seed(2), 101u);
  try {
    CampaignPlan::from_json("{\"runs\": 1}", "DIR/campaign.json");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("DIR/campaign.json: missing field 'approaches'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CampaignPlan::from_json("[", "x"), std::runtime_error);
}

TEST(Campaign, EncounterPlanJsonRoundTripAndGroups) {
  CampaignPlan p;
  p.encounters = 14;
  p.approaches = {2, 3};
  p.seed = 40;
  p.encounter.fast_one_in = 7.0;
  const std::string text = p.to_json();
  EXPECT_EQ(CampaignPlan::from_json(text, "x").to_json(), text);
  EXPECT_NE(text.find("\"stop_ends\""), std::string::npos);
  EXPECT_EQ(CampaignPlan().to_json().find("encounters"), std::string::npos) << "a comparison's plan reads as before";
  EXPECT_EQ(p.num_groups(), 4);
  EXPECT_EQ(p.num_jobs(), 14);
  // Job j: scene j / 4, group j % 4 = (approach, stop end), approach-major.
  EXPECT_EQ(p.run_of(5), 1);
  EXPECT_EQ(p.approach_of(5), 2);
  EXPECT_EQ(p.stop_end_of(5), robot::StopEnd::kInitial);
  EXPECT_EQ(p.approach_of(6), 3);
  EXPECT_EQ(p.stop_end_of(6), robot::StopEnd::kMinimumJerk);
  EXPECT_EQ(p.task_seed(p.run_of(13)), 43u);
  CampaignPlan bad = p;
  bad.stop_ends = {robot::StopEnd::kInitial, robot::StopEnd::kInitial};
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = p;
  bad.encounters = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = p;
  bad.encounter.after_script_s = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Campaign, ShardsPartitionTheJobs) {
  EXPECT_EQ(Shard::parse("2/3").index, 2);
  EXPECT_EQ(Shard::parse("2/3").count, 3);
  for (const char* bad : {"3/2", "0/2", "1/0", "a/b", "1", "1/2x", "/2", "-1/2"})
    EXPECT_THROW(Shard::parse(bad), std::invalid_argument) << bad;
  const int jobs = 300;
  for (int n : {1, 2, 7}) {
    std::vector<int> owners(jobs, 0);
    for (int i = 1; i <= n; ++i) {
      const Shard s = Shard::parse(std::to_string(i) + "/" + std::to_string(n));
      for (int j = 0; j < jobs; ++j) owners[j] += s.owns(j);
    }
    for (int j = 0; j < jobs; ++j) ASSERT_EQ(owners[j], 1) << "job " << j << " with " << n << " shards";
  }
  EXPECT_EQ(parse_approaches("3,1"), (std::vector<int>{3, 1}));
  EXPECT_THROW(parse_approaches("1,,2"), std::invalid_argument);
  EXPECT_THROW(parse_approaches(""), std::invalid_argument);
}

TEST(Campaign, WorkerRunsJobsFromAPipe) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("dynzone_campaign_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  CampaignPlan plan;
  plan.runs = 1;
  plan.approaches = {2};
  plan.num_waypoints = 1;
  std::ofstream(dir / "campaign.json") << plan.to_json();

  int to_worker[2], from_worker[2];
  ASSERT_EQ(::pipe(to_worker), 0);
  ASSERT_EQ(::pipe(from_worker), 0);
  const std::string input = "0\n7\nx\n";  // a job, one beyond the plan, garbage
  ASSERT_EQ(::write(to_worker[1], input.data(), input.size()), static_cast<ssize_t>(input.size()));
  ::close(to_worker[1]);
  run_campaign_worker(test::panda(), dir.string(), to_worker[0], from_worker[1]);
  ::close(to_worker[0]);
  ::close(from_worker[1]);
  std::string replies;
  char buf[512];
  for (ssize_t n; (n = ::read(from_worker[0], buf, sizeof buf)) > 0;) replies.append(buf, static_cast<size_t>(n));
  ::close(from_worker[0]);
  EXPECT_EQ(replies.rfind("ok 0 ", 0), 0u) << replies;
  EXPECT_NE(replies.find("error -1 not a job of this campaign: '7'"), std::string::npos) << replies;
  EXPECT_NE(replies.find("error -1 not a job of this campaign: 'x'"), std::string::npos) << replies;
  const std::vector<session::RunRecord> runs = load_runs(dir.string(), plan);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].info.seed, 1);
  EXPECT_EQ(runs[0].metrics.contacts_while_moving, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dynzone::sim
