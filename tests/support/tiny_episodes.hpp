#pragma once
// Test support: a tiny episode dataset written with policy::EpisodeWriter (smooth images, so
// the video codec's error stays small), with known counts for the tests to assert.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/policy/dataset.hpp"
#include "vbc/policy/episode_writer.hpp"

namespace vbc::test {

struct TinyEpisodes {
  std::vector<int> frames = {8, 6};          // per episode
  std::vector<bool> success = {true, false};
  bool wrist = true;
};

inline policy::DatasetInfo tiny_dataset_info(bool wrist) {
  policy::DatasetInfo info;
  info.object_classes = {"box", "cylinder"};
  info.action_classes = {"approach", "grasp", "lift"};
  info.fps = 15.0;
  info.cameras = {{"scene", 64, 48, 70.0, 71.0, 31.5, 23.5}};
  if (wrist) info.cameras.push_back({"wrist", 32, 32, 30.0, 30.0, 15.5, 15.5});
  info.source = "tiny test dataset";
  info.roi = "object_window";
  return info;
}

// A smooth colour image that changes with `k`: gradients and a soft disc.
inline cv::Mat tiny_image(int width, int height, int k, int channel_shift) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double d = std::hypot(x - (10 + 3 * k), y - height / 2.0);
      const int disc = d < 8 ? 120 : 0;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(40 + 2 * x + channel_shift),
                                          cv::saturate_cast<uchar>(60 + 3 * y + disc),
                                          cv::saturate_cast<uchar>(200 - 2 * x - disc / 2));
    }
  }
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.5);
  return img;
}

// Labels of frame k of episode e: some unlabelled, both classes, values with many digits.
inline policy::FrameLabels tiny_labels(int e, int k) {
  static const char* const actions[] = {"approach", "grasp", "lift", ""};
  policy::FrameLabels f;
  f.t = k / 15.0;
  f.action = actions[(k + e) % 4];
  if (k % 3 != 2) {
    f.target_object = e == 0 ? "box_1" : (k < 3 ? "cylinder_0" : "box_7");
    f.target_class = f.target_object.substr(0, f.target_object.find('_'));
    f.roi_px = cv::Rect(3 + k, 4 + e, 20 + k, 18);
  }
  for (int j = 0; j < 3; ++j) {
    f.q.push_back(0.123456789 * (j + 1) + 0.01 * k - 0.2 * e);
    f.dq.push_back(-0.0314159 * (j + 1) * std::sin(0.3 * k + e));
  }
  f.v_c = {0.02 * std::sin(0.5 * k), -0.013 * k, 0.0051 * e, 0.3 * std::cos(0.2 * k), -0.11, 0.0};
  f.gripper = k > 4 ? 1.0 : 0.0;
  return f;
}

/// Writes the dataset at `root`; returns its dataset.json.
inline policy::DatasetInfo write_tiny_episodes(const std::filesystem::path& root, const TinyEpisodes& spec = {}) {
  const policy::DatasetInfo info = tiny_dataset_info(spec.wrist);
  for (std::size_t e = 0; e < spec.frames.size(); ++e) {
    policy::EpisodeInfo episode;
    episode.seed = 100 + e;
    episode.scenario = "tiny";
    episode.objects = {{"box_1", "box"}, {"cylinder_0", "cylinder"}};
    episode.camera = info.cameras.front();
    policy::EpisodeWriter writer(root, info, episode);
    for (int k = 0; k < spec.frames[e]; ++k) {
      const cv::Mat wrist = spec.wrist ? tiny_image(32, 32, k, 30) : cv::Mat();
      writer.add_frame(tiny_image(64, 48, k + static_cast<int>(e), 0), tiny_labels(static_cast<int>(e), k), wrist);
    }
    writer.finish(spec.success[e]);
  }
  return info;
}

}  // namespace vbc::test
