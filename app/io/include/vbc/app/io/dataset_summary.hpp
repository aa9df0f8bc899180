#pragma once
/// @file
/// What an episode dataset holds, for `vbc dataset info`: counts of episodes and frames, its
/// cameras and frame rate, and how many frames each object class and action phase labels.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/policy/dataset.hpp"

namespace vbc::app {

/// A class and the frames labelled with it.
struct ClassCount {
  std::string name;
  std::size_t frames = 0;
};

struct DatasetSummary {
  std::filesystem::path root;
  policy::DatasetInfo info;                 ///< dataset.json
  std::size_t episodes = 0;
  std::size_t successful_episodes = 0;
  std::size_t frames = 0;
  std::size_t min_frames = 0, max_frames = 0;  ///< per episode
  double duration_s = 0.0;                  ///< frames / fps, all episodes
  std::vector<ClassCount> object_classes;   ///< dataset.json's order, then none
  std::vector<ClassCount> action_classes;
  std::size_t frames_without_object = 0;    ///< target_class empty
  std::size_t frames_without_action = 0;    ///< action empty
  std::size_t wrist_episodes = 0;           ///< episodes with wrist.mp4
};

/// Reads dataset.json, every episode.json and frames.csv (not the videos).
/// @throws std::runtime_error naming the file for a missing or malformed one, or a label that
/// is not a class of dataset.json.
DatasetSummary summarise_dataset(const std::filesystem::path& root);

/// The summary as the JSON report of `vbc dataset info --json`.
nlohmann::json summary_json(const DatasetSummary& s);

}  // namespace vbc::app
