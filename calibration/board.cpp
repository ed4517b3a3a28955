#include "calibration/board.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dynzone::calibration {
namespace {

// Tag-frame corner directions in TagDetection's order (see tag_detector.hpp).
constexpr double kCornerSigns[4][2] = {{-1.0, 1.0}, {1.0, 1.0}, {1.0, -1.0}, {-1.0, -1.0}};

const char* const kBoardForms = "chessboard:COLSxROWS:SQUARE_M, tag:ID:SIZE_M or taggrid:COLSxROWS:TAG_M:GAP_M[:FIRST_ID]";

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream stream(text);
  while (std::getline(stream, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

[[noreturn]] void bad_board(const std::string& text, const std::string& why) {
  throw std::invalid_argument("board '" + text + "': " + why + "; expected " + kBoardForms);
}

int parse_int(const std::string& text, const std::string& field, const std::string& whole) {
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) bad_board(whole, field + " '" + text + "' is not an integer");
  return value;
}

double parse_positive_m(const std::string& text, const std::string& field, const std::string& whole, bool allow_zero) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    bad_board(whole, field + " '" + text + "' is not a number");
  }
  if (value < 0.0 || (!allow_zero && value == 0.0)) bad_board(whole, field + " " + text + " must be " + (allow_zero ? ">= 0" : "> 0"));
  return value;
}

std::pair<int, int> parse_size(const std::string& text, const std::string& whole) {
  const auto x = text.find('x');
  if (x == std::string::npos) bad_board(whole, "size '" + text + "' is not COLSxROWS");
  return {parse_int(text.substr(0, x), "columns", whole), parse_int(text.substr(x + 1), "rows", whole)};
}

}  // namespace

std::vector<Eigen::Vector3d> ChessboardSpec::corners_Board() const {
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(static_cast<std::size_t>(inner_cols) * inner_rows);
  for (int r = 0; r < inner_rows; ++r) {
    for (int c = 0; c < inner_cols; ++c) corners.emplace_back(c * square_m, r * square_m, 0.0);
  }
  return corners;
}

TagBoard TagBoard::single(const std::string& family, int id, double size_m) { return grid(family, 1, 1, size_m, 0.0, id); }

TagBoard TagBoard::grid(const std::string& family, int cols, int rows, double size_m, double gap_m, int first_id) {
  TagBoard board;
  board.family = family;
  const double pitch_m = size_m + gap_m;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      board.tags.push_back(
          {first_id + r * cols + c, size_m, Eigen::Vector2d((c - 0.5 * (cols - 1)) * pitch_m, (r - 0.5 * (rows - 1)) * pitch_m)});
    }
  }
  return board;
}

int TagBoard::index_of(int id) const {
  for (std::size_t i = 0; i < tags.size(); ++i) {
    if (tags[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

std::array<Eigen::Vector3d, 4> TagBoard::corners_Board(std::size_t index) const {
  const Tag& tag = tags.at(index);
  std::array<Eigen::Vector3d, 4> corners;
  for (int k = 0; k < 4; ++k) {
    corners[k] = Eigen::Vector3d(tag.p_BoardTag_Board.x() + 0.5 * tag.size_m * kCornerSigns[k][0],
                                 tag.p_BoardTag_Board.y() + 0.5 * tag.size_m * kCornerSigns[k][1], 0.0);
  }
  return corners;
}

void TagBoard::validate() const {
  const TagFamilyInfo info = tag_family_info(family);
  if (tags.empty()) throw std::invalid_argument("tag board has no tags");
  std::map<int, int> seen;
  for (const Tag& tag : tags) {
    if (tag.id < 0 || tag.id >= info.code_count) {
      throw std::invalid_argument("tag board: id " + std::to_string(tag.id) + " is out of range for " + family + " (0.." +
                                  std::to_string(info.code_count - 1) + ")");
    }
    if (++seen[tag.id] > 1) throw std::invalid_argument("tag board: id " + std::to_string(tag.id) + " appears twice");
    if (!(std::isfinite(tag.size_m) && tag.size_m > 0.0)) {
      throw std::invalid_argument("tag board: tag " + std::to_string(tag.id) + " size_m = " + std::to_string(tag.size_m) + " must be > 0");
    }
  }
}

BoardSpec parse_board_spec(const std::string& text, const std::string& family) {
  const std::vector<std::string> parts = split(text, ':');
  if (parts.empty()) bad_board(text, "empty");
  const std::string& kind = parts[0];
  if (kind == "chessboard") {
    if (parts.size() != 3) bad_board(text, "a chessboard has 3 fields");
    const auto [cols, rows] = parse_size(parts[1], text);
    if (cols < 2 || rows < 2) bad_board(text, "a chessboard needs at least 2x2 inner corners");
    return ChessboardSpec{cols, rows, parse_positive_m(parts[2], "square size", text, false)};
  }
  TagBoard board;
  if (kind == "tag") {
    if (parts.size() != 3) bad_board(text, "a single tag has 3 fields");
    board = TagBoard::single(family, parse_int(parts[1], "id", text), parse_positive_m(parts[2], "tag size", text, false));
  } else if (kind == "taggrid") {
    if (parts.size() != 4 && parts.size() != 5) bad_board(text, "a tag grid has 4 or 5 fields");
    const auto [cols, rows] = parse_size(parts[1], text);
    if (cols < 1 || rows < 1) bad_board(text, "a tag grid needs at least 1x1 tags");
    const int first_id = parts.size() == 5 ? parse_int(parts[4], "first id", text) : 0;
    board = TagBoard::grid(family, cols, rows, parse_positive_m(parts[2], "tag size", text, false),
                           parse_positive_m(parts[3], "gap", text, true), first_id);
  } else {
    bad_board(text, "unknown kind '" + kind + "'");
  }
  try {
    board.validate();
  } catch (const std::invalid_argument& e) {
    bad_board(text, e.what());
  }
  return board;
}

std::string describe(const BoardSpec& board) {
  std::ostringstream out;
  if (const auto* chess = std::get_if<ChessboardSpec>(&board)) {
    out << "chessboard:" << chess->inner_cols << "x" << chess->inner_rows << ":" << chess->square_m;
    return out.str();
  }
  const TagBoard& tags = std::get<TagBoard>(board);
  out << tags.family << " board of " << tags.tags.size() << (tags.tags.size() == 1 ? " tag" : " tags") << " (ids";
  for (const auto& tag : tags.tags) out << " " << tag.id;
  out << "; size " << tags.tags.front().size_m << " m)";
  return out.str();
}

BoardObservation observe_tag_board(const TagBoard& board, const std::vector<TagDetection>& detections) {
  std::map<int, int> count_by_id;
  for (const auto& d : detections) {
    if (d.family == board.family && board.index_of(d.id) >= 0) ++count_by_id[d.id];
  }
  BoardObservation obs;
  double edge_sum_px = 0.0;
  obs.min_decision_margin = std::numeric_limits<double>::infinity();
  for (const auto& d : detections) {
    if (d.family != board.family) continue;
    const int index = board.index_of(d.id);
    if (index < 0) continue;
    if (count_by_id[d.id] > 1) continue;
    const auto corners = board.corners_Board(static_cast<std::size_t>(index));
    for (int k = 0; k < 4; ++k) {
      obs.points_Board.push_back(corners[k]);
      obs.points_px.push_back(d.corners_px[k]);
      edge_sum_px += (d.corners_px[k] - d.corners_px[(k + 1) % 4]).norm();
    }
    obs.min_decision_margin = std::min(obs.min_decision_margin, d.decision_margin);
    ++obs.tags_found;
  }
  for (const auto& [id, count] : count_by_id) {
    if (count > 1) ++obs.duplicate_ids;
  }
  if (obs.tags_found == 0) obs.min_decision_margin = 0.0;
  obs.mean_tag_edge_px = obs.tags_found > 0 ? edge_sum_px / (4.0 * obs.tags_found) : 0.0;
  return obs;
}

}  // namespace dynzone::calibration
