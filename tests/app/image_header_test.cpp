// declared_image_size: the size in an image's header, read without decoding it, equals the size
// OpenCV encoded, for every format vbc reads; hostile headers (the fuzzer's 99-byte JPEG, a PNG,
// a TIFF and a WebP declaring 20000x20000) are refused before decoding, naming the size.

#include "vbc/app/io/image_header.hpp"

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <tiffio.h>
#include <zlib.h>

#include "vbc/app/io/frame_source.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / "image_header_test";
  fs::create_directories(dir);
  return dir / name;
}

void write_bytes(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class DeclaredImageSize : public ::testing::TestWithParam<std::string> {};

TEST_P(DeclaredImageSize, IsTheSizeOpenCvEncoded) {
  const fs::path file = temp_file("encoded" + GetParam());
  const cv::Mat image(23, 37, GetParam() == ".pgm" ? CV_8UC1 : CV_8UC3, cv::Scalar::all(90));
  ASSERT_TRUE(cv::imwrite(file.string(), image));
  const auto size = declared_image_size(file);
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->width, 37U);
  EXPECT_EQ(size->height, 23U);
  EXPECT_NO_THROW(check_declared_image_size(file));
}

INSTANTIATE_TEST_SUITE_P(EveryFormatVbcReads, DeclaredImageSize,
                         ::testing::Values(".png", ".jpg", ".bmp", ".pgm", ".ppm", ".tiff", ".webp"),
                         [](const auto& info) { return info.param.substr(1); });

TEST(DeclaredImageSize, NoneForAFileNoReaderKnows) {
  const fs::path file = temp_file("notes.png");
  write_bytes(file, {'n', 'o', 't', ' ', 'a', 'n', ' ', 'i', 'm', 'a', 'g', 'e'});
  EXPECT_FALSE(declared_image_size(file).has_value());
  EXPECT_NO_THROW(check_declared_image_size(file));  // the decoder refuses it, not this check
}

// The input the image fuzzer found: its start-of-frame marker (FF C0) declares 44440 rows of
// 23970 columns, and OpenCV asked for 3 GB before libjpeg found the data missing.
TEST(CheckDeclaredImageSize, RefusesTheFuzzersJpegNamingItsSize) {
  const fs::path file = fs::path(VBC_FUZZ_REGRESSIONS_DIR) / "image/jpeg_declares_23970x44440.jpg";
  const auto size = declared_image_size(file);
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->width, 23970U);
  EXPECT_EQ(size->height, 44440U);
  EXPECT_THAT([&] { check_declared_image_size(file); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "it declares 23970x44440 pixels, more than the 8192x8192 (67108864 pixels) vbc reads")));
  EXPECT_THAT(
      [&] {
        FrameSource frames(file);
        cv::Mat bgr;
        std::string source;
        frames.next(&bgr, &source);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("declares 23970x44440")));
}

void put_big_endian(std::vector<std::uint8_t>* bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*bytes)[at + i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

// A real PNG with its IHDR's width and height (big-endian, bytes 16-23) set to 20000 and the
// chunk's CRC (bytes 29-32, over type and data) made to match, as libpng checks it.
TEST(CheckDeclaredImageSize, RefusesAPngWhoseHeaderDeclares20000Squared) {
  const fs::path file = temp_file("big.png");
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(7))));
  std::vector<std::uint8_t> png = read_bytes(file);
  put_big_endian(&png, 16, 20000);
  put_big_endian(&png, 20, 20000);
  put_big_endian(&png, 29, static_cast<std::uint32_t>(crc32(0, png.data() + 12, 17)));
  write_bytes(file, png);
  EXPECT_THAT([&] { check_declared_image_size(file); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("declares 20000x20000")));
}

// A TIFF directory that declares 20000x20000 grey pixels in one strip of 16 bytes (libtiff).
TEST(CheckDeclaredImageSize, RefusesATiffWhoseDirectoryDeclares20000Squared) {
  const fs::path file = temp_file("big.tiff");
  TIFF* tiff = TIFFOpen(file.c_str(), "w");
  ASSERT_NE(tiff, nullptr);
  TIFFSetField(tiff, TIFFTAG_IMAGEWIDTH, 20000U);
  TIFFSetField(tiff, TIFFTAG_IMAGELENGTH, 20000U);
  TIFFSetField(tiff, TIFFTAG_BITSPERSAMPLE, 8);
  TIFFSetField(tiff, TIFFTAG_SAMPLESPERPIXEL, 1);
  TIFFSetField(tiff, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tiff, TIFFTAG_ROWSPERSTRIP, 20000U);
  std::uint8_t strip[16] = {};
  ASSERT_EQ(TIFFWriteRawStrip(tiff, 0, strip, sizeof strip), 16);
  ASSERT_EQ(TIFFWriteDirectory(tiff), 1);
  TIFFClose(tiff);
  EXPECT_THAT([&] { check_declared_image_size(file); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("declares 20000x20000")));
}

// A WebP of one VP8X chunk (the extended format's header: canvas width and height minus one,
// 24-bit little-endian) that declares a 20000x20000 animation canvas, per the WebP container spec.
TEST(CheckDeclaredImageSize, RefusesAWebpWhoseCanvasIs20000Squared) {
  const fs::path file = temp_file("big.webp");
  const std::uint32_t m = 20000 - 1;
  const auto b = [](std::uint32_t v, int i) { return static_cast<std::uint8_t>(v >> (8 * i)); };
  write_bytes(file, {'R', 'I', 'F', 'F', 22, 0, 0, 0, 'W', 'E', 'B', 'P', 'V', 'P', '8', 'X', 10, 0, 0, 0,
                     0x02, 0, 0, 0,  // flags: animation
                     b(m, 0), b(m, 1), b(m, 2), b(m, 0), b(m, 1), b(m, 2)});
  EXPECT_THAT([&] { check_declared_image_size(file); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("declares 20000x20000")));
}

}  // namespace
}  // namespace vbc::app
