#include "vbc/perception/calibration_board.hpp"

#include <apriltag/apriltag.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpException.h>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/vision/vpPose.h>

#include "apriltag_family_table.hpp"
#include "vbc/perception/tag_detector.hpp"

namespace vbc::perception {
namespace {

template <typename T>
[[noreturn]] void violated(const char* field, T value, const std::string& constraint) {
  std::ostringstream msg;
  msg << "BoardSpec::" << field << " = " << value << ". Violated constraint: " << constraint;
  throw std::invalid_argument(msg.str());
}

// libapriltag's image of one tag (total_width bits square, white border included).
struct TagBitmap {
  std::vector<unsigned char> pixels;
  int width = 0;
};

TagBitmap tag_bitmap(TagFamily family, int id) {
  const auto fns = internal::apriltag_family_functions(family);
  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> fam(fns.create(), fns.destroy);
  if (id < 0 || static_cast<uint32_t>(id) >= fam->ncodes) {
    throw std::invalid_argument("tag id " + std::to_string(id) + " does not exist in family " +
                                std::string(family_name(family)) + " (ids 0 to " +
                                std::to_string(fam->ncodes - 1) + ")");
  }
  image_u8_t* im = apriltag_to_image(fam.get(), id);
  TagBitmap bitmap;
  bitmap.width = im->width;
  bitmap.pixels.resize(static_cast<std::size_t>(im->width) * im->height);
  for (int y = 0; y < im->height; ++y) {
    for (int x = 0; x < im->width; ++x) {
      bitmap.pixels[static_cast<std::size_t>(y) * im->width + x] = im->buf[y * im->stride + x];
    }
  }
  // image_u8_destroy is not exported by Debian's libapriltag (notes/visp.md section 1).
  free(im->buf);
  free(im);
  return bitmap;
}

// Offsets of the four tag corners from the tag centre, in the detector's corner order.
constexpr double kCornerSign[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};

}  // namespace

std::string board_type_name(BoardType type) {
  switch (type) {
    case BoardType::kAprilTag: return "apriltag";
    case BoardType::kChessboard: return "chessboard";
    case BoardType::kCircles: return "circles";
  }
  return "?";
}

BoardType parse_board_type(const std::string& name) {
  if (name == "apriltag") return BoardType::kAprilTag;
  if (name == "chessboard") return BoardType::kChessboard;
  if (name == "circles") return BoardType::kCircles;
  throw std::invalid_argument("unknown board type '" + name +
                              "'; expected apriltag, chessboard or circles");
}

void BoardSpec::validate() const {
  const int min_features = type == BoardType::kAprilTag ? 1 : 2;
  if (rows < min_features) violated("rows", rows, "rows >= " + std::to_string(min_features));
  if (cols < min_features) violated("cols", cols, "cols >= " + std::to_string(min_features));
  if (!(spacing_m > 0) || !std::isfinite(spacing_m)) violated("spacing_m", spacing_m, "spacing_m > 0");
  if (type == BoardType::kAprilTag) {
    if (!(tag_size_m > 0) || !std::isfinite(tag_size_m)) {
      violated("tag_size_m", tag_size_m, "tag_size_m > 0");
    }
    // The white borders of neighbouring tags must not overlap.
    const double border = tag_size_m / black_square_fraction(family) - tag_size_m;
    if (spacing_m < border * (1 - 1e-9)) {
      violated("spacing_m", spacing_m,
               "spacing_m >= " + std::to_string(border) + " (the two white borders of " +
                   std::string(family_name(family)) + " tags of this size)");
    }
    if (first_id < 0) violated("first_id", first_id, "first_id >= 0");
  }
}

double BoardSpec::pitch_m() const {
  return type == BoardType::kAprilTag ? tag_size_m + spacing_m : spacing_m;
}

std::vector<vpPoint> board_points(const BoardSpec& spec) {
  spec.validate();
  const double pitch = spec.pitch_m();
  std::vector<vpPoint> points;
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      const double x = c * pitch;
      const double y = -r * pitch;
      if (spec.type == BoardType::kAprilTag) {
        const double h = spec.tag_size_m / 2;
        for (const auto& s : kCornerSign) points.emplace_back(x + s[0] * h, y + s[1] * h, 0.0);
      } else {
        points.emplace_back(x, y, 0.0);
      }
    }
  }
  return points;
}

std::optional<BoardView> detect_board(const BoardSpec& spec, const vpImage<unsigned char>& image,
                                      TagDetector* detector, int min_tags) {
  spec.validate();
  if (image.getSize() == 0) throw std::invalid_argument("detect_board: the image is empty");
  const auto model = board_points(spec);
  BoardView view;

  if (spec.type == BoardType::kAprilTag) {
    if (detector == nullptr) throw std::invalid_argument("detect_board: a tag board needs a detector");
    int tags = 0;
    for (const auto& d : detector->detect(image)) {
      const int index = d.id - spec.first_id;
      if (d.family != spec.family || index < 0 || index >= spec.feature_count()) continue;
      ++tags;
      for (int k = 0; k < 4; ++k) {
        view.points.push_back(model[static_cast<std::size_t>(4 * index + k)]);
        view.image_points.push_back(d.corners[static_cast<std::size_t>(k)]);
      }
    }
    if (tags < min_tags) return std::nullopt;
    return view;
  }

  cv::Mat grey;
  vpImageConvert::convert(image, grey);
  const cv::Size pattern(spec.cols, spec.rows);
  std::vector<cv::Point2f> found;
  bool ok = false;
  if (spec.type == BoardType::kChessboard) {
    ok = cv::findChessboardCorners(grey, pattern, found,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (ok) {
      cv::cornerSubPix(grey, found, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    }
  } else {
    ok = cv::findCirclesGrid(grey, pattern, found, cv::CALIB_CB_SYMMETRIC_GRID);
  }
  if (!ok || found.size() != model.size()) return std::nullopt;
  view.points = model;
  for (const auto& p : found) view.image_points.emplace_back(p.y, p.x);  // (i = row, j = col)
  return view;
}

vpHomogeneousMatrix estimate_board_pose(const BoardView& view, const vpCameraParameters& cam) {
  if (view.size() < 4) throw std::runtime_error("a board pose needs at least 4 points");
  vpPose pose;
  for (std::size_t i = 0; i < view.size(); ++i) {
    vpPoint p = view.points[i];
    double x = 0, y = 0;
    vpPixelMeterConversion::convertPoint(cam, view.image_points[i], x, y);
    p.set_x(x);
    p.set_y(y);
    pose.addPoint(p);
  }
  vpHomogeneousMatrix c_M_b;
  try {
    // Planar targets: Lagrange is the robust linear start; VVS refines on all points.
    if (!pose.computePose(vpPose::LAGRANGE, c_M_b)) throw std::runtime_error("no linear pose");
    pose.computePose(vpPose::VIRTUAL_VS, c_M_b);
  } catch (const vpException& e) {
    throw std::runtime_error("no board pose fits the detected points: " + e.getStringMessage());
  }
  return c_M_b;
}

BoardImage render_board(const BoardSpec& spec, double dpi) {
  spec.validate();
  const double px_per_m = dpi / 0.0254;
  const double pitch_px = spec.pitch_m() * px_per_m;
  // Half the printed extent of one feature around its centre.
  double half_feature_m = 0;
  int bits = 0, black_bits = 0;
  if (spec.type == BoardType::kAprilTag) {
    bits = total_width_bits(spec.family);
    black_bits = static_cast<int>(std::lround(bits * black_square_fraction(spec.family)));
    const double bit_px = spec.tag_size_m / black_bits * px_per_m;
    if (bit_px < 2) {
      throw std::invalid_argument("--dpi " + std::to_string(dpi) + " draws a tag bit with " +
                                  std::to_string(bit_px) + " px; at least 2 px needed");
    }
    half_feature_m = spec.tag_size_m / black_bits * bits / 2;
  } else if (spec.type == BoardType::kChessboard) {
    half_feature_m = spec.spacing_m;  // one square around the outer inner corners
  } else {
    half_feature_m = spec.spacing_m / 4;
  }
  const double margin_px = pitch_px + half_feature_m * px_per_m;
  const int width = static_cast<int>(std::ceil(2 * margin_px + (spec.cols - 1) * pitch_px));
  const int height = static_cast<int>(std::ceil(2 * margin_px + (spec.rows - 1) * pitch_px));
  cv::Mat board(height, width, CV_8UC1, cv::Scalar(255));
  auto centre_px = [&](int r, int c) {
    return cv::Point2d(margin_px + c * pitch_px, margin_px + r * pitch_px);
  };

  if (spec.type == BoardType::kAprilTag) {
    const double bit_px = spec.tag_size_m / black_bits * px_per_m;
    for (int r = 0; r < spec.rows; ++r) {
      for (int c = 0; c < spec.cols; ++c) {
        const auto bitmap = tag_bitmap(spec.family, spec.tag_id(r, c));
        const cv::Point2d o = centre_px(r, c) - cv::Point2d(bits * bit_px / 2, bits * bit_px / 2);
        const int x0 = static_cast<int>(std::floor(o.x)), y0 = static_cast<int>(std::floor(o.y));
        const int n = static_cast<int>(std::ceil(bits * bit_px)) + 1;
        for (int y = y0; y < y0 + n && y < height; ++y) {
          for (int x = x0; x < x0 + n && x < width; ++x) {
            // Sample the bit under the pixel centre.
            const int bx = static_cast<int>(std::floor((x + 0.5 - o.x) / bit_px));
            const int by = static_cast<int>(std::floor((y + 0.5 - o.y) / bit_px));
            if (bx < 0 || by < 0 || bx >= bits || by >= bits || x < 0 || y < 0) continue;
            board.at<unsigned char>(y, x) =
                bitmap.pixels[static_cast<std::size_t>(by) * bitmap.width + bx];
          }
        }
      }
    }
  } else if (spec.type == BoardType::kChessboard) {
    // (rows + 1) x (cols + 1) squares; the top-left square is black.
    const cv::Point2d tl = centre_px(0, 0) - cv::Point2d(pitch_px, pitch_px);
    for (int r = 0; r <= spec.rows; ++r) {
      for (int c = 0; c <= spec.cols; ++c) {
        if ((r + c) % 2) continue;
        const cv::Point p0(static_cast<int>(std::lround(tl.x + c * pitch_px)),
                           static_cast<int>(std::lround(tl.y + r * pitch_px)));
        const cv::Point p1(static_cast<int>(std::lround(tl.x + (c + 1) * pitch_px)) - 1,
                           static_cast<int>(std::lround(tl.y + (r + 1) * pitch_px)) - 1);
        cv::rectangle(board, p0, p1, cv::Scalar(0), cv::FILLED);
      }
    }
  } else {
    constexpr int kShift = 4;  // sub-pixel precision of cv::circle
    for (int r = 0; r < spec.rows; ++r) {
      for (int c = 0; c < spec.cols; ++c) {
        const auto p = centre_px(r, c);
        cv::circle(board, cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                                    static_cast<int>(std::lround(p.y * (1 << kShift)))),
                   static_cast<int>(std::lround(half_feature_m * px_per_m * (1 << kShift))),
                   cv::Scalar(0), cv::FILLED, cv::LINE_AA, kShift);
      }
    }
  }
  return {board, px_per_m, centre_px(0, 0)};
}

}  // namespace vbc::perception
