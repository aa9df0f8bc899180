#pragma once
/// @file
/// What the network sees: a square crop around the object's ROI with a margin (or, for a tall
/// window, the ROI itself stretched to the input's square), resized to the model input, normalised per channel with the training split's mean and standard deviation;
/// and training-time augmentation. Training and inference share these functions, so the two
/// cannot drift apart.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/policy/dataset.hpp"  // square_crop: which crop a ROI kind takes
#include "vbc/policy/policy_config.hpp"

namespace vbc::policy {

/// Per-channel statistics of pixel values scaled to [0, 1], in RGB order (the network's). A
/// grey model uses element 0 (the three elements are then equal).
struct Normalisation {
  std::array<float, 3> mean{0.5F, 0.5F, 0.5F};
  std::array<float, 3> std{0.25F, 0.25F, 0.25F};
};

/// The region cropped for `roi`: `square`: centred on it, side = larger ROI side * (1 + 2
/// margin); else the ROI grown by margin * its side on each side. An empty roi means the whole
/// image (then the region is the image itself, not square).
cv::Rect crop_region(const cv::Rect& roi, double margin, const cv::Size& image_size, bool square = true);

/// The pixels of the image that crop_to_input() reads for `roi`: crop_region() inside the
/// image, or its nearest pixel when the region lies wholly outside (empty for an empty image).
cv::Rect crop_source(const cv::Rect& roi, double margin, const cv::Size& image_size, bool square = true);

/// Crops `image_bgr` (8-bit, 1, 3 or 4 channels) to crop_region(), padding with the replicated
/// border where the region leaves the image, and resizes to size x size (area interpolation
/// when shrinking, bilinear when enlarging). @returns BGR 8-bit, or grey 8-bit when
/// `channels` is 1 (colour converted with OpenCV's BGR2GRAY weights).
/// @throws std::invalid_argument for an empty image, a non-8-bit one, or channels not 1 or 3.
cv::Mat crop_to_input(const cv::Mat& image_bgr, const cv::Rect& roi, double margin, int size,
                      int channels = 3, bool square = true);

/// Mean and standard deviation of every channel over all pixels of `images` (all BGR 8-bit
/// or all grey 8-bit, any sizes); std is clamped to >= 1e-3. Grey images give the same value
/// in all three elements. @throws std::invalid_argument when empty.
Normalisation compute_normalisation(const std::vector<cv::Mat>& images);

/// Writes `image` (8-bit BGR, or grey) as normalised planes (C x H x W floats, RGB order for
/// colour) to `dst`, which must hold channels * rows * cols floats.
void to_planar(const cv::Mat& image, const Normalisation& norm, float* dst);

/// `image_bgr` (8-bit) with every pixel's hue turned by `degrees` (red to green at +120),
/// saturation and value kept.
cv::Mat rotate_hue(const cv::Mat& image_bgr, double degrees);

/// One random augmentation of `image_bgr` drawn from `seed` (same seed, same output): shift by
/// up to shift_px (replicated border), rotation, a horizontal flip (flip_probability), hue
/// rotation (hue_deg), brightness, contrast and saturation jitter. A grey image gets the
/// geometric ones, brightness and contrast (hue and saturation have no meaning there).
/// Returns the image unchanged when `config.enabled` is false.
cv::Mat augment(const cv::Mat& image_bgr, const AugmentConfig& config, std::uint64_t seed);

}  // namespace vbc::policy
