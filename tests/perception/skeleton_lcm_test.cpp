// SkeletonList <-> hrc.human_skeleton_list_t (perception/skeleton_lcm.hpp): field by field
// against the generated type, float rounding, and bad bytes.
#include "perception/skeleton_lcm.hpp"

#include "hrc/human_skeleton_list_t.hpp"

#include <gtest/gtest.h>

namespace dynzone::perception {
namespace {

SkeletonList sample() {
  SkeletonList l;
  l.utime_us = 1'700'000'000'123'456;
  l.capture_utime_us = 1'700'000'000'040'000;
  l.source = SkeletonSource::kAzureKinect;
  l.frame_id = "panda_link0";
  for (int b = 0; b < 2; ++b) {
    Skeleton s;
    s.body_id = 7 + b;
    for (std::size_t k = 0; k < kNumCoco18; ++k) {
      s.p_m[k] = Eigen::Vector3d(0.1 * static_cast<double>(k), -1.0 / 3.0, 1.25 + b);
      s.confidence[k] = k == 5 ? 0.0 : 0.75;
    }
    l.bodies.push_back(s);
  }
  return l;
}

TEST(SkeletonLcm, EncodesTheGeneratedTypeFieldByField) {
  const std::vector<std::uint8_t> bytes = encode_skeleton_list(sample());
  EXPECT_EQ(bytes.size(), 629u);  // lcm-gen 1.3.1's encoding: 2 bodies, frame_id "panda_link0"
  hrc::human_skeleton_list_t m;
  ASSERT_EQ(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())), 629);
  EXPECT_EQ(m.utime, 1'700'000'000'123'456);
  EXPECT_EQ(m.capture_utime, 1'700'000'000'040'000);
  EXPECT_EQ(m.source, hrc::human_skeleton_list_t::SOURCE_K4ABT);
  EXPECT_EQ(m.frame_id, "panda_link0");
  ASSERT_EQ(m.num_bodies, 2);
  EXPECT_EQ(m.bodies[1].body_id, 8);
  EXPECT_EQ(m.bodies[1].position[hrc::human_skeleton_t::L_WRIST][0], static_cast<float>(0.7));
  EXPECT_EQ(m.bodies[1].position[3][2], 2.25f);
  EXPECT_EQ(m.bodies[0].confidence[hrc::human_skeleton_t::L_SHOULDER], 0.0f);
  EXPECT_EQ(skeleton_list_fingerprint(), 0xaf61e9ee02912a72ull);
}

TEST(SkeletonLcm, RoundTripRoundsToFloat) {
  const SkeletonList in = sample();
  SkeletonList out;
  const SkeletonDecode d = decode_skeleton_list(encode_skeleton_list(in), out);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(out.frame_id, in.frame_id);
  EXPECT_EQ(out.source, in.source);
  ASSERT_EQ(out.bodies.size(), 2u);
  for (std::size_t b = 0; b < 2; ++b)
    for (std::size_t k = 0; k < kNumCoco18; ++k) {
      EXPECT_LT((out.bodies[b].p_m[k] - in.bodies[b].p_m[k]).norm(), 1e-6);
      EXPECT_EQ(out.bodies[b].confidence[k], static_cast<double>(static_cast<float>(in.bodies[b].confidence[k])));
    }
  // Decoding into a list that held more bodies leaves exactly the decoded ones.
  SkeletonList one = sample();
  one.bodies.resize(1);
  ASSERT_TRUE(decode_skeleton_list(encode_skeleton_list(one), out).ok);
  EXPECT_EQ(out.bodies.size(), 1u);
}

TEST(SkeletonLcm, BadBytesAreReportedNotThrown) {
  std::vector<std::uint8_t> bytes = encode_skeleton_list(sample());
  SkeletonList out;
  SkeletonDecode d = decode_skeleton_list(std::span(bytes.data(), 100), out);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.error.find("num_bodies"), std::string::npos) << d.error;
  bytes[0] ^= 1;
  d = decode_skeleton_list(bytes, out);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.error.find("fingerprint"), std::string::npos);
  SkeletonList bad = sample();
  bad.frame_id = std::string("a\0b", 3);
  EXPECT_THROW((void)encode_skeleton_list(bad), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::perception
