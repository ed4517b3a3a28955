// Skeleton -> six human capsules (perception/human_capsules.hpp). Oracles: the real CMU walk's
// keypoints must lie inside their capsules, and for every way of losing keypoints the bounded
// capsule must contain the capsule built with full information (exact containment test for
// capsules: both end spheres of the inner one inside the outer one).
#include "perception/human_capsules.hpp"

#include "perception/bvh_to_coco.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace dynzone::perception {
namespace {

std::vector<SkeletonList> walk() {
  Bvh bvh = load_bvh(std::string(DYNZONE_THIRD_PARTY_DIR) + "/mocap/cmu-131/scaled_131_01.bvh");
  trim_trailing_duplicate_frames(bvh);
  BvhSessionParams p;
  p.place = {2.9, 0.9, 3.14159};
  return bvh_to_skeletons(bvh, p);
}

double distance_to_axis(const Eigen::Vector3d& p, const Capsule& c) { return closest_point_on_segment(p, c.axis).distance_m; }

bool contains(const Capsule& outer, const Capsule& inner) {
  return distance_to_axis(inner.axis.a_m, outer) + inner.radius_m <= outer.radius_m + 1e-12 &&
         distance_to_axis(inner.axis.b_m, outer) + inner.radius_m <= outer.radius_m + 1e-12;
}

TEST(HumanCapsules, RealWalkKeypointsAreInsideTheirCapsules) {
  const HumanBodyParams params;
  const std::pair<Coco18, HumanPart> inside[] = {{Coco18::kNeck, HumanPart::kChest},
                                                 {Coco18::kRightShoulder, HumanPart::kChest},
                                                 {Coco18::kLeftShoulder, HumanPart::kChest},
                                                 {Coco18::kRightHip, HumanPart::kChest},
                                                 {Coco18::kLeftHip, HumanPart::kChest},
                                                 {Coco18::kNose, HumanPart::kHead},
                                                 {Coco18::kRightEye, HumanPart::kHead},
                                                 {Coco18::kLeftEar, HumanPart::kHead},
                                                 {Coco18::kRightElbow, HumanPart::kRightUpperArm},
                                                 {Coco18::kRightWrist, HumanPart::kRightForearm},
                                                 {Coco18::kLeftElbow, HumanPart::kLeftUpperArm},
                                                 {Coco18::kLeftWrist, HumanPart::kLeftForearm}};
  for (const SkeletonList& l : walk()) {
    PersonCapsules h;
    ASSERT_TRUE(human_capsules_from_skeleton(l.bodies[0], params, h));
    for (const CapsuleQuality q : h.quality) EXPECT_EQ(q, CapsuleQuality::kMeasured);
    for (const auto& [k, part] : inside) EXPECT_LE(distance_to_axis(l.bodies[0].at(k), h[part]), h[part].radius_m) << coco18_name(index(k));
    // The forearm capsule reaches the 95th-percentile fingertip: 0.51 m from the elbow.
    const Capsule& f = h[HumanPart::kRightForearm];
    EXPECT_NEAR((f.axis.b_m - f.axis.a_m).norm() + f.radius_m, 0.51, 1e-9);
    EXPECT_EQ(h[HumanPart::kChest].radius_m, 0.255);
  }
}

TEST(HumanCapsules, EveryMissingKeypointGivesAnEnclosingCapsule) {
  const HumanBodyParams params;
  using K = Coco18;
  const std::vector<std::vector<K>> losses = {{K::kNeck},
                                              {K::kRightShoulder},
                                              {K::kLeftShoulder},
                                              {K::kRightElbow},
                                              {K::kLeftElbow},
                                              {K::kRightWrist},
                                              {K::kLeftWrist},
                                              {K::kRightHip},
                                              {K::kLeftHip},
                                              {K::kRightEar},
                                              {K::kLeftEar},
                                              {K::kRightHip, K::kLeftHip},
                                              {K::kNeck, K::kRightShoulder},
                                              {K::kNeck, K::kRightShoulder, K::kRightElbow},
                                              {K::kRightElbow, K::kRightWrist},
                                              {K::kRightEar, K::kLeftEar},
                                              {K::kRightEar, K::kLeftEar, K::kRightEye, K::kLeftEye, K::kNose},
                                              {K::kNeck, K::kRightEar, K::kLeftEar, K::kRightEye, K::kLeftEye, K::kNose}};
  const std::vector<SkeletonList> lists = walk();
  int checked = 0;
  for (std::size_t i = 0; i < lists.size(); i += 3) {
    const Skeleton& full = lists[i].bodies[0];
    PersonCapsules truth;
    ASSERT_TRUE(human_capsules_from_skeleton(full, params, truth));
    for (const auto& loss : losses) {
      for (const bool by_confidence : {true, false}) {
        Skeleton s = full;
        for (const K k : loss) {
          if (by_confidence)
            s.confidence[static_cast<std::size_t>(index(k))] = 0.29;  // below min_confidence
          else
            s.p_m[static_cast<std::size_t>(index(k))].setConstant(NAN);
        }
        PersonCapsules h;
        ASSERT_TRUE(human_capsules_from_skeleton(s, params, h));
        for (int c = 0; c < kNumHumanCapsules; ++c) {
          const auto part = static_cast<HumanPart>(c);
          EXPECT_TRUE(contains(h[part], truth[part])) << "frame " << i << " part " << c << " loss " << coco18_name(index(loss[0]));
          if (h.quality[static_cast<std::size_t>(c)] == CapsuleQuality::kMeasured)
            EXPECT_EQ(h[part].radius_m, truth[part].radius_m);
          else  // the oracle discriminates: a bounded capsule is strictly larger
            EXPECT_FALSE(contains(truth[part], h[part]));
          ++checked;
        }
        bool any_bounded = false;
        for (const CapsuleQuality q : h.quality) any_bounded |= q == CapsuleQuality::kBounded;
        EXPECT_TRUE(any_bounded);
      }
    }
  }
  EXPECT_GT(checked, 17000);
}

TEST(HumanCapsules, NoTorsoMeansUnknown) {
  Skeleton s = walk().front().bodies[0];
  for (const Coco18 k : {Coco18::kNeck, Coco18::kRightShoulder, Coco18::kLeftShoulder})
    s.confidence[static_cast<std::size_t>(index(k))] = 0.0;
  PersonCapsules h;
  EXPECT_FALSE(human_capsules_from_skeleton(s, HumanBodyParams{}, h));
  EXPECT_FALSE(human_capsules_from_skeleton(Skeleton{}, HumanBodyParams{}, h));  // nothing detected
}

TEST(HumanCapsules, ParamsAreValidated) {
  HumanBodyParams p;
  EXPECT_NO_THROW(p.validate());
  p.arm_radius_m = -0.01;
  EXPECT_THROW(
      {
        try {
          p.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "arm_radius_m = -0.010000 must be finite and > 0");
          throw;
        }
      },
      std::invalid_argument);
  p = {};
  p.min_confidence = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::perception
