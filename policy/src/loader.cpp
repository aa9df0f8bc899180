#include "vbc/policy/loader.hpp"

#include <algorithm>
#include <atomic>
#include <map>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace vbc::policy {

namespace {

struct Shape {
  int rows = 0, cols = 0, channels = 0;
  bool operator!=(const Shape& o) const {
    return rows != o.rows || cols != o.cols || channels != o.channels;
  }
};

std::string describe(const Shape& s) {
  return std::to_string(s.cols) + "x" + std::to_string(s.rows) + "x" + std::to_string(s.channels);
}

}  // namespace

std::vector<cv::Mat> load_inputs(const Dataset& data, const std::vector<std::size_t>& indices,
                                 int size, double margin, int threads,
                                 const LoadProgress& progress, int channels) {
  const bool square = square_crop(data.roi);  // a tall window is stretched to the input
  // Work units: one per video file (its frames in order), one per still image.
  std::map<std::string, std::vector<std::size_t>> videos;  // file -> positions in `indices`
  std::vector<std::size_t> stills;
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const Sample& s = data.samples.at(indices[i]);
    if (s.frame >= 0) videos[s.file].push_back(i); else stills.push_back(i);
  }
  std::vector<std::vector<std::size_t>> units;
  for (auto& [file, pos] : videos) {
    std::sort(pos.begin(), pos.end(), [&](std::size_t a, std::size_t b) {
      return data.samples[indices[a]].frame < data.samples[indices[b]].frame;
    });
    units.push_back(pos);
  }
  for (std::size_t p : stills) units.push_back({p});

  std::vector<cv::Mat> out(indices.size());
  std::vector<Shape> shapes(indices.size());
  std::atomic<std::size_t> next_unit{0};
  std::size_t done = 0;
  std::mutex error_mutex, progress_mutex;
  std::exception_ptr error;

  auto work = [&]() {
    for (;;) {
      const std::size_t u = next_unit++;
      if (u >= units.size()) return;
      try {
        const auto& pos = units[u];
        const Sample& first = data.samples[indices[pos[0]]];
        if (first.frame >= 0) {
          cv::VideoCapture cap(first.file, cv::CAP_FFMPEG);
          if (!cap.isOpened()) throw std::runtime_error("cannot open video '" + first.file + "'");
          cv::Mat frame;
          int at = -1;
          for (std::size_t p : pos) {
            const Sample& s = data.samples[indices[p]];
            while (at < s.frame) {
              if (!cap.read(frame) || frame.empty()) {
                throw std::runtime_error("video '" + s.file + "' ends after " +
                                         std::to_string(at + 1) + " frames but its labels name frame " +
                                         std::to_string(s.frame) + ": truncated or damaged");
              }
              ++at;
            }
            out[p] = crop_to_input(frame, s.roi, margin, size, channels, square);
          }
        } else {
          const std::size_t p = pos[0];
          const Sample& s = data.samples[indices[p]];
          cv::Mat img;
          if (s.memory_index >= 0) {
            img = data.images.at(static_cast<std::size_t>(s.memory_index));
          } else {
            img = cv::imread(s.file, cv::IMREAD_UNCHANGED);
            if (img.empty()) throw std::runtime_error("cannot decode image '" + s.file + "'");
            if (img.depth() != CV_8U) {
              throw std::runtime_error("image '" + s.file + "' is not 8-bit per channel");
            }
          }
          shapes[p] = {img.rows, img.cols, img.channels()};
          out[p] = crop_to_input(img, s.roi, margin, size, channels, square);
        }
        // Counted under the lock, so the callback sees a non-decreasing count.
        std::lock_guard<std::mutex> lock(progress_mutex);
        done += pos.size();
        if (progress) progress(done, indices.size());
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next_unit = units.size();
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(units.size())));
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  // One data set, one image geometry: a mix is almost always a packaging mistake.
  std::size_t ref = indices.size();
  for (std::size_t p = 0; p < indices.size(); ++p) {
    if (shapes[p].channels == 0) continue;
    if (ref == indices.size()) { ref = p; continue; }
    if (shapes[p] != shapes[ref]) {
      throw std::runtime_error("images of mixed sizes or channels: '" +
                               data.samples[indices[p]].file + "' is " + describe(shapes[p]) +
                               ", '" + data.samples[indices[ref]].file + "' is " +
                               describe(shapes[ref]) + " (width x height x channels)");
    }
  }
  return out;
}

std::uint64_t augmentation_seed(std::uint64_t seed, int epoch, std::size_t sample) {
  // SplitMix64 finaliser over the three inputs.
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(epoch) * 0xBF58476D1CE4E5B9ULL +
                    static_cast<std::uint64_t>(sample) * 0x94D049BB133111EBULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

BatchPrefetcher::BatchPrefetcher(const std::vector<cv::Mat>& inputs,
                                 std::vector<std::size_t> order, int batch,
                                 const Normalisation& norm, const AugmentConfig& augment,
                                 std::uint64_t seed, int epoch)
    : inputs_(inputs), order_(std::move(order)), batch_(batch), norm_(norm), augment_(augment),
      seed_(seed), epoch_(epoch), worker_([this] { run(); }) {}

BatchPrefetcher::~BatchPrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void BatchPrefetcher::run() {
  try {
    for (std::size_t b = 0; b < order_.size(); b += static_cast<std::size_t>(batch_)) {
      Batch out;
      const std::size_t end = std::min(order_.size(), b + static_cast<std::size_t>(batch_));
      const int side = inputs_.at(order_[b]).rows;
      const std::size_t per = static_cast<std::size_t>(inputs_.at(order_[b]).channels()) * side * side;
      out.inputs.resize((end - b) * per);
      for (std::size_t i = b; i < end; ++i) {
        const std::size_t row = order_[i];
        const cv::Mat img = augment(inputs_[row], augment_, augmentation_seed(seed_, epoch_, row));
        to_planar(img, norm_, out.inputs.data() + (i - b) * per);
        out.rows.push_back(row);
      }
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || ready_.size() < 2; });
      if (stop_) return;
      ready_.push_back(std::move(out));
      cv_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = true;
  cv_.notify_all();
}

bool BatchPrefetcher::next(Batch& batch) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !ready_.empty() || done_; });
  if (!ready_.empty()) {
    batch = std::move(ready_.front());
    ready_.pop_front();
    cv_.notify_all();
    return true;
  }
  if (error_) std::rethrow_exception(error_);
  return false;
}

}  // namespace vbc::policy
