#include "vbc/policy/episode_writer.hpp"

#include <unistd.h>

#include <algorithm>
#include <stdexcept>
#include <system_error>

#include <opencv2/videoio.hpp>

#include "vbc/common/atomic_file.hpp"
#include "episode_temp_folder.hpp"
#include "frames_csv.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

struct EpisodeWriter::Impl {
  fs::path episodes;
  fs::path temp;
  DatasetInfo info;
  EpisodeInfo episode;
  cv::VideoWriter scene;
  cv::VideoWriter wrist;
  cv::Size scene_size, wrist_size;
  bool has_wrist = false;
  std::size_t joints = 0;
  std::string csv;
  std::size_t frames = 0;
  bool finished = false;
  std::optional<int> index;  // episodes/<index>, or the next free one
  int lock_fd = -1;  // the lock on `temp` while this writer lives (episode_temp_folder.hpp)

  void unlock() {
    if (lock_fd >= 0) ::close(lock_fd);
    lock_fd = -1;
  }

  cv::VideoWriter open(const std::string& name, cv::Size size) {
    cv::VideoWriter w;
    const fs::path file = temp / name;
    if (!w.open(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), info.fps, size, true)) {
      throw std::runtime_error("cannot open video '" + file.string() + "' for writing (mp4v)");
    }
    return w;
  }
};

namespace {

void check_label(const std::vector<std::string>& classes, const std::string& name,
                 const char* head) {
  if (name.empty() || classes.empty()) return;
  if (std::find(classes.begin(), classes.end(), name) == classes.end()) {
    throw std::invalid_argument(std::string("EpisodeWriter: ") + head + " label '" + name +
                                "' is not a class of dataset.json");
  }
}

void check_image(const cv::Mat& img, const char* what) {
  if (img.empty() || img.type() != CV_8UC3) {
    throw std::invalid_argument(std::string("EpisodeWriter: the ") + what +
                                " image must be a non-empty BGR 8-bit image");
  }
}

}  // namespace

EpisodeWriter::EpisodeWriter(const fs::path& root, const DatasetInfo& info, EpisodeInfo episode,
                             std::optional<int> index)
    : impl_(std::make_unique<Impl>()) {
  if (index && *index < 0) {
    throw std::invalid_argument("EpisodeWriter: index = " + std::to_string(*index) +
                                ". Violated constraint: index >= 0");
  }
  impl_->index = index;
  impl_->info = info;
  impl_->episode = std::move(episode);
  if (!(info.fps > 0.0)) throw std::invalid_argument("EpisodeWriter: fps must be > 0");
  if (fs::exists(root / "dataset.json")) {
    const DatasetInfo existing = read_dataset_info(root);
    if (existing.object_classes != info.object_classes ||
        existing.action_classes != info.action_classes) {
      throw std::runtime_error("'" + root.string() + "' already holds a dataset with other " +
                               "class names; write to a new folder");
    }
    if (existing.roi != info.roi) {
      throw std::runtime_error("'" + root.string() + "' already holds a dataset whose frames frame " + existing.roi +
                               ", not " + info.roi + "; write to a new folder");
    }
  } else {
    write_dataset_info(root, info);
  }
  impl_->episodes = root / "episodes";
  fs::create_directories(impl_->episodes);
  impl_->temp = impl_->episodes / (detail::kEpisodeTempPrefix + std::to_string(::getpid()) + "-" +
                                   std::to_string(reinterpret_cast<std::uintptr_t>(impl_.get())));
  fs::create_directories(impl_->temp);
  impl_->lock_fd = detail::lock_folder(impl_->temp);
  if (impl_->lock_fd < 0) {
    std::error_code ec;
    fs::remove_all(impl_->temp, ec);
    throw std::runtime_error("EpisodeWriter: cannot lock '" + impl_->temp.string() + "'");
  }
}

EpisodeWriter::~EpisodeWriter() {
  if (!impl_) return;
  impl_->unlock();
  if (impl_->finished) return;
  impl_->scene.release();
  impl_->wrist.release();
  std::error_code ec;
  fs::remove_all(impl_->temp, ec);
}

std::size_t EpisodeWriter::frames() const { return impl_->frames; }

void EpisodeWriter::add_frame(const cv::Mat& scene_bgr, const FrameLabels& labels,
                              const cv::Mat& wrist_bgr) {
  Impl& d = *impl_;
  if (d.finished) throw std::logic_error("EpisodeWriter::add_frame after finish()");
  check_image(scene_bgr, "scene");
  check_label(d.info.object_classes, labels.target_class, "object");
  check_label(d.info.action_classes, labels.action, "action");
  if (d.frames == 0) {
    d.scene_size = scene_bgr.size();
    d.has_wrist = !wrist_bgr.empty();
    d.joints = labels.q.size();
    d.scene = d.open("scene.mp4", d.scene_size);
    if (d.has_wrist) {
      check_image(wrist_bgr, "wrist");
      d.wrist_size = wrist_bgr.size();
      d.wrist = d.open("wrist.mp4", d.wrist_size);
    }
    d.csv = detail::frames_csv_header(d.joints);
  }
  if (scene_bgr.size() != d.scene_size) {
    throw std::invalid_argument("EpisodeWriter: frame " + std::to_string(d.frames) +
                                " has another size than the first");
  }
  if (d.has_wrist != !wrist_bgr.empty() || (d.has_wrist && wrist_bgr.size() != d.wrist_size)) {
    throw std::invalid_argument("EpisodeWriter: frame " + std::to_string(d.frames) +
                                ": every frame needs a wrist image of the first one's size, or none");
  }
  d.csv += detail::frames_csv_row(static_cast<int>(d.frames), labels, d.joints);
  d.scene.write(scene_bgr);
  if (d.has_wrist) d.wrist.write(wrist_bgr);
  ++d.frames;
}

fs::path EpisodeWriter::finish(bool success, const std::map<std::string, std::string>& extra_files) {
  Impl& d = *impl_;
  if (d.finished) throw std::logic_error("EpisodeWriter::finish called twice");
  if (d.frames == 0) throw std::runtime_error("EpisodeWriter: an episode needs at least one frame");
  for (const auto& [name, text] : extra_files) {
    if (name == "scene.mp4" || name == "wrist.mp4" || name == "frames.csv" || name == "episode.json" ||
        name.empty() || name.find('/') != std::string::npos || name[0] == '.') {
      throw std::invalid_argument("EpisodeWriter: '" + name + "' cannot be an extra file of an episode");
    }
  }
  d.scene.release();
  d.wrist.release();
  // Every file on disk before the folder's rename, so that a power loss leaves the episode
  // whole or absent: OpenCV's videos synced here, the text files by write_text_atomically
  // (which syncs each file and the folder).
  common::sync_path(d.temp / "scene.mp4");
  if (d.has_wrist) common::sync_path(d.temp / "wrist.mp4");
  d.episode.success = success;
  common::write_text_atomically(d.temp / "frames.csv", d.csv);
  for (const auto& [name, text] : extra_files) common::write_text_atomically(d.temp / name, text);
  d.episode.files.clear();
  for (const auto& e : fs::directory_iterator(d.temp)) {
    if (e.is_regular_file()) d.episode.files[e.path().filename().string()] = digest_file(e.path());
  }
  common::write_text_atomically(d.temp / "episode.json", detail::episode_info_json(d.episode));
  if (d.index) {
    const fs::path target = d.episodes / episode_folder_name(*d.index);
    if (fs::exists(target)) {
      throw std::runtime_error("EpisodeWriter: episode '" + target.string() + "' already exists");
    }
    std::error_code ec;
    fs::rename(d.temp, target, ec);
    if (ec) throw std::runtime_error("EpisodeWriter: cannot move the episode to '" + target.string() + "': " + ec.message());
    common::sync_path(d.episodes);
    d.finished = true;
    return target;
  }
  // The next free index; rename fails (and we retry) if another writer took it meanwhile.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const fs::path target = d.episodes / episode_folder_name(next_episode_index(d.episodes.parent_path()));
    std::error_code ec;
    if (fs::exists(target)) continue;
    fs::rename(d.temp, target, ec);
    if (!ec) {
      common::sync_path(d.episodes);
      d.finished = true;
      return target;
    }
  }
  throw std::runtime_error("EpisodeWriter: cannot move the episode into '" + d.episodes.string() + "'");
}

}  // namespace vbc::policy
