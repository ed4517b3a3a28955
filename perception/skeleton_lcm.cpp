#include "perception/skeleton_lcm.hpp"

#include "hrc/human_skeleton_list_t.hpp"
#include "lcmtypes/checked_decode.hpp"

#include <limits>
#include <stdexcept>

namespace dynzone::perception {

std::vector<std::uint8_t> encode_skeleton_list(const SkeletonList& list) {
  if (list.frame_id.find('\0') != std::string::npos) throw std::invalid_argument("skeleton list frame_id contains a NUL byte");
  if (list.bodies.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("skeleton list has too many bodies to encode");
  hrc::human_skeleton_list_t msg;
  msg.utime = list.utime_us;
  msg.capture_utime = list.capture_utime_us;
  msg.source = static_cast<std::int8_t>(list.source);
  msg.frame_id = list.frame_id;
  msg.num_bodies = static_cast<std::int32_t>(list.bodies.size());
  msg.bodies.resize(list.bodies.size());
  for (std::size_t b = 0; b < list.bodies.size(); ++b) {
    const Skeleton& s = list.bodies[b];
    hrc::human_skeleton_t& m = msg.bodies[b];
    m.body_id = s.body_id;
    for (std::size_t k = 0; k < kNumCoco18; ++k) {
      for (int i = 0; i < 3; ++i) m.position[k][i] = static_cast<float>(s.p_m[k][i]);
      m.confidence[k] = static_cast<float>(s.confidence[k]);
    }
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

SkeletonDecode decode_skeleton_list(std::span<const std::uint8_t> bytes, SkeletonList& list) {
  hrc::human_skeleton_list_t msg;
  std::string error = lcmtypes::decode_checked(bytes, msg);
  if (!error.empty()) return {false, std::move(error)};
  list.utime_us = msg.utime;
  list.capture_utime_us = msg.capture_utime;
  list.source = static_cast<SkeletonSource>(msg.source);
  list.frame_id = msg.frame_id;
  list.bodies.resize(msg.bodies.size());
  for (std::size_t b = 0; b < msg.bodies.size(); ++b) {
    const hrc::human_skeleton_t& m = msg.bodies[b];
    Skeleton& s = list.bodies[b];
    s.body_id = m.body_id;
    for (std::size_t k = 0; k < kNumCoco18; ++k) {
      s.p_m[k] = Eigen::Vector3d(m.position[k][0], m.position[k][1], m.position[k][2]);
      s.confidence[k] = m.confidence[k];
    }
  }
  return {true, {}};
}

std::uint64_t skeleton_list_fingerprint() { return static_cast<std::uint64_t>(hrc::human_skeleton_list_t::getHash()); }

}  // namespace dynzone::perception
