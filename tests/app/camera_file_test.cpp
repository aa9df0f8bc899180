#include "vbc/app/io/camera_file.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class CameraFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_camera_file_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CameraFileTest, VispXmlRoundTripsBothModels) {
  CameraFile in;
  in.cam.initPersProjWithDistortion(601.5, 598.25, 321.0, 239.5, -0.12, 0.125);
  in.width = 640;
  in.height = 480;
  in.name = "wrist";
  save_camera_xml(dir_ / "cam.xml", in);
  const auto out = load_camera_file(dir_ / "cam.xml");
  EXPECT_EQ(out.name, "wrist");
  EXPECT_EQ(out.width, 640u);
  EXPECT_DOUBLE_EQ(out.cam.get_px(), 601.5);
  EXPECT_DOUBLE_EQ(out.cam.get_v0(), 239.5);
  EXPECT_DOUBLE_EQ(out.cam.get_kud(), -0.12);
  EXPECT_DOUBLE_EQ(out.cam.get_kdu(), 0.125);
  // No temporary file is left beside it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1);
}

TEST_F(CameraFileTest, RosYamlRoundTripsAndMapsK1ToViSPRadialModel) {
  const cv::Matx33d k(550, 0, 310, 0, 552, 245, 0, 0, 1);
  save_camera_yaml(dir_ / "cam.yaml", "scene", 640, 480, k, {-0.2, 0, 0, 0, 0});
  const auto out = load_camera_file(dir_ / "cam.yaml");
  EXPECT_EQ(out.name, "scene");
  EXPECT_DOUBLE_EQ(out.cam.get_px(), 550);
  EXPECT_DOUBLE_EQ(out.cam.get_py(), 552);
  EXPECT_DOUBLE_EQ(out.cam.get_kud(), -0.2);
  // kdu inverts kud: a point distorted by kud and undistorted by kdu comes back within 1.5 px
  // anywhere in the image. ViSP's one-coefficient inverse is exact only to first order: with
  // this strong k1 = -0.2 the fitted kdu is 0.7 px off at x = 0.3 and 1.4 px at the edge.
  for (double x : {-0.5, -0.3, -0.1, 0.1, 0.3, 0.5}) {
    double u = 0, v = 0, xb = 0, yb = 0;
    vpMeterPixelConversion::convertPoint(out.cam, x, 0.3 * x, u, v);
    vpPixelMeterConversion::convertPoint(out.cam, u, v, xb, yb);
    EXPECT_NEAR(xb * out.cam.get_px(), x * out.cam.get_px(), 1.5) << x;
  }
}

TEST_F(CameraFileTest, ImpossibleOrMalformedFilesNameTheFileAndValue) {
  std::ofstream(dir_ / "zero.yaml") << "camera_matrix: {rows: 3, cols: 3, data: [0, 0, 320, 0, 500, 240, 0, 0, 1]}\n";
  try {
    load_camera_file(dir_ / "zero.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("zero.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("px (must be > 0) = 0"));
  }
  std::ofstream(dir_ / "short.yaml") << "camera_matrix: {rows: 3, cols: 3, data: [500, 0, 320]}\n";
  EXPECT_THROW(load_camera_file(dir_ / "short.yaml"), std::invalid_argument);
  std::ofstream(dir_ / "far.yaml") << "image_width: 640\nimage_height: 480\n"
                                      "camera_matrix: {rows: 3, cols: 3, data: [500, 0, 3200, 0, 500, 240, 0, 0, 1]}\n";
  EXPECT_THROW(load_camera_file(dir_ / "far.yaml"), std::invalid_argument);
  std::ofstream(dir_ / "x.xml") << "<root><camera><name>c</name><model><type>perspectiveProjWithoutDistortion</type>"
                                   "<px>0</px><py>500</py><u0>320</u0><v0>240</v0></model></camera></root>";
  EXPECT_THROW(load_camera_file(dir_ / "x.xml"), std::invalid_argument);
  EXPECT_THROW(load_camera_file(dir_ / "missing.xml"), std::invalid_argument);
  EXPECT_THROW(load_camera_file(dir_ / "zero.txt"), std::invalid_argument);
}

// Inputs the camera_yaml fuzz target found (tests/fuzz/regressions/camera_yaml/): yaml-cpp's own
// exceptions escaped, naming no file.
TEST_F(CameraFileTest, MisshapenYamlNamesTheFileAndField) {
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& what) {
    std::ofstream(dir_ / name) << text;
    try {
      load_camera_file(dir_ / name);
      ADD_FAILURE() << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(name));
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  const std::string k = "camera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n";
  expect_error("scalar.yaml", "im:begK i[i", "expected a YAML mapping");
  expect_error("width.yaml", k + "image_width: -640\n", "field 'image_width' has a bad value '-640'");
  expect_error("name.yaml", k + "camera_name: [a, b]\n", "field 'camera_name' has a bad value");
  expect_error("model.yaml", k + "distortion_model: {a: 1}\n", "field 'distortion_model' has a bad value");
  expect_error("k.yaml", "camera_matrix: 5\n", "field 'camera_matrix' needs 9 numbers");
  expect_error("d.yaml", k + "D: 0.1\n", "field 'distortion_coefficients' needs 5 numbers");
}

TEST_F(CameraFileTest, IntrinsicsArgument) {
  const auto cam = parse_intrinsics("615.1,615.2,312.1,243.4");
  EXPECT_DOUBLE_EQ(cam.get_py(), 615.2);
  EXPECT_THROW(parse_intrinsics("615,615,312"), std::invalid_argument);
  EXPECT_THROW(parse_intrinsics("615,x,312,243"), std::invalid_argument);
  try {
    parse_intrinsics("0,615,312,243");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("--intrinsics: impossible camera: px"));
  }
}

}  // namespace
}  // namespace vbc::app
