// Scenario files: the shipped Table 1 task, and every way a scenario can be wrong.
#include "app/scenario.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace dynzone::app {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "dynzone_scenario_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

void expect_error(const std::string& text, const std::string& fragment) {
  const std::string path = write_temp("s.yaml", text);
  try {
    load_scenario(path, test::panda());
    FAIL() << "accepted: " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

const std::string kGood = "[0.469, -0.619, -2.637, -2.721, 1.101, 3.440, -2.208]";

TEST(Scenario, LoadsTable1) {
  const Scenario s = load_scenario(test::data_path("scenarios/table1.yaml"), test::panda());
  EXPECT_EQ(s.name, "table1");
  EXPECT_DOUBLE_EQ(s.t_wp_s, 2.0);
  ASSERT_EQ(s.waypoints_rad.size(), 6u);
  EXPECT_DOUBLE_EQ(s.waypoints_rad[5][4], -2.615);
}

TEST(Scenario, BadInput) {
  EXPECT_THROW(load_scenario("/nonexistent.yaml", test::panda()), std::runtime_error);
  expect_error("name: x\nt_wp_s: 2\nwaypoints_rad: [" + kGood + ", [0, 0, 0, -1, 0, 1, 0, 9]]\n", "waypoints_rad[1] must have 7 numbers");
  expect_error("name: x\nt_wp_s: 2\nwaypoints_rad: [" + kGood + ", [0, 0, 0, 0.5, 0, 1, 0]]\n",
               "waypoints_rad[1] joint 4 = 0.5 rad is outside");
  expect_error("name: x\nt_wp_s: 0\nwaypoints_rad: [" + kGood + ", " + kGood + "]\n", "t_wp_s = 0 s must lie in [0.001, 86400] s");
  expect_error("name: x\nt_wp_s: 2\nwaypoints_rad: [" + kGood + "]\n", "at least one way point");
  expect_error("name: x\nt_wp_s: 2\nspeed: 3\nwaypoints_rad: [" + kGood + ", " + kGood + "]\n", "unknown key 'speed'");
  expect_error("name: x\nwaypoints_rad: [" + kGood + ", " + kGood + "]\n", "missing key 't_wp_s'");
  expect_error("name: x\nt_wp_s: 2\nwaypoints_rad: [" + kGood + ", [a, 0, 0, -1, 0, 1, 0]]\n", "waypoints_rad[1][0] is not a number");
  expect_error("name: [unclosed\n", "malformed YAML");
}

// Issue #15: t_wp_s = 1e-300 crashed sim, replay and live; 0.5 s ran the arm at 4x its velocity limit.
TEST(Scenario, ImplausibleAndInfeasibleTasksAreRefused) {
  const std::string table1 = test::read_text(test::data_path("scenarios/table1.yaml"));
  const auto with_t_wp = [&](const std::string& t) {
    std::string text = table1;
    text.replace(text.find("t_wp_s: 2.0"), 11, "t_wp_s: " + t);
    return text;
  };
  expect_error(with_t_wp("1e-300"), "t_wp_s = 1e-300 s must lie in [0.001, 86400] s");
  expect_error(with_t_wp("0.5"), "segment 0 -> 1: peak |qd|/limit = ");
  expect_error(with_t_wp("0.5"), "exceeds 1 with t_wp_s = 0.5 s; the arm cannot follow this task");
  expect_error(table1 + "t_wp_s: 0.5\n", "duplicate key 't_wp_s'");
  // read_scenario does not judge feasibility (task check prints the table first).
  const std::string path = write_temp("fast.yaml", with_t_wp("0.5"));
  EXPECT_NO_THROW((void)read_scenario(path, test::panda()));
  const std::vector<SegmentCheck> checks = check_task(test::panda(), read_scenario(path, test::panda()).waypoints_rad, 0.5);
  ASSERT_EQ(checks.size(), 5u);
  EXPECT_GT(checks[0].velocity_ratio, 3.0);
  // The ratios scale as the oracle says: peak velocity ~ 1/T, so halving T doubles the ratio.
  const std::vector<SegmentCheck> slow = check_task(test::panda(), read_scenario(path, test::panda()).waypoints_rad, 1.0);
  EXPECT_NEAR(checks[0].velocity_ratio, 2.0 * slow[0].velocity_ratio, 1e-9);
}

TEST(Scenario, TaskCheckExitsNonZeroForAnInfeasibleScenario) {
  std::string text = test::read_text(test::data_path("scenarios/table1.yaml"));
  text.replace(text.find("t_wp_s: 2.0"), 11, "t_wp_s: 0.5");
  const std::string path = write_temp("infeasible.yaml", text);
  const test::CliResult r = test::run_cli({"task", "check", "--scenario", path});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("INFEASIBLE"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("dynzone: error: scenario '" + path + "' is infeasible: segment 0 -> 1: peak |qd|/limit = "), std::string::npos)
      << r.err;
  const test::CliResult ok = test::run_cli({"task", "check"});
  EXPECT_EQ(ok.code, 0) << ok.err;
}

}  // namespace
}  // namespace dynzone::app
