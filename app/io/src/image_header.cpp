#include "vbc/app/io/image_header.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include <jpeglib.h>
#include <png.h>
#include <stb_image.h>
#include <tiffio.h>
#include <webp/decode.h>

namespace vbc::app {
namespace {

namespace fs = std::filesystem;

// The first bytes of a file: enough for WebP's headers (VP8X: 30, VP8: 30, VP8L: 25).
std::string first_bytes(const fs::path& file, std::size_t n) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes(n, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(n));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

bool starts_with(const std::string& bytes, const char* magic, std::size_t n, std::size_t at = 0) {
  return bytes.size() >= at + n && std::memcmp(bytes.data() + at, magic, n) == 0;
}

bool is_jpeg(const std::string& b) { return starts_with(b, "\xff\xd8\xff", 3); }
bool is_png(const std::string& b) { return starts_with(b, "\x89PNG\r\n\x1a\n", 8); }

bool is_tiff(const std::string& b) {
  return starts_with(b, "II*\0", 4) || starts_with(b, "MM\0*", 4) ||  // classic TIFF
         starts_with(b, "II+\0", 4) || starts_with(b, "MM\0+", 4);    // BigTIFF
}

bool is_webp(const std::string& b) { return starts_with(b, "RIFF", 4) && starts_with(b, "WEBP", 4, 8); }

struct File {
  explicit File(const fs::path& path) : f(std::fopen(path.c_str(), "rb")) {}
  ~File() {
    if (f) std::fclose(f);
  }
  std::FILE* f;
};

// libjpeg reports an error by a call that must not return: back to jpeg_size's setjmp.
struct JpegErrors {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
};
void jpeg_fail(j_common_ptr info) { std::longjmp(reinterpret_cast<JpegErrors*>(info->err)->jump, 1); }
void jpeg_quiet(j_common_ptr, int) {}  // the decoder warns about the same data again

std::optional<ImageSize> jpeg_size(const fs::path& path) {
  File file(path);
  if (!file.f) return std::nullopt;
  jpeg_decompress_struct info;
  JpegErrors errors;
  info.err = jpeg_std_error(&errors.manager);
  errors.manager.error_exit = jpeg_fail;
  errors.manager.emit_message = jpeg_quiet;
  jpeg_create_decompress(&info);
  volatile bool read = false;  // set between setjmp and a longjmp
  if (setjmp(errors.jump) == 0) {
    jpeg_stdio_src(&info, file.f);
    read = jpeg_read_header(&info, TRUE) == JPEG_HEADER_OK;
  }
  const ImageSize size{info.image_width, info.image_height};
  jpeg_destroy_decompress(&info);
  if (!read) return std::nullopt;
  return size;
}

// libpng likewise: its error function longjmps to png_size's setjmp.
void png_fail(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void png_quiet(png_structp, png_const_charp) {}

std::optional<ImageSize> png_size(const fs::path& path) {
  File file(path);
  if (!file.f) return std::nullopt;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, png_fail, png_quiet);
  if (!png) return std::nullopt;
  png_infop info = png_create_info_struct(png);
  volatile bool read = false;  // set between setjmp and a longjmp
  if (info && setjmp(png_jmpbuf(png)) == 0) {
    png_init_io(png, file.f);
    png_read_info(png, info);
    read = true;
  }
  const ImageSize size{read ? png_get_image_width(png, info) : 0, read ? png_get_image_height(png, info) : 0};
  png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  if (!read) return std::nullopt;
  return size;
}

// libtiff's messages go to stderr unless a handler takes them; the decoder reports the failure.
int silent(TIFF*, void*, const char*, const char*, va_list) { return 1; }

std::optional<ImageSize> tiff_size(const fs::path& file) {
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(options, silent, nullptr);
  TIFFOpenOptionsSetWarningHandlerExtR(options, silent, nullptr);
  TIFF* tiff = TIFFOpenExt(file.c_str(), "r", options);
  TIFFOpenOptionsFree(options);
  if (!tiff) return std::nullopt;
  std::uint32_t width = 0, height = 0;
  const bool found = TIFFGetField(tiff, TIFFTAG_IMAGEWIDTH, &width) == 1 &&
                     TIFFGetField(tiff, TIFFTAG_IMAGELENGTH, &height) == 1;
  TIFFClose(tiff);
  if (!found) return std::nullopt;
  return ImageSize{width, height};
}

std::optional<ImageSize> webp_size(const std::string& bytes) {
  int width = 0, height = 0;
  if (!WebPGetInfo(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), &width, &height)) {
    return std::nullopt;
  }
  return ImageSize{static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height)};
}

std::optional<ImageSize> stb_size(const fs::path& file) {
  int width = 0, height = 0, channels = 0;
  if (!stbi_info(file.c_str(), &width, &height, &channels)) return std::nullopt;
  return ImageSize{static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height)};
}

}  // namespace

std::optional<ImageSize> declared_image_size(const fs::path& file) {
  const std::string head = first_bytes(file, 64);
  if (is_jpeg(head)) return jpeg_size(file);
  if (is_png(head)) return png_size(file);
  if (is_tiff(head)) return tiff_size(file);
  if (is_webp(head)) return webp_size(head);
  return stb_size(file);
}

void check_declared_image_size(const fs::path& file) {
  const auto size = declared_image_size(file);
  if (!size || size->pixels() <= kMaxImagePixels) return;
  throw std::invalid_argument("cannot read image '" + file.string() + "': it declares " +
                              std::to_string(size->width) + "x" + std::to_string(size->height) +
                              " pixels, more than the 8192x8192 (" + std::to_string(kMaxImagePixels) +
                              " pixels) vbc reads");
}

}  // namespace vbc::app
