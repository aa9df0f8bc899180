#pragma once
/// @file
/// Calibration boards: a grid of distinct AprilTags (as Kalibr's AprilGrid), a chessboard, or a
/// symmetric grid of circles. Their geometry, a printable rendering, and their detection in an
/// image as 3-D board point / 2-D image point correspondences.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpPoint.h>

#include "vbc/perception/tag_family.hpp"

namespace vbc::perception {

class TagDetector;

enum class BoardType { kAprilTag, kChessboard, kCircles };

/// "apriltag", "chessboard" or "circles".
std::string board_type_name(BoardType type);
/// @throws std::invalid_argument for any other name.
BoardType parse_board_type(const std::string& name);

/// A board's layout. The board frame has its origin at the first feature (top-left tag centre,
/// top-left inner corner, top-left dot), x to the right along a row, y up, z out of the board:
/// the AprilTag frame convention of ViSP, so that every tag's pose in the board frame is a pure
/// translation.
struct BoardSpec {
  BoardType type = BoardType::kAprilTag;
  /// Tags (apriltag), inner corners (chessboard) or dots (circles) per column and per row.
  int rows = 6;
  int cols = 8;
  /// AprilTag: edge of each tag's black square, m.
  double tag_size_m = 0.03;
  /// AprilTag: gap between the black squares of neighbouring tags, m (at least the two white
  /// borders). Chessboard: square edge, m. Circles: distance between dot centres, m.
  double spacing_m = 0.009;
  TagFamily family = TagFamily::k36h11;
  /// Id of the top-left tag; ids grow along rows.
  int first_id = 0;

  /// @throws std::invalid_argument "BoardSpec::<field> = <value>. Violated constraint: ..."
  void validate() const;

  /// Distance between the centres of neighbouring features, m.
  double pitch_m() const;
  /// Tag id of the tag at (row, col).
  int tag_id(int row, int col) const { return first_id + row * cols + col; }
  /// Number of features (tags, inner corners or dots).
  int feature_count() const { return rows * cols; }
};

/// The 3-D points of a board in its frame. AprilTag: four corners per tag, in the detector's
/// corner order (tag bottom-left, bottom-right, top-right, top-left). Chessboard and circles:
/// one point per feature, row-major from the top-left.
std::vector<vpPoint> board_points(const BoardSpec& spec);

/// Where the board was seen in one image: each 3-D board point with its image point (pixels,
/// ViSP convention). A tag board seen in part gives the corners of the tags seen.
struct BoardView {
  std::vector<vpPoint> points;          ///< board frame, m (oX, oY, oZ set)
  std::vector<vpImagePoint> image_points;
  std::size_t size() const { return points.size(); }
};

/// Finds the board in `image`. Returns nullopt when it is not found: for a chessboard or
/// circle grid, when the full grid is not found; for a tag board, when fewer than
/// `min_tags` of its tags are seen. `detector` must detect spec.family (tag boards only).
/// @throws std::invalid_argument for a tag board without a detector, or an empty image.
std::optional<BoardView> detect_board(const BoardSpec& spec, const vpImage<unsigned char>& image,
                                      TagDetector* detector, int min_tags = 1);

/// Pose of the board in the camera from a view (vpPose: linear initialisation, then virtual
/// visual servoing on all correspondences; distortion from `cam`).
/// @throws std::runtime_error with fewer than 4 correspondences or when no pose fits.
vpHomogeneousMatrix estimate_board_pose(const BoardView& view, const vpCameraParameters& cam);

/// A printable rendering of a board.
struct BoardImage {
  cv::Mat image;          ///< 8-bit grey, white margin of one pitch around the features
  double px_per_m = 0;    ///< scale of the print
  /// Where the board frame's origin lies in the image, in continuous pixel coordinates (pixel
  /// (i, j) covers [j, j+1) x [i, i+1)); board (X, Y) is at origin + px_per_m * (X, -Y).
  cv::Point2d origin_px;
};

/// Renders the board at `dpi` dots per inch.
/// @throws std::invalid_argument when dpi is too low to draw one tag bit with 2 pixels.
BoardImage render_board(const BoardSpec& spec, double dpi);

}  // namespace vbc::perception
