#include "robot/model.hpp"

#include "robot/urdf_loader.hpp"
#include "robot/yaml_unique_keys.hpp"

#include <Eigen/Eigenvalues>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

namespace dynzone::robot {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

[[noreturn]] void fail(const std::string& file, const std::string& what) { throw std::runtime_error("'" + file + "': " + what); }

/// Reads the YAML parameter file strictly: every key must be known, every expected key present.
class ParamsReader {
 public:
  ParamsReader(const std::string& text, std::string source) : path_(std::move(source)) {
    try {
      root_ = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      fail(path_, std::string("malformed YAML: ") + e.what());
    }
    if (!root_.IsMap()) fail(path_, "the top level must be a mapping");
    detail::reject_duplicate_keys(root_, "'" + path_ + "'");
  }

  YAML::Node node(const YAML::Node& parent, const std::string& key, const std::string& where) const {
    const YAML::Node n = parent[key];
    if (!n) fail(path_, "missing key '" + where + key + "'");
    return n;
  }

  void only_keys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& where) const {
    if (!map.IsMap()) fail(path_, "'" + where + "' must be a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) fail(path_, "unknown key '" + where + (where.empty() ? "" : ".") + key + "'");
    }
  }

  double scalar(const YAML::Node& n, const std::string& where) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(path_, "'" + where + "' = " + fmt(v) + " is not finite");
      return v;
    } catch (const YAML::Exception&) {
      fail(path_, "'" + where + "' must be a number");
    }
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& n, const std::string& where) const {
    if (!n.IsSequence() || static_cast<int>(n.size()) != N)
      fail(path_, "'" + where + "' must be a list of " + std::to_string(N) + " numbers" +
                      (n.IsSequence() ? " (has " + std::to_string(n.size()) + ")" : ""));
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = scalar(n[i], where + "[" + std::to_string(i) + "]");
    return v;
  }

  const YAML::Node& root() const { return root_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  YAML::Node root_;
};

void check_inertia(const std::string& file, const std::string& link, const Eigen::Matrix3d& I) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  const Eigen::Vector3d l = eig.eigenvalues();
  if (!(l.minCoeff() > 0.0))
    fail(file, "link '" + link + "' inertia is not positive definite (smallest principal moment " + fmt(l.minCoeff()) + " kg m^2)");
  const double tol = 1e-12;
  if (l[0] + l[1] < l[2] - tol || l[0] + l[2] < l[1] - tol || l[1] + l[2] < l[0] - tol)
    fail(file, "link '" + link + "' inertia violates the triangle inequality (principal moments " + fmt(l[0]) + ", " + fmt(l[1]) + ", " +
                   fmt(l[2]) + " kg m^2)");
}

void read_params(const ParamsReader& r, Model& m, const std::vector<std::string>& link_names) {
  const std::string& file = r.path();
  r.only_keys(r.root(), {"robot", "gravity_mps2", "limits", "friction", "capsules"}, "");
  m.gravity_Base_mps2 = r.vector<3>(r.node(r.root(), "gravity_mps2", ""), "gravity_mps2");
  using P = RobotFileLimits;
  const Eigen::Vector3d& g = m.gravity_Base_mps2;
  const std::string g_text = "gravity_mps2 = [" + fmt(g.x()) + ", " + fmt(g.y()) + ", " + fmt(g.z()) + "]";
  if (!(g.norm() >= P::kGravityMin_mps2 && g.norm() <= P::kGravityMax_mps2))
    fail(file, g_text + ": its magnitude " + fmt(g.norm()) + " m/s^2 is not Earth's (" + fmt(P::kGravityMin_mps2) + ".." +
                   fmt(P::kGravityMax_mps2) + ")");
  if (!(-g.z() >= g.norm() * std::cos(P::kGravityMaxTilt_deg * std::numbers::pi / 180.0)))
    fail(file, g_text + " must point down the base's -z axis (within " + fmt(P::kGravityMaxTilt_deg) + " deg): the arm stands on a floor");

  const YAML::Node lim = r.node(r.root(), "limits", "");
  r.only_keys(lim, {"q_min_rad", "q_max_rad", "qd_max_radps", "qdd_max_radps2", "qddd_max_radps3", "tau_max_Nm"}, "limits");
  auto limit = [&](const char* key) { return r.vector<kNumJoints>(r.node(lim, key, "limits."), std::string("limits.") + key); };
  JointLimits& L = m.limits;
  L.q_min_rad = limit("q_min_rad");
  L.q_max_rad = limit("q_max_rad");
  L.qd_max_radps = limit("qd_max_radps");
  L.qdd_max_radps2 = limit("qdd_max_radps2");
  L.qddd_max_radps3 = limit("qddd_max_radps3");
  L.tau_max_Nm = limit("tau_max_Nm");
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string j = "[" + std::to_string(i) + "]";
    if (!(L.q_min_rad[i] < L.q_max_rad[i]))
      fail(file,
           "limits out of order: q_min_rad" + j + " = " + fmt(L.q_min_rad[i]) + " must be < q_max_rad" + j + " = " + fmt(L.q_max_rad[i]));
    const std::pair<const char*, double> positive[] = {{"qd_max_radps", L.qd_max_radps[i]},
                                                       {"qdd_max_radps2", L.qdd_max_radps2[i]},
                                                       {"qddd_max_radps3", L.qddd_max_radps3[i]},
                                                       {"tau_max_Nm", L.tau_max_Nm[i]}};
    for (const auto& [name, v] : positive)
      if (!(v > 0.0)) fail(file, std::string("limits.") + name + j + " = " + fmt(v) + " must be > 0");
    const std::pair<const char*, std::pair<double, double>> bounded[] = {
        {"q_min_rad", {std::abs(L.q_min_rad[i]), P::kJointRangeMax_rad}},
        {"q_max_rad", {std::abs(L.q_max_rad[i]), P::kJointRangeMax_rad}},
        {"qd_max_radps", {L.qd_max_radps[i], P::kVelocityMax_radps}},
        {"qdd_max_radps2", {L.qdd_max_radps2[i], P::kAccelerationMax_radps2}},
        {"qddd_max_radps3", {L.qddd_max_radps3[i], P::kJerkMax_radps3}},
        {"tau_max_Nm", {L.tau_max_Nm[i], P::kTorqueMax_Nm}}};
    for (const auto& [name, v] : bounded)
      if (v.first > v.second)
        fail(file, std::string("limits.") + name + j + " = " + fmt(v.first) + " exceeds the plausible " + fmt(v.second) +
                       " (magnitude; docs/parameters.md)");
  }

  const YAML::Node fr = r.node(r.root(), "friction", "");
  r.only_keys(fr, {"phi1_Nm", "phi2_sprad", "phi3_radps"}, "friction");
  m.friction.phi1_Nm = r.vector<kNumJoints>(r.node(fr, "phi1_Nm", "friction."), "friction.phi1_Nm");
  m.friction.phi2_sprad = r.vector<kNumJoints>(r.node(fr, "phi2_sprad", "friction."), "friction.phi2_sprad");
  m.friction.phi3_radps = r.vector<kNumJoints>(r.node(fr, "phi3_radps", "friction."), "friction.phi3_radps");
  m.friction.update_offset();
  for (int i = 0; i < kNumJoints; ++i) {
    if (m.friction.phi1_Nm[i] < 0.0)
      fail(file, "friction.phi1_Nm[" + std::to_string(i) + "] = " + fmt(m.friction.phi1_Nm[i]) + " must be >= 0");
    if (m.friction.phi2_sprad[i] < 0.0)
      fail(file, "friction.phi2_sprad[" + std::to_string(i) + "] = " + fmt(m.friction.phi2_sprad[i]) + " must be >= 0");
    const std::pair<const char*, std::pair<double, double>> bounded[] = {
        {"phi1_Nm", {m.friction.phi1_Nm[i], P::kFrictionMax_Nm}},
        {"phi2_sprad", {m.friction.phi2_sprad[i], P::kFrictionSlopeMax_sprad}},
        {"phi3_radps", {std::abs(m.friction.phi3_radps[i]), P::kFrictionShiftMax_radps}}};
    for (const auto& [name, v] : bounded)
      if (v.first > v.second)
        fail(file, std::string("friction.") + name + "[" + std::to_string(i) + "] = " + fmt(v.first) + " exceeds the plausible " +
                       fmt(v.second) + " (magnitude; docs/parameters.md)");
  }

  const YAML::Node caps = r.node(r.root(), "capsules", "");
  if (!caps.IsSequence() || caps.size() != kNumCapsules)
    fail(file, "'capsules' must be a list of " + std::to_string(kNumCapsules) + " capsules");
  for (int k = 0; k < kNumCapsules; ++k) {
    const std::string where = "capsules[" + std::to_string(k) + "]";
    const YAML::Node c = caps[k];
    r.only_keys(c, {"name", "link", "a_m", "b_m", "radius_m"}, where);
    CapsuleSpec& spec = m.capsules[k];
    spec.name = r.node(c, "name", where + ".").as<std::string>();
    const std::string link = r.node(c, "link", where + ".").as<std::string>();
    spec.link = -1;
    for (size_t i = 0; i < link_names.size(); ++i)
      if (link_names[i] == link) spec.link = static_cast<int>(i);
    if (spec.link < 0 || spec.link > kNumJoints) fail(file, where + ".link = '" + link + "' is not a link of the arm (link0..link7)");
    spec.a_Link_m = r.vector<3>(r.node(c, "a_m", where + "."), where + ".a_m");
    spec.b_Link_m = r.vector<3>(r.node(c, "b_m", where + "."), where + ".b_m");
    spec.radius_m = r.scalar(r.node(c, "radius_m", where + "."), where + ".radius_m");
    if (!(spec.radius_m >= P::kCapsuleRadiusMin_m && spec.radius_m <= P::kCapsuleRadiusMax_m))
      fail(file, where + ".radius_m = " + fmt(spec.radius_m) + " must lie in [" + fmt(P::kCapsuleRadiusMin_m) + ", " +
                     fmt(P::kCapsuleRadiusMax_m) + "] m");
    for (const auto& [key, p] : {std::pair<const char*, Eigen::Vector3d>{"a_m", spec.a_Link_m}, {"b_m", spec.b_Link_m}})
      if (p.stableNorm() > P::kCapsuleEndMax_m)
        fail(file, where + "." + key + " = [" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + "] lies " + fmt(p.stableNorm()) +
                       " m from its link's origin, more than the plausible " + fmt(P::kCapsuleEndMax_m) + " m");
  }
}

}  // namespace

void Joint::classify_rotation() {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d Rx_plus, Rx_minus;
  Rx_plus << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  Rx_minus << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  rotation = Rotation::kGeneral;
  if ((R_ParentChild - I).cwiseAbs().maxCoeff() < 1e-12) rotation = Rotation::kIdentity;
  if ((R_ParentChild - Rx_plus).cwiseAbs().maxCoeff() < 1e-12) rotation = Rotation::kRotXPlus90;
  if ((R_ParentChild - Rx_minus).cwiseAbs().maxCoeff() < 1e-12) rotation = Rotation::kRotXMinus90;
}

void FrictionParams::update_offset() {
  for (int i = 0; i < kNumJoints; ++i) offset_Nm[i] = phi1_Nm[i] / (1.0 + std::exp(-phi2_sprad[i] * phi3_radps[i]));
}

double Model::total_mass_kg() const {
  double m = 0.0;
  for (const auto& l : links) m += l.mass_kg;
  return m;
}

bool Model::within_position_limits(const Vector7d& q_rad) const {
  return q_rad.allFinite() && (q_rad.array() >= limits.q_min_rad.array()).all() && (q_rad.array() <= limits.q_max_rad.array()).all();
}

namespace {

std::string read_params_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error("parameter file '" + path + "' does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error("parameter file '" + path + "' is not a regular file");
  if (const auto bytes = std::filesystem::file_size(path); static_cast<double>(bytes) > RobotFileLimits::kFileMaxBytes)
    fail(path, "the file has " + std::to_string(bytes) + " bytes, more than " + fmt(RobotFileLimits::kFileMaxBytes));
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) fail(path, "cannot be read");
  return text.str();
}

Model model_from(const detail::UrdfChain& chain, const std::string& urdf_path, const std::string& params_text,
                 const std::string& params_path) {
  Model m;
  m.name = chain.robot_name;

  // The chain must be: root, 7 revolute joints about z, then at most one fixed joint (the flange).
  int revolute = 0;
  for (const auto& j : chain.joints) revolute += (j.type == "revolute") ? 1 : 0;
  if (revolute != kNumJoints)
    fail(urdf_path, "expected " + std::to_string(kNumJoints) + " revolute joints in the chain from '" + chain.root_link + "', found " +
                        std::to_string(revolute));
  for (int i = 0; i < kNumJoints; ++i) {
    const detail::UrdfJoint& j = chain.joints[i];
    if (j.type != "revolute")
      fail(urdf_path, "joint '" + j.name + "' is " + j.type + "; the first " + std::to_string(kNumJoints) + " joints must be revolute");
    if (!(j.axis - Eigen::Vector3d::UnitZ()).isZero(1e-12))
      fail(urdf_path, "joint '" + j.name + "' axis = (" + fmt(j.axis.x()) + " " + fmt(j.axis.y()) + " " + fmt(j.axis.z()) +
                          "); dynzone requires joints about their child frame's z axis (0 0 1)");
    using P = RobotFileLimits;
    const Eigen::Vector3d offset = j.X_ParentChild.translation();
    if (!offset.allFinite() || offset.stableNorm() > P::kJointOffsetMax_m)
      fail(urdf_path, "joint '" + j.name + "' <origin xyz=\"" + fmt(offset.x()) + " " + fmt(offset.y()) + " " + fmt(offset.z()) +
                          "\"> is more than the plausible " + fmt(P::kJointOffsetMax_m) + " m from its parent link");
    m.joints[i] = Joint{j.name, j.X_ParentChild.linear(), j.X_ParentChild.translation()};
    m.joints[i].classify_rotation();

    const detail::UrdfLink& l = chain.links[i + 1];
    if (!l.has_inertial) fail(urdf_path, "link '" + l.name + "' has no <inertial>");
    if (!(l.mass >= P::kLinkMassMin_kg && l.mass <= P::kLinkMassMax_kg))
      fail(urdf_path, "link '" + l.name + "' mass = " + fmt(l.mass) + " kg must lie in [" + fmt(P::kLinkMassMin_kg) + ", " +
                          fmt(P::kLinkMassMax_kg) + "] kg");
    if (!l.I_inertial.allFinite()) fail(urdf_path, "link '" + l.name + "' inertia is not finite");
    check_inertia(urdf_path, l.name, l.I_inertial);
    if (const double largest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(l.I_inertial).eigenvalues().maxCoeff();
        largest > P::kInertiaMax_kgm2)
      fail(urdf_path, "link '" + l.name + "' inertia has a principal moment of " + fmt(largest) + " kg m^2, more than the plausible " +
                          fmt(P::kInertiaMax_kgm2));
    if (const Eigen::Vector3d c = l.X_LinkInertial.translation(); !c.allFinite() || c.stableNorm() > P::kComOffsetMax_m)
      fail(urdf_path, "link '" + l.name + "' <inertial><origin xyz=\"" + fmt(c.x()) + " " + fmt(c.y()) + " " + fmt(c.z()) +
                          "\"> puts the centre of mass more than the plausible " + fmt(P::kComOffsetMax_m) + " m from the link's origin");
    const Eigen::Matrix3d R = l.X_LinkInertial.linear();
    m.links[i] = LinkInertia{l.name, l.mass, l.X_LinkInertial.translation(), R * l.I_inertial * R.transpose()};
  }
  for (size_t k = kNumJoints; k < chain.joints.size(); ++k) {
    const detail::UrdfJoint& j = chain.joints[k];
    if (j.type != "fixed") fail(urdf_path, "joint '" + j.name + "' after joint 7 must be fixed, is " + j.type);
    if (j.X_ParentChild.translation().stableNorm() > RobotFileLimits::kJointOffsetMax_m)
      fail(urdf_path, "joint '" + j.name + "' <origin> is " + fmt(j.X_ParentChild.translation().stableNorm()) +
                          " m from its parent link, more than the plausible " + fmt(RobotFileLimits::kJointOffsetMax_m) + " m");
    if (k == kNumJoints)
      m.X_Link7Flange = j.X_ParentChild;
    else
      m.X_Link7Flange = m.X_Link7Flange * j.X_ParentChild;
  }

  std::vector<std::string> link_names;
  for (const auto& l : chain.links) link_names.push_back(l.name);
  const ParamsReader params(params_text, params_path);
  read_params(params, m, link_names);

  // The URDF carries position, velocity and effort limits too: they must agree with the parameter file.
  for (int i = 0; i < kNumJoints; ++i) {
    const detail::UrdfJoint& j = chain.joints[i];
    if (!j.has_limits) fail(urdf_path, "joint '" + j.name + "' has no <limit>");
    const std::pair<const char*, std::pair<double, double>> pairs[] = {{"lower", {j.lower, m.limits.q_min_rad[i]}},
                                                                       {"upper", {j.upper, m.limits.q_max_rad[i]}},
                                                                       {"velocity", {j.velocity, m.limits.qd_max_radps[i]}},
                                                                       {"effort", {j.effort, m.limits.tau_max_Nm[i]}}};
    for (const auto& [attr, v] : pairs)
      if (std::abs(v.first - v.second) > 1e-9)
        fail(urdf_path, "joint '" + j.name + "' <limit " + attr + "=\"" + fmt(v.first) + "\"> disagrees with '" + params_path + "' (" +
                            fmt(v.second) + ")");
  }
  return m;
}

}  // namespace

Model load_model(const std::string& urdf_path, const std::string& params_path) {
  const detail::UrdfChain chain = detail::read_urdf_chain(urdf_path);
  return model_from(chain, urdf_path, read_params_file(params_path), params_path);
}

Model load_model_text(const std::string& urdf_text, const std::string& urdf_source, const std::string& params_text,
                      const std::string& params_source) {
  return model_from(detail::read_urdf_chain_text(urdf_text, urdf_source), urdf_source, params_text, params_source);
}

}  // namespace dynzone::robot
