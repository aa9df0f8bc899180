// MNIST's IDX container: a 4-byte magic (0, 0, element type, number of dimensions), one
// big-endian 32-bit size per dimension, then the elements row-major. Read through zlib's
// gz* calls, which read gzip-compressed and plain files alike.
#include <zlib.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <regex>
#include <stdexcept>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

constexpr unsigned char kUnsignedByte = 0x08;

struct IdxArray {
  std::vector<std::uint32_t> dims;
  std::vector<unsigned char> data;
};

std::string type_name(unsigned char t) {
  switch (t) {
    case 0x08: return "unsigned byte";
    case 0x09: return "signed byte";
    case 0x0B: return "short";
    case 0x0C: return "int";
    case 0x0D: return "float";
    case 0x0E: return "double";
    default: return "unknown type 0x" + std::to_string(t);
  }
}

// Reads an unsigned-byte IDX file with `want_dims` dimensions.
IdxArray read_idx_file(const fs::path& file, std::size_t want_dims) {
  const std::string name = file.string();
  std::unique_ptr<gzFile_s, int (*)(gzFile)> gz(gzopen(name.c_str(), "rb"), gzclose);
  if (!gz) throw std::runtime_error("IDX file '" + name + "' cannot be opened");
  auto read = [&](void* dst, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      const unsigned chunk = static_cast<unsigned>(std::min<std::size_t>(n - got, 1U << 30));
      const int r = gzread(gz.get(), static_cast<char*>(dst) + got, chunk);
      if (r < 0) {
        int err = 0;
        throw std::runtime_error("IDX file '" + name + "': " + gzerror(gz.get(), &err) +
                                 " (a damaged .gz?)");
      }
      if (r == 0) break;
      got += static_cast<std::size_t>(r);
    }
    return got;
  };
  unsigned char magic[4];
  if (read(magic, 4) != 4) throw std::runtime_error("IDX file '" + name + "' is empty or shorter than its 4-byte header");
  if (magic[0] != 0 || magic[1] != 0) {
    throw std::runtime_error("'" + name + "' is not an IDX file (its first two bytes are not 0)");
  }
  if (magic[2] != kUnsignedByte) {
    throw std::runtime_error("IDX file '" + name + "' holds " + type_name(magic[2]) +
                             " elements; vbc reads unsigned-byte images and labels only");
  }
  if (magic[3] != want_dims) {
    throw std::runtime_error("IDX file '" + name + "' has " + std::to_string(magic[3]) +
                             " dimensions, expected " + std::to_string(want_dims) +
                             (want_dims == 3 ? " (images: count, rows, columns)" : " (labels: count)"));
  }
  IdxArray a;
  std::size_t total = 1;
  for (std::size_t d = 0; d < want_dims; ++d) {
    unsigned char b[4];
    if (read(b, 4) != 4) throw std::runtime_error("IDX file '" + name + "' is truncated inside its header");
    const std::uint32_t v = (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) |
                            (std::uint32_t{b[2]} << 8) | std::uint32_t{b[3]};
    a.dims.push_back(v);
    total *= v;
    if (total > (std::size_t{1} << 34)) throw std::runtime_error("IDX file '" + name + "' declares more than 16 GiB of elements");
  }
  if (want_dims == 3 && (a.dims[1] == 0 || a.dims[2] == 0 || a.dims[1] > 4096 || a.dims[2] > 4096)) {
    throw std::runtime_error("IDX file '" + name + "' declares images of " + std::to_string(a.dims[2]) + "x" +
                             std::to_string(a.dims[1]) + " pixels (expected 1 to 4096 a side)");
  }
  a.data.resize(total);
  const std::size_t got = read(a.data.data(), total);
  if (got != total) {
    throw std::runtime_error("IDX file '" + name + "' is truncated: its header declares " + std::to_string(total) +
                             " bytes of elements, the file holds " + std::to_string(got));
  }
  unsigned char extra;
  if (read(&extra, 1) != 0) {
    throw std::runtime_error("IDX file '" + name + "' has bytes after the " + std::to_string(total) +
                             " its header declares: not the file its header describes");
  }
  return a;
}

// The one file of `root` whose name matches `pattern` (with or without .gz).
fs::path find_one(const fs::path& root, const std::regex& pattern, const std::string& what) {
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(root)) {
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), pattern)) found.push_back(e.path());
  }
  std::sort(found.begin(), found.end());
  // The same data both plain and compressed: take the plain one.
  if (found.size() == 2 && found[1].string() == found[0].string() + ".gz") found.pop_back();
  if (found.empty()) throw std::runtime_error("'" + root.string() + "' has no " + what);
  if (found.size() > 1) {
    throw std::runtime_error("'" + root.string() + "' has several " + what + ": '" + found[0].filename().string() +
                             "' and '" + found[1].filename().string() + "'; keep one data set per folder");
  }
  return found.front();
}

}  // namespace

Dataset read_idx(const fs::path& root, DataPart part) {
  if (!fs::is_directory(root)) throw std::runtime_error("'" + root.string() + "' is not a folder");
  const std::string split = part == DataPart::kTrain ? "train" : "(?:t10k|test)";
  const std::string what = part == DataPart::kTrain ? "training" : "test";
  const fs::path images_file = find_one(root, std::regex("(.*)" + split + "-images[-.]idx3-ubyte(\\.gz)?"),
                                        what + " images (*" + (part == DataPart::kTrain ? "train" : "t10k") +
                                            "-images-idx3-ubyte[.gz])");
  const fs::path labels_file = find_one(root, std::regex("(.*)" + split + "-labels[-.]idx1-ubyte(\\.gz)?"),
                                        what + " labels (*" + (part == DataPart::kTrain ? "train" : "t10k") +
                                            "-labels-idx1-ubyte[.gz])");
  const IdxArray images = read_idx_file(images_file, 3);
  const IdxArray labels = read_idx_file(labels_file, 1);
  if (images.dims[0] != labels.dims[0]) {
    throw std::runtime_error("'" + images_file.filename().string() + "' holds " + std::to_string(images.dims[0]) +
                             " images but '" + labels_file.filename().string() + "' " + std::to_string(labels.dims[0]) +
                             " labels: files of different data sets or parts?");
  }
  if (images.dims[0] == 0) throw std::runtime_error("'" + images_file.string() + "' holds no images");

  Dataset data;
  data.format = "idx";
  data.root = root;
  data.channels = 1;
  const int rows = static_cast<int>(images.dims[1]), cols = static_cast<int>(images.dims[2]);
  data.native_side = std::max(rows, cols);
  HeadSpec head{kObjectHead, {}};
  if (std::ifstream names(root / "classes.txt"); names) {
    for (std::string line; std::getline(names, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (!line.empty()) head.classes.push_back(line);
    }
  }
  const unsigned char max_label = *std::max_element(labels.data.begin(), labels.data.end());
  if (head.classes.empty()) {
    for (int c = 0; c <= max_label; ++c) head.classes.push_back(std::to_string(c));
  } else if (max_label >= head.classes.size()) {
    throw std::runtime_error("'" + labels_file.filename().string() + "' has label " + std::to_string(max_label) +
                             " but '" + (root / "classes.txt").string() + "' names " +
                             std::to_string(head.classes.size()) + " classes");
  }
  if (head.classes.size() < 2) throw std::runtime_error("'" + labels_file.string() + "' has one class only; a classifier needs two");
  data.heads.push_back(std::move(head));

  const std::size_t pixels = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  data.images.reserve(images.dims[0]);
  data.samples.reserve(images.dims[0]);
  for (std::size_t i = 0; i < images.dims[0]; ++i) {
    cv::Mat img(rows, cols, CV_8UC1);
    std::copy_n(images.data.data() + i * pixels, pixels, img.data);
    Sample s;
    s.group = static_cast<int>(i);
    s.memory_index = static_cast<int>(i);
    s.labels = {labels.data[i]};
    data.images.push_back(img);
    data.samples.push_back(std::move(s));
  }
  return data;
}

}  // namespace vbc::policy
