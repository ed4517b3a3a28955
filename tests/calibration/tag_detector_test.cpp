// Tag detection against real photos with upstream's expected corners, and against rendered tags
// with exact corners (pixel convention, families).
#include "calibration/tag_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "calibration/image.hpp"
#include "tests/calibration/synthetic_scene.hpp"

namespace dynzone::calibration {
namespace {

const std::string kNasaDir = std::string(DYNZONE_THIRD_PARTY_DIR) + "/apriltag/nasa-swarmathon/";

struct ExpectedTag {
  int id;
  std::array<Eigen::Vector2d, 4> corners;
};

// "id, (x y), (x y), (x y), (x y)" per line: upstream apriltag's test expectations.
std::vector<ExpectedTag> read_expected(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<ExpectedTag> tags;
  const std::regex row(
      R"(^\s*(\d+),\s*\(([-\d.]+) ([-\d.]+)\),\s*\(([-\d.]+) ([-\d.]+)\),\s*\(([-\d.]+) ([-\d.]+)\),\s*\(([-\d.]+) ([-\d.]+)\))");
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, row)) continue;
    ExpectedTag tag{std::stoi(m[1]), {}};
    for (int k = 0; k < 4; ++k) tag.corners[k] = {std::stod(m[2 + 2 * k]), std::stod(m[3 + 2 * k])};
    tags.push_back(tag);
  }
  return tags;
}

class NasaSwarmathon : public ::testing::TestWithParam<const char*> {};

// Upstream settings (data/README): decimate 1, sigma 0, refine_edges 0 reproduce the corners.
TEST_P(NasaSwarmathon, DetectionsEqualUpstreamCornersWithin0p2px) {
  const std::string stem = kNasaDir + GetParam();
  const std::vector<ExpectedTag> expected = read_expected(stem + ".txt");
  ASSERT_FALSE(expected.empty());
  TagDetectorParams params;
  params.decimate = 1.0;
  params.sigma_px = 0.0;
  params.refine_edges = false;
  const std::vector<TagDetection> found = TagDetector(params).detect(load_gray_image(stem + ".jpg"));
  ASSERT_EQ(found.size(), expected.size());
  std::vector<bool> used(found.size(), false);
  double worst_px = 0.0;
  for (const ExpectedTag& tag : expected) {
    // All tags are id 0: match by the nearest first corner, then compare all four in order.
    std::size_t best = 0;
    double best_d = 1e9;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double d = (found[i].raw_library_corners_px()[0] - tag.corners[0]).norm();
      if (!used[i] && d < best_d) best_d = d, best = i;
    }
    used[best] = true;
    EXPECT_EQ(found[best].id, tag.id);
    EXPECT_EQ(found[best].family, "tag36h11");
    for (int k = 0; k < 4; ++k) {
      const double d = (found[best].raw_library_corners_px()[k] - tag.corners[k]).norm();
      worst_px = std::max(worst_px, d);
      EXPECT_LT(d, 0.2) << GetParam() << " corner " << k << " expected " << tag.corners[k].transpose();
    }
  }
  RecordProperty("worst_corner_error_px", std::to_string(worst_px));
}

INSTANTIATE_TEST_SUITE_P(ThreePhotos, NasaSwarmathon,
                         ::testing::Values("33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c", "34139872896_defdb2f8d9_c"));

// The library's corners sit +0.5 px off the OpenCV convention; TagDetection removes that. Checked
// against exact projections of a rendered tag at many sub-pixel placements and tilts.
TEST(TagDetector, CornersFollowOpenCvPixelConvention) {
  const CameraIntrinsics camera = testing::vga_camera();
  const TagBoard board = TagBoard::single("tag36h11", 7, 0.10);
  testing::RenderSettings render;
  render.noise_sigma_grey = 0.0;
  TagDetectorParams params;
  params.decimate = 1.0;
  const TagDetector detector(params);
  Eigen::Vector2d mean_error = Eigen::Vector2d::Zero();
  double sum_sq_px2 = 0.0;
  int corners = 0;
  for (int trial = 0; trial < 12; ++trial) {
    Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
    X_CameraBoard.linear() = testing::rpy_deg(3.0 * (trial % 4) - 4.0, 2.5 * (trial % 3) - 2.0, 7.0 * trial);
    X_CameraBoard.translation() = Eigen::Vector3d(0.013 * (trial % 5) - 0.03, 0.011 * (trial % 3) - 0.01, 0.45 + 0.01 * trial);
    const std::vector<TagDetection> found = detector.detect(testing::render_board_view(board, camera, X_CameraBoard, render, trial));
    ASSERT_EQ(found.size(), 1u) << "trial " << trial;
    const auto truth = board.corners_Board(0);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d error = found[0].corners_px[k] - camera.project_px(X_CameraBoard * truth[k]);
      EXPECT_LT(error.norm(), 0.35) << "trial " << trial << " corner " << k;
      mean_error += error;
      sum_sq_px2 += error.squaredNorm();
      ++corners;
    }
    EXPECT_LT((found[0].center_px - camera.project_px(X_CameraBoard.translation())).norm(), 0.35);
  }
  mean_error /= corners;
  EXPECT_LT(std::sqrt(sum_sq_px2 / corners), 0.15);
  EXPECT_LT(mean_error.norm(), 0.05) << "systematic corner offset " << mean_error.transpose();
}

TEST(TagDetector, OtherFamiliesByName) {
  const CameraIntrinsics camera = testing::vga_camera();
  Eigen::Isometry3d X_CameraBoard = Eigen::Isometry3d::Identity();
  X_CameraBoard.linear() = testing::rpy_deg(10.0, 5.0, 0.0);
  X_CameraBoard.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  for (const std::string family : {"tag16h5", "tag25h9", "tagStandard41h12", "tagCircle21h7"}) {
    const TagBoard board = TagBoard::single(family, 3, 0.08);
    TagDetectorParams params;
    params.family = family;
    params.max_hamming = 0;  // tag16h5 (minimum distance 5) decodes false positives with 2 corrected bits.
    const std::vector<TagDetection> found = TagDetector(params).detect(testing::render_board_view(board, camera, X_CameraBoard, {}, 1));
    ASSERT_EQ(found.size(), 1u) << family;
    EXPECT_EQ(found[0].id, 3) << family;
    EXPECT_EQ(found[0].family, family);
    EXPECT_EQ(found[0].hamming, 0);
  }
  // The default family does not see another family's tag.
  const TagBoard other = TagBoard::single("tag25h9", 3, 0.08);
  EXPECT_TRUE(TagDetector(TagDetectorParams{}).detect(testing::render_board_view(other, camera, X_CameraBoard, {}, 1)).empty());
}

TEST(TagDetector, FamilyFacts) {
  const TagFamilyInfo info = tag_family_info("tag36h11");
  EXPECT_EQ(info.total_width_modules, 10);
  EXPECT_EQ(info.width_at_border_modules, 8);
  EXPECT_EQ(info.code_count, 587);
  const GrayImage bitmap = render_tag("tag36h11", 0);
  EXPECT_EQ(bitmap.width_px, 10);
  EXPECT_EQ(bitmap.at(0, 0), 255);  // White outer border, black square inside it.
  EXPECT_EQ(bitmap.at(1, 1), 0);
}

TEST(TagDetector, BadInputIsNamed) {
  TagDetectorParams params;
  params.family = "tag99h99";
  EXPECT_THROW(
      {
        try {
          TagDetector{params};
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("tag99h99"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  params = {};
  params.decimate = 0.5;
  EXPECT_THROW(params.validate(), std::invalid_argument);
  params = {};
  params.threads = 0;
  EXPECT_THROW(params.validate(), std::invalid_argument);
  params = {};
  params.max_hamming = 4;
  EXPECT_THROW(params.validate(), std::invalid_argument);
  EXPECT_THROW(render_tag("tag36h11", 587), std::invalid_argument);
  EXPECT_THROW(TagDetector(TagDetectorParams{}).detect(GrayImage{}), std::invalid_argument);
}

TEST(Image, UnreadableFilesAreNamed) {
  const std::string missing = std::string(DYNZONE_BINARY_DIR) + "/no_such_image.png";
  try {
    load_gray_image(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
  // A file that is not an image (the expected-corners text file).
  const std::string text = kNasaDir + "33369213973_9d9bb4cc96_c.txt";
  try {
    load_gray_image(text);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be decoded"), std::string::npos);
  }
  EXPECT_THROW(list_image_files(std::string(DYNZONE_BINARY_DIR) + "/no_such_folder"), std::runtime_error);
}

}  // namespace
}  // namespace dynzone::calibration
