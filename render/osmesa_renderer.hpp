#pragma once
// Offscreen renderer of what the supervisor sees: robot capsules, human capsules and the
// translucent safety zones coloured by state, a floor grid and a text overlay (time, approach,
// t_s, minimum distance, state), drawn through a CameraModel — a virtual camera for simulations or
// the calibrated real camera over its frames. It also renders the same scene as a depth image
// (mm) and a label image (which body each pixel shows) for synthetic depth-camera tests.
//
// How: OSMesa (Mesa's llvmpipe, no display) with the fixed-function pipeline. Capsules are
// tessellated once into a unit cylinder and a unit hemisphere and placed per capsule by a
// transform; the colour mesh (64 segments around, 16 rings per hemisphere) stays within ±0.12 % of
// the radius from the true surface (0.2 mm on the Panda's 0.155 m base capsule, under 0.1 px at
// workspace range), the depth mesh (160 x 40) within ±0.02 %. OpenGL renders a pinhole image; a
// camera with plumb_bob distortion is rendered on a larger undistorted canvas and remapped pixel
// by pixel (map built once per camera from CameraModel::undistort), so that drawn pixels land
// where cv::projectPoints puts them. Colour is remapped bilinearly (premultiplied alpha); labels
// take the nearest pixel of a canvas of twice the resolution; depth is interpolated in window
// depth when the four canvas neighbours show the same body and taken from the nearest otherwise,
// so no depth is blended across two bodies. docs/rendering.md has the details and the accuracy
// the tests measure.
//
// Zones are drawn as one translucent surface (the nearest zone surface per pixel, blended once),
// so overlapping zones of neighbouring links read as their union.
//
// Thread contract: an OsmesaRenderer is used by one thread at a time (each call makes its OSMesa
// context current on the calling thread); separate instances may render on separate threads.
// Image buffers are reused from frame to frame (reallocated when the size or the intrinsics
// change); the text overlay's few short strings are the only other allocations. It is meant to run
// off the supervisor's thread, which it never blocks.
//
// Errors: construction throws std::runtime_error if OSMesa cannot create a context; the render
// calls throw std::invalid_argument for an invalid camera model (CameraModel::validate), a
// background of the wrong size, or more than kMaxHumanCapsules human capsules. Capsules that are
// not valid (non-finite endpoint or radius, see Capsule::valid) are skipped, not drawn.

#include "render/camera_model.hpp"
#include "render/image.hpp"
#include "render/render_scene.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace dynzone::render {

/// How the scene is drawn. Plain values; validate() names a bad field.
struct RenderStyle {
  /// The floor (plane z = 0 of the base frame) spans |x|, |y| <= floor_half_extent_m: a grid in
  /// the colour image, a plane (kLabelFloor) in the depth and label images. 0 = no floor.
  double floor_half_extent_m = 1.5;
  double grid_spacing_m = 0.25;                            ///< Spacing of the grid lines [m]; > 0.
  double zone_opacity = 0.35;                              ///< Alpha of the safety zones, in (0, 1].
  bool show_text = true;                                   ///< Draw the text overlay (top left).
  std::array<std::uint8_t, 3> background_bgr{40, 34, 30};  ///< Behind the scene when no background image is given.

  /// Throws std::invalid_argument("render style: grid_spacing_m = 0 must be > 0") and the like.
  void validate() const;
};

class OsmesaRenderer {
 public:
  /// Creates the OSMesa context and the capsule meshes. Throws std::invalid_argument for a bad
  /// style and std::runtime_error if no OSMesa context can be created.
  explicit OsmesaRenderer(const RenderStyle& style = {});
  ~OsmesaRenderer();
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  /// Renders the scene through `camera` into `out` (resized to the camera's image size). The
  /// scene is composed over `background` when given (a camera frame of exactly the camera's image
  /// size; its pixels stay untouched, bit for bit, wherever nothing is drawn), otherwise over
  /// style.background_bgr. The text overlay, if on, is drawn last, in image coordinates.
  void render_colour(const RenderScene& scene, const CameraModel& camera, ImageBgr8& out, const ImageBgr8* background = nullptr);

  /// Renders the bodies (robot capsules, human capsules and the floor plane; not the zones, the
  /// grid or the text) as seen by `camera`: depth_mm holds each pixel's depth along the optical
  /// axis (camera z) in millimetres, rounded, 0 where nothing is seen or beyond 65.535 m; label
  /// holds kLabelNone, kLabelFloor, kLabelRobotFirst + i or kLabelHumanFirst + j. Both are resized
  /// to the camera's image size.
  void render_depth_label(const RenderScene& scene, const CameraModel& camera, ImageDepthMm& depth_mm, ImageLabel& label);

  /// The OpenGL renderer string, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)", for reports.
  [[nodiscard]] std::string gl_renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::render
