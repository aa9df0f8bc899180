#pragma once
/// @file
/// Output files that appear whole or not at all: written under a temporary name in the same
/// folder, renamed over the target on commit(), removed if never committed. Every component
/// and layer writes its files through these (one implementation for the whole project).

#include <filesystem>
#include <fstream>
#include <string>

namespace vbc::common {

class AtomicFile {
 public:
  /// Opens temporary_sibling(target) for writing. @throws std::runtime_error if it cannot.
  explicit AtomicFile(std::filesystem::path target);
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  /// The temporary path, for writers that need a file name (OpenCV, ViSP).
  const std::filesystem::path& temp_path() const { return temp_; }
  /// Flushes, closes and renames onto the target. @throws std::runtime_error on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Temporary name beside `target` with the same extension (writers that pick the format from
/// the extension, like cv::imwrite, still see it): "out.png" -> "out.tmp-<pid>.png".
std::filesystem::path temporary_sibling(const std::filesystem::path& target);

/// Renames `temp` onto `target` (same file system; target's folder must exist), durably: the
/// file's data reach the disk before the rename and the rename before it returns (fsync of
/// the file, then of the folder), so a power loss leaves the old file or the new one, whole.
/// @throws std::runtime_error naming both paths.
void commit_file(const std::filesystem::path& temp, const std::filesystem::path& target);

/// fsync of a file or a folder. @throws std::runtime_error naming it.
void sync_path(const std::filesystem::path& path);

/// Writes `text` whole to `file` (through AtomicFile). @throws std::runtime_error on failure.
void write_text_atomically(const std::filesystem::path& file, const std::string& text);

/// Reads a whole file. @throws std::runtime_error when it cannot be opened.
std::string read_text(const std::filesystem::path& file);

}  // namespace vbc::common
