// vbc train / eval / export through the executable: exit codes, files, JSON, bad input.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "idx_files.hpp"
#include "shapes.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using ::testing::HasSubstr;

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr
};

CliRun vbc(const std::string& args) {
  CliRun r;
  const std::string cmd = std::string(VBC_BINARY) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Cli, TrainEvalExportOnShapes) {
  TempDir dir("cli_ok");
  const fs::path data = dir.path / "shapes", model = dir.path / "model";
  testing::write_shape_folder(data, 12, 32, 3);
  CliRun r = vbc("train --data " + data.string() + " --input-size 32 --epochs 2 --batch 8 --seed 3 --threads 1 --out " + model.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("trained 2 epoch(s)"));
  for (const char* f : {"model.onnx", "model.json", "checkpoint.pt", "metrics.json", "learning_curves.png"}) {
    EXPECT_TRUE(fs::is_regular_file(model / f)) << f;
  }

  r = vbc("eval --model " + model.string() + " --data " + data.string() + " --json -");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  ASSERT_TRUE(j.contains("accuracy"));
  ASSERT_EQ(j["heads"].size(), 1U);
  EXPECT_EQ(j["heads"][0]["name"], "object");
  EXPECT_EQ(j["heads"][0]["recall"].size(), 3U);
  EXPECT_EQ(j["heads"][0]["confusion"].size(), 3U);
  EXPECT_DOUBLE_EQ(j["accuracy"].template get<double>(), j["heads"][0]["accuracy"].template get<double>());
  std::size_t total = 0, diagonal = 0;
  for (int t = 0; t < 3; ++t) {
    for (int p = 0; p < 3; ++p) total += j["heads"][0]["confusion"][t][p].template get<std::size_t>();
    diagonal += j["heads"][0]["confusion"][t][t].template get<std::size_t>();
  }
  EXPECT_EQ(total, 36U);
  EXPECT_DOUBLE_EQ(j["accuracy"].template get<double>(), static_cast<double>(diagonal) / 36.0);

  r = vbc("eval --model " + model.string() + " --data " + data.string() + " --json " + (dir.path / "e.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("head object: accuracy"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir.path / "e.json"))["heads"][0]["samples"], 36);

  r = vbc("export --checkpoint " + model.string() + " --out " + (dir.path / "exported").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(slurp(dir.path / "exported" / "model.onnx"), slurp(model / "model.onnx"));

  r = vbc("train --data " + data.string() + " --input-size 32 --epochs 3 --batch 8 --threads 1 --resume --out " + model.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("trained 3 epoch(s)"));
}

TEST(Cli, BadInputIsOneClearLineAndNoModel) {
  TempDir dir("cli_bad");
  const fs::path model = dir.path / "model";
  auto expect_failure = [&](const std::string& args, const std::string& message) {
    const CliRun r = vbc(args + " --out " + model.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_THAT(r.out, HasSubstr(message));
    EXPECT_FALSE(fs::exists(model));
    EXPECT_FALSE(fs::exists(dir.path / "model.partial"));
  };
  fs::create_directories(dir.path / "empty");
  expect_failure("train --data " + (dir.path / "empty").string(), "is empty");

  testing::write_shape_folder(dir.path / "noimages", 2, 32, 1);
  fs::create_directories(dir.path / "noimages" / "hexagon");
  expect_failure("train --data " + (dir.path / "noimages").string(), "class 'hexagon' has no images");

  testing::write_shape_folder(dir.path / "mixed", 3, 32, 1);
  cv::imwrite((dir.path / "mixed" / "circle" / "x.png").string(), cv::Mat(16, 16, CV_8UC1, cv::Scalar(5)));
  expect_failure("train --data " + (dir.path / "mixed").string() + " --input-size 32", "mixed sizes or channels");

  fs::create_directories(dir.path / "cifar");
  std::ofstream(dir.path / "cifar" / "data_batch_1.bin") << std::string(3073 * 10, 'x');
  expect_failure("train --data " + (dir.path / "cifar").string() + " --format cifar10", "expected 30730000");

  const CliRun r = vbc("eval --model " + (dir.path / "empty").string() + " --data " + (dir.path / "mixed").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("has no model.json"));

  const CliRun usage = vbc("train --data x");
  EXPECT_EQ(usage.code, 2) << usage.out;  // --out is required
}

// An IDX folder of grey images: detected, trained on a subset, scored on its t10k part beside
// the baselines, which fit exactly the model's training split.
TEST(Cli, IdxTrainAndEvalWithBaselines) {
  TempDir dir("cli_idx");
  const fs::path data = dir.path / "idx", model = dir.path / "model";
  for (const char* part : {"train", "t10k"}) {
    std::vector<cv::Mat> images;
    std::vector<int> labels;
    for (int i = 0; i < 40; ++i) {  // class 0 lit on the left half, class 1 on the right
      cv::Mat img(8, 8, CV_8UC1, cv::Scalar(20 + i % 7));
      img(cv::Rect((i % 2) * 4, 0, 4, 8)).setTo(200 + i % 13);
      images.push_back(img);
      labels.push_back(i % 2);
    }
    testing::write_idx_pair(data, part, images, labels, ".gz");
  }
  CliRun r = vbc("train --data " + data.string() + " --max-per-class 15 --val-fraction 0.2 --epochs 1 --threads 1 --out " +
                 model.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("format idx"));
  const auto info = nlohmann::json::parse(slurp(model / "model.json"));
  EXPECT_EQ(info["channels"], 1);
  EXPECT_EQ(info["input_size"], 16);  // 8x8 images: the fast preset's smallest input
  r = vbc("eval --model " + model.string() + " --data " + data.string() + " --baseline --json -");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["samples"], 40);
  ASSERT_EQ(j["baselines"].size(), 2U);
  EXPECT_EQ(j["baselines"][0]["classifier"], "nearest_class_mean");
  EXPECT_EQ(j["baselines"][0]["train_samples"], 24);  // 30 images, 6 held out for validation
  EXPECT_DOUBLE_EQ(j["baselines"][0]["accuracy"].get<double>(), 1.0);
  EXPECT_EQ(j["baselines"][1]["classifier"], "svm_rbf");
  EXPECT_DOUBLE_EQ(j["baselines"][1]["accuracy"].get<double>(), 1.0);

  // An ImageFolder has no training part beside it: --train-data is asked for.
  const fs::path shapes = dir.path / "shapes";
  testing::write_shape_folder(shapes, 4, 16, 3);
  r = vbc("eval --model " + model.string() + " --data " + shapes.string() + " --baseline");
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--train-data"));
}

}  // namespace
}  // namespace vbc::policy
