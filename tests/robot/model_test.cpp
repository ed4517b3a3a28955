// Loading the Panda model, and every way its two input files can be wrong.
#include "robot/model.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

namespace dynzone::robot {
namespace {

using test::data_path;
using test::panda;

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Writes `text` to a fresh file in the test's temporary folder and returns its path.
std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "dynzone_model_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the file";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Expects load_model to throw with a message containing every fragment.
void expect_load_error(const std::string& urdf, const std::string& params, const std::vector<std::string>& fragments) {
  try {
    load_model(urdf, params);
    FAIL() << "load_model accepted bad input";
  } catch (const std::runtime_error& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

const std::string kUrdf = data_path("robots/panda.urdf");
const std::string kParams = data_path("robots/panda_params.yaml");

TEST(Model, LoadsThePanda) {
  const Model& m = panda();
  EXPECT_EQ(m.name, "panda");
  EXPECT_NEAR(m.total_mass_kg(), 16.062, 1e-3);  // Gaz et al. 2019, links 1-7
  EXPECT_EQ(m.joints[0].name, "panda_joint1");
  EXPECT_EQ(m.links[6].name, "panda_link7");
  EXPECT_DOUBLE_EQ(m.limits.tau_max_Nm[3], 87.0);
  EXPECT_DOUBLE_EQ(m.limits.tau_max_Nm[4], 12.0);
  EXPECT_DOUBLE_EQ(m.limits.qdd_max_radps2[1], 7.5);
  EXPECT_NEAR(m.X_Link7Flange.translation().z(), 0.107, 1e-15);
  EXPECT_EQ(m.capsules[0].link, 1);
  EXPECT_EQ(m.capsules[3].link, 7);
  // Barycentric inertia read from the URDF keeps the products' sign (tensor entries).
  EXPECT_DOUBLE_EQ(m.links[1].I_Com_kgm2(0, 1), -3.925e-03);
}

TEST(Model, MissingFiles) {
  expect_load_error("/nonexistent/panda.urdf", kParams, {"/nonexistent/panda.urdf", "does not exist"});
  expect_load_error(kUrdf, "/nonexistent/params.yaml", {"/nonexistent/params.yaml", "does not exist"});
}

TEST(Model, MalformedUrdf) {
  const auto path = write_temp("malformed.urdf", read(kUrdf).substr(0, 2000));
  expect_load_error(path, kParams, {path, "malformed"});
}

TEST(Model, WrongNumberOfJoints) {
  // Turn joint 7 into a fixed joint: six revolute joints remain.
  const auto text =
      replace_once(read(kUrdf), "<joint name=\"panda_joint7\" type=\"revolute\">", "<joint name=\"panda_joint7\" type=\"fixed\">");
  const auto path = write_temp("six_joints.urdf", text);
  expect_load_error(path, kParams, {path, "expected 7 revolute joints", "found 6"});
}

TEST(Model, NegativeMass) {
  const auto path = write_temp("negative_mass.urdf", replace_once(read(kUrdf), "<mass value=\"3.228604\"/>", "<mass value=\"-3.2\"/>"));
  expect_load_error(path, kParams, {path, "panda_link3", "mass = -3.2"});
}

TEST(Model, InertiaNotPositiveDefinite) {
  // Make link 4's inertia indefinite: a product of inertia far larger than the moments.
  const auto text = replace_once(read(kUrdf), "ixy=\"0.007796\"", "ixy=\"0.5\"");
  const auto bad = write_temp("indefinite_inertia.urdf", text);
  expect_load_error(bad, kParams, {bad, "panda_link4", "not positive definite"});
}

TEST(Model, InertiaViolatesTriangleInequality) {
  const auto text = replace_once(read(kUrdf), "izz=\"0.004815\"", "izz=\"0.04815\"");  // link 7: Izz > Ixx + Iyy
  const auto bad = write_temp("triangle.urdf", text);
  expect_load_error(bad, kParams, {bad, "panda_link7", "triangle inequality"});
}

TEST(Model, JointAxisNotZ) {
  const auto text = replace_once(read(kUrdf), "<origin xyz=\"0 0 0.333\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>",
                                 "<origin xyz=\"0 0 0.333\" rpy=\"0 0 0\"/><axis xyz=\"1 0 0\"/>");
  const auto bad = write_temp("axis.urdf", text);
  expect_load_error(bad, kParams, {bad, "panda_joint1", "axis"});
}

TEST(Model, LimitsOutOfOrder) {
  const auto text = replace_once(read(kParams), "q_max_rad:       [ 2.8973,", "q_max_rad:       [-3.0,");
  const auto bad = write_temp("order.yaml", text);
  expect_load_error(kUrdf, bad, {bad, "q_min_rad[0] = -2.8973", "q_max_rad[0] = -3"});
}

TEST(Model, NonPositiveLimit) {
  const auto text = replace_once(read(kParams), "tau_max_Nm:      [ 87.0,", "tau_max_Nm:      [ 0.0,");
  const auto bad = write_temp("tau.yaml", text);
  expect_load_error(kUrdf, bad, {bad, "limits.tau_max_Nm[0] = 0", "must be > 0"});
}

TEST(Model, WrongVectorLength) {
  const auto text = replace_once(read(kParams), "[ 15.0,    7.5,     10.0,    12.5,    15.0,    20.0,    20.0]", "[15.0, 7.5]");
  const auto bad = write_temp("length.yaml", text);
  expect_load_error(kUrdf, bad, {bad, "limits.qdd_max_radps2", "list of 7 numbers", "has 2"});
}

TEST(Model, NotANumber) {
  const auto text = replace_once(read(kParams), "phi1_Nm:    [5.4615e-01,", "phi1_Nm:    [abc,");
  const auto bad = write_temp("nan.yaml", text);
  expect_load_error(kUrdf, bad, {bad, "friction.phi1_Nm[0]", "must be a number"});
}

TEST(Model, UnknownAndMissingKeys) {
  const auto unknown = write_temp("unknown.yaml", read(kParams) + "\nextra_key: 1\n");
  expect_load_error(kUrdf, unknown, {unknown, "unknown key 'extra_key'"});
  const auto missing = write_temp("missing.yaml", replace_once(read(kParams), "gravity_mps2:", "gravity_typo:"));
  expect_load_error(kUrdf, missing, {missing, "gravity_typo"});
}

TEST(Model, MalformedYaml) {
  const auto bad = write_temp("malformed.yaml", "limits: [unclosed\n");
  expect_load_error(kUrdf, bad, {bad, "malformed YAML"});
}

TEST(Model, UrdfLimitDisagreesWithParameters) {
  const auto text = replace_once(read(kUrdf), "velocity=\"2.175\" effort=\"87\"", "velocity=\"3.0\" effort=\"87\"");
  const auto bad = write_temp("velocity.urdf", text);
  expect_load_error(bad, kParams, {bad, "panda_joint1", "velocity=\"3\"", "disagrees"});
}

TEST(Model, CapsuleOnUnknownLinkOrBadRadius) {
  const auto link = write_temp("caps_link.yaml", replace_once(read(kParams), "link: panda_link3", "link: panda_link9"));
  expect_load_error(kUrdf, link, {link, "capsules[1].link = 'panda_link9'"});
  const auto radius = write_temp("caps_radius.yaml", replace_once(read(kParams), "radius_m: 0.095", "radius_m: -0.09"));
  expect_load_error(kUrdf, radius, {radius, "capsules[2].radius_m = -0.09", "must lie in [0.01, 0.5] m"});
}

// Issue #15: numbers that are finite and of the right sign but no real arm has.
TEST(Model, ImplausibleParameterValues) {
  const std::string params = read(kParams);
  const std::vector<std::tuple<std::string, std::string, std::vector<std::string>>> cases = {
      {"radius_m: 0.095", "radius_m: 1e-12", {"capsules[2].radius_m = 1e-12", "must lie in [0.01, 0.5] m"}},
      {"gravity_mps2: [0.0, 0.0, -9.80665]", "gravity_mps2: [0.0, 0.0, 9.81]", {"gravity_mps2 = [0, 0, 9.81]", "must point down"}},
      {"gravity_mps2: [0.0, 0.0, -9.80665]", "gravity_mps2: [0.0, 0.0, -98.1]", {"gravity_mps2 = [0, 0, -98.1]", "magnitude 98.1"}},
      {"b_m: [0.0, 0.0, 0.207]", "b_m: [0.0, 0.0, 1e300]", {"capsules[3].b_m = [0, 0, 1e+300]", "plausible 1 m"}},
      {"tau_max_Nm:      [ 87.0,", "tau_max_Nm:      [ 87000.0,", {"limits.tau_max_Nm[0] = 87000", "plausible 1000"}},
      {"phi2_sprad: [5.1181,", "phi2_sprad: [1e9,", {"friction.phi2_sprad[0] = 1000000000", "plausible 1000"}},
  };
  int k = 0;
  for (const auto& [from, to, fragments] : cases) {
    const auto bad = write_temp("implausible_" + std::to_string(k++) + ".yaml", replace_once(params, from, to));
    std::vector<std::string> expected = fragments;
    expected.push_back(bad);
    expect_load_error(kUrdf, bad, expected);
  }
}

TEST(Model, DuplicateKeysAreRefused) {
  // yaml-cpp would keep the first radius and ignore the second.
  const auto bad = write_temp("duplicate.yaml", replace_once(read(kParams), "radius_m: 0.095", "radius_m: 0.095\n    radius_m: 1e-12"));
  expect_load_error(kUrdf, bad, {bad, "duplicate key 'capsules[2].radius_m'", "line"});
  const auto top = write_temp("duplicate_top.yaml", read(kParams) + "\ngravity_mps2: [0.0, 0.0, 9.81]\n");
  expect_load_error(kUrdf, top, {top, "duplicate key 'gravity_mps2'"});
}

TEST(Model, ImplausibleUrdfValues) {
  const std::string urdf = read(kUrdf);
  const auto offset = write_temp("offset.urdf", replace_once(urdf, "<origin xyz=\"0 -0.316 0\"", "<origin xyz=\"0 -31.6 0\""));
  expect_load_error(offset, kParams, {offset, "panda_joint3", "0 -31.6 0", "plausible 1 m"});
  const auto tiny = write_temp("tiny_mass.urdf", replace_once(urdf, "<mass value=\"3.228604\"/>", "<mass value=\"1e-300\"/>"));
  expect_load_error(tiny, kParams, {tiny, "panda_link3", "mass = 1e-300 kg", "[0.01, 100] kg"});
  // urdfdom reads "nan" as 0 (after printing an error); the loader names the text instead.
  const auto nan = write_temp("nan_mass.urdf", replace_once(urdf, "<mass value=\"3.228604\"/>", "<mass value=\"nan\"/>"));
  expect_load_error(nan, kParams, {nan, "<mass value=\"nan\">", "not a list of finite numbers", "line"});
}

TEST(Model, DeeplyNestedUrdfIsRefusedBeforeParsing) {
  std::string deep = "<robot name=\"deep\">";
  for (int i = 0; i < 50000; ++i) deep += "<a>";
  for (int i = 0; i < 50000; ++i) deep += "</a>";
  deep += "</robot>";
  const auto bad = write_temp("deep.urdf", deep);
  const auto start = std::chrono::steady_clock::now();
  expect_load_error(bad, kParams, {bad, "nested more than 32 deep"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

TEST(Model, ADeviceOrADirectoryIsNamed) {
  expect_load_error("/dev/zero", kParams, {"URDF file '/dev/zero' is not a regular file"});
  expect_load_error(kUrdf, "/tmp", {"parameter file '/tmp' is not a regular file"});
}

TEST(Model, LoadsFromText) {
  const Model m = load_model_text(read(kUrdf), "panda.urdf", read(kParams), "panda_params.yaml");
  EXPECT_NEAR(m.total_mass_kg(), 16.062, 1e-3);
  EXPECT_THROW((void)load_model_text("<robot", "x.urdf", read(kParams), "p.yaml"), std::runtime_error);
}

TEST(Model, PositionLimitCheck) {
  const Model& m = panda();
  Vector7d q = 0.5 * (m.limits.q_min_rad + m.limits.q_max_rad);
  EXPECT_TRUE(m.within_position_limits(q));
  q[3] = 0.0;  // joint 4 must stay below -0.0698
  EXPECT_FALSE(m.within_position_limits(q));
  q[3] = std::nan("");
  EXPECT_FALSE(m.within_position_limits(q));
}

}  // namespace
}  // namespace dynzone::robot
