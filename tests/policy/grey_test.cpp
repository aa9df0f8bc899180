// Grey data sets end to end: an IDX set of grey shapes trains a 1-channel fast model at an
// input size that follows the data, and each model accepts the other kind of image.
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "idx_files.hpp"
#include "shapes.hpp"
#include "vbc/policy/evaluation.hpp"
#include "vbc/policy/policy_model.hpp"
#include "vbc/policy/torch_reference.hpp"
#include "vbc/policy/trainer.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// `per_class` grey 28x28 shapes of each class, as an IDX pair `<prefix>-*`.
void write_grey_shapes(const fs::path& dir, const std::string& prefix, int per_class, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<cv::Mat> images;
  std::vector<int> labels;
  for (int i = 0; i < per_class * 3; ++i) {
    const int cls = i % 3;
    cv::Mat img = testing::background(28, 28, rng);
    testing::draw_shape(img, cls, rng, 10, 26);
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    images.push_back(grey);
    labels.push_back(cls);
  }
  testing::write_idx_pair(dir, prefix, images, labels, ".gz");
  std::ofstream(dir / "classes.txt") << "circle\nsquare\ntriangle\n";
}

TEST(InputSize, FollowsStillImagesAndKeepsThePresetForVideo) {
  PolicyConfig fast;
  EXPECT_EQ(fast.effective_input_size(28), 32);   // MNIST: up to a multiple of 8
  EXPECT_EQ(fast.effective_input_size(32), 32);   // CIFAR-10
  EXPECT_EQ(fast.effective_input_size(5), 16);    // at least two multiples
  EXPECT_EQ(fast.effective_input_size(640), 96);  // at most the preset's default
  EXPECT_EQ(fast.effective_input_size(0), 96);    // video crops
  PolicyConfig paper;
  paper.arch = Arch::kPaper;
  EXPECT_EQ(paper.effective_input_size(28), 28);
  EXPECT_EQ(paper.effective_input_size(30), 32);
  EXPECT_EQ(paper.effective_input_size(0), 480);
  fast.input_size = 64;
  EXPECT_EQ(fast.effective_input_size(28), 64);  // asked for: kept
}

TEST(TrainingLength, AtLeastThreeThousandStepsAndAQuarterOfThemAsPatience) {
  PolicyConfig cfg;  // batch 64
  EXPECT_EQ(cfg.effective_epochs(48000), 20);   // 750 steps an epoch: 15,000 in 20 epochs
  EXPECT_EQ(cfg.effective_epochs(400), 429);    // 7 steps an epoch: ceil(3000 / 7)
  EXPECT_EQ(cfg.effective_epochs(0), 3000);     // no sample: one step an epoch
  EXPECT_EQ(cfg.effective_patience(20), 5);
  EXPECT_EQ(cfg.effective_patience(429), 107);
  EXPECT_EQ(cfg.effective_patience(8), 5);
  cfg.epochs = 7;
  cfg.early_stop_patience = 0;
  EXPECT_EQ(cfg.effective_epochs(400), 7);  // asked for: kept
  EXPECT_EQ(cfg.effective_patience(7), 0);
}

TEST(Grey, IdxShapesTrainAOneChannelModelEndToEnd) {
  TempDir dir("grey_e2e");
  write_grey_shapes(dir.path, "train", 80, 1);
  write_grey_shapes(dir.path, "t10k", 40, 2);
  const Dataset data = read_idx(dir.path, DataPart::kTrain);
  PolicyConfig cfg = testing::small_fast_config();
  cfg.input_size = 0;  // follow the data: 28 -> 32
  const TrainResult r = train(data, cfg, dir.path / "model", false);
  EXPECT_EQ(r.parameters, parameter_count(Arch::kFast, 32, {3}, 1));
  EXPECT_LT(r.parameters, parameter_count(Arch::kFast, 32, {3}, 3));

  std::ifstream json_in(dir.path / "model" / "model.json");
  const auto j = nlohmann::json::parse(json_in);
  EXPECT_EQ(j["channels"], 1);
  EXPECT_EQ(j["input"]["channels"], "grey");
  EXPECT_EQ(j["input_size"], 32);
  EXPECT_EQ(j["normalisation"]["mean"].size(), 1U);

  PolicyModel model = PolicyModel::load(dir.path / "model");
  EXPECT_EQ(model.info().channels, 1);
  const Dataset test = read_idx(dir.path, DataPart::kTest);
  const auto reports = evaluate(model, test, 1);
  ASSERT_EQ(reports.size(), 1U);
  EXPECT_GE(reports[0].accuracy, 0.9);
  std::printf("grey held-out accuracy %.4f\n", reports[0].accuracy);

  // LibTorch eager and OpenCV DNN agree on 1-channel input.
  std::vector<cv::Mat> crops;
  for (int i = 0; i < 4; ++i) crops.push_back(model.crop(test.images[static_cast<std::size_t>(i)], {}));
  ASSERT_EQ(crops[0].type(), CV_8UC1);
  std::vector<float> planar(4 * 32 * 32);
  for (int i = 0; i < 4; ++i) to_planar(crops[static_cast<std::size_t>(i)], model.info().norm, planar.data() + i * 32 * 32);
  auto torch_net = internal::TorchReference::load(dir.path / "model");
  EXPECT_LE(cv::norm(torch_net.predict_planar(planar, 4)[0], model.predict(crops)[0], cv::NORM_INF), 1e-4);

  // A colour image of the same content gives the grey model's answer (converted once).
  std::vector<cv::Mat> colour;
  for (const auto& c : crops) {
    cv::Mat bgr;
    cv::cvtColor(c, bgr, cv::COLOR_GRAY2BGR);
    colour.push_back(bgr);
  }
  EXPECT_LE(cv::norm(model.predict(colour)[0], model.predict(crops)[0], cv::NORM_INF), 1e-5);
}

TEST(Grey, MaxPerClassTrainsOnTheFirstImagesOfEachClass) {
  TempDir dir("grey_limit");
  write_grey_shapes(dir.path, "train", 30, 4);
  PolicyConfig cfg = testing::small_fast_config();
  cfg.epochs = 1;
  cfg.max_per_class = 10;
  const TrainResult r = train(read_idx(dir.path, DataPart::kTrain), cfg, dir.path / "model", false);
  EXPECT_EQ(r.train_samples + r.val_samples, 30U);
  std::ifstream metrics(dir.path / "model" / "metrics.json");
  EXPECT_EQ(nlohmann::json::parse(metrics)["config"]["max_per_class"], 10);
}

TEST(Grey, PaperPresetTakesRgbAndAColourModelTakesGrey) {
  TempDir dir("grey_paper");
  write_grey_shapes(dir.path, "train", 20, 3);
  const Dataset data = read_idx(dir.path, DataPart::kTrain);
  PolicyConfig cfg = testing::small_fast_config();
  cfg.arch = Arch::kPaper;
  cfg.input_size = 0;  // 28, a multiple of 4
  cfg.epochs = 1;
  train(data, cfg, dir.path / "paper", false);
  PolicyModel paper = PolicyModel::load(dir.path / "paper");
  EXPECT_EQ(paper.info().channels, 3);  // the reference design's RGB input
  EXPECT_EQ(paper.info().input_size, 28);
  const cv::Mat grey = data.images[0];
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const auto from_grey = paper.predict({grey});
  EXPECT_LE(cv::norm(from_grey[0], paper.predict({bgr})[0], cv::NORM_INF), 1e-5);
  // And the whole test part, grey, through evaluate().
  const auto reports = evaluate(paper, data, 1);
  EXPECT_EQ(reports[0].samples, 60U);
}

}  // namespace
}  // namespace vbc::policy
