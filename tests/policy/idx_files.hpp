#pragma once
// Writes MNIST-format (IDX) files for the tests, byte by byte from the format's definition
// (magic 0 0 0x08 ndims, big-endian 32-bit sizes, row-major unsigned bytes), plain or gzip.
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vbc::policy::testing {

inline std::string idx_bytes(const std::vector<std::uint32_t>& dims, const std::vector<unsigned char>& data,
                             unsigned char type = 0x08) {
  std::string out = {0, 0, static_cast<char>(type), static_cast<char>(dims.size())};
  for (std::uint32_t d : dims) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((d >> shift) & 0xFF));
  }
  out.append(data.begin(), data.end());
  return out;
}

/// Writes `bytes` to `file`, gzip-compressed when its name ends in ".gz".
inline void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  if (file.extension() == ".gz") {
    gzFile gz = gzopen(file.string().c_str(), "wb");
    if (!gz) throw std::runtime_error("cannot write " + file.string());
    gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size()));
    gzclose(gz);
    return;
  }
  std::ofstream(file, std::ios::binary) << bytes;
}

/// `<dir>/<prefix>-images-idx3-ubyte[suffix]` and `<dir>/<prefix>-labels-idx1-ubyte[suffix]`
/// from grey images of one size and their labels.
inline void write_idx_pair(const std::filesystem::path& dir, const std::string& prefix,
                           const std::vector<cv::Mat>& grey, const std::vector<int>& labels,
                           const std::string& suffix = "") {
  std::filesystem::create_directories(dir);
  const int rows = grey.empty() ? 0 : grey[0].rows, cols = grey.empty() ? 0 : grey[0].cols;
  std::vector<unsigned char> pixels;
  for (const auto& g : grey) {
    CV_Assert(g.type() == CV_8UC1 && g.rows == rows && g.cols == cols);
    const cv::Mat c = g.clone();
    pixels.insert(pixels.end(), c.data, c.data + c.total());
  }
  std::vector<unsigned char> l(labels.begin(), labels.end());
  write_bytes(dir / (prefix + "-images-idx3-ubyte" + suffix),
              idx_bytes({static_cast<std::uint32_t>(grey.size()), static_cast<std::uint32_t>(rows),
                         static_cast<std::uint32_t>(cols)}, pixels));
  write_bytes(dir / (prefix + "-labels-idx1-ubyte" + suffix),
              idx_bytes({static_cast<std::uint32_t>(labels.size())}, l));
}

}  // namespace vbc::policy::testing
