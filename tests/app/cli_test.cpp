// The `dynzone` command line, driven in-process through app::run: exit codes and messages.
#include "app/cli.hpp"
#include "tests/support/cli.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace dynzone::app {
namespace {

using Result = test::CliResult;
using test::run_cli;

const std::string kReady = "0 -0.785398163 0 -2.35619449 0 1.570796327 0.785398163";

TEST(Cli, RobotInfo) {
  const Result r = run_cli({"robot", "info"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("total mass   16.0621 kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrist_hand"), std::string::npos);
}

TEST(Cli, RobotTauMatchesTheReferenceGravity) {
  const Result r = run_cli({"robot", "tau", "--q", kReady, "--qd", "0 0 0 0 0 0 0", "--qdd", "0 0 0 0 0 0 0", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  // Joint 4's gravity torque in the ready pose: 18.52 Nm in Gaz et al.'s peer model ([gaz2019]).
  EXPECT_NE(r.out.find("\"tau_gravity_Nm\""), std::string::npos);
  EXPECT_NE(r.out.find("18.5"), std::string::npos) << r.out;
}

TEST(Cli, RobotTauRejectsBadVectors) {
  Result r = run_cli({"robot", "tau", "--q", "1 2 3", "--qd", "0 0 0 0 0 0 0", "--qdd", "0 0 0 0 0 0 0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--q needs 7 numbers, got 3"), std::string::npos) << r.err;
  r = run_cli({"robot", "tau", "--q", kReady, "--qd", "0 0 x 0 0 0 0", "--qdd", "0 0 0 0 0 0 0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--qd: 'x' is not a number"), std::string::npos) << r.err;
  r = run_cli({"robot", "tau", "--q", kReady, "--qd", "0 0 0 0 0 0 nan", "--qdd", "0 0 0 0 0 0 0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
}

// Issue #15: `robot tau --q 1e300 ...` printed torques of an arm that cannot be there.
TEST(Cli, RobotTauRejectsImplausibleStates) {
  Result r = run_cli({"robot", "tau", "--q", "1e300 0 0 -1 0 1 0", "--qd", "0 0 0 0 0 0 0", "--qdd", "0 0 0 0 0 0 0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: --q[1] = 1e+300 rad is outside joint 1's range [-2.8973, 2.8973]"), std::string::npos) << r.err;
  r = run_cli({"robot", "tau", "--q", kReady, "--qd", "0 0 0 0 0 0 1e300", "--qdd", "0 0 0 0 0 0 0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--qd[7] = 1e+300 rad/s exceeds the plausible 10 rad/s"), std::string::npos) << r.err;
  r = run_cli({"robot", "tau", "--q", kReady, "--qd", "0 0 0 0 0 0 0", "--qdd", "-1e5 0 0 0 0 0 0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--qdd[1] = -100000 rad/s^2 exceeds the plausible 100 rad/s^2"), std::string::npos) << r.err;
}

TEST(Cli, MissingModelFileIsAnError) {
  const Result r = run_cli({"robot", "info", "--urdf", "/nonexistent.urdf"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: URDF file '/nonexistent.urdf' does not exist"), std::string::npos) << r.err;
}

TEST(Cli, UsageErrors) {
  EXPECT_EQ(run_cli({}).code, 2);
  EXPECT_EQ(run_cli({"no-such-command"}).code, 2);
  EXPECT_EQ(run_cli({"robot", "tau", "--q", kReady}).code, 2);  // --qd and --qdd are required
  EXPECT_EQ(run_cli({"--help"}).code, 0);
}

TEST(Cli, StaticZonesPrintEveryTerm) {
  const Result r = run_cli({"zones", "static", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* key : {"v_robot_max_mps", "S_h_m", "S_r_m", "S_s_m", "xi_m", "r_sz_m", "wrist_hand"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  const Result bad = run_cli({"zones", "static", "--t-stop-wc", "0"});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("t_stop_wc_s = 0"), std::string::npos) << bad.err;
  // Issue #15: --xi 1e300 printed zones of 10^300 m.
  const Result huge = run_cli({"zones", "static", "--xi", "1e300"});
  EXPECT_EQ(huge.code, 1);
  EXPECT_NE(huge.err.find("dynzone: error: --xi = 1e+300 m exceeds the plausible 1 m"), std::string::npos) << huge.err;
  EXPECT_EQ(run_cli({"zones", "static", "--v-human", "1e9"}).code, 1);
}

TEST(Cli, TaskCheckRunsOnTheShippedData) {
  const Result r = run_cli({"task", "check", "--seed", "3"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("scenario 'table1'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("random task, seed 3"), std::string::npos);
  const Result negative = run_cli({"task", "check", "--seed", "-1"});  // used to wrap to 2^64 - 1
  EXPECT_EQ(negative.code, 1);
  EXPECT_NE(negative.err.find("dynzone: error: --seed = '-1' must be an integer in [0, 2^64 - 1]"), std::string::npos) << negative.err;
}

}  // namespace
}  // namespace dynzone::app
