// Golden regression tests on recorded data: every shipped session (real CMU motion capture,
// data/sessions/) replayed against a fixed task gives the events and metrics stored in
// tests/golden/. A change fails with a readable, field-by-field diff. After an intended change,
// regenerate with `DYNZONE_UPDATE_GOLDEN=1 ctest -R replay_golden` and review the diff in git.
//
// Numbers compare to 1e-6 relative (the runs are deterministic; the slack only absorbs compilers
// and sanitizer builds that contract floating point differently); event times, kinds and texts
// compare exactly.
#include "perception/event_log.hpp"
#include "perception/skeleton_session.hpp"
#include "perception/recorded_human.hpp"
#include "sim/simulation.hpp"
#include "safety/task_generator.hpp"

#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace dynzone::sim {
namespace {

struct GoldenCase {
  const char* session;  // file in data/sessions/
  const char* task;     // "table1" or "seedN"
  int approach;
};

std::string golden_path(const GoldenCase& c) {
  return std::string(DYNZONE_DATA_DIR) + "/../tests/golden/replay_" + c.session + "_" + c.task + "_a" + std::to_string(c.approach) +
         ".json";
}

nlohmann::ordered_json replay(const GoldenCase& c) {
  const std::vector<std::uint8_t> bytes = perception::read_file_bytes(test::data_path(std::string("sessions/") + c.session + ".lcmlog"));
  const perception::SkeletonSession session = perception::load_skeleton_session(bytes, "HUMAN_SKELETONS", perception::SkeletonLimits{});
  perception::RecordedHuman human(session, perception::RecordedHumanParams{});
  std::vector<robot::Vector7d> waypoints = test::table1_waypoints();
  if (std::string(c.task) != "table1")
    waypoints =
        safety::generate_random_task(test::panda(), std::stoull(std::string(c.task).substr(4)), safety::TaskGeneratorParams{}).waypoints;
  const robot::WaypointTrajectory task(waypoints, 2.0);
  SimConfig config;
  config.supervisor.approach = static_cast<safety::Approach>(c.approach);
  config.max_time_s = 30.0;  // Approach 3 never restarts once the person stands beside the robot
  const session::SessionResult r = session::run_session(test::panda(), task, config, human);
  session::RunInfo info;
  info.approach = c.approach;
  info.task = c.task;
  nlohmann::ordered_json j;
  j["session"] = c.session;
  j["task"] = c.task;
  j["approach"] = c.approach;
  j["end"] = to_string(r.series.end_reason);
  j["metrics"] = nlohmann::ordered_json::parse(session::metrics_to_json(info, r.metrics));
  j["events"] = nlohmann::ordered_json::parse(session::events_to_json(r.series.events));
  return j;
}

/// Differences between `golden` and `now`, one line each, paths like "metrics.t_time_s".
void diff(const nlohmann::ordered_json& golden, const nlohmann::ordered_json& now, const std::string& path, std::vector<std::string>& out) {
  if (golden.is_number() && now.is_number()) {
    const double g = golden.get<double>(), n = now.get<double>();
    if (!(std::abs(g - n) <= 1e-6 * std::max(1.0, std::abs(g)))) out.push_back(path + ": golden " + golden.dump() + ", now " + now.dump());
    return;
  }
  if (golden.type() != now.type()) {
    out.push_back(path + ": golden " + golden.dump() + ", now " + now.dump());
    return;
  }
  if (golden.is_object()) {
    for (const auto& [key, value] : golden.items())
      if (!now.contains(key))
        out.push_back(path + "." + key + ": missing now (golden " + value.dump() + ")");
      else
        diff(value, now.at(key), path + "." + key, out);
    for (const auto& [key, value] : now.items())
      if (!golden.contains(key)) out.push_back(path + "." + key + ": new (" + value.dump() + ")");
    return;
  }
  if (golden.is_array()) {
    const size_t n = std::max(golden.size(), now.size());
    for (size_t i = 0; i < n; ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      if (i >= now.size())
        out.push_back(p + ": missing now (golden " + golden[i].dump() + ")");
      else if (i >= golden.size())
        out.push_back(p + ": new (" + now[i].dump() + ")");
      else
        diff(golden[i], now[i], p, out);
    }
    return;
  }
  if (golden != now) out.push_back(path + ": golden " + golden.dump() + ", now " + now.dump());
}

class ReplayGolden : public testing::TestWithParam<GoldenCase> {};

TEST_P(ReplayGolden, MatchesItsGoldenFile) {
  const GoldenCase c = GetParam();
  const nlohmann::ordered_json now = replay(c);
  const std::string path = golden_path(c);
  const char* update = std::getenv("DYNZONE_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::ofstream(path) << now.dump(2) << "\n";
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "no golden file " << path << " (DYNZONE_UPDATE_GOLDEN=1 writes it)";
  const nlohmann::ordered_json golden = nlohmann::ordered_json::parse(in);
  std::vector<std::string> lines;
  diff(golden, now, "", lines);
  std::string report;
  for (const std::string& l : lines) report += "  " + l + "\n";
  EXPECT_TRUE(lines.empty()) << path << " differs in " << lines.size() << " places:\n" << report;
  // The property behind the numbers: the recorded person is never touched by a moving robot.
  EXPECT_EQ(now["metrics"]["contacts_while_moving"].get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(ShippedSessions, ReplayGolden,
                         testing::Values(GoldenCase{"walk_131_01", "seed1", 1}, GoldenCase{"walk_131_02", "seed1", 1},
                                         GoldenCase{"walk_131_01_tracker", "seed1", 1}, GoldenCase{"walk_131_02", "table1", 1},
                                         GoldenCase{"walk_131_02", "seed3", 2}, GoldenCase{"walk_131_02", "seed1", 3}),
                         [](const testing::TestParamInfo<GoldenCase>& i) {
                           return std::string(i.param.session) + "_" + i.param.task + "_a" + std::to_string(i.param.approach);
                         });

}  // namespace
}  // namespace dynzone::sim
