#include "vbc/common/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <sstream>
#include <stdexcept>
#include <system_error>

namespace vbc::common {

namespace fs = std::filesystem;

fs::path temporary_sibling(const fs::path& target) {
  fs::path temp = target;
  temp.replace_filename(target.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                        target.extension().string());
  return temp;
}

void sync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open '" + path.string() + "' to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // EINVAL: a file system without fsync (some FUSE mounts); nothing more can be done there.
  if (rc != 0 && err != EINVAL) throw std::runtime_error("cannot sync '" + path.string() + "': " + std::strerror(err));
}

namespace {

fs::path folder_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

}  // namespace

void commit_file(const fs::path& temp, const fs::path& target) {
  std::error_code ec;
  try {
    sync_path(temp);
  } catch (const std::exception& e) {
    fs::remove(temp, ec);
    throw std::runtime_error("cannot write '" + target.string() + "': " + e.what());
  }
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw std::runtime_error("cannot write '" + target.string() + "': rename from '" +
                             temp.string() + "' failed: " + ec.message());
  }
  sync_path(folder_of(target));
}

AtomicFile::AtomicFile(fs::path target)
    : target_(std::move(target)), temp_(temporary_sibling(target_)) {
  if (target_.has_parent_path() && !fs::is_directory(target_.parent_path())) {
    throw std::runtime_error("cannot write '" + target_.string() + "': folder '" +
                             target_.parent_path().string() + "' does not exist");
  }
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot open '" + temp_.string() + "' for writing");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw std::runtime_error("write error on '" + temp_.string() + "'");
  commit_file(temp_, target_);
  committed_ = true;
}

void write_text_atomically(const fs::path& file, const std::string& text) {
  AtomicFile out(file);
  out.stream() << text;
  out.commit();
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + file.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace vbc::common
