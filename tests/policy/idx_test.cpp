// MNIST's IDX files: reading plain and gzip files, and refusing bad ones with clear errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "idx_files.hpp"
#include "shapes.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing::TempDir;

// Three 2x3 images with known pixels: image i has pixel (r, c) = 10 i + 3 r + c.
std::vector<cv::Mat> known_images() {
  std::vector<cv::Mat> out;
  for (int i = 0; i < 3; ++i) {
    cv::Mat m(2, 3, CV_8UC1);
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c) m.at<unsigned char>(r, c) = static_cast<unsigned char>(10 * i + 3 * r + c);
    }
    out.push_back(m);
  }
  return out;
}

void expect_known(const Dataset& d) {
  EXPECT_EQ(d.format, "idx");
  EXPECT_EQ(d.channels, 1);
  EXPECT_EQ(d.native_side, 3);
  ASSERT_EQ(d.samples.size(), 3U);
  ASSERT_EQ(d.heads.size(), 1U);
  EXPECT_EQ(d.heads[0].classes, (std::vector<std::string>{"0", "1", "2"}));  // labels 2, 0, 1
  EXPECT_EQ(d.samples[0].labels, std::vector<int>{2});
  EXPECT_EQ(d.samples[2].labels, std::vector<int>{1});
  const cv::Mat& img = d.images.at(static_cast<std::size_t>(d.samples[1].memory_index));
  ASSERT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.rows, 2);
  EXPECT_EQ(img.cols, 3);
  EXPECT_EQ(img.at<unsigned char>(1, 2), 10 + 3 + 2);
}

TEST(Idx, ReadsPlainAndGzipFilesOfBothParts) {
  TempDir dir("idx_read");
  testing::write_idx_pair(dir.path / "plain", "train", known_images(), {2, 0, 1});
  testing::write_idx_pair(dir.path / "plain", "t10k", known_images(), {2, 0, 1});
  testing::write_idx_pair(dir.path / "gz", "train", known_images(), {2, 0, 1}, ".gz");
  testing::write_idx_pair(dir.path / "gz", "t10k", known_images(), {2, 0, 1}, ".gz");
  expect_known(read_idx(dir.path / "plain", DataPart::kTrain));
  expect_known(read_idx(dir.path / "plain", DataPart::kTest));
  expect_known(read_idx(dir.path / "gz", DataPart::kTrain));
  expect_known(read_dataset(dir.path / "gz", DataFormat::kIdx, DataPart::kTest));
  EXPECT_EQ(parse_data_format("idx"), DataFormat::kIdx);
}

TEST(Idx, NamingVariantsOfOtherMnistSets) {
  TempDir dir("idx_names");
  // EMNIST's prefix, the "." spelling of some mirrors, and "test" for the test part.
  testing::write_idx_pair(dir.path, "emnist-letters-train", known_images(), {2, 0, 1});
  fs::rename(dir.path / "emnist-letters-train-images-idx3-ubyte", dir.path / "emnist-letters-train-images.idx3-ubyte");
  testing::write_idx_pair(dir.path, "emnist-letters-test", known_images(), {2, 0, 1});
  expect_known(read_idx(dir.path, DataPart::kTrain));
  expect_known(read_idx(dir.path, DataPart::kTest));
}

TEST(Idx, ClassNamesFromClassesTxt) {
  TempDir dir("idx_classes");
  testing::write_idx_pair(dir.path, "train", known_images(), {2, 0, 1});
  std::ofstream(dir.path / "classes.txt") << "T-shirt/top\r\nTrouser\nPullover\nDress\n";
  const Dataset d = read_idx(dir.path, DataPart::kTrain);
  EXPECT_EQ(d.heads[0].classes, (std::vector<std::string>{"T-shirt/top", "Trouser", "Pullover", "Dress"}));
  std::ofstream(dir.path / "classes.txt") << "a\nb\n";  // label 2 has no name
  EXPECT_THAT([&] { read_idx(dir.path, DataPart::kTrain); },
              ThrowsMessage<std::runtime_error>(HasSubstr("has label 2 but")));
}

class BadIdx : public ::testing::Test {
 protected:
  BadIdx() : dir_("idx_bad") { testing::write_idx_pair(dir_.path, "train", known_images(), {2, 0, 1}); }
  fs::path images() const { return dir_.path / "train-images-idx3-ubyte"; }
  fs::path labels() const { return dir_.path / "train-labels-idx1-ubyte"; }
  std::string error() const {
    try {
      read_idx(dir_.path, DataPart::kTrain);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  }
  TempDir dir_;
};

TEST_F(BadIdx, TruncatedPixels) {
  fs::resize_file(images(), fs::file_size(images()) - 1);
  EXPECT_THAT(error(), HasSubstr("is truncated: its header declares 18 bytes of elements, the file holds 17"));
}

TEST_F(BadIdx, TruncatedGzip) {
  testing::write_idx_pair(dir_.path, "t10k", known_images(), {2, 0, 1}, ".gz");
  const fs::path gz = dir_.path / "t10k-images-idx3-ubyte.gz";
  fs::resize_file(gz, fs::file_size(gz) / 2);
  try {
    read_idx(dir_.path, DataPart::kTest);
    FAIL() << "a cut .gz was read";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("t10k-images-idx3-ubyte.gz"));
  }
}

TEST_F(BadIdx, TruncatedHeaderAndEmptyFile) {
  fs::resize_file(labels(), 6);
  EXPECT_THAT(error(), HasSubstr("truncated inside its header"));
  fs::resize_file(labels(), 0);
  EXPECT_THAT(error(), HasSubstr("shorter than its 4-byte header"));
}

TEST_F(BadIdx, TrailingBytes) {
  std::ofstream(images(), std::ios::binary | std::ios::app) << "x";
  EXPECT_THAT(error(), HasSubstr("has bytes after the 18 its header declares"));
}

TEST_F(BadIdx, CountsOfImagesAndLabelsDiffer) {
  testing::write_bytes(labels(), testing::idx_bytes({2}, {0, 1}));
  EXPECT_THAT(error(), HasSubstr("holds 3 images but 'train-labels-idx1-ubyte' 2 labels"));
}

TEST_F(BadIdx, NotIdxOrOtherElementTypes) {
  testing::write_bytes(images(), "\x89PNG....");
  EXPECT_THAT(error(), HasSubstr("is not an IDX file"));
  testing::write_bytes(images(), testing::idx_bytes({3, 2, 3}, std::vector<unsigned char>(72), 0x0D));
  EXPECT_THAT(error(), HasSubstr("holds float elements; vbc reads unsigned-byte"));
  testing::write_bytes(images(), testing::idx_bytes({3, 6}, std::vector<unsigned char>(18)));
  EXPECT_THAT(error(), HasSubstr("has 2 dimensions, expected 3 (images: count, rows, columns)"));
  testing::write_idx_pair(dir_.path, "train", known_images(), {2, 0, 1});
  testing::write_bytes(labels(), testing::idx_bytes({3, 1}, std::vector<unsigned char>(3)));
  EXPECT_THAT(error(), HasSubstr("has 2 dimensions, expected 1 (labels: count)"));
}

TEST_F(BadIdx, MissingAndAmbiguousFiles) {
  fs::remove(labels());
  EXPECT_THAT(error(), HasSubstr("has no training labels (*train-labels-idx1-ubyte[.gz])"));
  testing::write_idx_pair(dir_.path, "train", known_images(), {2, 0, 1});
  testing::write_idx_pair(dir_.path, "kmnist-train", known_images(), {2, 0, 1});
  EXPECT_THAT(error(), HasSubstr("has several training images"));
  EXPECT_THAT([&] { read_idx(dir_.path, DataPart::kTest); },
              ThrowsMessage<std::runtime_error>(HasSubstr("has no test images (*t10k-images-idx3-ubyte[.gz])")));
}

TEST_F(BadIdx, PlainBesideItsGzipIsNotAmbiguous) {
  testing::write_idx_pair(dir_.path, "train", known_images(), {2, 0, 1}, ".gz");
  EXPECT_EQ(error(), "no error");
}

TEST_F(BadIdx, OneClassOnly) {
  testing::write_bytes(labels(), testing::idx_bytes({3}, {0, 0, 0}));
  EXPECT_THAT(error(), HasSubstr("one class only"));
}

}  // namespace
}  // namespace vbc::policy
