#pragma once
/// @file
/// Streams one demonstration episode into an episode dataset (DESIGN.md "File formats"), one
/// frame at a time, as `vbc collect` produces them. The episode appears whole or not at all:
/// it is written into a hidden temporary folder and renamed to `episodes/<NNNNNN>/` by
/// finish(); an unfinished writer removes its folder.

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

class EpisodeWriter {
 public:
  /// Opens the next episode of the dataset at `root`: creates `root` and writes
  /// `dataset.json` from `info` when absent; otherwise checks that its class names equal
  /// `info`'s. `index`: the episode's folder episodes/<index> (6 digits); default the next
  /// free index when finished. @throws std::runtime_error when they differ or a folder cannot
  /// be created; std::invalid_argument for a negative index.
  EpisodeWriter(const std::filesystem::path& root, const DatasetInfo& info,
                EpisodeInfo episode, std::optional<int> index = std::nullopt);
  /// Removes the temporary folder unless finish() succeeded.
  ~EpisodeWriter();
  EpisodeWriter(const EpisodeWriter&) = delete;
  EpisodeWriter& operator=(const EpisodeWriter&) = delete;

  /// Appends one frame: the scene image (BGR 8-bit, the size of the first frame), its labels
  /// and optionally the wrist image (then every frame must have one).
  /// @throws std::invalid_argument for a frame of another size or type, a label that is not
  /// a class of dataset.json, or joint vectors whose length changed.
  void add_frame(const cv::Mat& scene_bgr, const FrameLabels& labels,
                 const cv::Mat& wrist_bgr = cv::Mat());

  /// Writes frames.csv, the `extra_files` (name -> contents, e.g. the simulator's result.json)
  /// and episode.json (with `success` and the digest of every other file), closes the videos,
  /// syncs everything to disk and renames the folder into place. @returns the episode folder.
  /// @throws std::runtime_error with no frames, on a write error, or when the given index is
  /// already taken; std::invalid_argument for an extra file named like one of the episode's.
  std::filesystem::path finish(bool success, const std::map<std::string, std::string>& extra_files = {});

  /// Frames added so far.
  std::size_t frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbc::policy
