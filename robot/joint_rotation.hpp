#pragma once
// Internal to dynzone_robot: the joint rotation R = R_ParentChild * Rz(q) applied to vectors,
// without 3x3 products for the fixed rotations the Panda has (robot::Joint::Rotation). Shared by
// the dynamics and the kinematics, the two hot paths.

#include "robot/model.hpp"

#include <cmath>

namespace dynzone::robot::detail {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

/// sin and cos of a joint angle; glibc's sincos computes both for the price of one.
inline void sin_cos(double x, double& s, double& c) { ::sincos(x, &s, &c); }
template <typename T>
void sin_cos(const T& x, T& s, T& c) {
  using std::cos;
  using std::sin;
  s = sin(x);
  c = cos(x);
}

/// R_ParentChild^T v and R_ParentChild v, without the 3x3 product for the rotations the Panda has.
template <typename T>
[[gnu::always_inline]] inline Vec3<T> fixed_to_child(const Joint& joint, const Vec3<T>& v) {
  switch (joint.rotation) {
    case Joint::Rotation::kIdentity:
      return v;
    case Joint::Rotation::kRotXPlus90:
      return Vec3<T>(v.x(), v.z(), -v.y());
    case Joint::Rotation::kRotXMinus90:
      return Vec3<T>(v.x(), -v.z(), v.y());
    case Joint::Rotation::kGeneral:
      break;
  }
  return joint.R_ParentChild.transpose().template cast<T>() * v;
}

template <typename T>
[[gnu::always_inline]] inline Vec3<T> fixed_to_parent(const Joint& joint, const Vec3<T>& v) {
  switch (joint.rotation) {
    case Joint::Rotation::kIdentity:
      return v;
    case Joint::Rotation::kRotXPlus90:
      return Vec3<T>(v.x(), -v.z(), v.y());
    case Joint::Rotation::kRotXMinus90:
      return Vec3<T>(v.x(), v.z(), -v.y());
    case Joint::Rotation::kGeneral:
      break;
  }
  return joint.R_ParentChild.template cast<T>() * v;
}

/// R^T v for the joint rotation R = R_ParentChild * Rz(q): the parent vector in child coordinates.
template <typename T>
[[gnu::always_inline]] inline Vec3<T> to_child(const Joint& joint, const T& c, const T& s, const Vec3<T>& v_parent) {
  const Vec3<T> u = fixed_to_child(joint, v_parent);                     // into the joint frame at q = 0
  return Vec3<T>(c * u.x() + s * u.y(), -s * u.x() + c * u.y(), u.z());  // Rz(q)^T u
}

/// R v for R = R_ParentChild * Rz(q): a child vector in parent coordinates.
template <typename T>
[[gnu::always_inline]] inline Vec3<T> to_parent(const Joint& joint, const T& c, const T& s, const Vec3<T>& v_child) {
  return fixed_to_parent(joint, Vec3<T>(c * v_child.x() - s * v_child.y(), s * v_child.x() + c * v_child.y(), v_child.z()));
}

}  // namespace dynzone::robot::detail
