// image.cpp - PNG files of RGBA8 pictures through libpng.
#include "fluid/image.h"

#include "fluid/atomic_file.h"

#if FLUID_WITH_PNG
#include <png.h>
#endif

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace fluid {

#if FLUID_WITH_PNG
namespace {

struct PngError {
  char message[256] = {};
};

void on_error(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", msg);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

// libpng reports errors by longjmp: these functions keep only trivially destructible locals
// (the pixels live in the caller's frame), so the jump skips no destructor.
// The encoded bytes go to a string the caller holds (then written atomically, atomic_file.h).
void append_bytes(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}

void no_flush(png_structp) {}

constexpr std::uint32_t kMaxPngSide = 16384;
constexpr std::uint64_t kMaxPngPixels = std::uint64_t{8192} * 8192;  // 256 MiB of RGBA

bool encode(std::string* bytes, std::uint32_t w, std::uint32_t h, const std::uint8_t* rgba, PngError& err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, bytes, append_bytes, no_flush);
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (std::uint32_t y = 0; y < h; ++y) png_write_row(png, rgba + std::size_t{4} * w * y);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// Every chunk's declared length against what the file holds after it, before libpng reads
// any: libpng allocates a text chunk whole before it reads it, and its own bound on that
// (png_set_chunk_malloc_max) is a benign error, only a warning on read, so a few bytes that
// declare a 2 GB chunk would take 2 GB. Leaves the file at its start.
bool chunks_fit(std::FILE* fp, PngError& err) {
  if (std::fseek(fp, 0, SEEK_END) != 0) return true;  // not seekable: libpng alone
  const long size = std::ftell(fp);
  std::rewind(fp);
  if (size < 8) return true;  // libpng names what is wrong
  long at = 8;
  unsigned char head[8];
  while (at + 8 <= size && std::fseek(fp, at, SEEK_SET) == 0 && std::fread(head, 1, 8, fp) == 8) {
    const std::uint64_t length = (std::uint64_t{head[0]} << 24) | (std::uint64_t{head[1]} << 16) |
                                 (std::uint64_t{head[2]} << 8) | std::uint64_t{head[3]};
    const auto left = static_cast<std::uint64_t>(size - at - 8);
    if (length + 4 > left) {  // the data and its CRC
      std::snprintf(err.message, sizeof err.message,
                    "truncated or corrupt: chunk '%c%c%c%c' declares %llu bytes, the file holds %llu after it", head[4],
                    head[5], head[6], head[7], static_cast<unsigned long long>(length),
                    static_cast<unsigned long long>(left));
      return false;
    }
    if (std::memcmp(head + 4, "IEND", 4) == 0) break;  // what follows is not libpng's to read
    at += static_cast<long>(12 + length);
  }
  std::rewind(fp);
  return true;
}

bool decode(std::FILE* fp, std::uint32_t& w, std::uint32_t& h, std::vector<std::uint8_t>& out, PngError& err) {
  if (!chunks_fit(fp, err)) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, fp);
  // The largest picture read: kMaxPngSide a side, kMaxPngPixels in all (before any allocation:
  // a header may declare any size up to 2^31 - 1 a side over a few bytes of data).
  png_set_user_limits(png, kMaxPngSide, kMaxPngSide);
  png_read_info(png, info);
  w = png_get_image_width(png, info);
  h = png_get_image_height(png, info);
  if (std::uint64_t{w} * h > kMaxPngPixels) {
    std::snprintf(err.message, sizeof err.message, "%u x %u pixels, more than the %llu this reader takes", w, h,
                  static_cast<unsigned long long>(kMaxPngPixels));
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  // Everything to 8-bit RGBA.
  png_set_expand(png);  // palette -> RGB, gray < 8 bits -> 8, tRNS -> alpha
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xFF, PNG_FILLER_AFTER);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != std::size_t{4} * w) {
    std::snprintf(err.message, sizeof err.message, "unexpected row size after conversion to RGBA");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  out.resize(std::size_t{4} * w * h);
  for (int pass = 0; pass < passes; ++pass)
    for (std::uint32_t y = 0; y < h; ++y) png_read_row(png, out.data() + std::size_t{4} * w * y, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png(const std::string& path, std::uint32_t width, std::uint32_t height,
               const std::vector<std::uint8_t>& rgba) {
  if (width == 0 || height == 0 || rgba.size() != std::size_t{4} * width * height)
    throw std::invalid_argument("write_png " + path + ": " + std::to_string(rgba.size()) + " bytes for " +
                                std::to_string(width) + " x " + std::to_string(height) + " RGBA pixels");
  std::string bytes;
  PngError err;
  if (!encode(&bytes, width, height, rgba.data(), err))
    throw std::runtime_error("cannot encode " + path + ": " + err.message);
  write_file_atomically(path, bytes);
}

Image read_png(const std::string& path) {
  std::FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  unsigned char sig[8] = {};
  const std::size_t got = std::fread(sig, 1, sizeof sig, fp);
  if (got != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0) {
    std::fclose(fp);
    throw std::runtime_error(path + " is not a PNG file");
  }
  std::rewind(fp);
  Image img;
  PngError err;
  const bool ok = decode(fp, img.width, img.height, img.rgba, err);
  std::fclose(fp);
  if (!ok) throw std::runtime_error("cannot read the PNG " + path + ": " + err.message);
  return img;
}

#else  // built without libpng (FLUID_WITH_PNG=OFF, e.g. the mingw cross build)

void write_png(const std::string& path, std::uint32_t, std::uint32_t, const std::vector<std::uint8_t>&) {
  throw std::runtime_error("cannot write " + path + ": built without PNG support (FLUID_WITH_PNG=OFF, no libpng)");
}

Image read_png(const std::string& path) {
  throw std::runtime_error("cannot read " + path + ": built without PNG support (FLUID_WITH_PNG=OFF, no libpng)");
}

#endif  // FLUID_WITH_PNG

}  // namespace fluid
