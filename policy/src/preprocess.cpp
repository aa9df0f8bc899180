#include "vbc/policy/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace vbc::policy {

cv::Rect crop_region(const cv::Rect& roi, double margin, const cv::Size& image_size, bool square) {
  if (roi.width <= 0 || roi.height <= 0) return cv::Rect(cv::Point(0, 0), image_size);
  if (!square) {
    const int mx = static_cast<int>(std::lround(roi.width * margin));
    const int my = static_cast<int>(std::lround(roi.height * margin));
    return {roi.x - mx, roi.y - my, roi.width + 2 * mx, roi.height + 2 * my};
  }
  const double side = std::max(roi.width, roi.height) * (1.0 + 2.0 * margin);
  const int s = std::max(1, static_cast<int>(std::lround(side)));
  const double cx = roi.x + roi.width / 2.0;
  const double cy = roi.y + roi.height / 2.0;
  return {static_cast<int>(std::lround(cx - s / 2.0)), static_cast<int>(std::lround(cy - s / 2.0)), s, s};
}

namespace {

// `image` (8-bit, 1, 2, 3 or 4 channels) as 8-bit with `channels` (1 or 3) channels.
cv::Mat convert_channels(const cv::Mat& image, int channels) {
  static constexpr int kToGrey[] = {-1, -1, -1, cv::COLOR_BGR2GRAY, cv::COLOR_BGRA2GRAY};
  static constexpr int kToBgr[] = {-1, cv::COLOR_GRAY2BGR, -1, -1, cv::COLOR_BGRA2BGR};
  const int have = image.channels();
  if (have == 2) {  // grey + alpha
    cv::Mat grey;
    cv::extractChannel(image, grey, 0);
    return convert_channels(grey, channels);
  }
  if (have < 1 || have > 4) throw std::invalid_argument("crop_to_input: 1, 2, 3 or 4 channels expected");
  if (have == channels) return image;
  const int code = channels == 1 ? kToGrey[have] : kToBgr[have];
  cv::Mat out;
  cv::cvtColor(image, out, code);
  return out;
}

}  // namespace

cv::Rect crop_source(const cv::Rect& roi, double margin, const cv::Size& image_size, bool square) {
  const cv::Rect region = crop_region(roi, margin, image_size, square);
  const cv::Rect inside = region & cv::Rect(cv::Point(0, 0), image_size);
  if (inside.area() > 0 || image_size.area() == 0) return inside;
  // Wholly outside: the nearest pixel, replicated by crop_to_input.
  return cv::Rect(std::clamp(region.x, 0, image_size.width - 1), std::clamp(region.y, 0, image_size.height - 1), 1, 1);
}

cv::Mat crop_to_input(const cv::Mat& image, const cv::Rect& roi, double margin, int size, int channels, bool square) {
  if (image.empty()) throw std::invalid_argument("crop_to_input: empty image");
  if (image.depth() != CV_8U) throw std::invalid_argument("crop_to_input: the image must be 8-bit");
  if (channels != 1 && channels != 3) throw std::invalid_argument("crop_to_input: channels must be 1 or 3");
  const cv::Mat bgr = convert_channels(image, channels);
  const cv::Rect region = crop_region(roi, margin, bgr.size(), square);
  const cv::Rect source = crop_source(roi, margin, bgr.size(), square);
  cv::Mat crop;
  if (source == region) {
    crop = bgr(region);
  } else if ((region & source).empty()) {
    // The ROI lies wholly outside the image: nothing to see; a replicated-border crop of the
    // nearest pixel keeps the output defined.
    cv::copyMakeBorder(bgr(source), crop, 0, region.height - 1, 0, region.width - 1, cv::BORDER_REPLICATE);
  } else {
    cv::copyMakeBorder(bgr(source), crop, source.y - region.y,
                       region.br().y - source.br().y, source.x - region.x,
                       region.br().x - source.br().x, cv::BORDER_REPLICATE);
  }
  if (crop.cols == size && crop.rows == size) return crop.clone();
  cv::Mat out;
  const bool shrink = crop.cols > size || crop.rows > size;
  cv::resize(crop, out, cv::Size(size, size), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

Normalisation compute_normalisation(const std::vector<cv::Mat>& images) {
  if (images.empty()) throw std::invalid_argument("compute_normalisation: no images");
  const int channels = images.front().channels();
  std::array<double, 3> sum{}, sq{};
  double n = 0.0;
  for (const auto& img : images) {
    CV_Assert(img.depth() == CV_8U && img.channels() == channels && (channels == 1 || channels == 3));
    for (int y = 0; y < img.rows; ++y) {
      const unsigned char* p = img.ptr<unsigned char>(y);
      for (int x = 0; x < img.cols * channels; x += channels) {
        for (int c = 0; c < channels; ++c) {
          const double v = p[x + c] / 255.0;
          sum[static_cast<std::size_t>(c)] += v;
          sq[static_cast<std::size_t>(c)] += v * v;
        }
      }
    }
    n += static_cast<double>(img.total());
  }
  Normalisation norm;
  for (int c = 0; c < 3; ++c) {
    const int from = channels == 1 ? 0 : c;
    const double mean = sum[static_cast<std::size_t>(from)] / n;
    const double var = std::max(0.0, sq[static_cast<std::size_t>(from)] / n - mean * mean);
    norm.mean[static_cast<std::size_t>(2 - c)] = static_cast<float>(mean);  // BGR -> RGB
    norm.std[static_cast<std::size_t>(2 - c)] = static_cast<float>(std::max(1e-3, std::sqrt(var)));
  }
  return norm;
}

void to_planar(const cv::Mat& img, const Normalisation& norm, float* dst) {
  CV_Assert(img.type() == CV_8UC3 || img.type() == CV_8UC1);
  const int channels = img.channels();
  const std::size_t plane = img.total();
  float scale[3], offset[3];
  for (int c = 0; c < 3; ++c) {
    scale[c] = 1.0F / (255.0F * norm.std[static_cast<std::size_t>(c)]);
    offset[c] = -norm.mean[static_cast<std::size_t>(c)] / norm.std[static_cast<std::size_t>(c)];
  }
  std::size_t i = 0;
  if (channels == 1) {
    for (int y = 0; y < img.rows; ++y) {
      const unsigned char* p = img.ptr<unsigned char>(y);
      for (int x = 0; x < img.cols; ++x, ++i) dst[i] = p[x] * scale[0] + offset[0];
    }
    return;
  }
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
  const int shift = cfg.effective_shift(std::max(img.cols, img.rows));
  const double dx = std::round(uniform(-shift, shift));
  const double dy = std::round(uniform(-shift, shift));
  const double angle = uniform(-cfg.rotation_deg, cfg.rotation_deg);
  const double brightness = uniform(-cfg.brightness, cfg.brightness) * 255.0;
  const double contrast = uniform(1.0 - cfg.contrast, 1.0 + cfg.contrast);
  const double saturation = uniform(1.0 - cfg.saturation, 1.0 + cfg.saturation);
  const double hue = uniform(-cfg.hue_deg, cfg.hue_deg);  // later draws: older ones unchanged
  const bool flip = uniform(0.0, 1.0) < cfg.flip_probability;

  cv::Mat out;
  cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(img.cols / 2.0F, img.rows / 2.0F), angle, 1.0);
  M.at<double>(0, 2) += dx;
  M.at<double>(1, 2) += dy;
  cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (flip) cv::flip(out, out, 1);
  const bool colour = out.channels() == 3;
  if (colour && cfg.hue_deg > 0) out = rotate_hue(out, hue);

  cv::Mat f;
  out.convertTo(f, colour ? CV_32FC3 : CV_32FC1);
  cv::Mat grey;
  if (colour) {
    cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  } else {
    grey = f;
  }
  const double mean_grey = cv::mean(grey)[0];
  // Saturation: blend with grey; contrast: scale about the mean grey; brightness: offset.
  if (colour) f = grey + (f - grey) * saturation;
  f = (f - cv::Scalar::all(mean_grey)) * contrast + cv::Scalar::all(mean_grey + brightness);
  f.convertTo(out, colour ? CV_8UC3 : CV_8UC1);  // saturating cast
  return out;
}

}  // namespace vbc::policy
