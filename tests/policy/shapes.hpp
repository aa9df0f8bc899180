#pragma once
// Test support: small generated data sets of coloured shapes drawn with OpenCV at random
// positions, sizes and colours, so the expected labels are known by construction.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/policy/episode_writer.hpp"
#include "vbc/policy/policy_config.hpp"

namespace vbc::policy::testing {

inline const std::vector<std::string> kShapeClasses = {"circle", "square", "triangle"};

/// A fresh, empty temporary folder, removed by the destructor.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    path = std::filesystem::temp_directory_path() /
           ("vbc_policy_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

/// The fast preset at 32x32 for 10 epochs: enough for the shape sets here, within CI time.
inline PolicyConfig small_fast_config() {
  PolicyConfig cfg;
  cfg.arch = Arch::kFast;
  cfg.input_size = 32;
  cfg.epochs = 10;
  cfg.batch = 32;
  cfg.lr = 3e-3;
  cfg.val_fraction = 0.2;
  cfg.early_stop_patience = 0;
  cfg.augment.shift_px = 2;
  cfg.seed = 7;
  // One LibTorch thread: ctest runs two tests at once on the 2-core CI machine, and two
  // OpenMP teams spinning against each other cost three times the wall time (BENCHMARKS.md).
  cfg.threads = 1;
  return cfg;
}

inline int uniform_int(std::mt19937_64& rng, int lo, int hi) {
  return lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
}

/// Draws shape `cls` (0 circle, 1 square, 2 triangle) on `img` inside a random box of side in
/// [min_side, max_side], of `colour` (BGR) or, by default, a random bright one; returns the box.
inline cv::Rect draw_shape(cv::Mat& img, int cls, std::mt19937_64& rng, int min_side, int max_side,
                           std::optional<cv::Scalar> fixed_colour = std::nullopt) {
  const int side = uniform_int(rng, min_side, max_side);
  const int x = uniform_int(rng, 0, img.cols - side);
  const int y = uniform_int(rng, 0, img.rows - side);
  cv::Scalar colour(uniform_int(rng, 60, 255), uniform_int(rng, 60, 255), uniform_int(rng, 60, 255));
  if (fixed_colour) colour = *fixed_colour;
  const cv::Rect box(x, y, side, side);
  if (cls == 0) {
    cv::circle(img, {x + side / 2, y + side / 2}, side / 2, colour, cv::FILLED, cv::LINE_AA);
  } else if (cls == 1) {
    cv::rectangle(img, box, colour, cv::FILLED);
  } else {
    std::vector<cv::Point> tri = {{x + side / 2, y}, {x, y + side - 1}, {x + side - 1, y + side - 1}};
    cv::fillConvexPoly(img, tri, colour, cv::LINE_AA);
  }
  return box;
}

/// A dark, slightly noisy background.
inline cv::Mat background(int w, int h, std::mt19937_64& rng) {
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(uniform_int(rng, 0, 40), uniform_int(rng, 0, 40), uniform_int(rng, 0, 40)));
  cv::Mat noise(h, w, CV_8UC3);
  cv::theRNG().state = rng();
  cv::randu(noise, 0, 20);
  img += noise;
  return img;
}

/// <root>/<class>/<i>.png, `per_class` images of size x size per shape class.
inline void write_shape_folder(const std::filesystem::path& root, int per_class, int size,
                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t c = 0; c < kShapeClasses.size(); ++c) {
    std::filesystem::create_directories(root / kShapeClasses[c]);
    for (int i = 0; i < per_class; ++i) {
      cv::Mat img = background(size, size, rng);
      draw_shape(img, static_cast<int>(c), rng, size / 3, size - 2);
      cv::imwrite((root / kShapeClasses[c] / (std::to_string(i) + ".png")).string(), img);
    }
  }
}

/// A hue band [lo, hi) in degrees.
struct HueBand {
  double lo, hi;
};

/// A colour (BGR, 0-255) with its hue drawn uniformly from `bands` (by width), saturation in
/// [0.4, 1] and value in [0.5, 1], converted by OpenCV.
inline cv::Scalar colour_in(const std::vector<HueBand>& bands, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double total = 0;
  for (const HueBand& b : bands) total += b.hi - b.lo;
  double h = u(rng) * total;
  for (const HueBand& b : bands) {
    if (h < b.hi - b.lo) {
      h += b.lo;
      break;
    }
    h -= b.hi - b.lo;
  }
  cv::Mat3f hsv(1, 1, cv::Vec3f(float(h), float(0.4 + 0.6 * u(rng)), float(0.5 + 0.5 * u(rng))));
  cv::Mat3f bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return cv::Scalar(255 * bgr(0, 0)[0], 255 * bgr(0, 0)[1], 255 * bgr(0, 0)[2]);
}

/// write_shape_folder with every shape's colour drawn from the hue `bands`.
inline void write_shape_folder_in_hues(const std::filesystem::path& root, int per_class, int size,
                                       std::uint64_t seed, const std::vector<HueBand>& bands) {
  std::mt19937_64 rng(seed);
  for (std::size_t c = 0; c < kShapeClasses.size(); ++c) {
    std::filesystem::create_directories(root / kShapeClasses[c]);
    for (int i = 0; i < per_class; ++i) {
      cv::Mat img = background(size, size, rng);
      draw_shape(img, static_cast<int>(c), rng, size / 3, size - 2, colour_in(bands, rng));
      cv::imwrite((root / kShapeClasses[c] / (std::to_string(i) + ".png")).string(), img);
    }
  }
}

/// An episode dataset: each episode shows one shape (class = episode % 3) at a random place,
/// labelled with actions "reach" for the first half of the frames, "grasp" after.
inline void write_shape_episodes(const std::filesystem::path& root, int episodes, int frames,
                                 std::uint64_t seed, int w = 96, int h = 72) {
  DatasetInfo info;
  info.object_classes = kShapeClasses;
  info.action_classes = {"reach", "grasp"};
  info.fps = 10.0;
  info.cameras = {{"scene", w, h, 100.0, 100.0, w / 2.0, h / 2.0}};
  info.source = "test shapes";
  std::mt19937_64 rng(seed);
  for (int e = 0; e < episodes; ++e) {
    EpisodeInfo ep;
    ep.seed = seed + static_cast<std::uint64_t>(e);
    ep.scenario = "shapes";
    ep.objects = {{"obj0", kShapeClasses[static_cast<std::size_t>(e % 3)]}};
    ep.camera = info.cameras[0];
    EpisodeWriter writer(root, info, ep);
    for (int f = 0; f < frames; ++f) {
      cv::Mat img = background(w, h, rng);
      const cv::Rect roi = draw_shape(img, e % 3, rng, h / 4, h / 2);
      FrameLabels l;
      l.t = f / info.fps;
      l.action = f < frames / 2 ? "reach" : "grasp";
      l.target_object = "obj0";
      l.target_class = kShapeClasses[static_cast<std::size_t>(e % 3)];
      l.roi_px = roi;
      l.q = {0.1 * f, -0.2, 0.3};
      l.dq = {0.1, 0.0, -0.05};
      l.v_c = {0.01, 0.0, 0.0, 0.0, 0.0, 0.02};
      l.gripper = f < frames / 2 ? 0.0 : 1.0;
      writer.add_frame(img, l);
    }
    writer.finish(true);
  }
}

}  // namespace vbc::policy::testing
