#pragma once
/// @file
/// robomimic's HDF5 dataset layout (robomimic docs/datasets/overview.md) for an episode
/// dataset: `vbc dataset export` writes one, `vbc dataset import` reads one back, or reads a
/// plain robomimic file someone else made (images, actions, dones; no vbc labels).
/// docs/formats.md "robomimic HDF5" lists every key written.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vbc::app {

/// Reports `done` of `total` frames (called after each frame; may be empty).
using FrameProgress = std::function<void(std::size_t done, std::size_t total)>;

struct RobomimicExportOptions {
  /// Fraction of demos in mask/valid, as split_train_val.py's --ratio: int(ratio * demos) of
  /// them, chosen by numpy's legacy shuffle seeded with 0 (the script's np.random.seed(0)).
  double valid_ratio = 0.1;
  /// Also write next_obs/ (each obs key but vbc_*, shifted one frame; the last frame
  /// repeated): robomimic's loader reads it by default (train.hdf5_load_next_obs).
  bool next_obs = true;
  /// gzip level of the image datasets (chunked per frame); 0: uncompressed.
  int compression = 4;
};

struct RobomimicExportResult {
  std::size_t demos = 0;
  std::size_t samples = 0;
  std::vector<std::string> cameras;           ///< the obs/<camera>_image keys' cameras
  std::array<double, 7> action_scale{};       ///< actions = raw / scale, per column
  std::vector<std::string> train, valid;      ///< mask/train and mask/valid
};

/// Writes the episode dataset at `dataset` as a robomimic HDF5 file `file` (whole or not at
/// all: a temporary beside it, renamed when complete).
/// @throws std::runtime_error naming the file (dataset or HDF5) and what is wrong.
RobomimicExportResult export_robomimic(const std::filesystem::path& dataset, const std::filesystem::path& file,
                                       const RobomimicExportOptions& options = {},
                                       const FrameProgress& progress = {});

struct RobomimicImportOptions {
  /// Frame rate of the videos; default: the file's (vbc's env_kwargs.fps, robosuite's
  /// env_kwargs.control_freq), else 20 (robosuite's default control rate).
  std::optional<double> fps;
};

struct RobomimicImportResult {
  bool vbc_file = false;        ///< written by vbc dataset export (labels restored)
  std::size_t demos = 0;
  std::size_t samples = 0;
  std::string scene_key;        ///< the obs key that became scene.mp4
  std::string wrist_key;        ///< the one that became wrist.mp4; empty: none
  std::vector<std::string> ignored_keys;  ///< image keys left out (vbc keeps two cameras)
  double fps = 0.0;
};

/// Reads the robomimic file `file` into a new episode dataset at `out` (which must not hold
/// one yet). The whole file is checked before anything is written.
/// @throws std::runtime_error naming the file and key it cannot read: no `data` group, a
/// demo without image observations or actions, datasets of mismatched lengths.
RobomimicImportResult import_robomimic(const std::filesystem::path& file, const std::filesystem::path& out,
                                       const RobomimicImportOptions& options = {},
                                       const FrameProgress& progress = {});

/// The demos robomimic's split_train_val.py puts in mask/valid for `names` at `ratio`:
/// `names` sorted as strings, int(ratio * n) of them chosen by numpy's legacy RandomState
/// seeded with `seed` (0 in the script) shuffling the mask; returned in sorted order.
std::vector<std::string> robomimic_valid_split(std::vector<std::string> names, double ratio,
                                               std::uint32_t seed = 0);

}  // namespace vbc::app
