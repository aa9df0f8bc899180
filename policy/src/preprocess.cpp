#include "vbc/policy/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace vbc::policy {

cv::Rect crop_region(const cv::Rect& roi, double margin, const cv::Size& image_size) {
  if (roi.width <= 0 || roi.height <= 0) return cv::Rect(cv::Point(0, 0), image_size);
  const double side = std::max(roi.width, roi.height) * (1.0 + 2.0 * margin);
  const int s = std::max(1, static_cast<int>(std::lround(side)));
  const double cx = roi.x + roi.width / 2.0;
  const double cy = roi.y + roi.height / 2.0;
  return {static_cast<int>(std::lround(cx - s / 2.0)), static_cast<int>(std::lround(cy - s / 2.0)), s, s};
}

cv::Mat crop_to_input(const cv::Mat& image, const cv::Rect& roi, double margin, int size) {
  if (image.empty()) throw std::invalid_argument("crop_to_input: empty image");
  if (image.depth() != CV_8U) throw std::invalid_argument("crop_to_input: the image must be 8-bit");
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  } else if (image.channels() == 3) {
    bgr = image;
  } else {
    throw std::invalid_argument("crop_to_input: 1, 3 or 4 channels expected");
  }
  const cv::Rect region = crop_region(roi, margin, bgr.size());
  const cv::Rect inside = region & cv::Rect(cv::Point(0, 0), bgr.size());
  cv::Mat crop;
  if (inside == region) {
    crop = bgr(region);
  } else if (inside.area() == 0) {
    // The ROI lies wholly outside the image: nothing to see; a replicated-border crop of the
    // nearest pixel keeps the output defined.
    const int x = std::clamp(region.x, 0, bgr.cols - 1), y = std::clamp(region.y, 0, bgr.rows - 1);
    crop = cv::Mat(region.size(), CV_8UC3, cv::Scalar(bgr.at<cv::Vec3b>(y, x)));
  } else {
    cv::copyMakeBorder(bgr(inside), crop, inside.y - region.y,
                       region.br().y - inside.br().y, inside.x - region.x,
                       region.br().x - inside.br().x, cv::BORDER_REPLICATE);
  }
  if (crop.cols == size && crop.rows == size) return crop.clone();
  cv::Mat out;
  const bool shrink = crop.cols > size || crop.rows > size;
  cv::resize(crop, out, cv::Size(size, size), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

Normalisation compute_normalisation(const std::vector<cv::Mat>& images) {
  if (images.empty()) throw std::invalid_argument("compute_normalisation: no images");
  std::array<double, 3> sum{}, sq{};
  double n = 0.0;
  for (const auto& img : images) {
    CV_Assert(img.type() == CV_8UC3);
    for (int y = 0; y < img.rows; ++y) {
      const auto* p = img.ptr<cv::Vec3b>(y);
      for (int x = 0; x < img.cols; ++x) {
        for (int c = 0; c < 3; ++c) {
          const double v = p[x][c] / 255.0;
          sum[c] += v;
          sq[c] += v * v;
        }
      }
    }
    n += static_cast<double>(img.total());
  }
  Normalisation norm;
  for (int c = 0; c < 3; ++c) {
    const double mean = sum[c] / n;
    const double var = std::max(0.0, sq[c] / n - mean * mean);
    norm.mean[2 - c] = static_cast<float>(mean);  // BGR -> RGB
    norm.std[2 - c] = static_cast<float>(std::max(1e-3, std::sqrt(var)));
  }
  return norm;
}

void to_planar_rgb(const cv::Mat& img, const Normalisation& norm, float* dst) {
  CV_Assert(img.type() == CV_8UC3);
  const std::size_t plane = img.total();
  float scale[3], offset[3];
  for (int c = 0; c < 3; ++c) {
    scale[c] = 1.0F / (255.0F * norm.std[c]);
    offset[c] = -norm.mean[c] / norm.std[c];
  }
  std::size_t i = 0;
  for (int y = 0; y < img.rows; ++y) {
    const auto* p = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x, ++i) {
      for (int c = 0; c < 3; ++c) dst[c * plane + i] = p[x][2 - c] * scale[c] + offset[c];
    }
  }
}

cv::Mat rotate_hue(const cv::Mat& image_bgr, double degrees) {
  cv::Mat hsv;
  cv::cvtColor(image_bgr, hsv, cv::COLOR_BGR2HSV_FULL);  // 8-bit hue over the full 0..255
  const int shift = static_cast<int>(std::lround(degrees * 256.0 / 360.0));
  cv::Mat lut(1, 256, CV_8U);
  for (int h = 0; h < 256; ++h) lut.at<unsigned char>(h) = static_cast<unsigned char>(((h + shift) % 256 + 256) % 256);
  std::vector<cv::Mat> planes;
  cv::split(hsv, planes);
  cv::LUT(planes[0], lut, planes[0]);
  cv::merge(planes, hsv);
  cv::Mat out;
  cv::cvtColor(hsv, out, cv::COLOR_HSV2BGR_FULL);
  return out;
}

cv::Mat augment(const cv::Mat& img, const AugmentConfig& cfg, std::uint64_t seed) {
  if (!cfg.enabled) return img;
  std::mt19937_64 rng(seed);
  // Explicit draws from the raw engine: std::uniform_real_distribution is not specified
  // bit-for-bit across standard libraries.
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  };
  const double dx = std::round(uniform(-cfg.shift_px, cfg.shift_px));
  const double dy = std::round(uniform(-cfg.shift_px, cfg.shift_px));
  const double angle = uniform(-cfg.rotation_deg, cfg.rotation_deg);
  const double brightness = uniform(-cfg.brightness, cfg.brightness) * 255.0;
  const double contrast = uniform(1.0 - cfg.contrast, 1.0 + cfg.contrast);
  const double saturation = uniform(1.0 - cfg.saturation, 1.0 + cfg.saturation);
  const double hue = uniform(-cfg.hue_deg, cfg.hue_deg);  // drawn last: older draws unchanged

  cv::Mat out;
  cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(img.cols / 2.0F, img.rows / 2.0F), angle, 1.0);
  M.at<double>(0, 2) += dx;
  M.at<double>(1, 2) += dy;
  cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (cfg.hue_deg > 0) out = rotate_hue(out, hue);

  cv::Mat f;
  out.convertTo(f, CV_32FC3);
  cv::Mat grey;
  cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  const double mean_grey = cv::mean(grey)[0];
  // Saturation: blend with grey; contrast: scale about the mean grey; brightness: offset.
  f = grey + (f - grey) * saturation;
  f = (f - cv::Scalar::all(mean_grey)) * contrast + cv::Scalar::all(mean_grey + brightness);
  f.convertTo(out, CV_8UC3);  // saturating cast
  return out;
}

}  // namespace vbc::policy
