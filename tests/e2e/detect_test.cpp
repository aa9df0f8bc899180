// End-to-end tests of `vbc detect`: the binary on real files, its JSON Lines and annotated
// output, and every bad input of issue 2 (one-line error, non-zero exit, no output file).

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using nlohmann::json;

const fs::path kImage = fs::path(VBC_TESTDATA_DIR) / "perception" / "AprilTag.pgm";
const fs::path kCamera = fs::path(VBC_TESTDATA_DIR) / "perception" / "AprilTag.xml";
const fs::path kRegistry = fs::path(VBC_TESTDATA_DIR) / "perception" / "registry.yaml";

struct CliResult {
  int code = -1;
  std::string out;
  std::vector<std::string> err_lines;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

class DetectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vbc_detect_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult vbc(const std::string& args) {
    const auto out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(VBC_BINARY) + " " + args + " >" + out.string() + " 2>" +
                            err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err_lines = lines_of(slurp(err));
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  // Every file in the test folder except the inputs the test wrote: the outputs, and any
  // temporary sibling left behind.
  std::vector<std::string> outputs(const std::set<std::string>& inputs) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (!inputs.count(e.path().filename().string())) out.push_back(e.path().filename().string());
    }
    return out;
  }

  // The bad-input contract: one line on stderr, exit 1, and neither output nor temporary files.
  void expect_clean_failure(const std::string& args, const std::string& message,
                            const std::set<std::string>& inputs = {}) {
    const auto r = vbc(args + " --json " + (dir_ / "out.jsonl").string() + " --annotate " +
                       (dir_ / "out.png").string());
    EXPECT_EQ(r.code, 1) << args;
    ASSERT_EQ(r.err_lines.size(), 1u) << args << ": stderr should be one line";
    EXPECT_THAT(r.err_lines[0], StartsWith("vbc: error: ")) << args;
    EXPECT_THAT(r.err_lines[0], HasSubstr(message)) << args;
    EXPECT_THAT(outputs(inputs), ::testing::IsEmpty()) << args;
  }

  fs::path write(const std::string& name, const std::string& content) {
    std::ofstream(dir_ / name, std::ios::binary) << content;
    return dir_ / name;
  }

  fs::path dir_;
};

// --- success --------------------------------------------------------------------------------

TEST_F(DetectCli, HelpListsEveryFlagOfTheIssue) {
  const auto r = vbc("detect --help");
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--family", "--tag-size", "--camera", "--intrinsics", "--decimate",
                           "--threads", "--track", "--registry", "--json", "--annotate"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
}

TEST_F(DetectCli, AnImageGivesOneJsonLineAndAnAnnotatedImage) {
  const auto json_path = dir_ / "tags.jsonl", png = dir_ / "annotated.png";
  const auto r = vbc("detect " + kImage.string() + " --camera " + kCamera.string() +
                     " --tag-size 0.053 --json " + json_path.string() + " --annotate " + png.string());
  ASSERT_EQ(r.code, 0);
  const auto lines = lines_of(slurp(json_path));
  ASSERT_EQ(lines.size(), 1u);
  const auto frame = json::parse(lines[0]);
  EXPECT_EQ(frame["frame"], 0);
  EXPECT_EQ(frame["source"], kImage.string());
  ASSERT_EQ(frame["tags"].size(), 12u);
  for (std::size_t k = 0; k < 12; ++k) {
    const auto& tag = frame["tags"][k];
    EXPECT_EQ(tag["family"], "36h11");
    EXPECT_EQ(tag["id"], 8 + static_cast<int>(k));
    EXPECT_EQ(tag["corners"].size(), 4u);
    EXPECT_EQ(tag["center"].size(), 2u);
    EXPECT_GT(tag["margin"].get<double>(), 20.0);
    ASSERT_TRUE(tag.contains("pose"));
    EXPECT_EQ(tag["pose"]["t"].size(), 3u);
    EXPECT_EQ(tag["pose"]["tu"].size(), 3u);
    EXPECT_FALSE(tag["pose"]["tracked"].get<bool>());
    EXPECT_LT(tag["pose"]["reproj_px"].get<double>(), 1.0);
    // Every tag of the sheet lies 0.35 to 0.6 m in front of the camera.
    EXPECT_GT(tag["pose"]["t"][2].get<double>(), 0.35);
    EXPECT_LT(tag["pose"]["t"][2].get<double>(), 0.6);
  }
  // Tag 8 against ViSP's ground truth (the unit tests check all twelve to 2 mm).
  EXPECT_NEAR(frame["tags"][0]["pose"]["t"][0].get<double>(), -0.02337, 0.002);
  EXPECT_NEAR(frame["tags"][0]["pose"]["t"][2].get<double>(), 0.56052, 0.002);
  const cv::Mat annotated = cv::imread(png.string());
  ASSERT_FALSE(annotated.empty());
  EXPECT_EQ(annotated.cols, 640);
  EXPECT_EQ(annotated.rows, 480);
  EXPECT_EQ(r.out.find("12 tags") != std::string::npos, true) << r.out;
}

TEST_F(DetectCli, WithoutSizeOrIntrinsicsThereIsNoPose) {
  const auto r = vbc("detect " + kImage.string() + " --json -");
  ASSERT_EQ(r.code, 0);
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 1u);
  const auto frame = json::parse(lines[0]);
  ASSERT_EQ(frame["tags"].size(), 12u);
  EXPECT_FALSE(frame["tags"][0].contains("pose"));
  EXPECT_FALSE(frame.contains("objects"));
}

TEST_F(DetectCli, ARegistryGivesObjectsInTheWorldOfTheReferenceTag) {
  const auto r = vbc("detect " + kImage.string() + " --camera " + kCamera.string() +
                     " --registry " + kRegistry.string() + " --json -");
  ASSERT_EQ(r.code, 0) << (r.err_lines.empty() ? "" : r.err_lines.back());
  const auto frame = json::parse(lines_of(r.out).at(0));
  ASSERT_EQ(frame["objects"].size(), 3u);
  std::map<std::string, json> by_name;
  for (const auto& o : frame["objects"]) by_name[o["name"]] = o;
  ASSERT_TRUE(by_name.count("tag8_object"));
  EXPECT_EQ(by_name["tag8_object"]["kind"], "object");
  EXPECT_EQ(by_name["tag8_object"]["class"], "marker");
  EXPECT_EQ(by_name["tag15_bin"]["kind"], "bin");
  for (const auto& [name, o] : by_name) {
    ASSERT_TRUE(o.contains("w_M_o")) << name;
    // All tags are printed on one sheet with the world tag: z = 0 in the world, within 1 cm
    // (the paper is not quite flat), and 2 to 30 cm away from the world tag.
    EXPECT_NEAR(o["w_M_o"]["t"][2].get<double>(), 0.0, 0.01) << name;
    const double d = std::hypot(o["w_M_o"]["t"][0].get<double>(), o["w_M_o"]["t"][1].get<double>());
    EXPECT_GT(d, 0.02) << name;
    EXPECT_LT(d, 0.30) << name;
  }
  // Only registered tags carry a size, so only they have a pose.
  for (const auto& tag : frame["tags"]) {
    const int id = tag["id"];
    EXPECT_EQ(tag.contains("pose"), id == 8 || id == 12 || id == 15 || id == 19) << id;
  }
}

TEST_F(DetectCli, AFolderIsReadInNameOrderIntoAnAnnotatedVideo) {
  fs::create_directories(dir_ / "frames");
  fs::copy_file(kImage, dir_ / "frames" / "b.pgm");
  const cv::Mat grey = cv::imread(kImage.string(), cv::IMREAD_GRAYSCALE);
  cv::Mat flipped;
  cv::flip(grey, flipped, 1);  // mirrored tags do not decode
  cv::imwrite((dir_ / "frames" / "a.png").string(), flipped);
  std::ofstream(dir_ / "frames" / "notes.txt") << "not an image";
  const auto avi = dir_ / "out.avi";
  const auto r = vbc("detect " + (dir_ / "frames").string() + " --json - --annotate " + avi.string());
  ASSERT_EQ(r.code, 0);
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_THAT(json::parse(lines[0])["source"].get<std::string>(), HasSubstr("a.png"));
  EXPECT_EQ(json::parse(lines[0])["tags"].size(), 0u);
  EXPECT_EQ(json::parse(lines[1])["frame"], 1);
  EXPECT_EQ(json::parse(lines[1])["tags"].size(), 12u);
  cv::VideoCapture video(avi.string());
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  cv::Mat f;
  while (video.read(f)) ++frames;
  EXPECT_EQ(frames, 2);
}

TEST_F(DetectCli, AVideoWithTrackingKeepsATagThroughAnUndecodableFrame) {
  // Five frames of the sheet; in the third, tag 8's code is painted over (corners visible).
  const auto mp4 = dir_ / "clip.avi";
  {
    const cv::Mat grey = cv::imread(kImage.string(), cv::IMREAD_GRAYSCALE);
    cv::Mat bgr;
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    cv::VideoWriter writer(mp4.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                           bgr.size());
    ASSERT_TRUE(writer.isOpened());
    for (int n = 0; n < 5; ++n) {
      cv::Mat f = bgr.clone();
      // Tag 8 spans u 245-327, v 35-74 around (286, 53).
      if (n == 2) cv::rectangle(f, cv::Rect(266, 46, 40, 14), cv::Scalar(128, 128, 128), cv::FILLED);
      writer.write(f);
    }
  }
  const auto r = vbc("detect " + mp4.string() + " --intrinsics 615.1674805,615.1675415,312.1889954,243.4373779"
                     " --tag-size 0.053 --track --json -");
  ASSERT_EQ(r.code, 0);
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 5u);
  const auto third = json::parse(lines[2]);
  EXPECT_EQ(third["frame"], 2);
  EXPECT_EQ(third["source"], mp4.string());
  bool tag8_tracked = false;
  for (const auto& tag : third["tags"]) {
    if (tag["id"] == 8) {
      tag8_tracked = tag["pose"]["tracked"].get<bool>();
      EXPECT_TRUE(tag["margin"].is_null());
    }
  }
  EXPECT_TRUE(tag8_tracked) << lines[2];
}

// --- bad input (issue 2, Acceptance) ------------------------------------------------------------

TEST_F(DetectCli, AMissingFile) {
  expect_clean_failure("detect " + (dir_ / "nope.png").string(), "no such file");
}

TEST_F(DetectCli, AnUnreadableFile) {
  const auto bad = write("garbage.png", "this is not a PNG file at all");
  expect_clean_failure("detect " + bad.string(), "not a readable image", {"garbage.png"});
}

TEST_F(DetectCli, AnEmptyImage) {
  const auto empty = write("empty.png", "");
  expect_clean_failure("detect " + empty.string(), "empty file", {"empty.png"});
}

TEST_F(DetectCli, ACorruptVideo) {
  std::string junk(20000, '\0');
  for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<char>((i * 7919) % 251);
  const auto bad = write("broken.mp4", junk);
  expect_clean_failure("detect " + bad.string(), "broken.mp4", {"broken.mp4"});
}

TEST_F(DetectCli, ACorruptImageInAFolderLeavesNoPartialOutput) {
  fs::create_directories(dir_ / "frames");
  fs::copy_file(kImage, dir_ / "frames" / "0001.pgm");
  std::ofstream(dir_ / "frames" / "0002.png") << "truncated";
  const auto r = vbc("detect " + (dir_ / "frames").string() + " --json " +
                     (dir_ / "out.jsonl").string() + " --annotate " + (dir_ / "out.avi").string());
  EXPECT_EQ(r.code, 1);
  ASSERT_FALSE(r.err_lines.empty());
  EXPECT_THAT(r.err_lines.back(), HasSubstr("0002.png"));
  EXPECT_THAT(outputs({"frames"}), ::testing::IsEmpty());
}

TEST_F(DetectCli, ACameraFileWithImpossibleValues) {
  const auto xml = write("bad.xml", R"(<?xml version="1.0"?>
<root><camera><name>c</name><image_width>640</image_width><image_height>480</image_height>
<model><type>perspectiveProjWithoutDistortion</type><px>-615</px><py>615</py><u0>312</u0><v0>243</v0></model>
</camera></root>
)");
  expect_clean_failure("detect " + kImage.string() + " --tag-size 0.053 --camera " + xml.string(),
                       "px", {"bad.xml"});
  const auto yaml = write("bad.yaml", R"(image_width: 640
image_height: 480
camera_name: c
camera_matrix: {rows: 3, cols: 3, data: [615, 0, 312, 0, 615, 9000, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}
)");
  expect_clean_failure("detect " + kImage.string() + " --tag-size 0.053 --camera " + yaml.string(),
                       "v0", {"bad.xml", "bad.yaml"});
  expect_clean_failure("detect " + kImage.string() + " --intrinsics 0,615,312,243", "px",
                       {"bad.xml", "bad.yaml"});
}

TEST_F(DetectCli, AnUnknownFamily) {
  expect_clean_failure("detect " + kImage.string() + " --family 36h12", "unknown tag family '36h12'");
}

TEST_F(DetectCli, ANonPositiveTagSize) {
  expect_clean_failure("detect " + kImage.string() + " --tag-size 0", "--tag-size");
  expect_clean_failure("detect " + kImage.string() + " --tag-size -0.05", "must be > 0");
}

TEST_F(DetectCli, ARegistryNamingATagTwice) {
  const auto yaml = write("twice.yaml", R"(objects:
  - name: a
    tags: [{id: 8, size: 0.053}]
bins:
  - name: b
    tags: [{id: 8, size: 0.053}]
)");
  expect_clean_failure("detect " + kImage.string() + " --camera " + kCamera.string() +
                           " --registry " + yaml.string(),
                       "tag 36h11 id 8 is named twice", {"twice.yaml"});
}

}  // namespace
