#pragma once

// Biovision hierarchy (BVH) motion capture: parser and forward kinematics.
//
// Format: a HIERARCHY section (one ROOT, nested JOINT blocks and End Sites, each with an OFFSET
// from its parent and a CHANNELS list) and a MOTION section ("Frames: N", "Frame Time: dt", then
// one line of channel values per frame). Rotations are in degrees; a joint's rotation is the
// product of its rotation channels in the order listed, so "Zrotation Yrotation Xrotation"
// means R_ParentJoint = Rz * Ry * Rx (the CMU files, data/third_party/mocap/cmu-131/README.md). Position
// channels are added to the joint's OFFSET. Lengths are in file units; the shipped CMU files
// are in metres.
//
// The parser takes the file's text (so it can be fuzzed) and validates it completely: unknown
// keywords, a joint without CHANNELS, bad channel names or counts, a value line with the wrong
// number of values, fewer or more frames than "Frames:" declares, anything that is not a finite
// number. Every error is a std::runtime_error "<source>:<line>: <what>". Memory use is bounded
// by the input's size.
//
// Thread safety: Bvh is an immutable value after parsing; the functions are pure.

#include <Eigen/Geometry>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dynzone::perception {

enum class BvhChannel : std::uint8_t { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;                  ///< As in the file; an End Site is named "<parent>_End".
  int parent = -1;                   ///< Index into Bvh::joints; -1 for the root.
  Eigen::Vector3d offset;            ///< Origin in the parent joint's frame (file units).
  std::vector<BvhChannel> channels;  ///< Empty for End Sites.
  int first_channel = 0;             ///< Index of channels[0] within one frame's values.
  bool end_site = false;
  int line = 0;  ///< Line of its ROOT / JOINT / End Site keyword.
};

/// Plausibility limits of the parser (docs/parameters.md, "Plausibility limits"), in the file's
/// own units: an OFFSET longer than 10^4 units (100 m in centimetres) or a channel value beyond
/// 10^6 (10 km, or 2,800 turns) is corrupt data; a Frame Time above 1 s is not motion capture (and
/// 1000 s per frame asked for gigabytes of skeleton lists).
inline constexpr double kBvhMaxOffset = 1e4;
inline constexpr double kBvhMaxChannelValue = 1e6;
inline constexpr double kBvhMaxFrameTime_s = 1.0;

/// A parsed BVH file.
struct Bvh {
  std::vector<BvhJoint> joints;  ///< File order: every parent precedes its children.
  int num_channels = 0;          ///< Values per frame.
  int num_frames = 0;
  double frame_time_s = 0.0;   ///< > 0.
  std::vector<double> values;  ///< num_frames x num_channels, frame-major, as in the file.

  [[nodiscard]] std::span<const double> frame(int f) const {
    return {values.data() + static_cast<std::ptrdiff_t>(f) * num_channels, static_cast<std::size_t>(num_channels)};
  }
  /// Index of the joint with this name, or -1.
  [[nodiscard]] int find_joint(std::string_view name) const;
  /// Duration from the first to the last frame [s].
  [[nodiscard]] double duration_s() const { return num_frames > 1 ? (num_frames - 1) * frame_time_s : 0.0; }
};

/// Parses BVH text. `source` names the input in error messages (usually the file path); a value
/// beyond the limits above is an error naming the line, the joint or frame, and the value.
[[nodiscard]] Bvh parse_bvh(std::string_view text, std::string_view source);

/// Reads and parses a file; errors name the path.
[[nodiscard]] Bvh load_bvh(const std::string& path);

/// Removes trailing frames identical to the frame before them (motion capture exports often
/// repeat the last pose; data/third_party/mocap/cmu-131/README.md) and returns how many were removed.
int trim_trailing_duplicate_frames(Bvh& bvh);

/// Local pose of one joint: rotation and origin in its parent's frame (file units).
struct BvhLocalPose {
  Eigen::Quaterniond R_ParentJoint = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_ParentJoint = Eigen::Vector3d::Zero();
};

/// Local poses of every joint at time t_s after the first frame, clamped to [0, duration_s()].
/// Between frames the rotation is slerped and the position interpolated linearly, so bone
/// lengths stay exact at any time. `poses` is resized to joints.size().
void bvh_local_poses(const Bvh& bvh, double t_s, std::vector<BvhLocalPose>& poses);

/// Local poses of every joint in frame f (0 <= f < num_frames).
void bvh_frame_local_poses(const Bvh& bvh, int f, std::vector<BvhLocalPose>& poses);

/// Forward kinematics: every joint's pose in the BVH world frame W from its local poses.
/// `X_WorldJoint` is resized to joints.size().
void bvh_forward_kinematics(const Bvh& bvh, std::span<const BvhLocalPose> poses, std::vector<Eigen::Isometry3d>& X_WorldJoint);

}  // namespace dynzone::perception
