#pragma once
// EpisodeWriter's temporary episode folders: their name, and the flock a writer holds on its
// folder while it runs. The kernel drops the lock when the process dies, however it dies, so
// a folder nobody holds is a killed writer's (a PID may be a zombie's or reused).

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>

namespace vbc::policy::detail {

/// episodes/<prefix><pid>-<n>/
inline constexpr const char* kEpisodeTempPrefix = ".episode.tmp-";

/// Opens `folder` and takes its lock without waiting: the descriptor that holds the lock
/// (close it to let go), or -1 when the folder cannot be opened or another process holds it.
inline int lock_folder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Whether `folder` is a temporary folder no live writer holds.
inline bool abandoned(const std::filesystem::path& folder) {
  const int fd = lock_folder(folder);
  if (fd < 0) return false;
  ::close(fd);  // releases the lock just taken
  return true;
}

}  // namespace vbc::policy::detail
