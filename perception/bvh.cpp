#include "perception/bvh.hpp"

#include "perception/event_log.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <numbers>
#include <sstream>
#include <unordered_set>

namespace dynzone::perception {
namespace {

constexpr int kMaxJoints = 10000;

// Whitespace tokenizer that knows the line of every token.
class Lexer {
 public:
  Lexer(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  // Next token, or an empty view at the end; token_line() is its line.
  std::string_view next() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    token_line_ = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view expect_token(std::string_view what) {
    const std::string_view t = next();
    if (t.empty()) fail(token_line_, "file ends where " + std::string(what) + " was expected");
    return t;
  }
  void expect(std::string_view keyword) {
    const std::string_view t = next();
    if (t != keyword)
      fail(token_line_, "expected '" + std::string(keyword) + "', found " + (t.empty() ? "end of file" : "'" + std::string(t) + "'"));
  }
  double number(std::string_view what) { return parse_number(expect_token(what), token_line_, what); }
  int integer(std::string_view what) {
    const std::string_view t = expect_token(what);
    int v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size())
      fail(token_line_, std::string(what) + " '" + std::string(t) + "' is not an integer");
    return v;
  }
  double parse_number(std::string_view t, int line, std::string_view what) const {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
      fail(line, std::string(what) + " '" + std::string(t) + "' is not a finite number");
    return v;
  }

  // The rest of the current line (after the last token), then one whole line per call.
  bool next_line(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    token_line_ = line_;
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    if (end != std::string_view::npos) ++line_;
    return true;
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw std::runtime_error(std::string(source_) + ":" + std::to_string(line) + ": " + what);
  }
  int token_line() const { return token_line_; }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

 private:
  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int token_line_ = 1;
};

bool parse_channel(std::string_view name, BvhChannel& c) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition}, {"Zposition", BvhChannel::kZposition},
      {"Xrotation", BvhChannel::kXrotation}, {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [n, v] : kNames)
    if (n == name) {
      c = v;
      return true;
    }
  return false;
}

Eigen::Vector3d read_offset(Lexer& lex, const std::string& joint) {
  lex.expect("OFFSET");
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p[i] = lex.number("OFFSET of '" + joint + "'");
  if (p.stableNorm() > kBvhMaxOffset) {
    std::ostringstream text;
    text << "OFFSET of '" << joint << "' (" << p.x() << " " << p.y() << " " << p.z() << ") is longer than the plausible " << kBvhMaxOffset
         << " units";
    lex.fail(lex.token_line(), text.str());
  }
  return p;
}

void parse_hierarchy(Lexer& lex, Bvh& bvh) {
  lex.expect("HIERARCHY");
  lex.expect("ROOT");
  std::unordered_set<std::string> names;
  std::vector<int> open;  // joints whose '}' has not been read, innermost last
  std::string_view keyword = "ROOT";
  while (true) {
    if (keyword == "ROOT" || keyword == "JOINT") {
      const int line = lex.token_line();
      BvhJoint j;
      j.name = std::string(lex.expect_token("a joint name"));
      j.parent = open.empty() ? -1 : open.back();
      j.line = line;
      if (!names.insert(j.name).second) lex.fail(line, "joint name '" + j.name + "' is used twice");
      if (bvh.joints.size() >= kMaxJoints) lex.fail(line, "more than " + std::to_string(kMaxJoints) + " joints");
      lex.expect("{");
      j.offset = read_offset(lex, j.name);
      if (lex.next() != "CHANNELS")
        lex.fail(lex.token_line(), "joint '" + j.name + "' (line " + std::to_string(line) + ") has no CHANNELS");
      const int n = lex.integer("CHANNELS count of '" + j.name + "'");
      if (n < 0 || n > 6) lex.fail(lex.token_line(), "joint '" + j.name + "' has " + std::to_string(n) + " channels; 0 to 6 allowed");
      unsigned seen = 0;
      for (int c = 0; c < n; ++c) {
        const std::string_view t = lex.expect_token("a channel name");
        BvhChannel ch{};
        if (!parse_channel(t, ch))
          lex.fail(lex.token_line(),
                   "joint '" + j.name + "': '" + std::string(t) + "' is not a channel name (CHANNELS declares " + std::to_string(n) + ")");
        if (seen & (1u << static_cast<unsigned>(ch)))
          lex.fail(lex.token_line(), "joint '" + j.name + "': channel " + std::string(t) + " listed twice");
        seen |= 1u << static_cast<unsigned>(ch);
        j.channels.push_back(ch);
      }
      j.first_channel = bvh.num_channels;
      bvh.num_channels += n;
      open.push_back(static_cast<int>(bvh.joints.size()));
      bvh.joints.push_back(std::move(j));
    } else if (keyword == "End") {
      const int line = lex.token_line();
      lex.expect("Site");
      if (open.empty()) lex.fail(line, "End Site outside a joint");
      BvhJoint j;
      j.parent = open.back();
      j.name = bvh.joints[static_cast<std::size_t>(j.parent)].name + "_End";
      j.end_site = true;
      j.line = line;
      j.first_channel = bvh.num_channels;
      if (bvh.joints.size() >= kMaxJoints) lex.fail(line, "more than " + std::to_string(kMaxJoints) + " joints");
      lex.expect("{");
      j.offset = read_offset(lex, j.name);
      lex.expect("}");
      bvh.joints.push_back(std::move(j));
    } else if (keyword == "}") {
      open.pop_back();
      if (open.empty()) break;
    } else if (keyword.empty()) {
      lex.fail(lex.token_line(), "file ends inside the HIERARCHY (a '}' is missing)");
    } else {
      lex.fail(lex.token_line(), "unexpected '" + std::string(keyword) + "' in the HIERARCHY (JOINT, End Site or '}' expected)");
    }
    keyword = lex.next();
  }
  if (bvh.num_channels == 0) lex.fail(lex.token_line(), "the hierarchy declares no channels");
}

void parse_motion(Lexer& lex, Bvh& bvh) {
  const std::string_view motion = lex.next();
  if (motion == "ROOT") lex.fail(lex.token_line(), "a second ROOT is not supported");
  if (motion != "MOTION") lex.fail(lex.token_line(), "expected 'MOTION', found '" + std::string(motion) + "'");
  lex.expect("Frames:");
  const int frames_line = lex.token_line();
  const int declared = lex.integer("Frames:");
  if (declared < 1) lex.fail(frames_line, "Frames: " + std::to_string(declared) + " must be >= 1");
  lex.expect("Frame");
  lex.expect("Time:");
  bvh.frame_time_s = lex.number("Frame Time:");
  if (!(bvh.frame_time_s > 0.0 && bvh.frame_time_s <= kBvhMaxFrameTime_s)) {
    std::ostringstream text;
    text << "Frame Time: " << bvh.frame_time_s << " s must lie in (0, " << kBvhMaxFrameTime_s << "] s";
    lex.fail(lex.token_line(), text.str());
  }

  std::string_view line;
  lex.next_line(line);  // rest of the "Frame Time:" line
  if (line.find_first_not_of(" \t\r") != std::string_view::npos)
    lex.fail(lex.token_line(), "unexpected text after Frame Time: '" + std::string(line) + "'");
  int frames = 0;
  int last_line = lex.token_line();
  while (lex.next_line(line)) {
    const int at = lex.token_line();
    std::size_t p = 0;
    int count = 0;
    while (true) {
      while (p < line.size() && Lexer::is_space(line[p])) ++p;
      if (p >= line.size()) break;
      std::size_t e = p;
      while (e < line.size() && !Lexer::is_space(line[e])) ++e;
      if (count == 0 && frames == declared)
        lex.fail(at, "more frames than 'Frames: " + std::to_string(declared) + "' (line " + std::to_string(frames_line) + ") declares");
      if (count >= bvh.num_channels)
        lex.fail(at, "frame " + std::to_string(frames + 1) + " has more than the " + std::to_string(bvh.num_channels) +
                         " values the hierarchy declares");
      bvh.values.push_back(
          lex.parse_number(line.substr(p, e - p), at, "value " + std::to_string(count + 1) + " of frame " + std::to_string(frames + 1)));
      if (std::abs(bvh.values.back()) > kBvhMaxChannelValue)
        lex.fail(at, "value " + std::to_string(count + 1) + " of frame " + std::to_string(frames + 1) + " '" +
                         std::string(line.substr(p, e - p)) + "' exceeds the plausible " +
                         std::to_string(static_cast<long long>(kBvhMaxChannelValue)));
      ++count;
      p = e;
    }
    if (count == 0) continue;  // blank line
    if (count != bvh.num_channels)
      lex.fail(at, "frame " + std::to_string(frames + 1) + " has " + std::to_string(count) + " values; the hierarchy declares " +
                       std::to_string(bvh.num_channels) + " channels");
    ++frames;
    last_line = at;
  }
  if (frames != declared)
    lex.fail(last_line, "'Frames: " + std::to_string(declared) + "' (line " + std::to_string(frames_line) +
                            ") but the motion data ends after " + std::to_string(frames) + " frames");
  bvh.num_frames = frames;
}

BvhLocalPose joint_local_pose(const BvhJoint& joint, std::span<const double> frame) {
  BvhLocalPose pose;
  pose.p_ParentJoint = joint.offset;
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    const double x = frame[static_cast<std::size_t>(joint.first_channel) + c];
    const BvhChannel ch = joint.channels[c];
    if (ch <= BvhChannel::kZposition) {
      pose.p_ParentJoint[static_cast<int>(ch)] += x;
    } else {
      const int axis = static_cast<int>(ch) - static_cast<int>(BvhChannel::kXrotation);
      pose.R_ParentJoint = pose.R_ParentJoint * Eigen::AngleAxisd(x * std::numbers::pi / 180.0, Eigen::Vector3d::Unit(axis));
    }
  }
  return pose;
}

}  // namespace

int Bvh::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Bvh parse_bvh(std::string_view text, std::string_view source) {
  Lexer lex(text, source);
  Bvh bvh;
  parse_hierarchy(lex, bvh);
  parse_motion(lex, bvh);
  return bvh;
}

Bvh load_bvh(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_bvh(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

int trim_trailing_duplicate_frames(Bvh& bvh) {
  const auto n = static_cast<std::size_t>(bvh.num_channels);
  int removed = 0;
  while (bvh.num_frames > 1) {
    const double* last = bvh.values.data() + static_cast<std::size_t>(bvh.num_frames - 1) * n;
    if (!std::equal(last, last + n, last - n)) break;
    --bvh.num_frames;
    ++removed;
  }
  bvh.values.resize(static_cast<std::size_t>(bvh.num_frames) * n);
  return removed;
}

void bvh_frame_local_poses(const Bvh& bvh, int f, std::vector<BvhLocalPose>& poses) {
  const std::span<const double> v = bvh.frame(f);
  poses.resize(bvh.joints.size());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) poses[j] = joint_local_pose(bvh.joints[j], v);
}

void bvh_local_poses(const Bvh& bvh, double t_s, std::vector<BvhLocalPose>& poses) {
  const double u = std::clamp(t_s / bvh.frame_time_s, 0.0, static_cast<double>(bvh.num_frames - 1));
  const int f0 = std::min(static_cast<int>(std::floor(u)), std::max(bvh.num_frames - 2, 0));
  const double a = u - f0;
  if (a == 0.0 || bvh.num_frames < 2) return bvh_frame_local_poses(bvh, f0, poses);
  const std::span<const double> v0 = bvh.frame(f0), v1 = bvh.frame(f0 + 1);
  poses.resize(bvh.joints.size());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhLocalPose p0 = joint_local_pose(bvh.joints[j], v0), p1 = joint_local_pose(bvh.joints[j], v1);
    poses[j].R_ParentJoint = p0.R_ParentJoint.slerp(a, p1.R_ParentJoint);
    poses[j].p_ParentJoint = (1.0 - a) * p0.p_ParentJoint + a * p1.p_ParentJoint;
  }
}

void bvh_forward_kinematics(const Bvh& bvh, std::span<const BvhLocalPose> poses, std::vector<Eigen::Isometry3d>& X_WorldJoint) {
  X_WorldJoint.resize(bvh.joints.size());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    Eigen::Isometry3d X_ParentJoint = Eigen::Isometry3d::Identity();
    X_ParentJoint.linear() = poses[j].R_ParentJoint.toRotationMatrix();
    X_ParentJoint.translation() = poses[j].p_ParentJoint;
    const int parent = bvh.joints[j].parent;
    X_WorldJoint[j] = parent < 0 ? X_ParentJoint : X_WorldJoint[static_cast<std::size_t>(parent)] * X_ParentJoint;
  }
}

}  // namespace dynzone::perception
