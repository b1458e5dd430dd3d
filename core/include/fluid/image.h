// image.h - RGBA8 pictures and their PNG files (libpng). No graphics-API type.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fluid {

// Rows top to bottom, 4 bytes (r, g, b, a) per pixel.
struct Image {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  const std::uint8_t* pixel(std::uint32_t x, std::uint32_t y) const { return &rgba[4 * (std::size_t{y} * width + x)]; }
};

// 8-bit RGBA PNG, written to path.tmp and renamed. Throws std::invalid_argument when rgba does
// not hold w * h * 4 bytes, std::runtime_error when the file cannot be written.
void write_png(const std::string& path, std::uint32_t width, std::uint32_t height,
               const std::vector<std::uint8_t>& rgba);
inline void write_png(const std::string& path, const Image& image) {
  write_png(path, image.width, image.height, image.rgba);
}

// Any PNG (gray, palette, RGB, with or without alpha, 8 or 16 bits) as 8-bit RGBA, up to 16,384
// pixels a side and 8,192 x 8,192 in all. Throws std::runtime_error naming the file for a
// missing, malformed or larger one.
Image read_png(const std::string& path);

}  // namespace fluid
