#pragma once
// AprilTag detection: the one place that wraps the AprilTag 3 C library (Debian libapriltag 3.3).
//
// Why a wrapper: the library is C with manual memory management, and Debian's build exports only
// the apriltag_* / tag* symbols (no matd_*/image_u8_* helpers), so every allocation it hands out
// must be released the way this file knows (see tag_detector.cpp). Everything else in dynzone
// sees TagDetection values only.
//
// Pixel convention: the library reports corners with the centre of pixel (col, row) at
// (col + 0.5, row + 0.5) (measured on rendered tags: +0.50 px in x and y against the exact
// projection). TagDetection converts to the OpenCV/ROS convention used everywhere else in
// dynzone::calibration (pixel centre at (col, row)) by subtracting 0.5 px, so that corners,
// camera_info intrinsics and chessboard corners agree. `raw_library_corners_px()` undoes it for
// comparisons with upstream outputs.
//
// Tag frame T (the library's, see docs/calibration.md): origin at the tag centre, x right and
// y down as the tag is printed, z into the tag (away from a camera that sees it). Corner k lies at
// (s/2)·{(−1,+1), (+1,+1), (+1,−1), (−1,−1)}[k] in T: bottom-left, bottom-right, top-right,
// top-left of the printed tag. OpenCV's ArUco module uses a different frame and corner order; it is
// not used here.

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "calibration/image.hpp"

namespace dynzone::calibration {

/// Detector settings. Defaults are the library's (v3.3.0 apriltag_detector_create()).
struct TagDetectorParams {
  std::string family = "tag36h11";  ///< One of tag_family_names().
  double decimate = 2.0;            ///< quad_decimate: quads are found on an image this many times smaller; >= 1.
  double sigma_px = 0.0;            ///< quad_sigma: Gaussian blur before quad detection, pixels; >= 0 (0 = none).
  bool refine_edges = true;         ///< Snap quad edges to strong gradients (recommended when decimate > 1).
  double decode_sharpening = 0.25;  ///< Sharpening of the decoded bit image; >= 0.
  int threads = 1;                  ///< Worker threads of the library's pool; >= 1.
  int max_hamming = 2;              ///< Bit errors corrected (0..3); 3 costs a lot of memory for large families.

  /// Throws std::invalid_argument naming the field and value when out of range or the family is unknown.
  void validate() const;
};

/// One detected tag. Corners in OpenCV/ROS pixel convention (see the file comment).
struct TagDetection {
  std::string family;                                   ///< Family name, e.g. "tag36h11".
  int id = -1;                                          ///< Code index within the family.
  int hamming = 0;                                      ///< Bit errors corrected to decode it.
  double decision_margin = 0;                           ///< Mean difference between bit intensity and threshold; higher is more reliable.
  std::array<Eigen::Vector2d, 4> corners_px;            ///< Bottom-left, bottom-right, top-right, top-left (printed tag).
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  ///< Image of the tag centre.

  /// The corners exactly as the AprilTag library reported them (its +0.5 px pixel convention).
  std::array<Eigen::Vector2d, 4> raw_library_corners_px() const;
};

/// Names accepted as TagDetectorParams::family: the families libapriltag 3.3 ships.
const std::vector<std::string>& tag_family_names();

/// Facts about a family needed to lay out boards and to render tags.
struct TagFamilyInfo {
  int total_width_modules = 0;      ///< Width of the whole tag image including its outer border (10 for 36h11).
  int width_at_border_modules = 0;  ///< Width of the square whose edge is the "tag size" (8 for 36h11).
  int code_count = 0;               ///< Number of ids (587 for 36h11).
};
/// Throws std::invalid_argument for an unknown family name.
TagFamilyInfo tag_family_info(const std::string& family);

/// The printed bitmap of tag `id`: total_width x total_width modules, one pixel per module, 0 = black,
/// 255 = white. Throws std::invalid_argument for an unknown family or an id out of range.
GrayImage render_tag(const std::string& family, int id);

/// Detects tags of one family in grey images.
///
/// Owns the library's detector and family (created once: building the family's decode table is the
/// slow part). Not thread-safe: one detect() at a time per instance; separate instances are
/// independent. detect() allocates (the library does); it is a setup/calibration path, never the
/// supervisor cycle.
class TagDetector {
 public:
  /// Throws std::invalid_argument when params.validate() does.
  explicit TagDetector(const TagDetectorParams& params);
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;

  /// All tags of the family found in `image`, in the library's order. Empty when none is found.
  /// Throws std::invalid_argument for an empty image.
  std::vector<TagDetection> detect(const GrayImage& image) const;

 private:
  struct Impl;
  TagDetectorParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynzone::calibration
