// verify_episode_dataset and remove_interrupted_writes (verify_dataset.hpp).
#include "vbc/policy/verify_dataset.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <system_error>

#include <opencv2/videoio.hpp>

#include "episode_temp_folder.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

using detail::abandoned;
using detail::kEpisodeTempPrefix;

// Frames of a video and the size of its first, by decoding every frame (the container's
// frame count can be wrong for a truncated file).
struct Decoded {
  bool opened = false;
  std::size_t frames = 0;
  cv::Size size;
};

Decoded decode_video(const fs::path& file) {
  Decoded d;
  cv::VideoCapture cap(file.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) return d;
  d.opened = true;
  cv::Mat frame;
  while (cap.read(frame)) {
    if (d.frames == 0) d.size = frame.size();
    ++d.frames;
  }
  return d;
}

// The temporary episode folders of writers that no longer run, sorted.
std::vector<fs::path> abandoned_episode_folders(const fs::path& root) {
  std::vector<fs::path> folders;
  if (!fs::is_directory(root / "episodes")) return folders;
  for (const auto& e : fs::directory_iterator(root / "episodes")) {
    if (e.path().filename().string().rfind(kEpisodeTempPrefix, 0) == 0 && abandoned(e.path())) {
      folders.push_back(e.path());
    }
  }
  std::sort(folders.begin(), folders.end());
  return folders;
}

bool is_class(const std::vector<std::string>& classes, const std::string& name) {
  return name.empty() || classes.empty() || std::find(classes.begin(), classes.end(), name) != classes.end();
}

void check_episode(const fs::path& dir, const DatasetInfo& info, DatasetCheck& check,
                   std::map<std::uint64_t, fs::path>& seen) {
  auto problem = [&](const std::string& what) { check.problems.push_back("'" + dir.string() + "': " + what); };
  EpisodeInfo episode;
  try {
    episode = read_episode_info(dir / "episode.json");
  } catch (const std::exception& e) {
    problem(e.what());
    return;
  }
  check.seeds.push_back(episode.seed);
  if (const auto it = seen.find(episode.seed); it != seen.end()) {
    problem("seed " + std::to_string(episode.seed) + " is recorded twice (also in '" + it->second.string() + "')");
  } else {
    seen[episode.seed] = dir;
  }
  // Every file against its recorded digest, and no file that episode.json does not know.
  for (const auto& [name, recorded] : episode.files) {
    const fs::path file = dir / name;
    if (!fs::is_regular_file(file)) {
      problem(name + " is missing");
      continue;
    }
    const FileDigest now = digest_file(file);
    if (now != recorded) {
      problem(name + " is " + std::to_string(now.bytes) + " bytes with another CRC-32 than the " +
              std::to_string(recorded.bytes) + " bytes episode.json records");
    }
  }
  if (!episode.files.empty()) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name != "episode.json" && !episode.files.count(name)) problem("'" + name + "' is not listed in episode.json");
    }
  }
  std::vector<FrameLabels> rows;
  try {
    rows = read_frames_csv(dir / "frames.csv");
  } catch (const std::exception& e) {
    problem(e.what());
    return;
  }
  if (rows.empty()) problem("frames.csv has no frames");
  for (std::size_t f = 0; f < rows.size(); ++f) {
    if (!is_class(info.object_classes, rows[f].target_class) || !is_class(info.action_classes, rows[f].action)) {
      problem("frames.csv row " + std::to_string(f) + ": a label that is not a class of dataset.json");
      break;
    }
  }
  check.frames += rows.size();
  for (const char* name : {"scene.mp4", "wrist.mp4"}) {
    const fs::path video = dir / name;
    if (!fs::exists(video)) {
      if (std::string(name) == "scene.mp4") problem("no scene.mp4");
      continue;
    }
    const Decoded d = decode_video(video);
    if (!d.opened) {
      problem(std::string(name) + " does not open");
    } else if (d.frames != rows.size()) {
      problem(std::string(name) + " decodes to " + std::to_string(d.frames) + " frames; frames.csv has " +
              std::to_string(rows.size()));
    } else if (std::string(name) == "scene.mp4" && episode.camera.width_px > 0 &&
               (d.size.width != episode.camera.width_px || d.size.height != episode.camera.height_px)) {
      problem("scene.mp4 is " + std::to_string(d.size.width) + "x" + std::to_string(d.size.height) +
              ", the episode's camera " + std::to_string(episode.camera.width_px) + "x" +
              std::to_string(episode.camera.height_px));
    }
  }
}

}  // namespace

DatasetCheck verify_episode_dataset(const fs::path& root, const std::function<void(std::size_t, std::size_t)>& progress) {
  if (!fs::is_directory(root)) throw std::runtime_error("'" + root.string() + "' is not a folder");
  DatasetCheck check;
  DatasetInfo info;
  try {
    info = read_dataset_info(root);
  } catch (const std::exception& e) {
    check.problems.push_back(e.what());
    return check;
  }
  check.interrupted = abandoned_episode_folders(root);
  const std::vector<fs::path> dirs = episode_folders(root);
  std::map<std::uint64_t, fs::path> seen;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    check_episode(dirs[k], info, check, seen);
    if (progress) progress(k + 1, dirs.size());
  }
  check.episodes = dirs.size();
  return check;
}

std::size_t remove_interrupted_writes(const fs::path& root) {
  std::size_t removed = 0;
  for (const fs::path& folder : abandoned_episode_folders(root)) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    if (!ec) ++removed;
  }
  return removed;
}

}  // namespace vbc::policy
