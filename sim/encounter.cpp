#include "sim/encounter.hpp"

#include "perception/skeleton_check.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dynzone::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using perception::Coco18;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Quintic smoothstep on [0, 1], clamped outside; its peak rate is 1.875.
double smoothstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
constexpr double kSmoothstepPeakRate = 1.875;

// The scripted skeleton (H frame: x forward, y left, z up; metres). The arm swings in its
// sagittal plane: reach 0 is the working posture, 1 the arm stretched out level.
constexpr double kUpperArm_m = 0.30;       // shoulder → elbow keypoint
constexpr double kElbowWrist_m = 0.25;     // elbow → wrist keypoint
constexpr double kShoulderHalf_m = 0.215;  // half the biacromial breadth
constexpr double kFlexionRest_rad = 0.20, kFlexionReach_rad = 1.45;
constexpr double kElbowRest_rad = 0.50, kElbowReach_rad = 0.05;
// Bounds for speed_bound_mps: the farthest capsule point from the shoulder (the forearm capsule
// reaches elbow_fingertip_m beyond the elbow) and from the chest axis (shoulder + arm).
constexpr double kArmReach_m = kUpperArm_m + 0.51;
constexpr double kBodyRadius_m = kShoulderHalf_m + kArmReach_m;
constexpr double kReachRate_m = kArmReach_m * (kFlexionReach_rad - kFlexionRest_rad) + 0.51 * (kElbowRest_rad - kElbowReach_rad);

double heading_to_base(const Eigen::Vector2d& p) { return std::atan2(-p.y(), -p.x()); }

/// splitmix64: a counter-based generator, so late cycle n needs no state.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double unit(std::uint64_t x) { return static_cast<double>(mix(x) >> 11) * 0x1.0p-53; }

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(mix(seed ^ 0x656E636F756E7465ull)) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  Eigen::Vector3d in_ball(double radius) {
    for (;;) {
      const Eigen::Vector3d v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      if (v.squaredNorm() <= 1.0) return radius * v;
    }
  }

 private:
  std::mt19937_64 rng_;
};

/// Builds a script key by key, timing each motion from its speed bound.
class ScriptBuilder {
 public:
  explicit ScriptBuilder(const ScriptPose& start) { keys_.push_back({0.0, start}); }
  void wait(double duration_s) { keys_.push_back({keys_.back().t_s + duration_s, keys_.back().pose}); }
  void move_to(ScriptPose to, double speed_mps) {
    const ScriptPose& from = keys_.back().pose;
    // Unwrap the heading so the person turns the short way.
    to.heading_rad = from.heading_rad + std::remainder(to.heading_rad - from.heading_rad, 2.0 * kPi);
    const double duration = std::max(0.05, ScriptedPerson::duration_for_s(from, to, speed_mps));
    keys_.push_back({keys_.back().t_s + duration, to});
  }
  void walk_to(const Eigen::Vector2d& p, double speed_mps) {
    ScriptPose to = keys_.back().pose;
    to.p_Base_m = p;
    to.heading_rad = heading_to_base(p);
    to.reach_left = to.reach_right = 0.0;
    move_to(to, speed_mps);
  }
  /// Stand, perhaps reaching towards the base with one or both arms.
  void stand_and_reach(Draw& d) {
    wait(d.uniform(0.2, 1.5));
    if (!d.chance(0.6)) {
      wait(d.uniform(0.3, 1.5));
      return;
    }
    ScriptPose reach = keys_.back().pose;
    const double r = d.uniform(0.5, 1.0);
    const int arms = d.integer(0, 2);  // 0 left, 1 right, 2 both
    if (arms != 1) reach.reach_left = r;
    if (arms != 0) reach.reach_right = r;
    const double speed = d.uniform(0.5, 1.4);
    const ScriptPose rest = keys_.back().pose;
    move_to(reach, speed);
    wait(d.uniform(0.3, 1.5));
    move_to(rest, speed);
    wait(d.uniform(0.2, 1.0));
  }
  double now_s() const { return keys_.back().t_s; }
  std::vector<ScriptedPerson::Key> keys() const { return keys_; }

 private:
  std::vector<ScriptedPerson::Key> keys_;
};

Eigen::Vector2d at_bearing(double distance_m, double bearing_rad) {
  return distance_m * Eigen::Vector2d(std::cos(bearing_rad), std::sin(bearing_rad));
}

bool inside(const std::vector<TrackerFaults::Span>& spans, double t_s) {
  return std::any_of(spans.begin(), spans.end(), [t_s](const TrackerFaults::Span& s) { return t_s >= s.begin_s && t_s < s.end_s; });
}

/// The largest distance an end point of the person's capsules moved between two instants.
double max_end_point_shift_m(const perception::PersonCapsules& a, const perception::PersonCapsules& b) {
  double m = 0.0;
  for (int c = 0; c < perception::kNumHumanCapsules; ++c)
    m = std::max({m, (a.capsules[c].axis.a_m - b.capsules[c].axis.a_m).norm(), (a.capsules[c].axis.b_m - b.capsules[c].axis.b_m).norm()});
  return m;
}

perception::PersonCapsules truth_capsules(const ScriptedPerson& person, double t_s, const perception::HumanBodyParams& body) {
  perception::PersonCapsules c;
  (void)perception::human_capsules_from_skeleton(person.skeleton(t_s, 1), body, c);  // every keypoint present: always placeable
  return c;
}

constexpr std::int64_t kLogEpoch_us = 1'000'000'000'000'000;  // a plausible log time (2001)

}  // namespace

// --- the scripted person -------------------------------------------------------------------------

ScriptedPerson::ScriptedPerson(std::vector<Key> keys) : keys_(std::move(keys)) {
  if (keys_.empty()) throw std::invalid_argument("a scripted person needs at least one key pose");
  for (size_t i = 0; i < keys_.size(); ++i) {
    const Key& k = keys_[i];
    if (!std::isfinite(k.t_s) || !k.pose.p_Base_m.allFinite() || !std::isfinite(k.pose.heading_rad) || !std::isfinite(k.pose.reach_left) ||
        !std::isfinite(k.pose.reach_right))
      throw std::invalid_argument("key pose " + std::to_string(i) + " is not finite");
    if (i > 0 && !(k.t_s > keys_[i - 1].t_s))
      throw std::invalid_argument("key pose " + std::to_string(i) + " at " + num(k.t_s) + " s does not follow " + num(keys_[i - 1].t_s) +
                                  " s");
  }
}

ScriptPose ScriptedPerson::pose(double t_s) const {
  if (t_s <= keys_.front().t_s) return keys_.front().pose;
  if (t_s >= keys_.back().t_s) return keys_.back().pose;
  const auto next = std::upper_bound(keys_.begin(), keys_.end(), t_s, [](double t, const Key& k) { return t < k.t_s; });
  const Key& b = *next;
  const Key& a = *(next - 1);
  const double s = smoothstep((t_s - a.t_s) / (b.t_s - a.t_s));
  ScriptPose p;
  p.p_Base_m = a.pose.p_Base_m + s * (b.pose.p_Base_m - a.pose.p_Base_m);
  p.heading_rad = a.pose.heading_rad + s * (b.pose.heading_rad - a.pose.heading_rad);
  p.reach_left = a.pose.reach_left + s * (b.pose.reach_left - a.pose.reach_left);
  p.reach_right = a.pose.reach_right + s * (b.pose.reach_right - a.pose.reach_right);
  return p;
}

perception::Skeleton ScriptedPerson::skeleton(double t_s, std::int32_t body_id) const {
  const ScriptPose p = pose(t_s);
  const Eigen::Rotation2Dd R(p.heading_rad);
  perception::Skeleton s;
  s.body_id = body_id;
  auto place = [&](const Eigen::Vector3d& h) {
    const Eigen::Vector2d xy = p.p_Base_m + R * h.head<2>();
    return Eigen::Vector3d(xy.x(), xy.y(), h.z());
  };
  auto set = [&](Coco18 k, const Eigen::Vector3d& h) {
    s.p_m[perception::index(k)] = place(h);
    s.confidence[perception::index(k)] = 1.0;
  };
  set(Coco18::kNeck, {0.0, 0.0, 1.50});
  set(Coco18::kNose, {0.10, 0.0, 1.62});
  set(Coco18::kRightEye, {0.08, -0.035, 1.66});
  set(Coco18::kLeftEye, {0.08, 0.035, 1.66});
  set(Coco18::kRightEar, {0.0, -0.075, 1.62});
  set(Coco18::kLeftEar, {0.0, 0.075, 1.62});
  set(Coco18::kRightHip, {0.0, -0.10, 0.95});
  set(Coco18::kLeftHip, {0.0, 0.10, 0.95});
  set(Coco18::kRightKnee, {0.02, -0.10, 0.50});
  set(Coco18::kLeftKnee, {0.02, 0.10, 0.50});
  set(Coco18::kRightAnkle, {0.0, -0.10, 0.08});
  set(Coco18::kLeftAnkle, {0.0, 0.10, 0.08});
  auto arm = [&](double side, double reach, Coco18 shoulder, Coco18 elbow, Coco18 wrist) {
    const double flexion = kFlexionRest_rad + reach * (kFlexionReach_rad - kFlexionRest_rad);
    const double bend = kElbowRest_rad + reach * (kElbowReach_rad - kElbowRest_rad);
    const Eigen::Vector3d S(0.0, side * kShoulderHalf_m, 1.45);
    const Eigen::Vector3d E = S + kUpperArm_m * Eigen::Vector3d(std::sin(flexion), 0.0, -std::cos(flexion));
    const Eigen::Vector3d W = E + kElbowWrist_m * Eigen::Vector3d(std::sin(flexion + bend), 0.0, -std::cos(flexion + bend));
    set(shoulder, S);
    set(elbow, E);
    set(wrist, W);
  };
  arm(1.0, p.reach_left, Coco18::kLeftShoulder, Coco18::kLeftElbow, Coco18::kLeftWrist);
  arm(-1.0, p.reach_right, Coco18::kRightShoulder, Coco18::kRightElbow, Coco18::kRightWrist);
  return s;
}

double ScriptedPerson::speed_bound_mps(const ScriptPose& from, const ScriptPose& to, double duration_s) {
  // Every point moves with the chest, turns with the heading about the chest axis (at most
  // kBodyRadius_m from it) and moves with its arm (at most kReachRate_m per unit of reach); each
  // follows the same smoothstep, so the speeds add up to at most its peak rate times the sum.
  const double shift = (to.p_Base_m - from.p_Base_m).norm() + kBodyRadius_m * std::abs(to.heading_rad - from.heading_rad) +
                       kReachRate_m * std::max(std::abs(to.reach_left - from.reach_left), std::abs(to.reach_right - from.reach_right));
  return kSmoothstepPeakRate * shift / duration_s;
}

double ScriptedPerson::duration_for_s(const ScriptPose& from, const ScriptPose& to, double speed_mps) {
  return speed_bound_mps(from, to, 1.0) / speed_mps;
}

double keypoint_noise_capsule_error_m(double noise_m) {
  if (!(noise_m >= 0.0) || !(2.0 * noise_m < kElbowWrist_m))
    throw std::invalid_argument("keypoint noise " + num(noise_m) + " m out of range");
  // The forearm's axis end T = E + L u, u = (W - E) / |W - E|, L = elbow_fingertip - radius. With
  // E and W moved by dE, dW (each at most n): dT = dE + L du, and to first order du is the part
  // of dW - dE across u over |W - E| (at least |EW| - 2n). So dT = dE_along + (1 - k) dE_across
  // + k dW_across with k = L / (|EW| - 2n): |dT| <= (max(1, |1 - k|) + k) n. Every other capsule
  // end moves by at most about n (the head's short axis turns a little: k of about 0.2).
  const perception::HumanBodyParams body;
  const double k = (body.elbow_fingertip_m - body.arm_radius_m) / (kElbowWrist_m - 2.0 * noise_m);
  return (std::max(1.0, std::abs(1.0 - k)) + k) * noise_m;
}

// --- the scene -------------------------------------------------------------------------------------

void EncounterParams::validate() const {
  if (num_waypoints < 1 || num_waypoints > 50)
    throw std::invalid_argument("encounter num_waypoints = " + std::to_string(num_waypoints) + " must be in [1, 50]");
  if (!(v_human_mps > 0.0) || !(v_human_mps <= 5.0))
    throw std::invalid_argument("encounter v_human_mps = " + num(v_human_mps) + " must be in (0, 5]");
  if (!(fast_one_in == 0.0 || fast_one_in >= 1.0) || !std::isfinite(fast_one_in))
    throw std::invalid_argument("encounter fast_one_in = " + num(fast_one_in) + " must be 0 or >= 1");
  if (!(after_script_s >= 1.0) || !(after_script_s <= 600.0))
    throw std::invalid_argument("encounter after_script_s = " + num(after_script_s) + " must be in [1, 600]");
}

EncounterScene make_encounter(const robot::Model& model, std::uint64_t seed, const EncounterParams& params) {
  params.validate();
  EncounterScene scene;
  scene.seed = seed;
  safety::TaskGeneratorParams task;
  task.num_waypoints = params.num_waypoints;
  const safety::GeneratedTask generated = safety::generate_random_task(model, seed, task);
  scene.waypoints = generated.waypoints;
  scene.t_wp_s = generated.t_wp_s;

  Draw d(seed);
  const double v_max = std::min(1.5, 0.95 * params.v_human_mps);  // below v_h with room for the grid's rounding
  const bool draw_fast = params.fast_one_in > 0.0 && d.chance(1.0 / params.fast_one_in);
  const double bearing = d.uniform(-kPi, kPi);
  ScriptPose start;
  start.p_Base_m = at_bearing(d.uniform(2.5, 3.5), bearing);
  start.heading_rad = heading_to_base(start.p_Base_m);
  ScriptBuilder b(start);
  b.wait(d.uniform(0.0, 1.0));
  const double fast_speed = d.uniform(1.9, 2.6);
  b.walk_to(at_bearing(d.uniform(0.35, 1.2), bearing + d.uniform(-0.5, 0.5)), draw_fast ? fast_speed : d.uniform(0.4, v_max));
  b.stand_and_reach(d);
  b.walk_to(at_bearing(d.uniform(1.3, 3.0), bearing + d.uniform(-1.0, 1.0)), d.uniform(0.4, v_max));
  b.wait(d.uniform(0.0, 1.5));
  const double bearing2 = bearing + d.uniform(-1.2, 1.2);
  b.walk_to(at_bearing(d.uniform(0.35, 1.2), bearing2), d.uniform(0.4, v_max));
  b.stand_and_reach(d);
  b.walk_to(at_bearing(d.uniform(3.5, 4.0), bearing2), d.uniform(0.4, v_max));
  scene.person = ScriptedPerson(b.keys());
  scene.script_end_s = b.now_s();
  scene.duration_s = scene.script_end_s + params.after_script_s;

  scene.has_bystander = d.chance(0.35);
  {
    ScriptPose p;
    p.p_Base_m = at_bearing(d.uniform(2.2, 3.5), bearing + kPi + d.uniform(-1.0, 1.0));
    p.heading_rad = heading_to_base(p.p_Base_m);
    scene.bystander = ScriptedPerson({{0.0, p}});
  }

  TrackerFaults& f = scene.faults;
  f.rate_hz = d.chance(0.3) ? 15.0 : 30.0;
  f.latency_s = d.uniform(0.0, 0.15);
  f.latency_jitter_s = d.chance(0.5) ? d.uniform(0.0, 0.01) : 0.0;
  f.noise_m = d.chance(0.5) ? d.uniform(0.002, 0.015) : 0.0;
  if (d.chance(0.4)) f.empty_one_in = std::array{3, 10, 30}[static_cast<size_t>(d.integer(0, 2))];
  if (d.chance(0.4))
    for (int i = d.integer(1, 3); i > 0; --i) {
      const double t = d.uniform(0.0, scene.script_end_s);
      f.dropouts.push_back({t, t + d.uniform(0.1, 1.0)});
    }
  if (d.chance(0.2))
    for (int i = d.integer(1, 2); i > 0; --i) {
      const double t = d.uniform(0.5, scene.script_end_s);
      f.silences.push_back({t, t + d.uniform(0.05, 0.5)});
    }
  f.swap_probability = scene.has_bystander && d.chance(0.6) ? d.uniform(0.02, 0.2) : 0.0;
  f.teleport_probability = d.chance(0.25) ? d.uniform(0.01, 0.1) : 0.0;
  f.nan_probability = d.chance(0.25) ? d.uniform(0.01, 0.1) : 0.0;
  f.missing_probability = d.chance(0.3) ? d.uniform(0.02, 0.2) : 0.0;
  if (d.chance(0.5)) {
    scene.late.probability = d.uniform(0.001, 0.05);
    scene.late.max_late_s = std::array{0.004, 0.009, 0.02}[static_cast<size_t>(d.integer(0, 2))];
  }
  scene.xi_m = f.noise_m > 0.0 ? keypoint_noise_capsule_error_m(f.noise_m) : 0.0;

  // The truth's fastest point, on the runner's 1 ms grid.
  const perception::HumanBodyParams body;
  perception::PersonCapsules before = truth_capsules(scene.person, 0.0, body);
  for (double t = 1e-3; t <= scene.script_end_s + 1e-3; t += 1e-3) {
    const perception::PersonCapsules now = truth_capsules(scene.person, t, body);
    scene.max_true_speed_mps = std::max(scene.max_true_speed_mps, max_end_point_shift_m(now, before) / 1e-3);
    before = now;
  }
  scene.fast = scene.max_true_speed_mps > params.v_human_mps;  // by the truth, not by the draw
  return scene;
}

std::string encounter_json(const EncounterScene& scene) {
  const TrackerFaults& f = scene.faults;
  nlohmann::ordered_json j;
  j["seed"] = scene.seed;
  j["fast"] = scene.fast;
  j["max_true_speed_mps"] = scene.max_true_speed_mps;
  j["script_end_s"] = scene.script_end_s;
  j["bystander"] = scene.has_bystander;
  j["rate_hz"] = f.rate_hz;
  j["latency_s"] = f.latency_s;
  j["latency_jitter_s"] = f.latency_jitter_s;
  j["noise_m"] = f.noise_m;
  j["xi_m"] = scene.xi_m;
  j["empty_one_in"] = f.empty_one_in;
  double dropout_s = 0.0, silence_s = 0.0;
  for (const TrackerFaults::Span& s : f.dropouts) dropout_s += s.end_s - s.begin_s;
  for (const TrackerFaults::Span& s : f.silences) silence_s += s.end_s - s.begin_s;
  j["dropouts"] = f.dropouts.size();
  j["dropout_s"] = dropout_s;
  j["silences"] = f.silences.size();
  j["silence_s"] = silence_s;
  j["swap_probability"] = f.swap_probability;
  j["teleport_probability"] = f.teleport_probability;
  j["nan_probability"] = f.nan_probability;
  j["missing_probability"] = f.missing_probability;
  j["late_cycle_probability"] = scene.late.probability;
  j["late_cycle_max_s"] = scene.late.max_late_s;
  return j.dump();
}

double late_cycle_s(const EncounterScene& scene, long cycle) {
  const std::uint64_t key = mix(scene.seed) ^ (static_cast<std::uint64_t>(cycle) * 0xD1B54A32D192ED03ull);
  if (!(unit(key) < scene.late.probability)) return 0.0;
  return std::round(unit(key + 1) * scene.late.max_late_s * 1e3) * 1e-3;  // whole control steps
}

TrackerOutput tracker_output(const EncounterScene& scene) {
  const TrackerFaults& f = scene.faults;
  Draw d(scene.seed ^ 0x747261636B6572ull);
  TrackerOutput out;
  const perception::SkeletonLimits limits;
  std::int32_t person_id = 1, bystander_id = 2;
  bool was_dropped = false;
  const long n = static_cast<long>(std::floor(scene.duration_s * f.rate_hz));
  for (long i = 0; i <= n; ++i) {
    const double arrival_s = static_cast<double>(i) / f.rate_hz;
    // Session time 0 is the first list's arrival: it is always published and valid.
    const bool first = i == 0;
    if (!first && inside(f.silences, arrival_s)) continue;
    const double capture_s = arrival_s - f.latency_s - d.uniform(0.0, f.latency_jitter_s);
    perception::SessionSkeletons e;
    e.log_utime_us = kLogEpoch_us + std::llround(1e6 * arrival_s);
    e.list.utime_us = e.log_utime_us;
    e.list.capture_utime_us = kLogEpoch_us + std::llround(1e6 * capture_s);
    e.list.frame_id = std::string(perception::kBaseFrameId);
    const bool empty = f.empty_one_in > 0 && d.chance(1.0 / f.empty_one_in);
    const bool dropped = inside(f.dropouts, capture_s);
    if (was_dropped && !dropped) ++person_id;  // reacquired under a new identity
    was_dropped = dropped;
    if (f.swap_probability > 0.0 && d.chance(f.swap_probability)) std::swap(person_id, bystander_id);
    if (!empty && !dropped) {
      perception::Skeleton s = scene.person.skeleton(capture_s, person_id);
      if (f.teleport_probability > 0.0 && d.chance(f.teleport_probability)) {
        const Eigen::Vector2d shift = at_bearing(d.uniform(2.5, 4.0), d.uniform(-kPi, kPi)) - scene.person.pose(capture_s).p_Base_m;
        for (Eigen::Vector3d& p : s.p_m) p.head<2>() += shift;
      }
      for (int k = 0; k < perception::kNumCoco18; ++k) {
        if (f.noise_m > 0.0) s.p_m[k] += d.in_ball(f.noise_m);
        if (f.missing_probability > 0.0 && d.chance(f.missing_probability)) s.confidence[k] = 0.0;
      }
      e.list.bodies.push_back(s);
    }
    if (!empty && scene.has_bystander) {
      perception::Skeleton s = scene.bystander.skeleton(capture_s, bystander_id);
      for (Eigen::Vector3d& p : s.p_m)
        if (f.noise_m > 0.0) p += d.in_ball(f.noise_m);
      e.list.bodies.push_back(s);
    }
    if (e.list.bodies.size() > 1 && d.chance(0.5)) std::swap(e.list.bodies.front(), e.list.bodies.back());
    if (!first && !e.list.bodies.empty() && f.nan_probability > 0.0 && d.chance(f.nan_probability)) {
      perception::Skeleton& s = e.list.bodies[static_cast<size_t>(d.integer(0, static_cast<int>(e.list.bodies.size()) - 1))];
      const int k = d.integer(0, perception::kNumCoco18 - 1);
      s.p_m[k].x() = std::numeric_limits<double>::quiet_NaN();
      s.confidence[k] = 1.0;
    }
    ++out.lists_published;
    if (!perception::check_skeletons(e.list, limits).ok()) {
      ++out.lists_rejected;
      continue;
    }
    out.lists_without_person += empty || dropped;
    out.session.skeletons.push_back(std::move(e));
  }
  return out;
}

// --- the human source and the run -----------------------------------------------------------------

EncounterHuman::EncounterHuman(const EncounterScene& scene, const perception::SkeletonSession& lists)
    : scene_(scene), faulty_(lists, [] {
        perception::RecordedHumanParams p;
        p.loop = false;
        return p;
      }()) {}

double EncounterHuman::end_time_s() const { return std::min(faulty_.end_time_s(), scene_.duration_s); }

void EncounterHuman::observe(double t_s, perception::HumanObservation& out) {
  faulty_.observe(t_s, out);
  const perception::PersonCapsules person = truth_capsules(scene_.person, t_s, body_);
  out.sighted.count = 0;
  for (const Capsule& c : person.capsules) out.sighted.capsules[out.sighted.count++] = c;
  if (scene_.has_bystander) {
    const perception::PersonCapsules other = truth_capsules(scene_.bystander, t_s, body_);
    for (const Capsule& c : other.capsules) out.sighted.capsules[out.sighted.count++] = c;
  }
  perception::PersonCapsules before = person;
  if (previous_t_s_ >= 0.0 && t_s > previous_t_s_) {
    for (int c = 0; c < perception::kNumHumanCapsules; ++c) before.capsules[c] = previous_truth_.capsules[c];
    out.true_speed_mps = max_end_point_shift_m(person, before) / (t_s - previous_t_s_);
  } else {
    out.true_speed_mps = 0.0;
  }
  for (int c = 0; c < perception::kNumHumanCapsules; ++c) previous_truth_.capsules[c] = person.capsules[c];
  previous_t_s_ = t_s;
}

SimConfig encounter_config(const EncounterScene& scene, safety::Approach approach, robot::StopEnd stop_end) {
  SimConfig c;
  c.supervisor.approach = approach;
  c.supervisor.stop_time.stop_end = stop_end;
  c.supervisor.separation.directed_speed = safety::default_directed_speed(approach);
  c.supervisor.separation.xi_m = scene.xi_m;
  c.supervisor.late_allowance_s = 0.010;
  c.supervisor.deadline = safety::DeadlineRule::kLateness;
  c.supervisor.deadline_s = c.supervisor.separation.t_reaction_s;
  c.max_time_s = scene.duration_s + 1.0;  // the tracker's lists end first
  return c;
}

session::SessionResult run_encounter(const robot::Model& model, const EncounterScene& scene, const SimConfig& config) {
  const TrackerOutput lists = tracker_output(scene);
  EncounterHuman human(scene, lists.session);
  const robot::WaypointTrajectory task(scene.waypoints, scene.t_wp_s);
  session::SessionOptions options;
  options.cycle_lateness_s = [&scene](long cycle) { return late_cycle_s(scene, cycle); };
  return session::run_session(model, task, config, human, options);
}

}  // namespace dynzone::sim
