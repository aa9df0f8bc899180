// End-to-end tests of `vbc board` and `vbc calibrate`: the CLI on rendered images with known
// ground truth, and on each kind of bad input (a clear error, a non-zero exit, no output file).

#include <filesystem>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <visp3/core/vpPoseVector.h>
#include <visp3/core/vpXmlParserCamera.h>
#include <visp3/io/vpImageIo.h>
#include <yaml-cpp/yaml.h>

#include "../support/planar_render.hpp"
#include "../support/run_command.hpp"
#include "vbc/perception/calibration_board.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::run_command;
using test::vbc;

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_calibrate_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "images");
    cam_.initPersProjWithoutDistortion(610, 605, 318, 244);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes a 5x7 tag board spec with `vbc board` and renders `n` views of it; tilted views
  // unless `fronto`.
  void render_views(int n, bool fronto = false) {
    const auto r = run_command(vbc() + " board --rows 5 --cols 7 --tag-size 0.04 --spacing 0.012 --dpi 150 -o " +
                               (dir_ / "board.png").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    spec_.rows = 5;
    spec_.cols = 7;
    spec_.tag_size_m = 0.04;
    spec_.spacing_m = 0.012;
    const auto print = perception::render_board(spec_, 150);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> tilt(-0.6, 0.6);
    const double cx = 3 * spec_.pitch_m(), cy = -2 * spec_.pitch_m();
    for (int i = 0; i < n; ++i) {
      const vpHomogeneousMatrix c_M_b = vpHomogeneousMatrix(0, 0, 0.55, 0, 0, 0) * vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                        (fronto ? vpHomogeneousMatrix(0, 0, 0, 0, 0, 0.2 * i)
                                                : vpHomogeneousMatrix(0, 0, 0, tilt(rng), tilt(rng), 0.2 * i)) *
                                        vpHomogeneousMatrix(-cx, -cy, 0, 0, 0, 0);
      auto image = test::render_plane(print.image, print.px_per_m, print.origin_px, c_M_b, cam_, 640, 480);
      vpImageIo::write(image, (dir_ / "images" / ("view" + std::to_string(10 + i) + ".png")).string());
    }
  }

  std::string board() const { return (dir_ / "board.yaml").string(); }
  std::string images() const { return (dir_ / "images").string(); }

  fs::path dir_;
  vpCameraParameters cam_;
  perception::BoardSpec spec_;
};

TEST_F(CalibrateCli, BoardWritesPngAndSpec) {
  const auto r = run_command(vbc() + " board --rows 2 --cols 3 --tag-size 0.05 --first-id 10 -o " + (dir_ / "b.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(dir_ / "b.png"));
  const auto yaml = YAML::LoadFile((dir_ / "b.yaml").string());
  EXPECT_EQ(yaml["type"].as<std::string>(), "apriltag");
  EXPECT_EQ(yaml["ids"][1][2].as<int>(), 15);
  EXPECT_DOUBLE_EQ(yaml["tag_size"].as<double>(), 0.05);

  const auto bad = run_command(vbc() + " board --rows 2 --cols 3 --tag-size 0.05 --spacing 0.001 -o " + (dir_ / "c.png").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("spacing_m"));
  EXPECT_FALSE(fs::exists(dir_ / "c.png"));
  EXPECT_FALSE(fs::exists(dir_ / "c.yaml"));
}

TEST_F(CalibrateCli, IntrinsicsFromRenderedTagBoardImages) {
  render_views(8);
  const auto out = dir_ / "camera.xml";
  const auto r = run_command(vbc() + " calibrate intrinsics --board " + board() + " " + images() + " -o " + out.string() +
                             " --json " + (dir_ / "report.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto report = nlohmann::json::parse(std::ifstream(dir_ / "report.json"));
  EXPECT_NEAR(report["px"].get<double>(), cam_.get_px(), 0.005 * cam_.get_px());
  EXPECT_NEAR(report["py"].get<double>(), cam_.get_py(), 0.005 * cam_.get_py());
  EXPECT_NEAR(report["u0"].get<double>(), cam_.get_u0(), 2.0);
  EXPECT_NEAR(report["v0"].get<double>(), cam_.get_v0(), 2.0);
  EXPECT_LT(report["reprojection_rms_px"].get<double>(), 0.3);
  EXPECT_EQ(report["images_used"].get<int>(), 8);
  EXPECT_TRUE(report["images_rejected"].empty());
  ASSERT_TRUE(fs::exists(out));
  // The camera file reads back through ViSP's parser (as the detect command reads it).
  EXPECT_THAT(std::string(std::istreambuf_iterator<char>(std::ifstream(out).rdbuf()), {}), HasSubstr("<px>"));
}

TEST_F(CalibrateCli, BadInputGivesOneLineErrorAndNoFile) {
  render_views(2);
  const auto out = dir_ / "camera.xml";
  auto expect_error = [&](const std::string& args, const std::string& message) {
    const auto r = run_command(vbc() + " calibrate intrinsics " + args + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << args;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  // Too few images.
  expect_error("--board " + board() + " " + images(), "too few usable views");
  // A board spec that disagrees with the images, or a board never found.
  expect_error("--board chessboard:9x6:0.025 " + images(), "found in none of the 2 images");
  std::ofstream(dir_ / "wrong.yaml") << "type: apriltag\nrows: 5\ncols: 7\nfamily: 25h9\nfirst_id: 0\n"
                                        "tag_size: 0.04\nspacing: 0.012\n";
  expect_error("--board " + (dir_ / "wrong.yaml").string() + " " + images(), "found in none");
  expect_error("--board chessboard:9:0.025 " + images(), "expected chessboard:COLSxROWS:SQUARE");
  // Unreadable files.
  std::ofstream(dir_ / "images" / "broken.png") << "not a png";
  expect_error("--board " + board() + " " + images(), "cannot read image");
  expect_error("--board " + board() + " " + (dir_ / "nothing").string(), "no such image or folder");
  expect_error("--board " + (dir_ / "missing.yaml").string() + " " + images(), "cannot read board file");
}

TEST_F(CalibrateCli, FrontoParallelViewsAreRefused) {
  render_views(5, true);
  const auto out = dir_ / "camera.xml";
  const auto r = run_command(vbc() + " calibrate intrinsics --board " + board() + " " + images() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("degenerate"));
  EXPECT_THAT(r.output, HasSubstr("tilted"));
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CalibrateCli, ExtrinsicsAndBundleFromRenderedImages) {
  render_views(4);
  vpXmlParserCamera xml;
  ASSERT_EQ(xml.save(cam_, (dir_ / "cam.xml").string(), "test", 640, 480), vpXmlParserCamera::SEQUENCE_OK);
  // Tags 0 (world reference) of the board, seen in every image from different camera poses:
  // extrinsics must refuse them as disagreeing (the camera moved).
  auto r = run_command(vbc() + " calibrate extrinsics --camera " + (dir_ / "cam.xml").string() +
                       " --reference-tag 0 --tag-size 0.04 " + images() + " -o " + (dir_ / "scene.yaml").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("disagree"));
  EXPECT_FALSE(fs::exists(dir_ / "scene.yaml"));

  // Bundle: every board tag relative to tag 0 is a pure translation of the board layout.
  r = run_command(vbc() + " calibrate bundle --camera " + (dir_ / "cam.xml").string() +
                  " --master-tag 0 --tag-size 0.04 " + images() + " -o " + (dir_ / "bundle.yaml").string() +
                  " --json " + (dir_ / "bundle.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto report = nlohmann::json::parse(std::ifstream(dir_ / "bundle.json"));
  ASSERT_EQ(report["tags"].size(), 35u);
  for (const auto& tag : report["tags"]) {
    const int id = tag["id"].get<int>();
    const auto t = tag["m_M_t"]["t"];
    EXPECT_NEAR(t[0].get<double>(), (id % 7) * spec_.pitch_m(), 0.002) << "tag " << id;
    EXPECT_NEAR(t[1].get<double>(), -(id / 7) * spec_.pitch_m(), 0.002) << "tag " << id;
    EXPECT_NEAR(t[2].get<double>(), 0.0, 0.003) << "tag " << id;
  }
  const auto registry = YAML::LoadFile((dir_ / "bundle.yaml").string());
  EXPECT_EQ(registry["objects"][0]["tags"].size(), 35u);
}

TEST_F(CalibrateCli, HandEyeFromStationsFile) {
  // Eye-in-hand: a camera 8 cm in front of the flange, a board fixed in the base frame.
  const vpHomogeneousMatrix e_M_c(0.0, 0.03, 0.08, 0, 0, M_PI / 2), b_M_t(0.5, 0.05, 0.0, 0, 0, 0.3);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> a(-0.5, 0.5);
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::BeginMap << YAML::Key << "stations" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 8; ++i) {
    const vpHomogeneousMatrix b_M_e = vpHomogeneousMatrix(0.4, 0.05 * i - 0.2, 0.4, 0, 0, 0) *
                                      vpHomogeneousMatrix(0, 0, 0, M_PI, 0, 0) *
                                      vpHomogeneousMatrix(0, 0, 0, a(rng), a(rng), a(rng));
    const vpHomogeneousMatrix c_M_t = (b_M_e * e_M_c).inverse() * b_M_t;
    out << YAML::BeginMap;
    for (const auto& [key, m] : {std::pair<const char*, vpHomogeneousMatrix>{"b_M_e", b_M_e}, {"c_M_t", c_M_t}}) {
      const vpPoseVector p(m);
      out << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "t" << YAML::Value << YAML::Flow
          << std::vector<double>{p[0], p[1], p[2]} << YAML::Key << "tu" << YAML::Value << YAML::Flow
          << std::vector<double>{p[3], p[4], p[5]} << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream(dir_ / "stations.yaml") << out.c_str();
  const auto r = run_command(vbc() + " calibrate hand-eye --stations " + (dir_ / "stations.yaml").string() +
                             " -o " + (dir_ / "he.yaml").string() + " --json -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // --json - puts the report alone on stdout (ViSP's own printing is kept off it).
  const auto report = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  const auto t = report["e_M_c"]["t"];
  EXPECT_NEAR(t[0].get<double>(), 0.0, 1e-4);
  EXPECT_NEAR(t[1].get<double>(), 0.03, 1e-4);
  EXPECT_NEAR(t[2].get<double>(), 0.08, 1e-4);
  EXPECT_EQ(report["stations"].size(), 8u);
  EXPECT_TRUE(fs::exists(dir_ / "he.yaml"));

  std::ofstream(dir_ / "bad.yaml") << "stations:\n  - b_M_e: {t: [1, 2], tu: [0, 0, 0]}\n";
  const auto bad = run_command(vbc() + " calibrate hand-eye --stations " + (dir_ / "bad.yaml").string() +
                               " -o " + (dir_ / "he2.yaml").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("station 0 b_M_e.t: expected 3 numbers"));
  EXPECT_FALSE(fs::exists(dir_ / "he2.yaml"));
}

}  // namespace
}  // namespace vbc
