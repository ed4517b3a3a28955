#include "calibration/tag_detector.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace dynzone::calibration {
namespace {

// The library reports pixel centres at +0.5 (see the header).
constexpr double kLibraryPixelOffset_px = 0.5;

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};

const FamilyEntry& find_family(const std::string& name) {
  for (const auto& entry : kFamilies) {
    if (name == entry.name) return entry;
  }
  std::string known;
  for (const auto& family : tag_family_names()) known += (known.empty() ? "" : ", ") + family;
  throw std::invalid_argument("tag family '" + name + "' is unknown; known families: " + known);
}

// A family owned for the lifetime of one object.
struct FamilyHandle {
  const FamilyEntry* entry;
  apriltag_family_t* family;
  explicit FamilyHandle(const std::string& name) : entry(&find_family(name)), family(entry->create()) {}
  ~FamilyHandle() { entry->destroy(family); }
  FamilyHandle(const FamilyHandle&) = delete;
  FamilyHandle& operator=(const FamilyHandle&) = delete;
};

}  // namespace

void TagDetectorParams::validate() const {
  const auto fail = [](const std::string& field, double value, const std::string& rule) {
    std::ostringstream msg;
    msg << field << " = " << value << " " << rule;
    throw std::invalid_argument(msg.str());
  };
  find_family(family);
  if (!(std::isfinite(decimate) && decimate >= 1.0)) fail("decimate", decimate, "must be >= 1");
  if (!(std::isfinite(sigma_px) && sigma_px >= 0.0)) fail("sigma_px", sigma_px, "must be >= 0");
  if (!(std::isfinite(decode_sharpening) && decode_sharpening >= 0.0)) fail("decode_sharpening", decode_sharpening, "must be >= 0");
  if (threads < 1) fail("threads", threads, "must be >= 1");
  if (max_hamming < 0 || max_hamming > 3) fail("max_hamming", max_hamming, "must be in 0..3");
}

std::array<Eigen::Vector2d, 4> TagDetection::raw_library_corners_px() const {
  std::array<Eigen::Vector2d, 4> raw;
  for (int k = 0; k < 4; ++k) raw[k] = corners_px[k] + Eigen::Vector2d::Constant(kLibraryPixelOffset_px);
  return raw;
}

const std::vector<std::string>& tag_family_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& entry : kFamilies) v.emplace_back(entry.name);
    return v;
  }();
  return names;
}

TagFamilyInfo tag_family_info(const std::string& family) {
  const FamilyHandle handle(family);
  return {handle.family->total_width, handle.family->width_at_border, static_cast<int>(handle.family->ncodes)};
}

GrayImage render_tag(const std::string& family, int id) {
  const FamilyHandle handle(family);
  if (id < 0 || id >= static_cast<int>(handle.family->ncodes)) {
    throw std::invalid_argument("tag id " + std::to_string(id) + " is out of range for " + family + " (0.." +
                                std::to_string(handle.family->ncodes - 1) + ")");
  }
  image_u8_t* bitmap = apriltag_to_image(handle.family, id);
  GrayImage image(bitmap->width, bitmap->height);
  for (int row = 0; row < bitmap->height; ++row) {
    for (int col = 0; col < bitmap->width; ++col) image.at(col, row) = bitmap->buf[row * bitmap->stride + col];
  }
  // image_u8_destroy is not exported by Debian's libapriltag; in 3.3 it frees the buffer and the struct.
  std::free(bitmap->buf);
  std::free(bitmap);
  return image;
}

struct TagDetector::Impl {
  FamilyHandle family;
  apriltag_detector_t* detector;

  explicit Impl(const TagDetectorParams& params) : family(params.family), detector(apriltag_detector_create()) {
    detector->quad_decimate = static_cast<float>(params.decimate);
    detector->quad_sigma = static_cast<float>(params.sigma_px);
    detector->refine_edges = params.refine_edges;
    detector->decode_sharpening = params.decode_sharpening;
    detector->nthreads = params.threads;
    apriltag_detector_add_family_bits(detector, family.family, params.max_hamming);
  }
  ~Impl() { apriltag_detector_destroy(detector); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

TagDetector::TagDetector(const TagDetectorParams& params) : params_(params) {
  params_.validate();
  impl_ = std::make_unique<Impl>(params_);
}
TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

std::vector<TagDetection> TagDetector::detect(const GrayImage& image) const {
  if (image.empty()) throw std::invalid_argument("tag detection on an empty image");
  // The library takes a non-const buffer but does not write to it.
  image_u8_t library_image{image.width_px, image.height_px, image.width_px, const_cast<std::uint8_t*>(image.pixels.data())};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &library_image);
  std::vector<TagDetection> detections;
  detections.reserve(static_cast<std::size_t>(zarray_size(found)));
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found, i, &det);
    TagDetection d;
    d.family = det->family->name;
    d.id = det->id;
    d.hamming = det->hamming;
    d.decision_margin = det->decision_margin;
    for (int k = 0; k < 4; ++k) {
      d.corners_px[k] = Eigen::Vector2d(det->p[k][0], det->p[k][1]) - Eigen::Vector2d::Constant(kLibraryPixelOffset_px);
    }
    d.center_px = Eigen::Vector2d(det->c[0], det->c[1]) - Eigen::Vector2d::Constant(kLibraryPixelOffset_px);
    detections.push_back(std::move(d));
  }
  apriltag_detections_destroy(found);
  return detections;
}

}  // namespace dynzone::calibration
