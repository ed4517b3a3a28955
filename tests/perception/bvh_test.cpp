// BVH parser and forward kinematics (perception/bvh.hpp) on the real CMU recordings of
// data/third_party/mocap/cmu-131 and on hand-made bad files, one per validation rule.
#include "perception/bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace dynzone::perception {
namespace {

const std::string kMocap = std::string(DYNZONE_THIRD_PARTY_DIR) + "/mocap/cmu-131/";

std::string error_of(const std::string& text) {
  try {
    (void)parse_bvh(text, "t.bvh");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

const char* kTiny = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 0.5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 1 0 0 0 0 0 0 0
1 1 0 90 0 0 0 0 90
)";

TEST(Bvh, ParsesTheCmuFiles) {
  for (const char* name : {"scaled_131_01.bvh", "scaled_131_02.bvh", "scaled_131_03.bvh"}) {
    const Bvh bvh = load_bvh(kMocap + name);
    EXPECT_EQ(bvh.num_channels, 96) << name;  // root 6 + 30 joints x 3
    int end_sites = 0;
    for (const BvhJoint& j : bvh.joints) end_sites += j.end_site;
    EXPECT_EQ(bvh.joints.size() - static_cast<std::size_t>(end_sites), 31u) << name;
    EXPECT_NEAR(bvh.frame_time_s, 1.0 / 120.0, 1e-6);
    EXPECT_GE(bvh.find_joint("Head_End"), 0);
  }
  EXPECT_EQ(load_bvh(kMocap + "scaled_131_01.bvh").num_frames, 995);
  EXPECT_EQ(load_bvh(kMocap + "scaled_131_02.bvh").num_frames, 1248);
  EXPECT_EQ(load_bvh(kMocap + "scaled_131_03.bvh").num_frames, 1248);
}

TEST(Bvh, TrimsTrailingDuplicates) {
  // data/third_party/mocap/cmu-131/README.md: 131_03's frames 1103-1248 (1-based) copy frame 1102; 01 and 02
  // have one extra trailing copy.
  Bvh b1 = load_bvh(kMocap + "scaled_131_01.bvh");
  EXPECT_EQ(trim_trailing_duplicate_frames(b1), 1);
  EXPECT_EQ(b1.num_frames, 994);
  EXPECT_EQ(b1.values.size(), 994u * 96u);
  EXPECT_EQ(trim_trailing_duplicate_frames(b1), 0);
  Bvh b2 = load_bvh(kMocap + "scaled_131_02.bvh");
  EXPECT_EQ(trim_trailing_duplicate_frames(b2), 1);
  Bvh b3 = load_bvh(kMocap + "scaled_131_03.bvh");
  EXPECT_EQ(trim_trailing_duplicate_frames(b3), 146);
  EXPECT_EQ(b3.num_frames, 1102);
  EXPECT_NEAR(b3.duration_s(), 1101 / 120.0, 1e-3);
}

TEST(Bvh, BoneLengthsAreConstantOverEveryFrame) {
  // Rigid bones: every joint's distance to its parent equals its OFFSET length in every frame of
  // every file (the CMU root has no position offset, so this tests the rotations alone), and
  // also at interpolated times between frames.
  std::vector<BvhLocalPose> poses;
  std::vector<Eigen::Isometry3d> X;
  for (const char* name : {"scaled_131_01.bvh", "scaled_131_02.bvh", "scaled_131_03.bvh"}) {
    const Bvh bvh = load_bvh(kMocap + name);
    double worst_m = 0.0;
    const auto check = [&] {
      for (std::size_t j = 1; j < bvh.joints.size(); ++j) {
        const auto p = static_cast<std::size_t>(bvh.joints[j].parent);
        worst_m = std::max(worst_m, std::abs((X[j].translation() - X[p].translation()).norm() - bvh.joints[j].offset.norm()));
      }
    };
    for (int f = 0; f < bvh.num_frames; ++f) {
      bvh_frame_local_poses(bvh, f, poses);
      bvh_forward_kinematics(bvh, poses, X);
      check();
    }
    for (double t = 0.0013; t < bvh.duration_s(); t += 0.0371) {
      bvh_local_poses(bvh, t, poses);
      bvh_forward_kinematics(bvh, poses, X);
      check();
    }
    EXPECT_LT(worst_m, 1e-9) << name;
  }
}

TEST(Bvh, ForwardKinematicsOfAHandMadeFile) {
  const Bvh bvh = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_EQ(bvh.joints.size(), 3u);
  std::vector<BvhLocalPose> poses;
  std::vector<Eigen::Isometry3d> X;
  bvh_frame_local_poses(bvh, 1, poses);
  bvh_forward_kinematics(bvh, poses, X);
  // Frame 1: root at (1, 1, 0) turned 90 deg about Z; spine 1 up in the root frame -> (-1, 0, 0)
  // in the world; the spine turns 90 deg about X, so the end site (0, 0.5, 0) goes to +Z of the
  // spine, which the root's Z rotation leaves as +Z.
  EXPECT_TRUE(X[1].translation().isApprox(Eigen::Vector3d(0, 1, 0), 1e-12)) << X[1].translation().transpose();
  EXPECT_TRUE(X[2].translation().isApprox(Eigen::Vector3d(0, 1, 0.5), 1e-12)) << X[2].translation().transpose();
  // Half way: rotations slerped (45 deg), root position interpolated.
  bvh_local_poses(bvh, 0.25, poses);
  bvh_forward_kinematics(bvh, poses, X);
  EXPECT_TRUE(X[0].translation().isApprox(Eigen::Vector3d(0.5, 1, 0), 1e-12));
  const double s = std::sqrt(0.5);
  EXPECT_TRUE(X[1].translation().isApprox(Eigen::Vector3d(0.5 - s, 1 + s, 0), 1e-12)) << X[1].translation().transpose();
}

TEST(Bvh, BadInputNamesTheLine) {
  std::string t = kTiny;
  // Missing CHANNELS in a joint.
  std::string bad = t;
  bad.replace(bad.find("    CHANNELS 3 Zrotation Yrotation Xrotation\n"), 45, "");
  EXPECT_EQ(error_of(bad), "t.bvh:9: joint 'Spine' (line 6) has no CHANNELS");
  // Channel count that does not match the names.
  bad = t;
  bad.replace(bad.find("CHANNELS 3"), 10, "CHANNELS 4");
  EXPECT_EQ(error_of(bad), "t.bvh:10: joint 'Spine': 'End' is not a channel name (CHANNELS declares 4)");
  // Unknown channel.
  bad = t;
  bad.replace(bad.find("Yrotation Xrotation\n    End"), 9, "Wrotation");
  EXPECT_NE(error_of(bad).find("t.bvh:9: joint 'Spine': 'Wrotation' is not a channel name"), std::string::npos) << error_of(bad);
  // Frame count: declared 3, 2 present.
  bad = t;
  bad.replace(bad.find("Frames: 2"), 9, "Frames: 3");
  EXPECT_EQ(error_of(bad), "t.bvh:20: 'Frames: 3' (line 17) but the motion data ends after 2 frames");
  // Frame count: declared 1, 2 present.
  bad = t;
  bad.replace(bad.find("Frames: 2"), 9, "Frames: 1");
  EXPECT_EQ(error_of(bad), "t.bvh:20: more frames than 'Frames: 1' (line 17) declares");
  // A value that is not a number, and one that is not finite.
  bad = t;
  bad.replace(bad.find("1 1 0 90"), 8, "1 1 x 90");
  EXPECT_EQ(error_of(bad), "t.bvh:20: value 3 of frame 2 'x' is not a finite number");
  bad = t;
  bad.replace(bad.find("1 1 0 90"), 8, "1 1 nan 90");
  EXPECT_EQ(error_of(bad), "t.bvh:20: value 3 of frame 2 'nan' is not a finite number");
  // A frame with too few and with too many values.
  bad = t;
  bad.replace(bad.find("1 1 0 90 0 0 0 0 90"), 19, "1 1 0 90 0 0 0 0");
  EXPECT_EQ(error_of(bad), "t.bvh:20: frame 2 has 8 values; the hierarchy declares 9 channels");
  bad = t;
  bad.replace(bad.find("1 1 0 90 0 0 0 0 90"), 19, "1 1 0 90 0 0 0 0 90 4");
  EXPECT_EQ(error_of(bad), "t.bvh:20: frame 2 has more than the 9 values the hierarchy declares");
  // Bad OFFSET number, bad frame time, missing brace, truncated file, duplicate names.
  bad = t;
  bad.replace(bad.find("OFFSET 0 1 0"), 12, "OFFSET 0 1e999 0");
  EXPECT_EQ(error_of(bad), "t.bvh:8: OFFSET of 'Spine' '1e999' is not a finite number");
  bad = t;
  bad.replace(bad.find("Frame Time: 0.5"), 15, "Frame Time: 0");
  EXPECT_EQ(error_of(bad), "t.bvh:18: Frame Time: 0 s must lie in (0, 1] s");
  EXPECT_EQ(error_of(t.substr(0, t.find("MOTION") - 2)), "t.bvh:15: file ends inside the HIERARCHY (a '}' is missing)");
  EXPECT_EQ(error_of("HIERARCHY\nROOT"), "t.bvh:2: file ends where a joint name was expected");
  bad = t;
  bad.replace(bad.find("JOINT Spine"), 11, "JOINT Hips");
  EXPECT_EQ(error_of(bad), "t.bvh:6: joint name 'Hips' is used twice");
  EXPECT_EQ(error_of("MOTION"), "t.bvh:1: expected 'HIERARCHY', found 'MOTION'");
  EXPECT_EQ(error_of(""), "t.bvh:1: expected 'HIERARCHY', found end of file");
}

TEST(Bvh, MissingFileNamesThePath) {
  try {
    (void)load_bvh("/nonexistent/x.bvh");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.bvh: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace dynzone::perception
