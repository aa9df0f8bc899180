// The size and CRC-32 of a file (zlib's crc32), recorded in episode.json by EpisodeWriter and
// checked by verify_episode_dataset.
#include <fstream>
#include <stdexcept>
#include <vector>

#include <zlib.h>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

FileDigest digest_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + file.string() + "'");
  FileDigest d;
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<char> chunk(1 << 16);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    crc = crc32(crc, reinterpret_cast<const Bytef*>(chunk.data()), static_cast<uInt>(n));
    d.bytes += static_cast<std::uint64_t>(n);
  }
  if (in.bad()) throw std::runtime_error("read error on '" + file.string() + "'");
  d.crc32 = static_cast<std::uint32_t>(crc);
  return d;
}

}  // namespace vbc::policy
