#include "vbc/app/loop/faults.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpExponentialMap.h>

namespace vbc::app {
namespace {

[[noreturn]] void violated(const std::string& field, const std::string& value, const std::string& rule) {
  throw std::invalid_argument("--faults " + field + " = " + value + ". Violated constraint: " + rule);
}

vpColVector unit_vector(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  vpColVector v(3);
  do {
    for (unsigned k = 0; k < 3; ++k) v[k] = n(rng);
  } while (v.frobeniusNorm() < 1e-6);
  return v / v.frobeniusNorm();
}

}  // namespace

FaultSpec FaultSpec::parse(const std::string& text) {
  FaultSpec f;
  if (text.empty() || text == "none") return f;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) violated(item, "(none)", "name=value");
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::exception&) {
      violated(name, value, "a number");
    }
    if (!std::isfinite(v) || v < 0) violated(name, value, "finite and >= 0");
    if (name == "drop") {
      if (v > 1) violated(name, value, "a probability, 0 to 1");
      f.drop = v;
    } else if (name == "blur") {
      f.blur_px = v;
    } else if (name == "noise") {
      f.noise = v;
    } else if (name == "occlusion") {
      f.occlusion = v;
    } else if (name == "occlusion_s") {
      if (v <= 0) violated(name, value, "> 0");
      f.occlusion_s = v;
    } else if (name == "latency") {
      if (v != std::floor(v) || v > 30) violated(name, value, "whole ticks, 0 to 30");
      f.latency = static_cast<int>(v);
    } else if (name == "encoder") {
      f.encoder = v;
    } else if (name == "slip") {
      f.slip = v;
    } else if (name == "drift") {
      f.drift = v;
    } else {
      violated(name, value, "one of drop, blur, noise, occlusion, occlusion_s, latency, encoder, slip, drift");
    }
  }
  return f;
}

bool FaultSpec::any() const {
  return drop > 0 || touches_pixels() || encoder > 0 || slip > 0 || drift > 0;
}

nlohmann::json FaultSpec::to_json() const {
  return {{"drop", drop},       {"blur_px", blur_px}, {"noise", noise},     {"occlusion", occlusion},
          {"occlusion_s", occlusion_s}, {"latency", latency}, {"encoder", encoder}, {"slip", slip},
          {"drift", drift}};
}

FaultInjector::FaultInjector(const FaultSpec& spec, std::uint64_t seed, std::size_t cameras, double time_limit_s)
    // Its own stream: the faults do not shift the scene's draws.
    : spec_(spec), rng_(seed ^ 0xFA017FA017ull), queue_(cameras), time_limit_(time_limit_s) {
  drift_axis_ = unit_vector(rng_);
  drift_dir_ = unit_vector(rng_);
  if (spec_.occlusion > 0) next_burst_ = std::exponential_distribution<double>(spec_.occlusion)(rng_);
}

bool FaultInjector::drop_frame() {
  return spec_.drop > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < spec_.drop;
}

void FaultInjector::degrade(cv::Mat& image, const std::vector<cv::Rect>& tag_boxes, double t) {
  if (spec_.occlusion > 0) {
    if (t >= next_burst_ && t > burst_end_) {  // a new burst: which tag, and until when
      burst_end_ = t + spec_.occlusion_s;
      burst_tag_ = static_cast<std::size_t>(rng_() % std::max<std::size_t>(1, tag_boxes.size()));
      next_burst_ = burst_end_ + std::exponential_distribution<double>(spec_.occlusion)(rng_);
    }
    if (t <= burst_end_ && burst_tag_ < tag_boxes.size()) {
      // A dark patch over the tag and a margin of a fifth of its size (a hand, a cable).
      const cv::Rect b = tag_boxes[burst_tag_];
      const int m = std::max(b.width, b.height) / 5;
      const cv::Rect cover = cv::Rect(b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m) &
                             cv::Rect(0, 0, image.cols, image.rows);
      if (!cover.empty()) image(cover).setTo(cv::Scalar(40, 40, 40));
    }
  }
  if (spec_.blur_px >= 1) {
    const int n = static_cast<int>(std::ceil(spec_.blur_px)) | 1;
    const double a = std::uniform_real_distribution<double>(0, M_PI)(rng_);
    cv::Mat kernel(n, n, CV_32F, cv::Scalar(0));
    const double c = (n - 1) / 2.0;
    cv::line(kernel, cv::Point2d(c - c * std::cos(a), c - c * std::sin(a)),
             cv::Point2d(c + c * std::cos(a), c + c * std::sin(a)), cv::Scalar(1.0), 1, cv::LINE_AA);
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(image, image, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  }
  if (spec_.noise > 0) {
    cv::Mat noise(image.size(), CV_16SC(image.channels()));
    cv::RNG cv_rng(rng_());
    cv_rng.fill(noise, cv::RNG::NORMAL, 0, spec_.noise);
    cv::Mat sum;
    image.convertTo(sum, CV_16SC(image.channels()));
    sum += noise;
    sum.convertTo(image, image.type());
  }
}

cv::Mat FaultInjector::delayed(std::size_t camera, const cv::Mat& image) {
  if (spec_.latency <= 0 || camera >= queue_.size()) return image;
  std::deque<cv::Mat>& q = queue_[camera];
  q.push_back(image);
  if (q.size() <= static_cast<std::size_t>(spec_.latency)) return cv::Mat();
  cv::Mat out = q.front();
  q.pop_front();
  return out;
}

vpColVector FaultInjector::encoder_noise(std::size_t dof) {
  vpColVector n(static_cast<unsigned>(dof), 0.0);
  if (spec_.encoder <= 0) return n;
  std::normal_distribution<double> d(0, spec_.encoder);
  for (unsigned k = 0; k < n.size(); ++k) n[k] = d(rng_);
  return n;
}

bool FaultInjector::slip(double dt) {
  if (spec_.slip <= 0) return false;
  return std::uniform_real_distribution<double>(0, 1)(rng_) < 1 - std::exp(-spec_.slip * dt);
}

vpHomogeneousMatrix FaultInjector::drift(double t) const {
  if (spec_.drift <= 0 || time_limit_ <= 0) return vpHomogeneousMatrix();
  const double s = std::clamp(t / time_limit_, 0.0, 1.0) * spec_.drift;
  vpColVector v(6);
  for (unsigned k = 0; k < 3; ++k) {
    v[k] = s * drift_dir_[k];  // 0.01: 1 cm and 10 mrad by the time limit
    v[k + 3] = s * drift_axis_[k];
  }
  return vpExponentialMap::direct(v, 1.0);
}

}  // namespace vbc::app
