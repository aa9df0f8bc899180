#pragma once
/// @file
/// Labelled image data sets for behaviour cloning: the episode dataset of DESIGN.md, an
/// ImageFolder, CIFAR-10's official binary batches and MNIST's IDX files, all read into one
/// Dataset (a list of
/// samples that say where their pixels are and what their labels are). Pixels are decoded
/// later, on several threads, by loader.hpp.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vbc::policy {

/// The two label heads of the policy. Either may be absent from a data set.
inline constexpr const char* kObjectHead = "object";
inline constexpr const char* kActionHead = "action";

/// A label head: its name and class names (index = label).
struct HeadSpec {
  std::string name;
  std::vector<std::string> classes;
  bool operator==(const HeadSpec& o) const { return name == o.name && classes == o.classes; }
};

/// A camera of an episode dataset: name ("scene", "wrist"), image size and pinhole
/// intrinsics in pixels (0 when unknown).
struct CameraSpec {
  std::string name;
  int width_px = 0;
  int height_px = 0;
  double px = 0.0, py = 0.0, u0 = 0.0, v0 = 0.0;
};

/// `dataset.json` of an episode dataset.
struct DatasetInfo {
  std::vector<std::string> object_classes;  ///< empty: the data set has no object head
  std::vector<std::string> action_classes;  ///< empty: no action head
  double fps = 30.0;                        ///< frame rate of every episode video
  std::vector<CameraSpec> cameras;          ///< "scene" first; "wrist" optional
  std::string source;                       ///< free text, e.g. "sim expert", "import"
  /// What frames.csv's roi_* frame: "object_window" (the class-agnostic window around the
  /// target's tag, vbc's recorder), "table_window" (the same, from the table up past the
  /// approaching gripper: `vbc collect --window table`) or "object_box" (the target's own
  /// projected box: datasets recorded before windows, and the default when dataset.json does
  /// not say).
  std::string roi = "object_box";
};

/// Whether `roi` is one of DatasetInfo::roi's kinds.
bool is_roi_kind(const std::string& roi);

/// Whether crops of this ROI kind keep the ROI's aspect (a square around it, crop_region) or
/// stretch the ROI itself to the input: "table_window" stretches (a window from the table up
/// past the approaching gripper is twice as tall as wide; its square would shrink the object
/// to half the pixels), the others are square.
bool square_crop(const std::string& roi_kind);

/// One row of `frames.csv`: the labels of one frame.
struct FrameLabels {
  double t = 0.0;                  ///< time since the episode start (s)
  std::string action;              ///< action class name; empty = unlabelled
  std::string target_object;       ///< name of the target object; empty = none
  std::string target_class;        ///< object class name of the target; empty = none
  cv::Rect roi_px;                 ///< the target's image region; empty = none (whole frame)
  std::vector<double> q;           ///< joint positions (rad)
  std::vector<double> dq;          ///< joint velocities (rad/s)
  std::array<double, 6> v_c{};     ///< commanded camera twist [v; w] (m/s, rad/s)
  double gripper = 0.0;            ///< gripper command (0 open ... 1 closed)
};

/// An object of an episode.
struct EpisodeObject {
  std::string name;
  std::string class_name;
};

/// Size and CRC-32 (zlib's) of a file: what `vbc dataset verify` checks an episode's files
/// against. An integrity check against torn or truncated writes, not a cryptographic hash.
struct FileDigest {
  std::uint64_t bytes = 0;
  std::uint32_t crc32 = 0;
  bool operator==(const FileDigest& o) const { return bytes == o.bytes && crc32 == o.crc32; }
  bool operator!=(const FileDigest& o) const { return !(*this == o); }
};

/// The digest of a file's contents. @throws std::runtime_error when it cannot be read.
FileDigest digest_file(const std::filesystem::path& file);

/// `episode.json`.
struct EpisodeInfo {
  std::uint64_t seed = 0;
  std::string scenario;
  bool success = false;
  std::vector<EpisodeObject> objects;
  CameraSpec camera;  ///< the scene camera of this episode
  /// The digest of every other file of the episode folder, by name (written by EpisodeWriter;
  /// empty in episodes of earlier versions, which verify then checks by decoding alone).
  std::map<std::string, FileDigest> files;
};

/// Where a sample's pixels are and what its labels are.
struct Sample {
  int group = 0;              ///< the split unit: episode index, or image index
  std::string file;           ///< image or video file; empty for in-memory images
  int frame = -1;             ///< video frame index; -1 for a still image
  int memory_index = -1;      ///< index into Dataset::images; -1 when on disk
  cv::Rect roi;               ///< crop region in pixels; empty = the whole image
  std::vector<int> labels;    ///< one per head of the data set; -1 = unlabelled
};

/// A labelled data set.
struct Dataset {
  std::string format;                 ///< "episodes", "imagefolder", "cifar10" or "idx"
  std::string roi = "object_box";     ///< episodes: DatasetInfo::roi
  std::filesystem::path root;
  std::vector<HeadSpec> heads;        ///< the heads present, object first
  std::vector<Sample> samples;
  std::vector<cv::Mat> images;        ///< in-memory images (CIFAR-10 BGR, IDX grey), 8-bit
  /// Colour channels of the pixels: 1 (grey: IDX, grey image files) or 3 (colour).
  int channels = 3;
  /// Side of the (square or not) still images in pixels, max(width, height), when every
  /// image of the set has the same size (IDX, CIFAR-10, the first file of an ImageFolder);
  /// 0 for videos (episode crops). Default input sizes follow it (PolicyConfig).
  int native_side = 0;
  /// Frame rate of the videos the samples come from (episodes: dataset.json's fps); 0 for stills.
  double fps = 0.0;
  /// Index of the head called `name`, or -1.
  int head_index(const std::string& name) const;
};

/// How a data set is stored on disk.
enum class DataFormat { kEpisodes, kImageFolder, kCifar10, kIdx };
/// @throws std::invalid_argument for a name other than episodes, imagefolder, cifar10, idx.
DataFormat parse_data_format(const std::string& name);

/// Which part of a set shipped as training and test files to read (CIFAR-10: data_batch_1..5
/// or test_batch; IDX: train-* or t10k-*/test-*). Folder formats have one part.
enum class DataPart { kTrain, kTest };

/// Reads `dataset.json`. @throws std::runtime_error naming the file and the bad field.
DatasetInfo read_dataset_info(const std::filesystem::path& root);
/// Writes `dataset.json` atomically (temporary file, then rename).
void write_dataset_info(const std::filesystem::path& root, const DatasetInfo& info);
/// Reads an episode's `frames.csv`. @throws std::runtime_error on a missing column, a short
/// or malformed row, naming file and line.
std::vector<FrameLabels> read_frames_csv(const std::filesystem::path& file);
/// Reads an episode's `episode.json`.
EpisodeInfo read_episode_info(const std::filesystem::path& file);

/// The folder of episode `index` under `episodes/`: six digits, "000042".
std::string episode_folder_name(int index);
/// The finished episodes of the dataset at `root`: the all-digit folders of `episodes/`,
/// sorted (EpisodeWriter's hidden temporaries, whole or not, are skipped); empty when none.
std::vector<std::filesystem::path> episode_folders(const std::filesystem::path& root);
/// One past the highest index of episode_folders(root); 0 for none.
int next_episode_index(const std::filesystem::path& root);

/// The episode dataset of DESIGN.md: one sample per labelled frame of `scene.mp4`, its ROI
/// from frames.csv. @throws std::runtime_error for a missing or malformed file, an unknown
/// label, or no episodes.
Dataset read_episode_dataset(const std::filesystem::path& root);
/// `<root>/<class>/*.png|jpg|jpeg|bmp`, classes sorted by name, one object head; each image
/// is its own split group. @throws std::runtime_error for an empty root or an empty class.
Dataset read_image_folder(const std::filesystem::path& root);
/// CIFAR-10's official binary batches (10000 records of 1 + 3072 bytes each), decoded into
/// memory; class names from batches.meta.txt when present. Each image is its own group.
/// @throws std::runtime_error for a missing batch or a file of the wrong length.
Dataset read_cifar10(const std::filesystem::path& root, DataPart part);
/// MNIST's IDX files in `root` (MNIST, Fashion-MNIST, KMNIST, EMNIST):
/// `[prefix]train-images-idx3-ubyte[.gz]` with `[prefix]train-labels-idx1-ubyte[.gz]`, or for
/// the test part `t10k-` (or `test-`) ones; `.` may stand for the `-` before `idx`. Unsigned
/// byte images (N x rows x cols), one label byte each, decoded into memory as grey images.
/// Class names from `classes.txt` (one per line) when present, else the label values.
/// @throws std::runtime_error for missing, ambiguous, truncated or mismatched files, naming
/// the file and what is wrong.
Dataset read_idx(const std::filesystem::path& root, DataPart part);
/// Dispatches on `format`; two-part formats (CIFAR-10, IDX) read `part`.
Dataset read_dataset(const std::filesystem::path& root, DataFormat format,
                     DataPart part = DataPart::kTrain);

/// Indices of the first `per_class` samples of each class of the first head, ascending
/// (samples unlabelled there are dropped); every index when per_class is 0.
std::vector<std::size_t> first_per_class(const Dataset& data, std::size_t per_class);
/// `data` with only the samples at `indices`, in that order (in-memory images shared).
Dataset subset(const Dataset& data, const std::vector<std::size_t>& indices);

/// Labels that anticipate: each sample labelled in head `head` takes that head's label of the
/// sample of the same group (episode) `frames` video frames later, or of the group's last
/// labelled frame when the episode ends sooner. The learned policy asks, once a phase's goal is
/// reached, whether the next phase has begun; frames at a phase's end look like the next
/// phase's start, so labels taken a little ahead teach the network the phase about to start.
/// A head that is absent or frames <= 0 leaves `data` as it is.
void anticipate_labels(Dataset& data, const std::string& head, int frames);

/// Sample indices of a train/validation split.
struct Split {
  std::vector<std::size_t> train;
  std::vector<std::size_t> val;
};
/// Splits by group (episode), never by frame: a fixed-seed shuffle of the distinct groups,
/// the first round(val_fraction * groups) of them (at least one when val_fraction > 0 and
/// there are two groups or more) held out. Indices ascend within each part.
Split split_by_group(const Dataset& data, double val_fraction, std::uint64_t seed);

/// Per head, the number of samples of each class among `indices` (unlabelled ones skipped).
std::vector<std::vector<std::size_t>> class_counts(const Dataset& data,
                                                   const std::vector<std::size_t>& indices);

}  // namespace vbc::policy
