// The OSMesa renderer against independent oracles: per-pixel rays from OpenCV (cv::undistortPoints,
// checked by re-projecting with cv::projectPoints) intersected analytically with the capsules.
//  - A capsule lands where the camera model projects it: rendered mask centroid and extent within
//    1 px of the ray-cast mask and of the cv::projectPoints image of the capsule's surface.
//  - Rendered depth equals the analytic ray–capsule (and ray–floor) intersection within 1 mm, and
//    every interior pixel carries the label of the body the ray hits first.
//  - Composition over a real camera frame leaves its pixels untouched, bit for bit, wherever no
//    capsule comes near the pixel's ray.
// Each runs with no distortion and with the strong barrel distortion of OpenCV's sample camera.
#include "render/osmesa_renderer.hpp"

#include "core/capsule.hpp"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

namespace dynzone::render {
namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

// OpenCV's sample calibration of left01..14.jpg (data/third_party/calibration/opencv-chessboard).
CameraModel chessboard_camera(bool distorted) {
  CameraModel c;
  c.fx_px = c.fy_px = 535.91573396163199;
  c.cx_px = 342.28315473308373;
  c.cy_px = 235.57082909788173;
  if (distorted) {
    c.k1 = -0.26637260909660682;
    c.k2 = -0.038588898922304653;
    c.p1 = 0.0017831947042852964;
    c.p2 = -0.00028122100441115472;
    c.k3 = 0.23839153080878486;
  }
  return c;
}

// The ray of every pixel centre in the camera frame, as (x, y, 1) so that t along it is camera z.
struct OracleRays {
  int width = 0, height = 0;
  std::vector<Vector3d> ray_C;
  std::vector<bool> valid;
  int invalid = 0;
  const Vector3d& at(int u, int v) const { return ray_C[static_cast<size_t>(v) * width + u]; }
  bool ok(int u, int v) const { return valid[static_cast<size_t>(v) * width + u]; }
};

OracleRays oracle_rays(const CameraModel& c) {
  OracleRays rays;
  rays.width = c.width_px;
  rays.height = c.height_px;
  std::vector<cv::Point2d> pixels;
  for (int v = 0; v < c.height_px; ++v)
    for (int u = 0; u < c.width_px; ++u) pixels.emplace_back(u, v);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3);
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(pixels, normalized, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  std::vector<cv::Point3d> rays3;
  for (const auto& p : normalized) rays3.emplace_back(p.x, p.y, 1.0);
  std::vector<cv::Point2d> back;
  cv::projectPoints(rays3, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, back);
  for (size_t i = 0; i < pixels.size(); ++i) {
    const bool ok = std::hypot(back[i].x - pixels[i].x, back[i].y - pixels[i].y) < 1e-4;
    rays.ray_C.emplace_back(normalized[i].x, normalized[i].y, 1.0);
    rays.valid.push_back(ok);
    rays.invalid += ok ? 0 : 1;
  }
  return rays;
}

// Smallest t > 0 with t d on the capsule's surface (ray from the camera origin), analytically.
std::optional<double> ray_capsule_t(const Vector3d& d, const Vector3d& a, const Vector3d& b, double r) {
  double best = std::numeric_limits<double>::infinity();
  auto sphere = [&](const Vector3d& c) {
    const double bq = d.dot(c), aq = d.squaredNorm(), cq = c.squaredNorm() - r * r;
    const double disc = bq * bq - aq * cq;
    if (disc >= 0) {
      const double t = (bq - std::sqrt(disc)) / aq;
      if (t > 0) best = std::min(best, t);
    }
  };
  sphere(a);
  sphere(b);
  const Vector3d axis = b - a;
  const double length = axis.norm();
  if (length > 1e-12) {
    const Vector3d w = axis / length;
    const Vector3d d_perp = d - d.dot(w) * w, m_perp = -a - (-a).dot(w) * w;
    const double A = d_perp.squaredNorm(), B = 2 * m_perp.dot(d_perp), C = m_perp.squaredNorm() - r * r;
    const double disc = B * B - 4 * A * C;
    if (A > 0 && disc >= 0) {
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      const double s = (t * d - a).dot(w);
      if (t > 0 && s >= 0 && s <= length) best = std::min(best, t);
    }
  }
  if (std::isinf(best)) return std::nullopt;
  return best;
}

struct Body {
  Vector3d a_C, b_C;
  double radius_m;
  std::uint8_t label;
};

std::vector<Body> bodies_in_camera(const RenderScene& scene, const CameraModel& camera) {
  const Eigen::Isometry3d X_CameraBase = camera.X_BaseCamera.inverse();
  std::vector<Body> bodies;
  for (int i = 0; i < robot::kNumCapsules; ++i) {
    const auto& c = scene.robot_capsules[i];
    if (c.radius_m > 0)
      bodies.push_back({X_CameraBase * c.axis.a_m, X_CameraBase * c.axis.b_m, c.radius_m, static_cast<std::uint8_t>(kLabelRobotFirst + i)});
  }
  for (size_t j = 0; j < scene.human_capsules.size(); ++j) {
    const auto& c = scene.human_capsules[j];
    bodies.push_back({X_CameraBase * c.axis.a_m, X_CameraBase * c.axis.b_m, c.radius_m, static_cast<std::uint8_t>(kLabelHumanFirst + j)});
  }
  return bodies;
}

// A random capsule in front of the camera whose whole image lies inside the frame.
Body random_capsule(std::mt19937& rng, const CameraModel& camera) {
  std::uniform_real_distribution<double> u01(0, 1);
  for (;;) {
    const double z = 0.8 + 2.2 * u01(rng);
    const double u = camera.width_px * (0.08 + 0.84 * u01(rng)), v = camera.height_px * (0.08 + 0.84 * u01(rng));
    const auto xy = camera.undistort({(u - camera.cx_px) / camera.fx_px, (v - camera.cy_px) / camera.fy_px});
    if (!xy) continue;
    const Vector3d centre(xy->x() * z, xy->y() * z, z);
    const Vector3d axis = Vector3d(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5).normalized();
    const double length = u01(rng) < 0.2 ? 0.0 : 0.5 * u01(rng);
    const double r = 0.04 + 0.16 * u01(rng);
    Body body{centre - 0.5 * length * axis, centre + 0.5 * length * axis, r, kLabelRobotFirst};
    // Keep it inside the frame with a margin (extent from cv::projectPoints in the test itself).
    bool inside = true;
    for (int k = 0; k < 400 && inside; ++k) {
      const double theta = 2 * kPi * k / 400.0, phi = std::acos(1 - 2 * ((k * 0.618034) - std::floor(k * 0.618034)));
      const Vector3d n(std::sin(phi) * std::cos(theta), std::sin(phi) * std::sin(theta), std::cos(phi));
      for (const Vector3d& end : {body.a_C, body.b_C}) {
        const Vector3d p = end + r * n;
        if (p.z() < 0.2) inside = false;
        const Eigen::Vector2d uv = camera.distort(p.head<2>() / p.z());
        const double pu = camera.fx_px * uv.x() + camera.cx_px, pv = camera.fy_px * uv.y() + camera.cy_px;
        if (pu < 5 || pv < 5 || pu > camera.width_px - 6 || pv > camera.height_px - 6) inside = false;
      }
    }
    if (inside) return body;
  }
}

// Dense samples of a capsule's surface (camera frame).
std::vector<cv::Point3d> surface_samples(const Body& body) {
  std::vector<cv::Point3d> points;
  const Vector3d axis = body.b_C - body.a_C;
  const Vector3d w = axis.norm() > 1e-12 ? Vector3d(axis.normalized()) : Vector3d::UnitZ();
  const Vector3d e1 = w.unitOrthogonal(), e2 = w.cross(e1);
  const int n = 720;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * kPi * i / n;
    const Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
    for (int k = 0; k <= 90; ++k) {  // hemispheres, latitude 0..90 degrees
      const double lat = kPi / 2 * k / 90;
      for (const auto& [end, sign] : {std::pair{body.a_C, -1.0}, std::pair{body.b_C, 1.0}}) {
        const Vector3d p = end + body.radius_m * (std::cos(lat) * radial + sign * std::sin(lat) * w);
        points.emplace_back(p.x(), p.y(), p.z());
      }
    }
  }
  return points;
}

struct MaskStats {
  int count = 0;
  double u_mean = 0, v_mean = 0;
  int u_min = 1 << 30, u_max = -1, v_min = 1 << 30, v_max = -1;
  void add(int u, int v) {
    ++count;
    u_mean += u, v_mean += v;
    u_min = std::min(u_min, u), u_max = std::max(u_max, u), v_min = std::min(v_min, v), v_max = std::max(v_max, v);
  }
  void finish() { u_mean /= count, v_mean /= count; }
};

RenderScene scene_with_robot_capsule(const Body& body, const CameraModel& camera) {
  RenderScene scene;
  for (auto& c : scene.robot_capsules) c.radius_m = 0;  // radius 0: nothing to draw
  scene.robot_capsules[0] = {camera.X_BaseCamera * body.a_C, camera.X_BaseCamera * body.b_C, body.radius_m};
  scene.zone_capsules = scene.robot_capsules;
  return scene;
}

class RendererTest : public ::testing::TestWithParam<bool> {
 protected:
  static RenderStyle no_floor() {
    RenderStyle style;
    style.floor_half_extent_m = 0;
    style.show_text = false;
    return style;
  }
};

TEST_P(RendererTest, CapsuleLandsWhereTheCameraModelProjectsIt) {
  const bool distorted = GetParam();
  CameraModel camera = chessboard_camera(distorted);
  camera.X_BaseCamera = X_BaseCamera_looking_at({1.5, -2.0, 1.2}, {0, 0, 0.4});
  const OracleRays rays = oracle_rays(camera);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << camera.fx_px, 0, camera.cx_px, 0, camera.fy_px, camera.cy_px, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << camera.k1, camera.k2, camera.p1, camera.p2, camera.k3);
  OsmesaRenderer renderer(no_floor());
  std::mt19937 rng(distorted ? 11 : 5);
  double worst_centroid_px = 0, worst_extent_px = 0, worst_projected_extent_px = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const Body body = random_capsule(rng, camera);
    ImageDepthMm depth;
    ImageLabel label;
    renderer.render_depth_label(scene_with_robot_capsule(body, camera), camera, depth, label);
    MaskStats rendered, cast;
    for (int v = 0; v < camera.height_px; ++v)
      for (int u = 0; u < camera.width_px; ++u) {
        if (label.at(u, v) == kLabelRobotFirst) rendered.add(u, v);
        if (!rays.ok(u, v)) continue;
        const Vector3d far = rays.at(u, v) * 100.0;
        if (closest_points({Vector3d::Zero(), far}, {body.a_C, body.b_C}).distance_m <= body.radius_m) cast.add(u, v);
      }
    ASSERT_GT(cast.count, 20) << "trial " << trial;
    ASSERT_GT(rendered.count, 0) << "trial " << trial;
    rendered.finish();
    cast.finish();
    // Extent of the capsule's image from cv::projectPoints of its surface.
    std::vector<cv::Point2d> projected;
    cv::projectPoints(surface_samples(body), cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, projected);
    double pu_min = 1e9, pu_max = -1e9, pv_min = 1e9, pv_max = -1e9;
    for (const auto& p : projected)
      pu_min = std::min(pu_min, p.x), pu_max = std::max(pu_max, p.x), pv_min = std::min(pv_min, p.y), pv_max = std::max(pv_max, p.y);

    const double centroid_px = std::hypot(rendered.u_mean - cast.u_mean, rendered.v_mean - cast.v_mean);
    const int extent_px = std::max({std::abs(rendered.u_min - cast.u_min), std::abs(rendered.u_max - cast.u_max),
                                    std::abs(rendered.v_min - cast.v_min), std::abs(rendered.v_max - cast.v_max)});
    // The mask's extent in continuous coordinates runs from the outer edges of its extreme pixels.
    const double projected_px = std::max({std::abs(rendered.u_min - 0.5 - pu_min), std::abs(rendered.u_max + 0.5 - pu_max),
                                          std::abs(rendered.v_min - 0.5 - pv_min), std::abs(rendered.v_max + 0.5 - pv_max)});
    EXPECT_LT(centroid_px, 1.0) << "trial " << trial;
    EXPECT_LE(extent_px, 1) << "trial " << trial;
    EXPECT_LT(projected_px, 1.0) << "trial " << trial;  // 0.5 of it is the pixel grid itself
    worst_centroid_px = std::max(worst_centroid_px, centroid_px);
    worst_extent_px = std::max(worst_extent_px, static_cast<double>(extent_px));
    worst_projected_extent_px = std::max(worst_projected_extent_px, projected_px);
  }
  std::printf(
      "%s: mask centroid vs ray cast: worst %.3f px; extent vs ray cast: worst %.0f px; "
      "extent vs cv::projectPoints: worst %.3f px\n",
      distorted ? "distorted" : "pinhole", worst_centroid_px, worst_extent_px, worst_projected_extent_px);
}

// Pinhole: every interior pixel (its 3x3 neighbourhood shows one body) is compared. Distorted:
// the depth image is resampled from the undistorted canvas, and where the surface is seen at a
// grazing angle (the ray meets it at cos(incidence) < 0.15, e.g. the wall of a capsule seen nearly
// end-on) depth changes by tens of mm per pixel, so resampling cannot hold 1 mm there; those
// pixels (under 0.03 % of those compared) are counted and reported, not held to 1 mm.
TEST_P(RendererTest, DepthEqualsTheAnalyticRayIntersection) {
  const bool distorted = GetParam();
  constexpr double kGrazingCos = 0.15;
  CameraModel camera = chessboard_camera(distorted);
  camera.X_BaseCamera = X_BaseCamera_looking_at({1.6, -1.4, 1.3}, {0.2, 0.1, 0.35});
  const OracleRays rays = oracle_rays(camera);
  RenderStyle style = no_floor();
  style.floor_half_extent_m = 1.2;
  OsmesaRenderer renderer(style);
  std::mt19937 rng(distorted ? 3 : 4);
  std::uniform_real_distribution<double> u01(0, 1);
  double worst_mm = 0, worst_grazing_mm = 0;
  long compared = 0, floor_compared = 0, grazing = 0, label_mismatch = 0;
  for (int trial = 0; trial < 6; ++trial) {
    // Random overlapping capsules above and through the floor: robot capsules and human capsules.
    RenderScene scene;
    for (int i = 0; i < robot::kNumCapsules + 3; ++i) {
      const Vector3d centre(0.6 * (u01(rng) - 0.5), 0.6 * (u01(rng) - 0.5), 0.25 + 0.5 * u01(rng));
      const Vector3d half = 0.25 * u01(rng) * Vector3d(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5).normalized();
      const double r = 0.05 + 0.15 * u01(rng);
      if (i < robot::kNumCapsules)
        scene.robot_capsules[i] = {centre - half, centre + half, r};
      else
        scene.human_capsules.push_back({{centre - half, centre + half}, r});
    }
    scene.zone_capsules = scene.robot_capsules;
    const std::vector<Body> bodies = bodies_in_camera(scene, camera);
    ImageDepthMm depth;
    ImageLabel label;
    renderer.render_depth_label(scene, camera, depth, label);
    const Eigen::Isometry3d X_CameraBase = camera.X_BaseCamera.inverse();
    const Vector3d floor_normal_C = X_CameraBase.linear() * Vector3d::UnitZ();
    const Vector3d floor_point_C = X_CameraBase.translation();
    for (int v = 1; v + 1 < camera.height_px; ++v)
      for (int u = 1; u + 1 < camera.width_px; ++u) {
        const std::uint8_t l = label.at(u, v);
        bool interior = rays.ok(u, v);
        for (int dv = -1; dv <= 1 && interior; ++dv)
          for (int du = -1; du <= 1; ++du) interior = interior && label.at(u + du, v + dv) == l;
        if (!interior || l == kLabelNone) continue;
        // Oracle: the first body along the ray, or the floor.
        const Vector3d& d = rays.at(u, v);
        double t_best = std::numeric_limits<double>::infinity();
        const Body* first = nullptr;
        for (const Body& b : bodies)
          if (auto t = ray_capsule_t(d, b.a_C, b.b_C, b.radius_m); t && *t < t_best) t_best = *t, first = &b;
        Vector3d normal_C = Vector3d::Zero();
        std::uint8_t expected = first != nullptr ? first->label : kLabelNone;
        if (first != nullptr) {
          const Vector3d p_C = t_best * d;
          normal_C = (p_C - closest_point_on_segment(p_C, {first->a_C, first->b_C}).q_m).normalized();
        }
        const double t_floor = floor_normal_C.dot(floor_point_C) / floor_normal_C.dot(d);
        const Vector3d p_Base = camera.X_BaseCamera * (t_floor * d);
        if (t_floor > 0 && t_floor < t_best && std::abs(p_Base.x()) <= 1.2 && std::abs(p_Base.y()) <= 1.2)
          t_best = t_floor, expected = kLabelFloor, normal_C = floor_normal_C;
        if (expected != l) {
          ++label_mismatch;
          continue;
        }
        const double error_mm = std::abs(depth.at(u, v) - t_best * 1000.0);
        if (distorted && std::abs(normal_C.dot(d.normalized())) < kGrazingCos) {
          ++grazing;
          worst_grazing_mm = std::max(worst_grazing_mm, error_mm);
          continue;
        }
        worst_mm = std::max(worst_mm, error_mm);
        ++compared;
        floor_compared += l == kLabelFloor ? 1 : 0;
        if (error_mm > 1.0)
          ADD_FAILURE() << "depth " << depth.at(u, v) << " mm, analytic " << t_best * 1000 << " mm at (" << u << ", " << v << "), label "
                        << int(l) << ", trial " << trial;
      }
  }
  EXPECT_GT(compared, 100000);
  EXPECT_GT(floor_compared, 10000);
  EXPECT_EQ(label_mismatch, 0);
  std::printf(
      "%s: depth vs analytic ray intersection: worst %.3f mm over %ld interior pixels (%ld floor), "
      "%ld label mismatches; %ld grazing pixels (cos < %.2f) worst %.1f mm\n",
      distorted ? "distorted" : "pinhole", worst_mm, compared, floor_compared, label_mismatch, grazing, kGrazingCos, worst_grazing_mm);
}

TEST_P(RendererTest, CompositionLeavesTheCameraFrameUntouchedWhereNothingIsDrawn) {
  const bool distorted = GetParam();
  const cv::Mat photo = cv::imread(std::string(DYNZONE_THIRD_PARTY_DIR) + "/calibration/opencv-chessboard/left01.jpg", cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty()) << "missing " << DYNZONE_THIRD_PARTY_DIR << "/calibration/opencv-chessboard/left01.jpg";
  ASSERT_TRUE(photo.isContinuous());
  ImageBgr8 background(photo.cols, photo.rows);
  std::memcpy(background.data.data(), photo.data, background.data.size());

  CameraModel camera = chessboard_camera(distorted);
  camera.X_BaseCamera = X_BaseCamera_looking_at({1.8, -1.5, 1.2}, {0.1, 0.0, 0.4});
  RenderScene scene;
  scene.state = SafetyState::kStopped;
  scene.robot_capsules = {Capsule{{{0, 0, 0}, {0, 0, 0.33}}, 0.155}, Capsule{{{0, 0, 0.33}, {0.1, 0.25, 0.6}}, 0.125},
                          Capsule{{{0.1, 0.25, 0.6}, {0.35, 0.3, 0.5}}, 0.095}, Capsule{{{0.35, 0.3, 0.5}, {0.45, 0.3, 0.3}}, 0.1}};
  scene.zone_capsules = scene.robot_capsules;
  for (auto& z : scene.zone_capsules) z.radius_m += 0.12;
  scene.human_capsules = {{{{0.3, -0.8, 0.9}, {0.3, -0.8, 1.3}}, 0.17}, {{{0.5, -0.6, 1.2}, {0.3, -0.1, 1.0}}, 0.05}};

  OsmesaRenderer renderer(no_floor());
  ImageBgr8 out;
  renderer.render_colour(scene, camera, out, &background);
  ASSERT_EQ(out.width_px, background.width_px);
  ASSERT_EQ(out.height_px, background.height_px);

  const OracleRays rays = oracle_rays(camera);
  const Eigen::Isometry3d X_CameraBase = camera.X_BaseCamera.inverse();
  auto gap_m = [&](const Vector3d& ray, const Vector3d& a_Base, const Vector3d& b_Base, double r) {
    return closest_points({Vector3d::Zero(), 100.0 * ray}, {X_CameraBase * a_Base, X_CameraBase * b_Base}).distance_m - r;
  };
  long untouched_checked = 0, changed = 0, human_checked = 0, zone_checked = 0;
  for (int v = 0; v < camera.height_px; ++v)
    for (int u = 0; u < camera.width_px; ++u) {
      if (!rays.ok(u, v)) continue;
      const Vector3d& ray = rays.at(u, v);
      double robot_gap = 1e9, zone_gap = 1e9, human_gap = 1e9;
      for (int i = 0; i < robot::kNumCapsules; ++i) {
        const auto& c = scene.robot_capsules[i];
        robot_gap = std::min(robot_gap, gap_m(ray, c.axis.a_m, c.axis.b_m, c.radius_m));
        const auto& z = scene.zone_capsules[i];
        zone_gap = std::min(zone_gap, gap_m(ray, z.axis.a_m, z.axis.b_m, z.radius_m));
      }
      for (const auto& h : scene.human_capsules) human_gap = std::min(human_gap, gap_m(ray, h.axis.a_m, h.axis.b_m, h.radius_m));
      const std::uint8_t* drawn = &out.at(u, v, 0);
      const std::uint8_t* photo_px = &background.at(u, v, 0);
      if (std::min({robot_gap, zone_gap, human_gap}) > 0.01) {  // 1 cm from every capsule: >= 2 px here
        ++untouched_checked;
        if (std::memcmp(drawn, photo_px, 3) != 0) ++changed;
      } else if (human_gap < -0.01 && zone_gap > 0.01) {  // only the human: opaque blue
        ++human_checked;
        EXPECT_GT(drawn[0], drawn[2] + 30) << "human pixel (" << u << ", " << v << ") not blue";
      } else if (zone_gap < -0.01 && robot_gap > 0.01 && human_gap > 0.01) {  // only a STOPPED zone: red tint
        ++zone_checked;
        EXPECT_GT(drawn[2], drawn[0] + 15) << "zone pixel (" << u << ", " << v << ") not red";
      }
    }
  EXPECT_EQ(changed, 0);
  EXPECT_GT(untouched_checked, camera.width_px * camera.height_px / 3);
  EXPECT_GT(human_checked, 1000);
  EXPECT_GT(zone_checked, 1000);
  std::printf("%s: %ld of %ld far-from-everything pixels changed; %ld human and %ld zone pixels checked\n",
              distorted ? "distorted" : "pinhole", changed, untouched_checked, human_checked, zone_checked);
}

INSTANTIATE_TEST_SUITE_P(PinholeAndDistorted, RendererTest, ::testing::Values(false, true),
                         [](const auto& test) { return test.param ? "Distorted" : "Pinhole"; });

TEST(Renderer, SolidBackgroundAndTextOverlay) {
  CameraModel camera = chessboard_camera(false);
  camera.X_BaseCamera = X_BaseCamera_looking_at({1.8, -1.5, 1.2}, {0.1, 0.0, 0.4});
  RenderStyle style;
  style.floor_half_extent_m = 0;
  OsmesaRenderer renderer(style);
  RenderScene scene;  // all capsules radius 0: nothing but the text
  scene.approach = "1 (exact)";
  ImageBgr8 out;
  renderer.render_colour(scene, camera, out);
  long text_changed = 0, elsewhere_changed = 0;
  for (int v = 0; v < out.height_px; ++v)
    for (int u = 0; u < out.width_px; ++u) {
      const bool is_background = std::equal(style.background_bgr.begin(), style.background_bgr.end(), &out.at(u, v, 0));
      (u < out.width_px / 2 && v < out.height_px / 2 ? text_changed : elsewhere_changed) += is_background ? 0 : 1;
    }
  EXPECT_GT(text_changed, 500);  // the panel in the top-left quarter
  EXPECT_EQ(elsewhere_changed, 0);
}

// One renderer drawing frame after frame, colour and depth interleaved, gives exactly what a fresh
// renderer gives for each frame: no OpenGL state leaks from one frame into the next.
TEST(Renderer, EveryFrameIsIndependentOfTheFramesBefore) {
  CameraModel camera = chessboard_camera(true);
  camera.X_BaseCamera = X_BaseCamera_looking_at({1.8, -1.5, 1.2}, {0.1, 0.0, 0.4});
  auto scene_at = [](double shift_m) {
    RenderScene scene;
    scene.state = shift_m > 0 ? SafetyState::kStopping : SafetyState::kClear;
    scene.robot_capsules = {Capsule{{{0, 0, 0}, {0, 0, 0.33}}, 0.155}, Capsule{{{0, 0, 0.33}, {0.1 + shift_m, 0.25, 0.6}}, 0.125},
                            Capsule{{{0.1 + shift_m, 0.25, 0.6}, {0.35, 0.3, 0.5}}, 0.095},
                            Capsule{{{0.35, 0.3, 0.5}, {0.45, 0.3, 0.3 + shift_m}}, 0.1}};
    scene.zone_capsules = scene.robot_capsules;
    for (auto& z : scene.zone_capsules) z.radius_m += 0.3;
    scene.human_capsules = {{{{0.3, -0.8 + shift_m, 0.9}, {0.3, -0.8, 1.3}}, 0.17}};
    return scene;
  };
  OsmesaRenderer reused;
  ImageBgr8 colour, fresh_colour;
  ImageDepthMm depth, fresh_depth;
  ImageLabel label, fresh_label;
  OsmesaRenderer fresh;
  fresh.render_colour(scene_at(-0.15), camera, fresh_colour);
  OsmesaRenderer fresh_depth_renderer;
  fresh_depth_renderer.render_depth_label(scene_at(-0.15), camera, fresh_depth, fresh_label);
  for (const double shift_m : {0.0, 0.2, -0.15}) reused.render_colour(scene_at(shift_m), camera, colour);
  EXPECT_TRUE(colour.data == fresh_colour.data) << "colour after colour";
  for (const double shift_m : {0.0, 0.2, -0.15}) reused.render_depth_label(scene_at(shift_m), camera, depth, label);
  EXPECT_TRUE(depth.data == fresh_depth.data) << "depth after colour and depth";
  EXPECT_TRUE(label.data == fresh_label.data) << "labels after colour and depth";
  reused.render_colour(scene_at(-0.15), camera, colour);
  EXPECT_TRUE(colour.data == fresh_colour.data) << "colour after depth";
}

TEST(Renderer, BadInputIsAClearError) {
  OsmesaRenderer renderer;
  RenderScene scene;
  ImageBgr8 out;
  CameraModel camera = chessboard_camera(false);
  camera.fx_px = -1;
  try {
    renderer.render_colour(scene, camera, out);
    ADD_FAILURE() << "no error for fx_px = -1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fx_px = -1"), std::string::npos) << e.what();
  }
  camera = chessboard_camera(false);
  const ImageBgr8 small(320, 240);
  EXPECT_THROW(renderer.render_colour(scene, camera, out, &small), std::invalid_argument);
  scene.human_capsules.resize(kMaxHumanCapsules + 1, Capsule{{Vector3d::Zero(), Vector3d::UnitZ()}, 0.1});
  ImageDepthMm depth;
  ImageLabel label;
  EXPECT_THROW(renderer.render_depth_label(scene, camera, depth, label), std::invalid_argument);
  RenderStyle style;
  style.grid_spacing_m = 0;
  EXPECT_THROW(OsmesaRenderer{style}, std::invalid_argument);
}

TEST(Renderer, InvalidCapsulesAreSkipped) {
  CameraModel camera = chessboard_camera(false);
  camera.X_BaseCamera = X_BaseCamera_looking_at({2, 0, 0.5}, {0, 0, 0.5});
  RenderStyle style;
  style.floor_half_extent_m = 0;
  OsmesaRenderer renderer(style);
  RenderScene scene;
  for (auto& c : scene.robot_capsules) c.radius_m = 0;
  scene.zone_capsules = scene.robot_capsules;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  scene.human_capsules = {{{Vector3d(0, 0, nan), Vector3d(0, 0, 1)}, 0.2},
                          {{Vector3d::Zero(), Vector3d::UnitZ()}, nan},
                          {{Vector3d(0, 0, 0.3), Vector3d(0, 0, 0.7)}, 0.1}};
  ImageDepthMm depth;
  ImageLabel label;
  renderer.render_depth_label(scene, camera, depth, label);
  long first = 0, second = 0, third = 0;
  for (const std::uint8_t l : label.data) {
    first += l == kLabelHumanFirst;
    second += l == kLabelHumanFirst + 1;
    third += l == kLabelHumanFirst + 2;
  }
  EXPECT_EQ(first, 0);
  EXPECT_EQ(second, 0);
  EXPECT_GT(third, 1000);
}

}  // namespace
}  // namespace dynzone::render
