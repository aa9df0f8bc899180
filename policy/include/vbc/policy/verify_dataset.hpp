#pragma once
/// @file
/// Whether an episode dataset on disk is whole (`vbc dataset verify`): what a killed
/// `vbc collect` or `vbc sim --record` must leave behind, and what their rerun must complete.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace vbc::policy {

struct DatasetCheck {
  std::size_t episodes = 0;  ///< finished episode folders
  std::size_t frames = 0;    ///< frames.csv rows over all episodes
  std::vector<std::uint64_t> seeds;  ///< the episodes' seeds, in folder order
  /// What is wrong, one line each, naming the file: an empty list means the dataset verifies.
  std::vector<std::string> problems;
  /// Temporary folders of writers that did not finish and no longer run (a killed process);
  /// not part of the dataset, removed by remove_interrupted_writes. A running writer's folder
  /// is not listed.
  std::vector<std::filesystem::path> interrupted;
  bool ok() const { return problems.empty(); }
};

/// Checks dataset.json and every finished episode: episode.json, frames.csv and the videos
/// load; each file's size and CRC-32 equal those episode.json records; the scene (and wrist)
/// video decodes to as many frames as frames.csv has rows, at the episode camera's size; the
/// labels are classes of dataset.json; no seed is recorded twice. `progress(done, total)`
/// after each episode. @throws std::runtime_error only when `root` is not a folder.
DatasetCheck verify_episode_dataset(const std::filesystem::path& root,
                                    const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Removes the temporary episode folders of writers that no longer run (a killed collection):
/// a running EpisodeWriter holds an flock on its folder, which the kernel releases when its
/// process dies, however it dies. Running writers' folders stay. @returns how many went.
std::size_t remove_interrupted_writes(const std::filesystem::path& root);

}  // namespace vbc::policy
