// `dynzone sim` and `dynzone campaign`: bad input through app::run in-process (a clear error and a
// non-zero exit), and the campaign behaviour through the dynzone binary itself, because
// campaigns start worker processes of it and interruptions need a real process:
//  - the same seed gives the same summary.json byte for byte with --jobs 1, --jobs 2, shards
//    merged with `campaign merge`, and shards run one after the other in one folder;
//  - SIGINT keeps the finished simulations; the folder can be merged, and the same command resumes.
#include "app/cli.hpp"
#include "tests/support/cli.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace dynzone::app {
namespace {

namespace fs = std::filesystem;

using Result = test::CliResult;
using test::run_cli;

std::string read(const fs::path& p) { return test::read_text(p); }

class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("dynzone_sim_cli") {}
};

/// Starts the dynzone binary with stdout and stderr redirected to files.
pid_t start(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  std::vector<std::string> all{test::dynzone_binary()};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = test::spawn_process(all, out, err);
  EXPECT_GT(pid, 0) << "cannot start " << all.front();
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

Result run_binary(const TempDir& tmp, const std::vector<std::string>& args) {
  const std::string out = tmp / "stdout.txt", err = tmp / "stderr.txt";
  const int code = wait_for(start(args, out, err));
  return {code, read(out), read(err)};
}

/// Files under dir/runs whose name ends with `suffix` (or, with contains = true, holds it).
int count_runs(const std::string& dir, const std::string& suffix = ".json", bool contains = false) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir + "/runs", ec)) {
    const std::string name = e.path().filename().string();
    n += contains ? name.find(suffix) != std::string::npos
                  : name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  }
  return n;
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void expect_error(const Result& r, const std::string& message) {
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(message), std::string::npos) << "stderr: " << r.err;
}

TEST(SimCli, BadInputIsAClearErrorAndANonZeroExit) {
  const TempDir tmp;
  expect_error(run_cli({"sim", "--approach", "4", "--out", tmp / "a"}), "--approach '4' is not an approach (1, 2 or 3)");
  expect_error(run_cli({"sim", "--solver", "fmincon", "--out", tmp / "a"}), "--solver 'fmincon' is not a solver");
  expect_error(run_cli({"sim", "--scenario", "/nonexistent/s.yaml", "--out", tmp / "a"}), "file does not exist");
  {
    std::ofstream(tmp / "bad.yaml") << "name: [unclosed\n";
    expect_error(run_cli({"sim", "--scenario", tmp / "bad.yaml", "--out", tmp / "a"}), "malformed YAML");
    std::ofstream(tmp / "limits.yaml") << "name: x\nt_wp_s: 2.0\nwaypoints_rad:\n  - [0, 0, 0, -1.5, 0, 1.5, 0]\n"
                                       << "  - [0, 0, 0, 0.5, 0, 1.5, 0]\n";
    expect_error(run_cli({"sim", "--scenario", tmp / "limits.yaml", "--out", tmp / "a"}), "joint 4 = 0.5 rad is outside");
  }
  EXPECT_NE(run_cli({"sim", "--seed", "2", "--scenario", tmp / "limits.yaml"}).code, 0);  // excluded together
  expect_error(run_cli({"sim", "--waypoints", "1", "--out", "/dev/null/sim"}), "cannot create the output folder '/dev/null/sim'");
  expect_error(run_cli({"sim", "--waypoints", "1", "--arm-swing", "0.3 0 0 0.3", "--out", tmp / "a"}),
               "faster than the supervisor's v_h = 1.6 m/s");
  expect_error(run_cli({"sim", "--human-centre", "1 x", "--out", tmp / "a"}), "--human-centre: 'x' is not a finite number");

  expect_error(run_cli({"sim", "--seed", "-1", "--out", tmp / "a"}), "--seed -1 must be >= 0");
  expect_error(run_cli({"sim", "--stop-end", "back", "--out", tmp / "a"}), "--stop-end 'back' is not a stop end");
  expect_error(run_cli({"sim", "--static-zones", "huge", "--out", tmp / "a"}), "--static-zones 'huge'");
  expect_error(run_cli({"campaign", "--seed", "-1", "--out", tmp / "c"}), "--seed -1 must be >= 0");
  expect_error(run_cli({"campaign", "--stop-end", "x", "--out", tmp / "c"}), "--stop-end 'x'");
  expect_error(run_cli({"campaign", "--runs", "0", "--out", tmp / "c"}), "--runs = 0 must be >= 1");
  expect_error(run_cli({"campaign", "--approaches", "1,4", "--out", tmp / "c"}), "'4' is not an approach (1, 2 or 3)");
  expect_error(run_cli({"campaign", "--approaches", "2,2", "--out", tmp / "c"}), "approach 2 is listed twice");
  expect_error(run_cli({"campaign", "--shard", "3/2", "--out", tmp / "c"}), "--shard '3/2': i must be in 1..2");
  expect_error(run_cli({"campaign", "--shard", "1of2", "--out", tmp / "c"}), "--shard '1of2': expected i/N");
  expect_error(run_cli({"campaign", "--jobs", "0", "--out", tmp / "c"}), "--jobs = 0 must be >= 1");
  expect_error(run_cli({"campaign", "--runs", "1", "--out", "/dev/null/campaign"}), "cannot create the output folder");
  expect_error(run_cli({"campaign", "merge", tmp / "nothing"}), "is not a campaign folder (no campaign.json)");
  expect_error(run_cli({"campaign", "--encounters", "0", "--out", tmp / "c"}), "--encounters 0 must be in [1, 1000000]");
  expect_error(run_cli({"campaign", "--encounters", "-3", "--out", tmp / "c"}), "--encounters -3 must be in");
  expect_error(run_cli({"campaign", "--encounters", "4", "--runs", "3", "--out", tmp / "c"}), "excludes");
  EXPECT_FALSE(fs::exists(tmp / "c")) << "nothing is created for a bad command";
}

TEST(SimCli, SimWritesTheSeriesMetricsAndPlots) {
  const TempDir tmp;
  const Result r = run_cli({"sim", "--approach", "2", "--seed", "3", "--waypoints", "1", "--out", tmp / "s"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("dynzone sim: approach 2 (exact), random task seed 3, 1 way points"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("T-TIME"), std::string::npos);
  for (const char* f : {"control.csv", "cycles.csv", "metrics.json", "fig7.png", "fig8.png", "fig7.gp"})
    EXPECT_TRUE(fs::is_regular_file(tmp / ("s/" + std::string(f)))) << f;
  EXPECT_NE(read(tmp / "s/metrics.json").find("\"contacts_while_moving\": 0"), std::string::npos);
  // One row per 1 ms step plus the header.
  std::ifstream csv(tmp / "s/control.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,q1_rad,", 0), 0u) << header;
}

TEST(SimCli, CampaignSummaryIsTheSameWithAnyJobsAndSharding) {
  const TempDir tmp;
  const std::vector<std::string> plan = {"campaign",    "--runs", "2",      "--approaches", "1,2,3",
                                         "--waypoints", "1",      "--seed", "11",           "--no-plots"};
  auto with = [&](const std::vector<std::string>& extra) { return joined(plan, extra); };
  Result r = run_binary(tmp, with({"--jobs", "1", "--out", tmp / "A"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| Approach | t_s [s] | r_sz,1 [m] |"), std::string::npos) << r.out;
  const std::string reference = read(tmp / "A/summary.json");
  EXPECT_NE(reference.find("\"complete\": true"), std::string::npos);
  EXPECT_NE(reference.find("\"contacts_while_moving\": 0"), std::string::npos);

  ASSERT_EQ(run_binary(tmp, with({"--jobs", "2", "--out", tmp / "B"})).code, 0);
  EXPECT_EQ(read(tmp / "B/summary.json"), reference) << "--jobs 2 differs from --jobs 1";

  ASSERT_EQ(run_binary(tmp, with({"--jobs", "2", "--shard", "1/2", "--out", tmp / "C1"})).code, 0);
  ASSERT_EQ(run_binary(tmp, with({"--jobs", "1", "--shard", "2/2", "--out", tmp / "C2"})).code, 0);
  EXPECT_NE(read(tmp / "C1/summary.json").find("\"complete\": false"), std::string::npos);
  r = run_binary(tmp, {"campaign", "merge", tmp / "C1", tmp / "C2", "--out", tmp / "C", "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read(tmp / "C/summary.json"), reference) << "merged shards differ";

  for (const char* shard : {"3/3", "1/3", "2/3"}) ASSERT_EQ(run_binary(tmp, with({"--shard", shard, "--out", tmp / "D"})).code, 0);
  EXPECT_EQ(read(tmp / "D/summary.json"), reference) << "shards in one folder differ";

  // A folder holds one campaign: another plan is refused, the same one is resumed.
  expect_error(run_binary(tmp, {"campaign", "--runs", "3", "--approaches", "1", "--out", tmp / "A"}), "holds a different campaign");
  r = run_binary(tmp, with({"--out", tmp / "A"}));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("6 simulations (6 already done, 0 run now, 0 failed)"), std::string::npos) << r.out;
}

TEST(SimCli, EncounterCampaignCountsContactsPerGroupAndResumes) {
  const TempDir tmp;
  const std::vector<std::string> plan = {"campaign", "--encounters", "4", "--approaches", "1", "--seed", "3", "--no-plots"};
  auto with = [&](const std::vector<std::string>& extra) { return joined(plan, extra); };
  Result r = run_binary(tmp, with({"--jobs", "2", "--out", tmp / "A"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| Group | encounters | contacts while moving |"), std::string::npos) << r.out;
  EXPECT_EQ(count_runs(tmp / "A"), 4);
  EXPECT_TRUE(fs::exists(tmp / "A/runs/a1_free/scene_00000.json"));
  EXPECT_TRUE(fs::exists(tmp / "A/runs/a1_initial/scene_00001.json"));
  const std::string reference = read(tmp / "A/summary.json");
  const nlohmann::json s = nlohmann::json::parse(reference);
  EXPECT_EQ(s["complete"], true);
  EXPECT_TRUE(s["contacts_while_moving"].is_number_integer());
  EXPECT_TRUE(s["contacts_fast_human"].is_number_integer());
  ASSERT_EQ(s["groups"].size(), 2u);
  for (const auto& g : s["groups"]) {
    EXPECT_EQ(g["approach"], 1);
    EXPECT_EQ(g["encounters"], 2);
    EXPECT_TRUE(g["contacts_while_moving"].is_number_integer());
    EXPECT_EQ(g["contacts_while_moving"], 0) << g;
    EXPECT_TRUE(g["contacts_fast_human"].is_number_integer());
    EXPECT_TRUE(g["stops_per_min"]["mean"].is_number());
  }
  EXPECT_EQ(s["groups"][0]["stop_end"], "free");
  EXPECT_EQ(s["groups"][1]["stop_end"], "initial");
  const nlohmann::json run = nlohmann::json::parse(read(tmp / "A/runs/a1_initial/scene_00000.json"));
  EXPECT_EQ(run["task"], "encounter");
  EXPECT_EQ(run["stop_end"], "initial");
  EXPECT_EQ(run["encounter"]["seed"], 3);

  // The same summary with one worker, and a resume runs nothing.
  ASSERT_EQ(run_binary(tmp, with({"--jobs", "1", "--out", tmp / "B"})).code, 0);
  EXPECT_EQ(read(tmp / "B/summary.json"), reference);
  r = run_binary(tmp, with({"--out", tmp / "A"}));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("4 simulations (4 already done, 0 run now, 0 failed)"), std::string::npos) << r.out;
  // One stop end asked for: one group.
  ASSERT_EQ(
      run_binary(tmp, {"campaign", "--encounters", "1", "--approaches", "3", "--stop-end", "initial", "--no-plots", "--out", tmp / "C"})
          .code,
      0);
  const nlohmann::json c = nlohmann::json::parse(read(tmp / "C/summary.json"));
  ASSERT_EQ(c["groups"].size(), 1u);
  EXPECT_EQ(c["groups"][0]["stop_end"], "initial");
}

TEST(SimCli, InterruptedCampaignKeepsFinishedRunsAndResumes) {
  const TempDir tmp;
  const std::vector<std::string> args = {"campaign", "--runs", "8", "--approaches", "1,3",   "--waypoints", "1", "--seed",
                                         "3",        "--jobs", "1", "--no-plots",   "--out", tmp / "E"};
  const pid_t pid = start(args, tmp / "out.txt", tmp / "err.txt");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_runs(tmp / "E") < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGINT);
  const int code = wait_for(pid);
  const std::string err = read(tmp / "err.txt");
  EXPECT_NE(code, 0);
  EXPECT_NE(err.find("interrupted:"), std::string::npos) << err;
  EXPECT_NE(err.find("run the same command again to resume"), std::string::npos) << err;
  const int kept = count_runs(tmp / "E");
  EXPECT_GE(kept, 2);
  EXPECT_LT(kept, 16) << "the campaign finished before the interruption: the test proves nothing";
  EXPECT_EQ(count_runs(tmp / "E", ".tmp.", true), 0) << "no partial run file is left";
  EXPECT_NE(read(tmp / "E/summary.json").find("\"complete\": false"), std::string::npos);

  // The kept runs merge into a partial summary ...
  Result r = run_binary(tmp, {"campaign", "merge", tmp / "E", "--out", tmp / "F", "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(read(tmp / "F/summary.json").find("\"runs_present\": " + std::to_string(kept)), std::string::npos);
  // ... and the same command resumes where it stopped.
  r = run_binary(tmp, args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("16 simulations (" + std::to_string(kept) + " already done, " + std::to_string(16 - kept) + " run now"),
            std::string::npos)
      << r.out;
  EXPECT_NE(read(tmp / "E/summary.json").find("\"complete\": true"), std::string::npos);
}

}  // namespace
}  // namespace dynzone::app
