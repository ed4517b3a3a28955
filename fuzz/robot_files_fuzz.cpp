// Fuzzes the robot file readers (robot/model.hpp, load_model_text): the URDF loader (urdfdom behind
// our depth and number pre-scan) and the YAML parameter reader. The first input byte picks which
// file the rest replaces; the other is the shipped Panda's. Oracle: any input either loads or
// throws std::runtime_error, and a loaded model keeps every plausibility limit of RobotFileLimits
// (the loader's own checks, re-stated independently here).
#include "robot/model.hpp"

#include <console_bridge/console.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string& shipped_urdf() {
  static const std::string text = read(std::string(DYNZONE_DATA_DIR) + "/robots/panda.urdf");
  return text;
}
const std::string& shipped_params() {
  static const std::string text = read(std::string(DYNZONE_DATA_DIR) + "/robots/panda_params.yaml");
  return text;
}

void check_plausible(const dynzone::robot::Model& m) {
  using P = dynzone::robot::RobotFileLimits;
  const double g = m.gravity_Base_mps2.norm();
  if (!(g >= P::kGravityMin_mps2 && g <= P::kGravityMax_mps2 && m.gravity_Base_mps2.z() < 0.0)) std::abort();
  for (const auto& l : m.links)
    if (!(l.mass_kg >= P::kLinkMassMin_kg && l.mass_kg <= P::kLinkMassMax_kg) || !l.I_Com_kgm2.allFinite()) std::abort();
  for (const auto& j : m.joints)
    if (!(j.p_ParentChild_m.norm() <= P::kJointOffsetMax_m)) std::abort();
  for (const auto& c : m.capsules)
    if (!(c.radius_m >= P::kCapsuleRadiusMin_m && c.radius_m <= P::kCapsuleRadiusMax_m) || !(c.a_Link_m.norm() <= P::kCapsuleEndMax_m) ||
        !(c.b_Link_m.norm() <= P::kCapsuleEndMax_m))
      std::abort();
  if (!(m.limits.qd_max_radps.maxCoeff() <= P::kVelocityMax_radps && m.limits.tau_max_Nm.minCoeff() > 0.0)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // urdfdom's own error prints
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const bool urdf = (data[0] & 1) == 0;
  try {
    const dynzone::robot::Model m = urdf ? dynzone::robot::load_model_text(text, "fuzz.urdf", shipped_params(), "panda_params.yaml")
                                         : dynzone::robot::load_model_text(shipped_urdf(), "panda.urdf", text, "fuzz.yaml");
    check_plausible(m);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
