// The networks, their ONNX export and OpenCV DNN inference against LibTorch eager.
#include "vbc/policy/policy_model.hpp"

#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shapes.hpp"
#include "vbc/policy/model_info.hpp"
#include "vbc/policy/torch_reference.hpp"

namespace vbc::policy {
namespace {

using internal::TorchReference;
using testing::TempDir;

std::vector<float> random_planar(int count, int size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  std::vector<float> v(static_cast<std::size_t>(count) * 3 * size * size);
  for (auto& x : v) x = normal(rng);
  return v;
}

TEST(ParameterCount, PaperPresetMatchesTheReferenceFormula) {
  // conv 3x3x3x32 + 32, conv 3x3x32x64 + 64, dense (8*8*64)x128 + 128, dense 128x10 + 10.
  constexpr std::size_t kReference = 896 + 18496 + 524416 + 1290;
  ASSERT_EQ(kReference, 545098U);
  EXPECT_EQ(parameter_count(Arch::kPaper, 32, {10}), kReference);
  const TorchReference net(Arch::kPaper, 32, {{kObjectHead, std::vector<std::string>(10, "c")}}, 1, 2);
  EXPECT_EQ(net.parameter_count(), kReference);
  // The resolution trap of the notes: the dense layer grows with the square of the input.
  EXPECT_EQ(parameter_count(Arch::kPaper, 480, {10}) - parameter_count(Arch::kPaper, 32, {10}),
            (120U * 120U - 8U * 8U) * 64U * 128U);
}

TEST(ParameterCount, FastPresetLibTorchAgreesWithTheFormula) {
  const std::vector<HeadSpec> heads = {{kObjectHead, {"a", "b", "c"}}, {kActionHead, {"x", "y"}}};
  const TorchReference net(Arch::kFast, 96, heads, 1, 2);
  EXPECT_EQ(net.parameter_count(), parameter_count(Arch::kFast, 96, {3, 2}));
  // Global average pooling: the count does not depend on the input size.
  EXPECT_EQ(parameter_count(Arch::kFast, 96, {3}), parameter_count(Arch::kFast, 256, {3}));
}

// OpenCV DNN on the exported ONNX equals LibTorch eager on the same input, after a few
// training steps so that batch-norm statistics and weights are not at their initial values.
void expect_parity(Arch arch, int size, const std::vector<HeadSpec>& heads) {
  TempDir dir("parity_" + arch_name(arch));
  TorchReference net(arch, size, heads, 3, 1);
  std::mt19937_64 rng(4);
  for (int step = 0; step < 3; ++step) {
    std::vector<std::vector<int>> labels(heads.size());
    for (std::size_t h = 0; h < heads.size(); ++h) {
      for (int i = 0; i < 8; ++i) labels[h].push_back(static_cast<int>(rng() % heads[h].classes.size()));
    }
    net.train_step(random_planar(8, size, 10 + step), 8, labels);
  }
  Normalisation norm;
  net.export_model(dir.path, norm);
  PolicyModel model = PolicyModel::load(dir.path);
  ASSERT_EQ(model.info().heads, heads);
  const auto input = random_planar(5, size, 99);
  const auto want = net.predict_planar(input, 5);
  const auto got = model.predict_planar(input, 5);
  ASSERT_EQ(got.size(), heads.size());
  for (std::size_t h = 0; h < heads.size(); ++h) {
    ASSERT_EQ(got[h].size(), want[h].size());
    EXPECT_LE(cv::norm(got[h], want[h], cv::NORM_INF), 1e-4) << "head " << heads[h].name;
    for (int r = 0; r < 5; ++r) EXPECT_NEAR(cv::sum(got[h].row(r))[0], 1.0, 1e-5);
  }
}

TEST(Parity, FastPresetOpenCvDnnEqualsLibTorch) {
  expect_parity(Arch::kFast, 64, {{kObjectHead, {"a", "b", "c"}}, {kActionHead, {"x", "y", "z", "w"}}});
}

TEST(Parity, PaperPresetOpenCvDnnEqualsLibTorch) {
  expect_parity(Arch::kPaper, 32, {{kObjectHead, std::vector<std::string>(10, "c")}});
}

TEST(Parity, ActionHeadOnly) {
  expect_parity(Arch::kFast, 32, {{kActionHead, {"x", "y"}}});
}

TEST(PolicyModel, MissingOrBrokenModelDirectoryIsAClearError) {
  TempDir dir("model_missing");
  EXPECT_THAT([&] { PolicyModel::load(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("has no model.json")));
  std::ofstream(dir.path / "model.json") << "{\"arch\": \"fast\"}";
  EXPECT_THAT([&] { PolicyModel::load(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("malformed")));
  TorchReference net(Arch::kFast, 32, {{kObjectHead, {"a", "b"}}}, 1, 1);
  net.export_model(dir.path, Normalisation{});
  std::filesystem::resize_file(dir.path / "model.onnx", 100);
  EXPECT_THROW(PolicyModel::load(dir.path), std::runtime_error);
  std::filesystem::remove(dir.path / "model.onnx");
  EXPECT_THAT([&] { PolicyModel::load(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("has no model.onnx")));
}

TEST(PolicyModel, PredictsACropOfAnyImageSize) {
  TempDir dir("model_crop");
  TorchReference net(Arch::kFast, 32, {{kObjectHead, {"a", "b"}}}, 1, 1);
  net.export_model(dir.path, Normalisation{});
  PolicyModel model = PolicyModel::load(dir.path);
  const cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(10, 200, 30));
  const cv::Mat crop = model.crop(frame, {40, 30, 20, 20});
  EXPECT_EQ(crop.size(), cv::Size(32, 32));
  const auto p = model.predict({crop, frame});
  ASSERT_EQ(p.size(), 1U);
  EXPECT_EQ(p[0].size(), cv::Size(2, 2));
  // Same pixels (a flat colour), same probabilities whatever the crop size.
  EXPECT_LE(cv::norm(p[0].row(0), p[0].row(1), cv::NORM_INF), 1e-6);
  EXPECT_THROW(model.predict({cv::Mat()}), std::invalid_argument);
  EXPECT_EQ(model.predict({})[0].rows, 0);
}

}  // namespace
}  // namespace vbc::policy
