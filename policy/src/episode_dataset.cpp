// Reads the episode dataset of DESIGN.md into samples: one per labelled frame of scene.mp4.
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

int class_index(const std::vector<std::string>& classes, const std::string& name,
                const char* head, const fs::path& file, std::size_t frame) {
  if (name.empty()) return -1;
  const auto it = std::find(classes.begin(), classes.end(), name);
  if (it == classes.end()) {
    throw std::runtime_error("'" + file.string() + "' frame " + std::to_string(frame) + ": " +
                             head + " label '" + name + "' is not a class of dataset.json");
  }
  return static_cast<int>(it - classes.begin());
}

}  // namespace

std::string episode_folder_name(int index) {
  std::ostringstream name;
  name << std::setw(6) << std::setfill('0') << index;
  return name.str();
}

std::vector<fs::path> episode_folders(const fs::path& root) {
  std::vector<fs::path> dirs;
  const fs::path episodes = root / "episodes";
  if (!fs::is_directory(episodes)) return dirs;
  for (const auto& e : fs::directory_iterator(episodes)) {
    const std::string name = e.path().filename().string();
    // Finished episodes only: EpisodeWriter writes into a hidden temporary folder.
    if (e.is_directory() && !name.empty() && name.size() <= 9 &&
        std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      dirs.push_back(e.path());
    }
  }
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

int next_episode_index(const fs::path& root) {
  int next = 0;
  for (const fs::path& dir : episode_folders(root)) next = std::max(next, std::stoi(dir.filename().string()) + 1);
  return next;
}

Dataset read_episode_dataset(const fs::path& root) {
  const DatasetInfo info = read_dataset_info(root);
  Dataset data;
  data.format = "episodes";
  data.root = root;
  data.roi = info.roi;
  data.fps = info.fps;
  if (!info.object_classes.empty()) data.heads.push_back({kObjectHead, info.object_classes});
  if (!info.action_classes.empty()) data.heads.push_back({kActionHead, info.action_classes});
  const int h_obj = data.head_index(kObjectHead);
  const int h_act = data.head_index(kActionHead);

  const fs::path episodes = root / "episodes";
  if (!fs::is_directory(episodes)) {
    throw std::runtime_error("'" + root.string() + "': no episodes/ folder");
  }
  const std::vector<fs::path> dirs = episode_folders(root);
  if (dirs.empty()) throw std::runtime_error("'" + episodes.string() + "' holds no episodes");

  for (std::size_t g = 0; g < dirs.size(); ++g) {
    const fs::path video = dirs[g] / "scene.mp4";
    const fs::path csv = dirs[g] / "frames.csv";
    if (!fs::is_regular_file(video)) {
      throw std::runtime_error("episode '" + dirs[g].string() + "' has no scene.mp4");
    }
    const auto rows = read_frames_csv(csv);
    if (rows.empty()) throw std::runtime_error("'" + csv.string() + "' has no frames");
    for (std::size_t f = 0; f < rows.size(); ++f) {
      Sample s;
      s.group = static_cast<int>(g);
      s.file = video.string();
      s.frame = static_cast<int>(f);
      s.roi = rows[f].roi_px;
      s.labels.assign(data.heads.size(), -1);
      if (h_obj >= 0) s.labels[h_obj] = class_index(info.object_classes, rows[f].target_class, "object", csv, f);
      if (h_act >= 0) s.labels[h_act] = class_index(info.action_classes, rows[f].action, "action", csv, f);
      if (std::all_of(s.labels.begin(), s.labels.end(), [](int l) { return l < 0; })) continue;
      data.samples.push_back(std::move(s));
    }
  }
  if (data.samples.empty()) throw std::runtime_error("'" + root.string() + "' has no labelled frames");
  return data;
}

}  // namespace vbc::policy
