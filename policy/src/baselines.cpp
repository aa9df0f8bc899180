// Raw-pixel reference classifiers: nearest class mean, and cv::ml::SVM with an RBF kernel.
#include "vbc/policy/baselines.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

#include <opencv2/ml.hpp>

#include "shuffle.hpp"
#include "vbc/policy/loader.hpp"

namespace vbc::policy {

namespace {

void check_sizes(const cv::Mat& features, const std::vector<int>& labels, const char* who) {
  if (features.type() != CV_32F || features.rows != static_cast<int>(labels.size())) {
    throw std::invalid_argument(std::string(who) + ": features must be N x D CV_32F with one label per row");
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void NearestClassMean::fit(const cv::Mat& features, const std::vector<int>& labels, int classes) {
  check_sizes(features, labels, "NearestClassMean::fit");
  means_ = cv::Mat::zeros(classes, features.cols, CV_64F);
  std::vector<std::size_t> count(static_cast<std::size_t>(classes), 0);
  cv::Mat row64;
  for (int i = 0; i < features.rows; ++i) {
    const int k = labels[static_cast<std::size_t>(i)];
    if (k < 0) continue;
    if (k >= classes) throw std::invalid_argument("NearestClassMean::fit: label out of range");
    features.row(i).convertTo(row64, CV_64F);
    means_.row(k) += row64;
    ++count[static_cast<std::size_t>(k)];
  }
  present_.assign(static_cast<std::size_t>(classes), false);
  std::size_t total = 0;
  for (int k = 0; k < classes; ++k) {
    const std::size_t n = count[static_cast<std::size_t>(k)];
    total += n;
    present_[static_cast<std::size_t>(k)] = n > 0;
    if (n) means_.row(k) /= static_cast<double>(n);
  }
  if (total == 0) throw std::invalid_argument("NearestClassMean::fit: no labelled sample");
  means_.convertTo(means_, CV_32F);
}

std::vector<int> NearestClassMean::predict(const cv::Mat& features) const {
  std::vector<int> out(static_cast<std::size_t>(features.rows), -1);
  for (int i = 0; i < features.rows; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < means_.rows; ++k) {
      if (!present_[static_cast<std::size_t>(k)]) continue;
      const double d = cv::norm(features.row(i), means_.row(k), cv::NORM_L2SQR);
      if (d < best) {
        best = d;
        out[static_cast<std::size_t>(i)] = k;
      }
    }
  }
  return out;
}

struct RbfSvm::Impl {
  cv::Ptr<cv::ml::SVM> svm;
};

RbfSvm::RbfSvm(double c, double gamma) : impl_(std::make_unique<Impl>()), c_(c), gamma_(gamma) {}
RbfSvm::~RbfSvm() = default;
RbfSvm::RbfSvm(RbfSvm&&) noexcept = default;
RbfSvm& RbfSvm::operator=(RbfSvm&&) noexcept = default;

void RbfSvm::fit(const cv::Mat& features, const std::vector<int>& labels) {
  check_sizes(features, labels, "RbfSvm::fit");
  std::vector<int> rows;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] >= 0) rows.push_back(static_cast<int>(i));
  }
  cv::Mat x(static_cast<int>(rows.size()), features.cols, CV_32F);
  cv::Mat y(static_cast<int>(rows.size()), 1, CV_32S);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    features.row(rows[r]).copyTo(x.row(static_cast<int>(r)));
    y.at<int>(static_cast<int>(r)) = labels[static_cast<std::size_t>(rows[r])];
  }
  double lo = 0.0, hi = 0.0;
  if (!y.empty()) cv::minMaxLoc(y, &lo, &hi);
  if (y.empty() || lo == hi) throw std::invalid_argument("RbfSvm::fit: needs samples of two classes or more");
  if (gamma_ <= 0.0) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(x.reshape(1, 1), mean, stddev);
    const double var = std::max(1e-12, stddev[0] * stddev[0]);
    gamma_ = 1.0 / (static_cast<double>(x.cols) * var);
  }
  impl_->svm = cv::ml::SVM::create();
  impl_->svm->setType(cv::ml::SVM::C_SVC);
  impl_->svm->setKernel(cv::ml::SVM::RBF);
  impl_->svm->setC(c_);
  impl_->svm->setGamma(gamma_);
  impl_->svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 100000, 1e-3));
  impl_->svm->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
}

std::vector<int> RbfSvm::predict(const cv::Mat& features) const {
  if (!impl_->svm || !impl_->svm->isTrained()) throw std::logic_error("RbfSvm::predict before fit");
  cv::Mat out;
  impl_->svm->predict(features, out);
  std::vector<int> labels(static_cast<std::size_t>(features.rows));
  for (int i = 0; i < features.rows; ++i) labels[static_cast<std::size_t>(i)] = static_cast<int>(out.at<float>(i));
  return labels;
}

cv::Mat raw_pixel_features(const std::vector<cv::Mat>& images) {
  if (images.empty()) return cv::Mat(0, 0, CV_32F);
  const int d = static_cast<int>(images.front().total()) * images.front().channels();
  cv::Mat out(static_cast<int>(images.size()), d, CV_32F);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat& img = images[i];
    if (img.depth() != CV_8U || static_cast<int>(img.total()) * img.channels() != d) {
      throw std::invalid_argument("raw_pixel_features: images of one size and channel count, 8-bit");
    }
    img.clone().reshape(1, 1).convertTo(out.row(static_cast<int>(i)), CV_32F, 1.0 / 255.0);
  }
  return out;
}

namespace {

// A class-stratified, seeded subset of `rows` (labels[row] per class, round-robin) of at most
// `limit` rows, ascending.
std::vector<std::size_t> stratified_subset(const std::vector<int>& labels, std::size_t limit, std::uint64_t seed) {
  std::vector<std::vector<std::size_t>> per_class;
  for (std::size_t r = 0; r < labels.size(); ++r) {
    if (labels[r] < 0) continue;
    const auto k = static_cast<std::size_t>(labels[r]);
    if (per_class.size() <= k) per_class.resize(k + 1);
    per_class[k].push_back(r);
  }
  std::mt19937_64 rng(seed);
  for (auto& rows : per_class) detail::shuffle(rows, rng);
  std::vector<std::size_t> out;
  for (std::size_t round = 0; out.size() < limit; ++round) {
    bool any = false;
    for (const auto& rows : per_class) {
      if (round < rows.size() && out.size() < limit) {
        out.push_back(rows[round]);
        any = true;
      }
    }
    if (!any) break;
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<BaselineResult> run_baselines(const Dataset& train, const std::vector<std::size_t>& train_indices,
                                          const Dataset& test, const BaselineConfig& cfg,
                                          const BaselineProgress& progress) {
  const int threads = cfg.threads > 0 ? cfg.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  const int native = train.native_side > 0 ? train.native_side : cfg.max_side;
  const int side = std::min(native, cfg.max_side);
  const int channels = train.channels;
  auto decode = [&](const Dataset& data, const std::vector<std::size_t>& indices, const std::string& stage) {
    const auto images = load_inputs(data, indices, side, cfg.roi_margin, threads, [&](std::size_t d, std::size_t t) {
      if (progress) progress(stage, d, t);
    }, channels);
    return raw_pixel_features(images);
  };
  std::vector<std::size_t> test_indices(test.samples.size());
  for (std::size_t i = 0; i < test_indices.size(); ++i) test_indices[i] = i;
  const cv::Mat x_train = decode(train, train_indices, "decode train");
  const cv::Mat x_test = decode(test, test_indices, "decode test");

  std::vector<BaselineResult> results;
  bool shared = false;
  for (std::size_t h = 0; h < train.heads.size(); ++h) {
    const HeadSpec& head = train.heads[h];
    const int t = test.head_index(head.name);
    if (t < 0) continue;
    if (test.heads[static_cast<std::size_t>(t)].classes != head.classes) {
      throw std::runtime_error("head '" + head.name + "': the test set's class names differ from the training set's");
    }
    shared = true;
    std::vector<int> y_train, y_test;
    for (std::size_t i : train_indices) y_train.push_back(train.samples[i].labels[h]);
    for (const auto& s : test.samples) y_test.push_back(s.labels[static_cast<std::size_t>(t)]);
    const std::size_t labelled = static_cast<std::size_t>(std::count_if(y_train.begin(), y_train.end(), [](int l) { return l >= 0; }));

    BaselineResult ncm;
    ncm.classifier = "nearest_class_mean";
    ncm.train_samples = labelled;
    if (progress) progress(ncm.classifier, 0, 1);
    auto t0 = std::chrono::steady_clock::now();
    NearestClassMean mean_classifier;
    mean_classifier.fit(x_train, y_train, static_cast<int>(head.classes.size()));
    ncm.fit_seconds = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    ncm.report = make_head_report(head.name, head.classes, y_test, mean_classifier.predict(x_test));
    ncm.predict_seconds = seconds_since(t0);
    if (progress) progress(ncm.classifier, 1, 1);
    results.push_back(std::move(ncm));

    BaselineResult svm;
    svm.classifier = "svm_rbf";
    // The whole split (fit() skips unlabelled rows), or a stratified subset of it.
    cv::Mat x_fit = x_train;
    std::vector<int> y_fit = y_train;
    svm.train_samples = labelled;
    if (cfg.svm_max_train > 0 && cfg.svm_max_train < labelled) {
      const std::vector<std::size_t> rows = stratified_subset(y_train, cfg.svm_max_train, cfg.seed);
      x_fit = cv::Mat(static_cast<int>(rows.size()), x_train.cols, CV_32F);
      y_fit.clear();
      for (std::size_t r = 0; r < rows.size(); ++r) {
        x_train.row(static_cast<int>(rows[r])).copyTo(x_fit.row(static_cast<int>(r)));
        y_fit.push_back(y_train[rows[r]]);
      }
      svm.train_samples = rows.size();
    }
    if (progress) progress(svm.classifier, 0, 1);
    t0 = std::chrono::steady_clock::now();
    RbfSvm rbf(cfg.svm_c, cfg.svm_gamma);
    rbf.fit(x_fit, y_fit);
    svm.fit_seconds = seconds_since(t0);
    svm.gamma = rbf.gamma();
    t0 = std::chrono::steady_clock::now();
    svm.report = make_head_report(head.name, head.classes, y_test, rbf.predict(x_test));
    svm.predict_seconds = seconds_since(t0);
    if (progress) progress(svm.classifier, 1, 1);
    results.push_back(std::move(svm));
  }
  if (!shared) throw std::runtime_error("the test set has none of the training set's heads");
  return results;
}

}  // namespace vbc::policy
