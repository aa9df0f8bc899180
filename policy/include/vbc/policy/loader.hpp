#pragma once
/// @file
/// Decoding on several threads: every sample's pixels (video frame, image file or in-memory
/// image) cropped and resized to the model input once, so training epochs never wait on video
/// decoding; and a background batch builder that augments and normalises the next batch while
/// the current one trains.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/policy/dataset.hpp"
#include "vbc/policy/preprocess.hpp"

namespace vbc::policy {

/// Called with (done, total) as samples are decoded; may be empty.
using LoadProgress = std::function<void(std::size_t, std::size_t)>;

/// Decodes, crops (ROI + margin; square or stretched as square_crop(data.roi) says) and resizes `data.samples[indices[i]]` into element i of the
/// result (size x size 8-bit, BGR or with `channels` 1 grey) on `threads` threads. Videos are read sequentially, one
/// file per thread at a time (cv::VideoCapture).
/// @throws std::runtime_error naming the file for an unreadable image, a video shorter than
/// its labels (truncated), or images of mixed sizes or channel counts in one data set.
std::vector<cv::Mat> load_inputs(const Dataset& data, const std::vector<std::size_t>& indices,
                                 int size, double margin, int threads,
                                 const LoadProgress& progress = {}, int channels = 3);

/// One normalised batch: `inputs` holds count x C x size x size floats, `rows` the positions
/// (into the epoch order's source vector) of its samples.
struct Batch {
  std::vector<float> inputs;
  std::vector<std::size_t> rows;
};

/// Seed of one sample's augmentation in one epoch: independent of batch order and threads,
/// so a resumed run sees exactly the augmentations of an uninterrupted one.
std::uint64_t augmentation_seed(std::uint64_t seed, int epoch, std::size_t sample);

/// Builds the batches of one epoch in a background thread, two ahead of the consumer.
class BatchPrefetcher {
 public:
  /// @param[in] inputs  decoded inputs (from load_inputs), kept by reference
  /// @param[in] order   rows of `inputs` in epoch order
  /// @param[in] augment applied when enabled, seeded by augmentation_seed(seed, epoch, row)
  BatchPrefetcher(const std::vector<cv::Mat>& inputs, std::vector<std::size_t> order,
                  int batch, const Normalisation& norm, const AugmentConfig& augment,
                  std::uint64_t seed, int epoch);
  ~BatchPrefetcher();
  BatchPrefetcher(const BatchPrefetcher&) = delete;
  BatchPrefetcher& operator=(const BatchPrefetcher&) = delete;

  /// The next batch; false after the last one. Rethrows an error of the worker.
  bool next(Batch& batch);

 private:
  void run();

  const std::vector<cv::Mat>& inputs_;
  std::vector<std::size_t> order_;
  int batch_;
  Normalisation norm_;
  AugmentConfig augment_;
  std::uint64_t seed_;
  int epoch_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> ready_;
  bool done_ = false;
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace vbc::policy
