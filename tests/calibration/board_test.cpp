// Board specs as written on the command line, tag-board geometry, and detections -> correspondences.
#include "tests/support/error_of.hpp"
#include "calibration/board.hpp"

#include <gtest/gtest.h>

#include <functional>

namespace dynzone::calibration {
namespace {

using test::error_of;

TEST(BoardSpec, ParsesTheThreeForms) {
  const BoardSpec chess = parse_board_spec("chessboard:9x6:0.025");
  ASSERT_TRUE(std::holds_alternative<ChessboardSpec>(chess));
  EXPECT_EQ(std::get<ChessboardSpec>(chess).inner_cols, 9);
  EXPECT_EQ(std::get<ChessboardSpec>(chess).corners_Board().size(), 54u);
  EXPECT_TRUE(std::get<ChessboardSpec>(chess).corners_Board()[10].isApprox(Eigen::Vector3d(0.025, 0.025, 0.0)));
  EXPECT_EQ(describe(chess), "chessboard:9x6:0.025");

  const TagBoard one = std::get<TagBoard>(parse_board_spec("tag:12:0.1", "tag25h9"));
  ASSERT_EQ(one.tags.size(), 1u);
  EXPECT_EQ(one.tags[0].id, 12);
  EXPECT_EQ(one.family, "tag25h9");
  EXPECT_TRUE(one.tags[0].p_BoardTag_Board.isZero());

  const TagBoard grid = std::get<TagBoard>(parse_board_spec("taggrid:3x2:0.04:0.01:100"));
  ASSERT_EQ(grid.tags.size(), 6u);
  EXPECT_EQ(grid.tags[0].id, 100);
  EXPECT_EQ(grid.tags[5].id, 105);
  // Row-major from the printed top-left, pitch 0.05 m, centred: top-left at (-0.05, -0.025).
  EXPECT_TRUE(grid.tags[0].p_BoardTag_Board.isApprox(Eigen::Vector2d(-0.05, -0.025)));
  EXPECT_TRUE(grid.tags[5].p_BoardTag_Board.isApprox(Eigen::Vector2d(0.05, 0.025)));
}

TEST(BoardSpec, CornersFollowTheDetectionOrder) {
  const TagBoard board = TagBoard::single("tag36h11", 0, 0.2);
  const auto c = board.corners_Board(0);
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector3d(-0.1, 0.1, 0.0)));  // Bottom-left as printed (y down).
  EXPECT_TRUE(c[1].isApprox(Eigen::Vector3d(0.1, 0.1, 0.0)));
  EXPECT_TRUE(c[2].isApprox(Eigen::Vector3d(0.1, -0.1, 0.0)));
  EXPECT_TRUE(c[3].isApprox(Eigen::Vector3d(-0.1, -0.1, 0.0)));
}

TEST(BoardSpec, BadSpecsQuoteTheTextAndTheForms) {
  const auto expect_error = [](const std::string& text, const std::string& fragment) {
    const std::string message = error_of([&] { parse_board_spec(text); });
    EXPECT_NE(message.find("board '" + text + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
    EXPECT_NE(message.find("expected chessboard:COLSxROWS:SQUARE_M"), std::string::npos) << message;
  };
  expect_error("checkers:9x6:0.025", "unknown kind 'checkers'");
  expect_error("chessboard:9x6", "3 fields");
  expect_error("chessboard:9by6:0.025", "is not COLSxROWS");
  expect_error("chessboard:1x6:0.025", "at least 2x2");
  expect_error("chessboard:9x6:-0.025", "must be > 0");
  expect_error("tag:x:0.1", "id 'x' is not an integer");
  expect_error("tag:600:0.1", "out of range for tag36h11");
  expect_error("taggrid:2x2:0.05", "4 or 5 fields");
  expect_error("taggrid:30x30:0.05:0.01", "out of range");
  expect_error("taggrid:2x2:0.05:abc", "gap 'abc' is not a number");
  expect_error("", "empty");
  EXPECT_THROW(parse_board_spec("tag:1:0.1", "tag77h7"), std::invalid_argument);
}

TEST(ObserveTagBoard, PairsDetectionsAndSkipsAmbiguousIds) {
  const TagBoard board = TagBoard::grid("tag36h11", 2, 1, 0.05, 0.01, 3);
  const auto detection = [](const std::string& family, int id, double x) {
    TagDetection d;
    d.family = family;
    d.id = id;
    d.decision_margin = 50.0 + id;
    d.corners_px = {Eigen::Vector2d(x, 10), Eigen::Vector2d(x + 10, 10), Eigen::Vector2d(x + 10, 0), Eigen::Vector2d(x, 0)};
    return d;
  };
  BoardObservation obs = observe_tag_board(
      board, {detection("tag36h11", 3, 0), detection("tag36h11", 4, 20), detection("tag36h11", 9, 40), detection("tag25h9", 3, 60)});
  EXPECT_EQ(obs.tags_found, 2);
  EXPECT_EQ(obs.points_Board.size(), 8u);
  EXPECT_TRUE(obs.points_px[4].isApprox(Eigen::Vector2d(20, 10)));
  EXPECT_TRUE(obs.points_Board[4].isApprox(board.corners_Board(1)[0]));
  EXPECT_DOUBLE_EQ(obs.mean_tag_edge_px, 10.0);
  EXPECT_DOUBLE_EQ(obs.min_decision_margin, 53.0);

  obs = observe_tag_board(board, {detection("tag36h11", 3, 0), detection("tag36h11", 3, 20), detection("tag36h11", 4, 40)});
  EXPECT_EQ(obs.tags_found, 1);
  EXPECT_EQ(obs.duplicate_ids, 1);
}

}  // namespace
}  // namespace dynzone::calibration
