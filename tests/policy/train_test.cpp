// Training end to end on small generated data sets of coloured shapes.
#include "vbc/policy/trainer.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shapes.hpp"
#include "vbc/policy/evaluation.hpp"
#include "vbc/policy/policy_model.hpp"
#include "vbc/policy/torch_reference.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using ::testing::HasSubstr;

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Train, FastPresetReaches95PercentOnHeldOutShapes) {
  TempDir dir("train_fast");
  testing::write_shape_folder(dir.path / "train", 80, 32, 1);
  testing::write_shape_folder(dir.path / "test", 50, 32, 2);  // another seed: unseen images
  const Dataset data = read_image_folder(dir.path / "train");
  const TrainResult r = train(data, testing::small_fast_config(), dir.path / "model", false);
  ASSERT_EQ(r.history.size(), 10U);
  EXPECT_EQ(r.train_samples + r.val_samples, 240U);
  for (const char* f : {"model.onnx", "model.json", "checkpoint.pt", "metrics.json",
                        "learning_curves.png", "confusion_object.png"}) {
    EXPECT_TRUE(fs::is_regular_file(dir.path / "model" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir.path / "model.partial"));

  PolicyModel model = PolicyModel::load(dir.path / "model");
  const auto reports = evaluate(model, read_image_folder(dir.path / "test"), 2);
  ASSERT_EQ(reports.size(), 1U);
  EXPECT_EQ(reports[0].samples, 150U);
  EXPECT_GE(reports[0].accuracy, 0.95);
  std::printf("held-out accuracy %.4f\n", reports[0].accuracy);

  // metrics.json agrees with what train() returned.
  const auto m = nlohmann::json::parse(file_bytes(dir.path / "model" / "metrics.json"));
  ASSERT_EQ(m["epochs"].size(), 10U);
  EXPECT_DOUBLE_EQ(m["epochs"][9]["train_loss"].get<double>(), r.history[9].train_loss);
  EXPECT_EQ(m["validation"][0]["confusion"].size(), 3U);

  // The trained network, LibTorch eager against OpenCV DNN on the same crops.
  auto torch_net = internal::TorchReference::load(dir.path / "model");
  std::vector<cv::Mat> crops;
  for (int i = 0; i < 4; ++i) crops.push_back(cv::imread((dir.path / "test" / "circle" / (std::to_string(i) + ".png")).string()));
  std::vector<float> planar(4 * 3 * 32 * 32);
  for (int i = 0; i < 4; ++i) to_planar(crops[i], model.info().norm, planar.data() + i * 3 * 32 * 32);
  const auto a = torch_net.predict_planar(planar, 4);
  const auto b = model.predict(crops);
  EXPECT_LE(cv::norm(a[0], b[0], cv::NORM_INF), 1e-4);
}

// Squares in two colours of one luminance (OpenCV's BGR-to-grey weights), each image scaled
// by the same random brightness range: only the hue tells the classes apart.
void write_equal_luminance_colours(const fs::path& root, int per_class, std::uint64_t seed) {
  const cv::Scalar warm(0, 100, 200), cool(200, 140, 45);  // BGR; grey 118.5 and 118.4
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> brightness(0.6, 1.3);
  for (const auto& [name, colour] : {std::pair{"warm", warm}, std::pair{"cool", cool}}) {
    fs::create_directories(root / name);
    for (int i = 0; i < per_class; ++i) {
      cv::Mat img(32, 32, CV_8UC3, cv::Scalar(90, 90, 90));
      testing::draw_shape(img, 1, rng, 12, 24, colour * brightness(rng));
      cv::imwrite((root / name / (std::to_string(i) + ".png")).string(), img);
    }
  }
}

// --grey trains a 1-channel network that cannot use colour: on classes that differ only in
// hue it stays near chance, where the colour network separates them.
TEST(Train, GreyModelCannotTellColoursApart) {
  TempDir dir("train_grey");
  write_equal_luminance_colours(dir.path / "train", 80, 3);
  write_equal_luminance_colours(dir.path / "test", 60, 4);
  const Dataset data = read_image_folder(dir.path / "train");
  const Dataset test = read_image_folder(dir.path / "test");
  PolicyConfig cfg = testing::small_fast_config();
  cfg.augment.hue_deg = 0;
  train(data, cfg, dir.path / "colour", false);
  cfg.grey = true;
  train(data, cfg, dir.path / "grey", false);

  PolicyModel colour = PolicyModel::load(dir.path / "colour");
  PolicyModel grey = PolicyModel::load(dir.path / "grey");
  EXPECT_EQ(colour.info().channels, 3);
  EXPECT_EQ(grey.info().channels, 1);
  const double colour_accuracy = evaluate(colour, test, 1).at(0).accuracy;
  const double grey_accuracy = evaluate(grey, test, 1).at(0).accuracy;
  std::printf("hue-only classes: colour model %.3f, grey model %.3f\n", colour_accuracy, grey_accuracy);
  EXPECT_GE(colour_accuracy, 0.95);
  EXPECT_LE(grey_accuracy, 0.7);  // chance is 0.5; 120 test images
}

TEST(Train, GreyIsTheFastPresetsOnly) {
  PolicyConfig cfg;
  cfg.arch = Arch::kPaper;
  cfg.grey = true;
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
}

TEST(Train, TwoHeadsFromAnEpisodeDataset) {
  TempDir dir("train_episodes");
  testing::write_shape_episodes(dir.path / "data", 6, 8, 3);
  const Dataset data = read_episode_dataset(dir.path / "data");
  PolicyConfig cfg = testing::small_fast_config();
  cfg.epochs = 2;
  cfg.val_fraction = 0.34;  // 2 of 6 episodes
  const TrainResult r = train(data, cfg, dir.path / "model", false);
  EXPECT_EQ(r.val_samples, 16U);
  ASSERT_EQ(r.val_reports.size(), 2U);
  EXPECT_EQ(r.val_reports[1].name, kActionHead);
  EXPECT_EQ(r.val_reports[1].classes, (std::vector<std::string>{"reach", "grasp"}));
  PolicyModel model = PolicyModel::load(dir.path / "model");
  ASSERT_EQ(model.info().heads.size(), 2U);
  const auto reports = evaluate(model, data, 2);
  ASSERT_EQ(reports.size(), 2U);
  EXPECT_EQ(reports[0].samples, 48U);
}

TEST(Train, ResumeContinuesBitForBit) {
  TempDir dir("train_resume");
  testing::write_shape_folder(dir.path / "data", 20, 32, 5);
  const Dataset data = read_image_folder(dir.path / "data");
  PolicyConfig cfg = testing::small_fast_config();
  cfg.epochs = 3;
  cfg.batch = 16;
  cfg.threads = 0;  // all threads: determinism must hold for the multi-threaded kernels too
  const TrainResult straight = train(data, cfg, dir.path / "straight", false);

  // Interrupt after epoch 2 (the callback throws once that epoch's checkpoint is written).
  struct Interrupt {};
  auto stop_at_2 = [](const TrainProgress& p) {
    if (p.stage == TrainProgress::Stage::kEpochEnd && p.epoch == 2) throw Interrupt{};
  };
  EXPECT_THROW(train(data, cfg, dir.path / "resumed", false, stop_at_2), Interrupt);
  EXPECT_FALSE(fs::exists(dir.path / "resumed"));  // no model left behind ...
  EXPECT_TRUE(fs::exists(dir.path / "resumed.partial" / "checkpoint.pt"));  // ... but a checkpoint
  EXPECT_FALSE(fs::exists(dir.path / "resumed.partial" / "model.onnx"));

  PolicyConfig other = cfg;
  other.lr = 0.5;  // ignored on resume: the checkpoint's configuration holds
  other.seed = 99;
  const TrainResult resumed = train(data, other, dir.path / "resumed", true);
  ASSERT_EQ(resumed.history.size(), 3U);
  for (std::size_t e = 0; e < 3; ++e) {
    EXPECT_EQ(resumed.history[e].train_loss, straight.history[e].train_loss) << "epoch " << e + 1;
    EXPECT_EQ(resumed.history[e].val_loss, straight.history[e].val_loss) << "epoch " << e + 1;
  }
  EXPECT_EQ(file_bytes(dir.path / "resumed" / "model.onnx"), file_bytes(dir.path / "straight" / "model.onnx"));

  // Nothing left to do.
  EXPECT_THAT([&] { train(data, cfg, dir.path / "resumed", true); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("3 epochs already")));
  // More epochs from a finished model.
  PolicyConfig more = cfg;
  more.epochs = 4;
  EXPECT_EQ(train(data, more, dir.path / "resumed", true).history.size(), 4U);
}

// The same call again after an interruption (the same command rerun after a crash) resumes
// from the checkpoint, bit for bit; another configuration starts over, and says so.
TEST(Train, TheSameRunAgainAfterAnInterruptionResumes) {
  TempDir dir("train_same_command");
  testing::write_shape_folder(dir.path / "data", 20, 32, 5);
  const Dataset data = read_image_folder(dir.path / "data");
  PolicyConfig cfg = testing::small_fast_config();
  cfg.epochs = 3;
  cfg.batch = 16;
  cfg.threads = 1;
  const TrainResult straight = train(data, cfg, dir.path / "straight", false);

  struct Interrupt {};
  std::vector<std::string> notices;
  int first_epoch = 0;
  auto watch = [&](const TrainProgress& p) {
    if (p.stage == TrainProgress::Stage::kNotice) notices.push_back(p.notice);
    if (p.stage == TrainProgress::Stage::kTraining && first_epoch == 0) first_epoch = p.epoch;
  };
  auto stop_at = [&](int epoch) {
    return [&, epoch](const TrainProgress& p) {
      watch(p);
      if (p.stage == TrainProgress::Stage::kEpochEnd && p.epoch == epoch) throw Interrupt{};
    };
  };
  EXPECT_THROW(train(data, cfg, dir.path / "model", false, stop_at(2)), Interrupt);
  notices.clear();
  first_epoch = 0;
  const TrainResult resumed = train(data, cfg, dir.path / "model", false, watch);
  ASSERT_EQ(notices.size(), 1U);
  EXPECT_THAT(notices[0], HasSubstr("resuming the interrupted run"));
  EXPECT_EQ(first_epoch, 3);  // epochs 1 and 2 came from the checkpoint
  ASSERT_EQ(resumed.history.size(), 3U);
  EXPECT_EQ(resumed.history[2].train_loss, straight.history[2].train_loss);
  EXPECT_EQ(file_bytes(dir.path / "model" / "model.onnx"), file_bytes(dir.path / "straight" / "model.onnx"));
  EXPECT_FALSE(fs::exists(dir.path / "model.partial"));

  // Killed after the last epoch's checkpoint, before the model was written: only that is left.
  EXPECT_THROW(train(data, cfg, dir.path / "late", false, stop_at(3)), Interrupt);
  notices.clear();
  first_epoch = 0;
  train(data, cfg, dir.path / "late", false, watch);
  EXPECT_EQ(first_epoch, 0);  // no epoch trained again
  EXPECT_EQ(file_bytes(dir.path / "late" / "model.onnx"), file_bytes(dir.path / "straight" / "model.onnx"));

  // Another learning rate is another run: the checkpoint is not used.
  EXPECT_THROW(train(data, cfg, dir.path / "changed", false, stop_at(2)), Interrupt);
  notices.clear();
  first_epoch = 0;
  PolicyConfig other = cfg;
  other.lr = cfg.lr / 2;
  train(data, other, dir.path / "changed", false, watch);
  ASSERT_EQ(notices.size(), 1U);
  EXPECT_THAT(notices[0], HasSubstr("another configuration or data set; starting over"));
  EXPECT_EQ(first_epoch, 1);
}

TEST(Train, BadInputLeavesNoPartialModel) {
  TempDir dir("train_bad");
  testing::write_shape_folder(dir.path / "data", 4, 32, 5);
  cv::imwrite((dir.path / "data" / "square" / "odd.png").string(), cv::Mat(20, 24, CV_8UC3, cv::Scalar::all(3)));
  const Dataset data = read_image_folder(dir.path / "data");
  EXPECT_THAT([&] { train(data, testing::small_fast_config(), dir.path / "model", false); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("mixed sizes or channels")));
  EXPECT_FALSE(fs::exists(dir.path / "model"));
  EXPECT_FALSE(fs::exists(dir.path / "model.partial"));

  PolicyConfig bad = testing::small_fast_config();
  bad.batch = 0;
  EXPECT_THAT([&] { train(data, bad, dir.path / "model", false); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("PolicyConfig::batch = 0. Violated constraint: batch >= 1")));
  EXPECT_THAT([&] { train(data, testing::small_fast_config(), dir.path / "model", true); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("no checkpoint.pt")));
  EXPECT_FALSE(fs::exists(dir.path / "model"));
}

TEST(Export, CheckpointAloneGivesTheSameOnnx) {
  TempDir dir("export");
  testing::write_shape_folder(dir.path / "data", 10, 32, 5);
  PolicyConfig cfg = testing::small_fast_config();
  cfg.epochs = 1;
  train(read_image_folder(dir.path / "data"), cfg, dir.path / "model", false);
  export_checkpoint(dir.path / "model" / "checkpoint.pt", dir.path / "exported");
  EXPECT_EQ(file_bytes(dir.path / "exported" / "model.onnx"), file_bytes(dir.path / "model" / "model.onnx"));
  EXPECT_NO_THROW(PolicyModel::load(dir.path / "exported"));
  std::ofstream(dir.path / "junk.pt") << "not a checkpoint";
  EXPECT_THAT([&] { export_checkpoint(dir.path / "junk.pt", dir.path / "x"); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::AllOf(
                  HasSubstr("not a readable vbc checkpoint"), ::testing::Not(HasSubstr("Exception raised from")))));
  EXPECT_FALSE(fs::exists(dir.path / "x"));
}

}  // namespace
}  // namespace vbc::policy

namespace vbc::policy {
namespace {

TEST(Schedule, LearningRatePerEpoch) {
  PolicyConfig c;
  c.lr = 0.1;
  c.epochs = 10;
  c.schedule = LrSchedule::kConstant;
  EXPECT_DOUBLE_EQ(learning_rate(c, 7), 0.1);
  c.schedule = LrSchedule::kStep;
  c.lr_step_epochs = 3;
  EXPECT_DOUBLE_EQ(learning_rate(c, 2), 0.1);
  EXPECT_NEAR(learning_rate(c, 3), 0.01, 1e-15);
  EXPECT_NEAR(learning_rate(c, 6), 0.001, 1e-15);
  c.schedule = LrSchedule::kCosine;
  EXPECT_DOUBLE_EQ(learning_rate(c, 0), 0.1);
  EXPECT_NEAR(learning_rate(c, 5), 0.001 + 0.099 * 0.5, 1e-12);  // half way: cos = 0
  EXPECT_GT(learning_rate(c, 9), 0.001);
}

TEST(Train, EarlyStoppingWhenValidationLossStopsImproving) {
  // Labels drawn at random: the network can only memorise, so the validation loss soon rises.
  testing::TempDir dir("train_early");
  testing::write_shape_folder(dir.path / "data", 20, 32, 5);
  Dataset data = read_image_folder(dir.path / "data");
  std::mt19937_64 rng(3);
  for (auto& s : data.samples) s.labels[0] = static_cast<int>(rng() % 3);
  PolicyConfig cfg;
  cfg.input_size = 32;
  cfg.epochs = 30;
  cfg.batch = 8;
  cfg.optimizer = Optimizer::kSgd;
  cfg.lr = 0.05;
  cfg.schedule = LrSchedule::kConstant;
  cfg.augment.enabled = false;
  cfg.early_stop_patience = 2;
  cfg.val_fraction = 0.3;
  cfg.threads = 1;
  const TrainResult r = train(data, cfg, dir.path / "model", false);
  ASSERT_TRUE(r.early_stopped);
  ASSERT_LT(r.history.size(), 30U);
  // The rule, checked on the history: the last `patience` epochs did not beat the best before.
  const std::size_t n = r.history.size();
  double best = 1e300;
  for (std::size_t e = 0; e + 2 < n; ++e) best = std::min(best, r.history[e].val_loss);
  EXPECT_GE(r.history[n - 2].val_loss, best);
  EXPECT_GE(r.history[n - 1].val_loss, best);
  EXPECT_TRUE(std::filesystem::exists(dir.path / "model" / "model.onnx"));
}

}  // namespace
}  // namespace vbc::policy

namespace vbc::policy {
namespace {

TEST(Train, ValidationLossIsFiniteForAClassTheTrainingSplitLacks) {
  // The fixture has two episodes, a cube and a ball: holding one out leaves its object class
  // absent from training (class weight 0), yet its validation loss must be defined.
  testing::TempDir dir("train_absent_class");
  const Dataset data = read_episode_dataset(std::filesystem::path(VBC_TESTDATA_DIR) / "policy" / "episodes_min");
  PolicyConfig cfg;
  cfg.input_size = 32;
  cfg.epochs = 2;
  cfg.batch = 4;
  cfg.val_fraction = 0.5;
  cfg.seed = 1;
  cfg.threads = 1;
  const Split split = split_by_group(data, cfg.val_fraction, cfg.seed);
  const auto train_counts = class_counts(data, split.train);
  const auto val_counts = class_counts(data, split.val);
  std::size_t absent = 0;
  for (std::size_t c = 0; c < 2; ++c) absent += train_counts[0][c] == 0 && val_counts[0][c] > 0;
  ASSERT_EQ(absent, 1U) << "the split no longer holds out a class; pick another seed";
  const TrainResult r = train(data, cfg, dir.path / "model", false);
  ASSERT_EQ(r.history.size(), 2U);
  for (const auto& e : r.history) {
    EXPECT_TRUE(std::isfinite(e.val_loss)) << "epoch " << e.epoch;
    EXPECT_TRUE(std::isfinite(e.train_loss)) << "epoch " << e.epoch;
  }
}

}  // namespace
}  // namespace vbc::policy

namespace vbc::policy {
namespace {

TEST(ClassBalance, WeightsEqualiseTheClasses) {
  const auto w = balanced_class_weights({10, 30, 0, 60});
  ASSERT_EQ(w.size(), 4U);
  // n = 100, K = 4: 100 / (4 * n_k).
  EXPECT_FLOAT_EQ(w[0], 2.5F);
  EXPECT_FLOAT_EQ(w[1], 100.0F / 120.0F);
  EXPECT_FLOAT_EQ(w[2], 0.0F);
  EXPECT_FLOAT_EQ(w[3], 100.0F / 240.0F);
  // Each non-empty class's total weight n_k * w_k is the same.
  EXPECT_FLOAT_EQ(10 * w[0], 30 * w[1]);
  EXPECT_FLOAT_EQ(10 * w[0], 60 * w[3]);
}

}  // namespace
}  // namespace vbc::policy
