#include "perception/human_capsules.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dynzone::perception {
namespace {

using Eigen::Vector3d;

struct Point {
  Vector3d p = Vector3d::Zero();
  double d_m = 0.0;  // the true point lies within d_m of p
};

Capsule segment(const Vector3d& a, const Vector3d& b, double radius_m) { return Capsule{{a, b}, radius_m}; }
Capsule sphere(const Vector3d& c, double radius_m) { return Capsule{{c, c}, radius_m}; }

class Keypoints {
 public:
  Keypoints(const Skeleton& s, double min_confidence) : s_(s), min_(min_confidence) {}
  bool has(Coco18 k) const {
    const auto i = static_cast<std::size_t>(index(k));
    return s_.confidence[i] >= min_ && s_.p_m[i].allFinite();
  }
  const Vector3d& at(Coco18 k) const { return s_.p_m[static_cast<std::size_t>(index(k))]; }

 private:
  const Skeleton& s_;
  double min_;
};

void put(PersonCapsules& out, HumanPart part, const Capsule& c, bool bounded) {
  out.capsules[static_cast<std::size_t>(part)] = c;
  out.quality[static_cast<std::size_t>(part)] = bounded ? CapsuleQuality::kBounded : CapsuleQuality::kMeasured;
}

void arm(const Keypoints& kp, const HumanBodyParams& prm, const Point& neck, Coco18 shoulder, Coco18 elbow, Coco18 wrist, HumanPart upper,
         HumanPart fore, PersonCapsules& out) {
  const double r = prm.arm_radius_m;
  const Point s = kp.has(shoulder) ? Point{kp.at(shoulder), 0.0} : Point{neck.p, neck.d_m + prm.half_biacromial_m};
  const bool has_wrist = kp.has(wrist);
  if (!kp.has(elbow)) {
    double reach = prm.upper_arm_length_m + prm.elbow_fingertip_m;
    if (has_wrist) reach = std::max(reach, (kp.at(wrist) - s.p).norm() + prm.hand_length_m);
    put(out, upper, sphere(s.p, prm.upper_arm_length_m + r + s.d_m), true);
    put(out, fore, sphere(s.p, reach + s.d_m), true);
    return;
  }
  const Vector3d& e = kp.at(elbow);
  put(out, upper, segment(s.p, e, r + s.d_m), s.d_m > 0.0);
  const double forearm_m = has_wrist ? (kp.at(wrist) - e).norm() : 0.0;
  if (forearm_m < 1e-6) {
    put(out, fore, sphere(e, prm.elbow_fingertip_m), true);
    return;
  }
  const Vector3d u = (kp.at(wrist) - e) / forearm_m;
  const double reach = std::max(prm.elbow_fingertip_m, forearm_m + prm.hand_length_m);
  put(out, fore, segment(e, e + u * std::max(forearm_m, reach - r), r), false);
}

}  // namespace

void HumanBodyParams::validate() const {
  const std::pair<const char*, double> fields[] = {{"chest_radius_m", chest_radius_m},
                                                   {"head_radius_m", head_radius_m},
                                                   {"head_half_length_m", head_half_length_m},
                                                   {"arm_radius_m", arm_radius_m},
                                                   {"upper_arm_length_m", upper_arm_length_m},
                                                   {"elbow_fingertip_m", elbow_fingertip_m},
                                                   {"hand_length_m", hand_length_m},
                                                   {"half_biacromial_m", half_biacromial_m},
                                                   {"half_hip_breadth_m", half_hip_breadth_m},
                                                   {"trunk_length_m", trunk_length_m},
                                                   {"face_to_head_centre_m", face_to_head_centre_m},
                                                   {"neck_to_head_centre_m", neck_to_head_centre_m}};
  for (const auto& [name, v] : fields)
    if (!(std::isfinite(v) && v > 0.0))
      throw std::invalid_argument(std::string(name) + " = " + std::to_string(v) + " must be finite and > 0");
  if (!(min_confidence > 0.0 && min_confidence <= 1.0))
    throw std::invalid_argument("min_confidence = " + std::to_string(min_confidence) + " must be in (0, 1]");
}

bool human_capsules_from_skeleton(const Skeleton& skeleton, const HumanBodyParams& prm, PersonCapsules& out) noexcept {
  const Keypoints kp(skeleton, prm.min_confidence);
  out.body_id = skeleton.body_id;

  const bool rs = kp.has(Coco18::kRightShoulder), ls = kp.has(Coco18::kLeftShoulder);
  Point neck;
  if (kp.has(Coco18::kNeck)) {
    neck = {kp.at(Coco18::kNeck), 0.0};
  } else if (rs && ls) {
    // The neck is within half_biacromial of both shoulders: inside the lens of two balls,
    // whose points are all within the rim radius of the shoulders' midpoint.
    const Vector3d a = kp.at(Coco18::kRightShoulder), b = kp.at(Coco18::kLeftShoulder);
    const double h = prm.half_biacromial_m, half_gap = 0.5 * (a - b).norm();
    neck = {0.5 * (a + b), std::sqrt(std::max(0.0, h * h - half_gap * half_gap))};
  } else if (rs || ls) {
    neck = {kp.at(rs ? Coco18::kRightShoulder : Coco18::kLeftShoulder), prm.half_biacromial_m};
  } else {
    return false;
  }

  const bool rh = kp.has(Coco18::kRightHip), lh = kp.has(Coco18::kLeftHip);
  if (rh || lh) {
    const Point mid_hip = rh && lh ? Point{0.5 * (kp.at(Coco18::kRightHip) + kp.at(Coco18::kLeftHip)), 0.0}
                                   : Point{kp.at(rh ? Coco18::kRightHip : Coco18::kLeftHip), prm.half_hip_breadth_m};
    const double d = std::max(neck.d_m, mid_hip.d_m);
    put(out, HumanPart::kChest, segment(neck.p, mid_hip.p, prm.chest_radius_m + d), d > 0.0);
  } else {
    put(out, HumanPart::kChest, sphere(neck.p, prm.trunk_length_m + prm.chest_radius_m + neck.d_m), true);
  }

  const bool re = kp.has(Coco18::kRightEar), le = kp.has(Coco18::kLeftEar);
  if (re && le && neck.d_m == 0.0) {
    const Vector3d c = 0.5 * (kp.at(Coco18::kRightEar) + kp.at(Coco18::kLeftEar));
    const Vector3d axis = c - neck.p;
    const Vector3d u = axis.norm() > 1e-6 ? Vector3d(axis.normalized()) : Vector3d::UnitZ();
    put(out, HumanPart::kHead, segment(c - prm.head_half_length_m * u, c + prm.head_half_length_m * u, prm.head_radius_m), false);
  } else {
    Vector3d sum = Vector3d::Zero();
    int n = 0;
    for (const Coco18 k : {Coco18::kRightEar, Coco18::kLeftEar, Coco18::kRightEye, Coco18::kLeftEye, Coco18::kNose})
      if (kp.has(k)) {
        sum += kp.at(k);
        ++n;
      }
    // Without a measured axis the head may point anywhere: a sphere that holds the capsule in
    // every direction around the centre estimate.
    const double r = prm.head_half_length_m + prm.head_radius_m;
    if (n > 0 && re && le)
      put(out, HumanPart::kHead, sphere(0.5 * (kp.at(Coco18::kRightEar) + kp.at(Coco18::kLeftEar)), r), true);
    else if (n > 0)
      put(out, HumanPart::kHead, sphere(sum / n, r + prm.face_to_head_centre_m), true);
    else
      put(out, HumanPart::kHead, sphere(neck.p, r + prm.neck_to_head_centre_m + neck.d_m), true);
  }

  arm(kp, prm, neck, Coco18::kRightShoulder, Coco18::kRightElbow, Coco18::kRightWrist, HumanPart::kRightUpperArm, HumanPart::kRightForearm,
      out);
  arm(kp, prm, neck, Coco18::kLeftShoulder, Coco18::kLeftElbow, Coco18::kLeftWrist, HumanPart::kLeftUpperArm, HumanPart::kLeftForearm, out);
  return true;
}

}  // namespace dynzone::perception
