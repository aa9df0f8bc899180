// CIFAR-10's official binary version: each batch file is 10000 records of one label byte and
// 3072 pixel bytes (1024 red, 1024 green, 1024 blue, row-major 32x32).
#include <fstream>
#include <stdexcept>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kRecords = 10000;
constexpr std::size_t kRecordBytes = 1 + 3 * 32 * 32;

void read_batch(const fs::path& file, Dataset& data) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("CIFAR-10 batch '" + file.string() + "' cannot be opened");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  if (size != kRecords * kRecordBytes) {
    throw std::runtime_error("CIFAR-10 batch '" + file.string() + "' has " +
                             std::to_string(size) + " bytes, expected " +
                             std::to_string(kRecords * kRecordBytes) +
                             " (10000 records of 3073 bytes): truncated or not a CIFAR-10 file");
  }
  in.seekg(0);
  std::vector<unsigned char> buf(size);
  in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(size));
  if (!in) throw std::runtime_error("read error on '" + file.string() + "'");
  for (std::size_t r = 0; r < kRecords; ++r) {
    const unsigned char* rec = buf.data() + r * kRecordBytes;
    if (rec[0] > 9) {
      throw std::runtime_error("CIFAR-10 batch '" + file.string() + "' record " +
                               std::to_string(r) + " has label " + std::to_string(rec[0]) +
                               " (expected 0..9)");
    }
    cv::Mat img(32, 32, CV_8UC3);
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 32; ++x) {
        const int i = y * 32 + x;
        img.at<cv::Vec3b>(y, x) = {rec[1 + 2048 + i], rec[1 + 1024 + i], rec[1 + i]};  // BGR
      }
    }
    Sample s;
    s.group = static_cast<int>(data.samples.size());
    s.memory_index = static_cast<int>(data.images.size());
    s.labels = {rec[0]};
    data.images.push_back(img);
    data.samples.push_back(std::move(s));
  }
}

}  // namespace

Dataset read_cifar10(const fs::path& root, DataPart part) {
  if (!fs::is_directory(root)) throw std::runtime_error("'" + root.string() + "' is not a folder");
  Dataset data;
  data.format = "cifar10";
  data.root = root;
  data.native_side = 32;
  HeadSpec head{kObjectHead, {"airplane", "automobile", "bird", "cat", "deer", "dog", "frog",
                              "horse", "ship", "truck"}};
  if (std::ifstream meta(root / "batches.meta.txt"); meta) {
    std::vector<std::string> names;
    for (std::string line; std::getline(meta, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (!line.empty()) names.push_back(line);
    }
    if (names.size() != 10) {
      throw std::runtime_error("'" + (root / "batches.meta.txt").string() + "' names " +
                               std::to_string(names.size()) + " classes, expected 10");
    }
    head.classes = names;
  }
  data.heads.push_back(head);
  if (part == DataPart::kTest) {
    read_batch(root / "test_batch.bin", data);
  } else {
    for (int b = 1; b <= 5; ++b) {
      read_batch(root / ("data_batch_" + std::to_string(b) + ".bin"), data);
    }
  }
  return data;
}

}  // namespace vbc::policy
