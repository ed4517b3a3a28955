#pragma once
// Calibration targets: chessboards (intrinsics) and planar tag boards (intrinsics and extrinsics),
// how they are written on the command line, and how detections become 3D–2D correspondences.
//
// Board frame B of a tag board: origin at the centre of the tag grid, axes as the tag frame T of
// tag_detector.hpp (x right and y down as printed, z into the board). A single tag is a 1x1 grid,
// so its board frame is its tag frame. Board frame of a chessboard: OpenCV's, origin at the first
// inner corner found by cv::findChessboardCorners, x along a row, y down the columns, z into the board.

#include <Eigen/Core>

#include <array>
#include <string>
#include <variant>
#include <vector>

#include "calibration/tag_detector.hpp"

namespace dynzone::calibration {

/// A chessboard counted by its inner corners (OpenCV's patternSize).
struct ChessboardSpec {
  int inner_cols = 0;     ///< Inner corners along a row; >= 2.
  int inner_rows = 0;     ///< Inner corners along a column; >= 2.
  double square_m = 0.0;  ///< Edge of one square, metres; > 0.

  /// Corner (row r, col c) at (c·square, r·square, 0) in B, row-major: findChessboardCorners' order.
  std::vector<Eigen::Vector3d> corners_Board() const;
};

/// A planar board of equally oriented tags of one family (a printed sheet, a flange plate).
struct TagBoard {
  struct Tag {
    int id = 0;
    double size_m = 0.0;                                         ///< Edge of the tag's black square (the library's "tagsize"), metres.
    Eigen::Vector2d p_BoardTag_Board = Eigen::Vector2d::Zero();  ///< Tag centre in B (z = 0), metres.
  };
  std::string family = "tag36h11";
  std::vector<Tag> tags;

  /// One tag; B is its tag frame.
  static TagBoard single(const std::string& family, int id, double size_m);
  /// cols x rows tags of edge size_m with gap_m between black squares; ids first_id, first_id + 1, …
  /// row-major from the printed top-left tag.
  static TagBoard grid(const std::string& family, int cols, int rows, double size_m, double gap_m, int first_id);

  /// Index into `tags` of the tag with this id, or -1.
  int index_of(int id) const;
  /// The 4 corners of tags[index] in B, in TagDetection's corner order.
  std::array<Eigen::Vector3d, 4> corners_Board(std::size_t index) const;

  /// Throws std::invalid_argument when empty, an id repeats or is out of the family's range, or a size is not > 0.
  void validate() const;
};

/// What `--board` names: a chessboard or a tag board.
using BoardSpec = std::variant<ChessboardSpec, TagBoard>;

/// Parses a board written as
///   chessboard:COLSxROWS:SQUARE_M            e.g. chessboard:9x6:0.025 (inner corners)
///   tag:ID:SIZE_M                            e.g. tag:0:0.10
///   taggrid:COLSxROWS:TAG_M:GAP_M[:FIRST_ID] e.g. taggrid:2x2:0.06:0.012
/// Tag boards use `family`. Throws std::invalid_argument quoting the text and the expected forms.
BoardSpec parse_board_spec(const std::string& text, const std::string& family = "tag36h11");

/// A one-line description for provenance and messages: chessboards in the spec syntax above, tag
/// boards as family, ids and tag size.
std::string describe(const BoardSpec& board);

/// 3D–2D correspondences of one view of a board.
struct BoardObservation {
  std::vector<Eigen::Vector3d> points_Board;  ///< Object points in B, metres.
  std::vector<Eigen::Vector2d> points_px;     ///< Their images, pixels (OpenCV convention).
  int tags_found = 0;                         ///< Board tags used (0 for a chessboard).
  int duplicate_ids = 0;                      ///< Board ids seen more than once in the image and therefore not used.
  double min_decision_margin = 0;             ///< Weakest decision margin among the tags used.
  double mean_tag_edge_px = 0;                ///< Mean edge length of the used tags in the image (feedback: > 100 px is good).
};

/// Pairs detections with the board's tags: detections of other families or ids are ignored, an id
/// seen twice is ambiguous and skipped (counted in duplicate_ids).
BoardObservation observe_tag_board(const TagBoard& board, const std::vector<TagDetection>& detections);

}  // namespace dynzone::calibration
