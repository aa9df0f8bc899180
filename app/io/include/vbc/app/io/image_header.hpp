#pragma once
/// @file
/// The size an image file declares in its header, read without decoding the image, so that a
/// corrupt or hostile header (a 99-byte JPEG that declares 44440x23970 pixels) is refused before
/// the decoder allocates gigabytes for it. Each header is read by the library OpenCV decodes that
/// format with, so that the two agree on what a broken header declares: libjpeg, libpng, libtiff
/// and libwebp; BMP and binary PNM (OpenCV's own decoders) by stb_image's stbi_info. Formats
/// none of them reads (ASCII PNM, Sun raster, PFM) are left to OpenCV's own bound,
/// OPENCV_IO_MAX_IMAGE_PIXELS (2^30 pixels unless set in the environment vbc starts in).

#include <cstdint>
#include <filesystem>
#include <optional>

namespace vbc::app {

struct ImageSize {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
  std::uint64_t pixels() const { return width * height; }
};

/// The most pixels vbc decodes from one image: 2^26 (8192 x 8192, 192 MiB as BGR), far above any
/// camera's frame and far below what the decoders would ask for from a corrupt header.
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 26;

/// The width and height `file` declares, or nullopt when it is of a format none of the readers
/// knows, or too broken for its reader to find a size (the decoder then says so itself).
std::optional<ImageSize> declared_image_size(const std::filesystem::path& file);

/// @throws std::invalid_argument "cannot read image 'FILE': it declares WxH pixels, more than
/// the 8192x8192 (67108864 pixels) vbc reads" when its header declares more than kMaxImagePixels.
void check_declared_image_size(const std::filesystem::path& file);

}  // namespace vbc::app
