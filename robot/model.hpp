#pragma once
// robot::Model — the immutable description of a 7-joint serial arm (the Franka Emika Panda):
// kinematic chain, identified inertial parameters, joint limits, friction model and the four
// bounding capsules of the paper. It is loaded once (load_model) and then shared read-only by
// every algorithm; nothing in it changes at run time, so it is safe to use from many threads.
//
// Frames: link 0 is the fixed base (panda_link0, z up, gravity along -z). Link i (1..7) is the
// child of joint i; its frame is the URDF link frame, which for the Panda coincides with the
// Craig (modified DH) frame of [franka-docs] (docs/references.md). Every revolute joint turns about the z axis of
// its child frame. The flange (panda_link8) is rigidly attached to link 7.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>

namespace dynzone::robot {

inline constexpr int kNumJoints = 7;
inline constexpr int kNumCapsules = 4;

using Vector7d = Eigen::Matrix<double, kNumJoints, 1>;
using Matrix7d = Eigen::Matrix<double, kNumJoints, kNumJoints>;
template <typename T>
using Vector7 = Eigen::Matrix<T, kNumJoints, 1>;

/// Joint limits ([franka-docs], [franka-description]). All vectors are per joint, in joint order 1..7.
struct JointLimits {
  Vector7d q_min_rad;
  Vector7d q_max_rad;
  Vector7d qd_max_radps;
  Vector7d qdd_max_radps2;
  Vector7d qddd_max_radps3;
  Vector7d tau_max_Nm;
};

/// Sigmoid friction of Gaz et al. 2019 ([gaz2019] Table I), per joint:
///   tau_f(qd) = phi1 / (1 + exp(-phi2 (qd + phi3))) - phi1 / (1 + exp(-phi2 phi3)),
/// so tau_f(0) = 0.
struct FrictionParams {
  Vector7d phi1_Nm;
  Vector7d phi2_sprad;
  Vector7d phi3_radps;
  /// Derived: phi1 / (1 + exp(-phi2 phi3)), set by update_offset() (load_model calls it).
  Vector7d offset_Nm = Vector7d::Zero();
  void update_offset();
};

/// A revolute joint: the fixed pose of its child frame in its parent frame at q = 0
/// (URDF <origin>); the motion is a rotation about the child frame's z axis.
struct Joint {
  /// R_ParentChild recognised at load time, so that the dynamics can skip the 3x3 products for
  /// the rotations every Panda joint has (identity and +-pi/2 about x).
  enum class Rotation { kGeneral, kIdentity, kRotXPlus90, kRotXMinus90 };

  std::string name;
  Eigen::Matrix3d R_ParentChild;    ///< Rotation of the child frame in the parent frame at q = 0.
  Eigen::Vector3d p_ParentChild_m;  ///< Child origin in the parent frame [m].
  Rotation rotation = Rotation::kGeneral;

  /// Sets `rotation` from R_ParentChild (exact to 1e-12).
  void classify_rotation();
};

/// Rigid-body parameters of a moving link, in its own link frame.
struct LinkInertia {
  std::string name;
  double mass_kg = 0.0;
  Eigen::Vector3d p_LinkCom_m = Eigen::Vector3d::Zero();  ///< Centre of mass [m].
  Eigen::Matrix3d I_Com_kgm2 = Eigen::Matrix3d::Zero();   ///< Barycentric inertia, link axes.
};

/// A capsule (sphere-swept segment) rigidly attached to a link: end points a, b in the link frame
/// and the radius r_v that encloses the link geometry (paper Fig. 1).
struct CapsuleSpec {
  std::string name;
  int link = 0;  ///< 0 = base, 1..7 = moving links.
  Eigen::Vector3d a_Link_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_Link_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

class Model {
 public:
  std::string name;
  std::array<Joint, kNumJoints> joints;
  std::array<LinkInertia, kNumJoints> links;  ///< links[i] is link i + 1.
  Eigen::Isometry3d X_Link7Flange = Eigen::Isometry3d::Identity();
  Eigen::Vector3d gravity_Base_mps2{0.0, 0.0, -9.80665};
  JointLimits limits;
  FrictionParams friction;
  std::array<CapsuleSpec, kNumCapsules> capsules;

  /// Sum of the moving links' masses [kg].
  double total_mass_kg() const;
  /// True when q lies within [q_min, q_max] (inclusive) and every entry is finite.
  bool within_position_limits(const Vector7d& q_rad) const;
};

/// Physical plausibility limits on every number the robot files give, beyond finiteness and sign:
/// values outside are typing errors or unit mix-ups (a radius in µm, gravity pointing up, an
/// offset in mm read as m), never a real arm on a floor. docs/parameters.md ("Plausibility
/// limits") gives the reason for each; load_model() refuses a file that breaks one, naming the
/// file, the field and the value.
struct RobotFileLimits {
  static constexpr double kGravityMin_mps2 = 9.7;              ///< |gravity_mps2| lower bound.
  static constexpr double kGravityMax_mps2 = 9.9;              ///< |gravity_mps2| upper bound.
  static constexpr double kGravityMaxTilt_deg = 5.0;           ///< Angle between gravity and -z of the base.
  static constexpr double kJointRangeMax_rad = 6.3;            ///< |q_min|, |q_max| (one turn each way).
  static constexpr double kVelocityMax_radps = 10.0;           ///< qd_max.
  static constexpr double kAccelerationMax_radps2 = 100.0;     ///< qdd_max.
  static constexpr double kJerkMax_radps3 = 1e5;               ///< qddd_max.
  static constexpr double kTorqueMax_Nm = 1000.0;              ///< tau_max.
  static constexpr double kFrictionMax_Nm = 100.0;             ///< phi1.
  static constexpr double kFrictionSlopeMax_sprad = 1000.0;    ///< phi2.
  static constexpr double kFrictionShiftMax_radps = 10.0;      ///< |phi3|.
  static constexpr double kCapsuleRadiusMin_m = 0.01;          ///< radius_m lower bound.
  static constexpr double kCapsuleRadiusMax_m = 0.5;           ///< radius_m upper bound.
  static constexpr double kCapsuleEndMax_m = 1.0;              ///< |a_m|, |b_m| in the link frame.
  static constexpr double kJointOffsetMax_m = 1.0;             ///< |URDF joint origin xyz|.
  static constexpr double kLinkMassMin_kg = 0.01;              ///< URDF link mass lower bound.
  static constexpr double kLinkMassMax_kg = 100.0;             ///< URDF link mass upper bound.
  static constexpr double kComOffsetMax_m = 1.0;               ///< |URDF inertial origin xyz|.
  static constexpr double kInertiaMax_kgm2 = 10.0;             ///< Largest principal moment.
  static constexpr double kFileMaxBytes = 16.0 * 1024 * 1024;  ///< URDF and parameter file size.
  static constexpr int kUrdfMaxDepth = 32;                     ///< XML element nesting (the Panda's is 4).
};

/// Loads the model from a URDF (kinematics and inertia; read with urdfdom) and a YAML parameter
/// file (limits, friction, gravity, capsules). Validates everything: a missing or malformed file,
/// a wrong number of joints, a non-positive mass, an inertia that is not symmetric positive
/// definite (or violates the triangle inequality), limits out of order, a URDF limit that disagrees
/// with the parameter file, a capsule on an unknown link, a key given twice, or a value outside
/// RobotFileLimits throws std::runtime_error whose message names the file, the element and the value.
Model load_model(const std::string& urdf_path, const std::string& params_path);

/// load_model() from the two files' texts (the sources name them in messages), for fuzzing.
Model load_model_text(const std::string& urdf_text, const std::string& urdf_source, const std::string& params_text,
                      const std::string& params_source);

}  // namespace dynzone::robot
