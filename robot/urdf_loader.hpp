#pragma once
// Internal to dynzone_robot: the only place that sees urdfdom. Reads the serial chain of a URDF
// into plain structures; validation of values happens in model.cpp.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace dynzone::robot::detail {

struct UrdfJoint {
  std::string name;
  std::string type;  ///< "revolute", "continuous", "prismatic", "fixed", ...
  std::string parent_link;
  std::string child_link;
  Eigen::Isometry3d X_ParentChild = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  bool has_limits = false;
  double lower = 0.0, upper = 0.0, velocity = 0.0, effort = 0.0;
};

struct UrdfLink {
  std::string name;
  bool has_inertial = false;
  double mass = 0.0;
  Eigen::Isometry3d X_LinkInertial = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d I_inertial = Eigen::Matrix3d::Zero();  ///< In the inertial frame, about the CoM.
};

/// The chain from the root link, following the single child at every step.
struct UrdfChain {
  std::string robot_name;
  std::string root_link;
  std::vector<UrdfJoint> joints;  ///< In chain order, fixed joints included.
  std::vector<UrdfLink> links;    ///< links[0] = root, links[k + 1] = child of joints[k].
};

/// Throws std::runtime_error naming the file when it is missing, larger than
/// RobotFileLimits::kFileMaxBytes, not a URDF, or not a serial chain.
UrdfChain read_urdf_chain(const std::string& path);

/// The same from the text of a URDF (`path` names it in messages), so that it can be fuzzed.
/// Before urdfdom parses it, one pass refuses elements nested deeper than
/// RobotFileLimits::kUrdfMaxDepth (TinyXML recurses per level: 50,000 levels overflow the stack)
/// and numeric attributes (mass, inertia, origin, axis, limit) that are not finite numbers
/// (urdfdom would read "nan" as 0), naming the line and the text.
UrdfChain read_urdf_chain_text(const std::string& text, const std::string& path);

}  // namespace dynzone::robot::detail
