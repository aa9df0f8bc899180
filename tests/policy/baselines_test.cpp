// The raw-pixel baselines against sets whose answer is known by construction.
#include "vbc/policy/baselines.hpp"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vbc::policy {
namespace {

cv::Mat rows(const std::vector<std::vector<float>>& r) {
  cv::Mat m(static_cast<int>(r.size()), static_cast<int>(r[0].size()), CV_32F);
  for (std::size_t i = 0; i < r.size(); ++i) {
    for (std::size_t j = 0; j < r[i].size(); ++j) m.at<float>(static_cast<int>(i), static_cast<int>(j)) = r[i][j];
  }
  return m;
}

TEST(NearestClassMean, MeansAndNearestByHand) {
  NearestClassMean ncm;
  ncm.fit(rows({{0, 0}, {0, 2}, {4, 0}, {4, 2}, {9, 9}}), {0, 0, 1, 1, -1}, 3);  // -1: skipped
  EXPECT_FLOAT_EQ(ncm.means().at<float>(0, 1), 1.0F);
  EXPECT_FLOAT_EQ(ncm.means().at<float>(1, 0), 4.0F);
  // (1.9, 1) is nearer (0, 1); (2.1, 1) nearer (4, 1); class 2 has no sample and never wins.
  EXPECT_EQ(ncm.predict(rows({{1.9F, 1}, {2.1F, 1}, {100, 100}})), (std::vector<int>{0, 1, 1}));
  EXPECT_THROW(ncm.fit(rows({{0, 0}}), {0, 1}, 2), std::invalid_argument);
}

// XOR: classes by the sign of x*y around four clusters. Both class means are the origin, so
// the nearest mean is no better than chance; an RBF machine separates the clusters exactly.
TEST(Baselines, XorIsSeparableByTheRbfSvmOnly) {
  std::mt19937_64 rng(5);
  std::normal_distribution<float> noise(0.0F, 0.15F);
  std::vector<std::vector<float>> train, test;
  std::vector<int> y_train, y_test;
  for (int i = 0; i < 400; ++i) {
    const float x = (i % 2) ? 1.0F : -1.0F, y = ((i / 2) % 2) ? 1.0F : -1.0F;
    auto& set = i < 200 ? train : test;
    (i < 200 ? y_train : y_test).push_back(x * y > 0 ? 1 : 0);
    set.push_back({x + noise(rng), y + noise(rng)});
  }
  NearestClassMean ncm;
  ncm.fit(rows(train), y_train, 2);
  RbfSvm svm(10.0, 0.5);
  svm.fit(rows(train), y_train);
  const auto p_ncm = ncm.predict(rows(test));
  const auto p_svm = svm.predict(rows(test));
  int ncm_ok = 0, svm_ok = 0;
  for (std::size_t i = 0; i < y_test.size(); ++i) {
    ncm_ok += p_ncm[i] == y_test[i];
    svm_ok += p_svm[i] == y_test[i];
  }
  EXPECT_EQ(svm_ok, 200);
  EXPECT_LT(ncm_ok, 140);  // chance is 100 of 200
  EXPECT_DOUBLE_EQ(svm.gamma(), 0.5);
}

TEST(Baselines, GammaScaleIsOneOverFeaturesTimesVariance) {
  // Values 0 and 1 in equal numbers: variance 1/4; 2 features: gamma = 1 / (2 * 1/4) = 2.
  RbfSvm svm(1.0, 0.0);
  svm.fit(rows({{0, 1}, {1, 0}, {0, 1}, {1, 0}}), {0, 1, 0, 1});
  EXPECT_NEAR(svm.gamma(), 2.0, 1e-9);
  EXPECT_EQ(svm.predict(rows({{0, 1}, {1, 0}})), (std::vector<int>{0, 1}));
  RbfSvm one_class(1.0, 0.0);
  EXPECT_THROW(one_class.fit(rows({{0, 1}, {1, 0}}), {1, 1}), std::invalid_argument);
}

TEST(Baselines, RawPixelsAreRowMajorInUnitRange) {
  cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(0));
  grey.at<unsigned char>(0, 1) = 255;
  grey.at<unsigned char>(1, 0) = 51;
  const cv::Mat f = raw_pixel_features({grey, grey});
  ASSERT_EQ(f.rows, 2);
  ASSERT_EQ(f.cols, 4);
  EXPECT_FLOAT_EQ(f.at<float>(1, 1), 1.0F);
  EXPECT_FLOAT_EQ(f.at<float>(1, 2), 0.2F);
  EXPECT_THROW(raw_pixel_features({grey, cv::Mat(3, 3, CV_8UC1)}), std::invalid_argument);
}

// Grey 8x8 images lit on the left half (class 0) or the right half (class 1), with noise:
// both baselines must score every test image right.
Dataset halves(int per_class, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Dataset d;
  d.format = "idx";
  d.channels = 1;
  d.native_side = 8;
  d.heads.push_back({kObjectHead, {"left", "right"}});
  for (int i = 0; i < 2 * per_class; ++i) {
    const int cls = i % 2;
    cv::Mat img(8, 8, CV_8UC1);
    cv::randu(img, 0, 60);
    img(cv::Rect(cls * 4, 0, 4, 8)) += cv::Scalar(150 + static_cast<double>(rng() % 40));
    Sample s;
    s.group = i;
    s.memory_index = i;
    s.labels = {cls};
    d.images.push_back(img);
    d.samples.push_back(s);
  }
  return d;
}

TEST(Baselines, RunOnASeparableImageSet) {
  const Dataset train = halves(30, 1), test = halves(20, 2);
  std::vector<std::size_t> all(train.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  BaselineConfig cfg;
  cfg.threads = 1;
  cfg.svm_max_train = 20;  // a stratified subset: 10 of each class
  const auto results = run_baselines(train, all, test, cfg);
  ASSERT_EQ(results.size(), 2U);
  EXPECT_EQ(results[0].classifier, "nearest_class_mean");
  EXPECT_EQ(results[0].train_samples, 60U);
  EXPECT_DOUBLE_EQ(results[0].report.accuracy, 1.0);
  EXPECT_EQ(results[1].classifier, "svm_rbf");
  EXPECT_EQ(results[1].train_samples, 20U);
  EXPECT_DOUBLE_EQ(results[1].report.accuracy, 1.0);
  EXPECT_EQ(results[1].report.samples, 40U);

  Dataset other = test;
  other.heads[0].classes = {"a", "b"};
  EXPECT_THROW(run_baselines(train, all, other, cfg), std::runtime_error);
}

}  // namespace
}  // namespace vbc::policy
