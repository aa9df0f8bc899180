// `vbc dataset info`: an episode dataset counted from its text files alone (fast: no video is
// decoded).
#include "vbc/app/io/dataset_summary.hpp"

#include <algorithm>
#include <stdexcept>

namespace vbc::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<ClassCount> zero_counts(const std::vector<std::string>& classes) {
  std::vector<ClassCount> out;
  for (const auto& c : classes) out.push_back({c, 0});
  return out;
}

// Adds one frame to `name`'s count; empty names count in `none`.
void count(std::vector<ClassCount>& counts, std::size_t& none, const std::string& name, const char* head,
           const fs::path& csv, std::size_t frame) {
  if (name.empty()) {
    ++none;
    return;
  }
  const auto it = std::find_if(counts.begin(), counts.end(), [&](const ClassCount& c) { return c.name == name; });
  if (it == counts.end()) {
    throw std::runtime_error("'" + csv.string() + "' frame " + std::to_string(frame) + ": " + head + " label '" +
                             name + "' is not a class of dataset.json");
  }
  ++it->frames;
}

json counts_json(const std::vector<ClassCount>& counts) {
  json j = json::array();
  for (const auto& c : counts) j.push_back({{"name", c.name}, {"frames", c.frames}});
  return j;
}

}  // namespace

DatasetSummary summarise_dataset(const fs::path& root) {
  DatasetSummary s;
  s.root = root;
  s.info = policy::read_dataset_info(root);
  s.object_classes = zero_counts(s.info.object_classes);
  s.action_classes = zero_counts(s.info.action_classes);
  for (const fs::path& dir : policy::episode_folders(root)) {
    const policy::EpisodeInfo episode = policy::read_episode_info(dir / "episode.json");
    const fs::path csv = dir / "frames.csv";
    const std::vector<policy::FrameLabels> rows = policy::read_frames_csv(csv);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      count(s.object_classes, s.frames_without_object, rows[k].target_class, "object", csv, k);
      count(s.action_classes, s.frames_without_action, rows[k].action, "action", csv, k);
    }
    s.min_frames = s.episodes == 0 ? rows.size() : std::min(s.min_frames, rows.size());
    s.max_frames = std::max(s.max_frames, rows.size());
    ++s.episodes;
    s.successful_episodes += episode.success ? 1 : 0;
    s.wrist_episodes += fs::is_regular_file(dir / "wrist.mp4") ? 1 : 0;
    s.frames += rows.size();
  }
  s.duration_s = static_cast<double>(s.frames) / s.info.fps;
  return s;
}

json summary_json(const DatasetSummary& s) {
  json cameras = json::array();
  for (const auto& c : s.info.cameras) {
    cameras.push_back({{"name", c.name}, {"width_px", c.width_px}, {"height_px", c.height_px}});
  }
  return {{"dataset", s.root.string()},
          {"episodes", s.episodes},
          {"successful_episodes", s.successful_episodes},
          {"frames", s.frames},
          {"frames_per_episode", {{"min", s.min_frames}, {"max", s.max_frames}}},
          {"duration_s", s.duration_s},
          {"fps", s.info.fps},
          {"cameras", cameras},
          {"wrist_episodes", s.wrist_episodes},
          {"source", s.info.source},
          {"roi", s.info.roi},
          {"object_classes", counts_json(s.object_classes)},
          {"frames_without_object", s.frames_without_object},
          {"action_classes", counts_json(s.action_classes)},
          {"frames_without_action", s.frames_without_action}};
}

}  // namespace vbc::app
