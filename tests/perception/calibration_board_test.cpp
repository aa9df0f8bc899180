#include "vbc/perception/calibration_board.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "../support/planar_render.hpp"
#include "vbc/perception/intrinsic_calibration.hpp"
#include "vbc/perception/tag_detector.hpp"

namespace vbc::perception {
namespace {

vpCameraParameters camera() {
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(700, 700, 320, 240);
  return cam;
}

// The board seen from 0.5 m, tilted, so its rendering, detection and geometry must agree.
vpHomogeneousMatrix view_of(const BoardSpec& spec) {
  const double cx = (spec.cols - 1) * spec.pitch_m() / 2, cy = -(spec.rows - 1) * spec.pitch_m() / 2;
  return vpHomogeneousMatrix(0, 0, 0.5, 0, 0, 0) * vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
         vpHomogeneousMatrix(0, 0, 0, 0.3, -0.2, 0.1) * vpHomogeneousMatrix(-cx, -cy, 0, 0, 0, 0);
}

double max_corner_error_px(const BoardView& view, const vpHomogeneousMatrix& c_M_b) {
  const auto res = reprojection_residuals(view, c_M_b, camera());
  double worst = 0;
  for (std::size_t i = 0; i < res.size(); i += 2) worst = std::max(worst, std::hypot(res[i], res[i + 1]));
  return worst;
}

class TagBoardFamilies : public ::testing::TestWithParam<TagFamily> {};

TEST_P(TagBoardFamilies, RenderedBoardIsDetectedWhereItsGeometrySaysEveryTagIs) {
  BoardSpec spec;
  spec.family = GetParam();
  spec.rows = 3;
  spec.cols = 4;
  spec.tag_size_m = 0.03;
  spec.first_id = 5;
  // Room for the white quiet zone of every family: two border widths.
  spec.spacing_m = 2 * (spec.tag_size_m / black_square_fraction(spec.family) - spec.tag_size_m) + 0.004;
  const auto print = render_board(spec, 300);
  TagDetectorConfig config;
  config.families = {spec.family};
  TagDetector detector(config);
  const auto c_M_b = view_of(spec);
  const auto image = test::render_plane(print.image, print.px_per_m, print.origin_px, c_M_b, camera(), 640, 480);
  const auto view = detect_board(spec, image, &detector, spec.feature_count());
  ASSERT_TRUE(view.has_value()) << "not every tag of " << family_name(spec.family) << " was found";
  EXPECT_EQ(view->size(), 4u * spec.feature_count());
  EXPECT_LT(max_corner_error_px(*view, c_M_b), 0.75);
}

INSTANTIATE_TEST_SUITE_P(AllFamilies, TagBoardFamilies, ::testing::ValuesIn(kAllTagFamilies),
                         [](const auto& info) { return std::string(family_name(info.param)); });

TEST(CalibrationBoard, ChessboardAndCirclesAreFoundWithTheirGeometry) {
  for (const auto type : {BoardType::kChessboard, BoardType::kCircles}) {
    BoardSpec spec;
    spec.type = type;
    spec.rows = 5;
    spec.cols = 7;
    spec.spacing_m = 0.025;
    const auto print = render_board(spec, 300);
    const auto c_M_b = view_of(spec);
    const auto view = detect_board(spec, test::render_plane(print.image, print.px_per_m, print.origin_px, c_M_b, camera(), 640, 480), nullptr);
    ASSERT_TRUE(view.has_value()) << board_type_name(type);
    EXPECT_EQ(view->size(), 35u);
    EXPECT_LT(max_corner_error_px(*view, c_M_b), 0.75) << board_type_name(type);
  }
}

TEST(CalibrationBoard, PrintScaleFollowsDpi) {
  BoardSpec spec;
  spec.type = BoardType::kChessboard;
  spec.rows = 5;
  spec.cols = 7;
  spec.spacing_m = 0.0254;  // one inch squares
  const auto print = render_board(spec, 100);
  EXPECT_DOUBLE_EQ(print.px_per_m * 0.0254, 100.0);
  // 8 squares across plus a one-square margin each side, 100 px each.
  EXPECT_NEAR(print.image.cols, 100 * (spec.cols + 1) + 2 * 100, 2);
}

TEST(CalibrationBoard, RejectsImpossibleSpecs) {
  BoardSpec spec;
  spec.spacing_m = 0.001;  // white borders of 36h11 3 cm tags need 7.5 mm
  EXPECT_THROW(spec.validate(), std::invalid_argument);
  spec = {};
  spec.tag_size_m = -1;
  EXPECT_THROW(spec.validate(), std::invalid_argument);
  spec = {};
  spec.type = BoardType::kChessboard;
  spec.rows = 1;
  EXPECT_THROW(spec.validate(), std::invalid_argument);
  EXPECT_THROW(parse_board_type("aprilgrid"), std::invalid_argument);
  BoardSpec big;
  big.family = TagFamily::k16h5;
  big.rows = 10;  // 16h5 has 30 tags: ids 0..79 do not exist
  big.spacing_m = 0.02;
  EXPECT_THROW(render_board(big, 100), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::perception
