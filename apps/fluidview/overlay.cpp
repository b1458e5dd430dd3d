// overlay.cpp - the viewer's text as overlay triangles (overlay.h).
#include "overlay.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cstdio>

namespace fluid::view {

float add_text(std::vector<vk::OverlayVertex>& out, float x, float y, float scale,
               const std::vector<std::string>& lines) {
  const auto width_of = [](const std::string& text) {
    return static_cast<float>(stb_easy_font_width(const_cast<char*>(text.c_str())));
  };
  const auto quad = [&](float x0, float y0, float x1, float y1, std::uint32_t rgba) {
    const vk::OverlayVertex a{x0, y0, rgba}, b{x1, y0, rgba}, c{x1, y1, rgba}, d{x0, y1, rgba};
    out.insert(out.end(), {a, b, c, a, c, d});
  };
  struct StbVertex {
    float x, y, z;
    unsigned char c[4];
  };
  std::vector<StbVertex> buffer(4 * 1000);
  unsigned char white[4] = {240, 240, 240, 255};
  const auto print = [&](float px, float py, const std::string& text) {
    const int quads = stb_easy_font_print(0.0f, 0.0f, const_cast<char*>(text.c_str()), white, buffer.data(),
                                          static_cast<int>(buffer.size() * sizeof(StbVertex)));
    for (int q = 0; q < quads; ++q) {
      const StbVertex* v = &buffer[static_cast<std::size_t>(4 * q)];
      quad(px + scale * v[0].x, py + scale * v[0].y, px + scale * v[2].x, py + scale * v[2].y, 0xFFF0F0F0u);
    }
  };
  float column = 0.0f;  // unscaled pixels
  for (const std::string& l : lines)
    if (const std::size_t tab = l.find('\t'); tab != std::string::npos)
      column = std::max(column, width_of(l.substr(0, tab)) + 12.0f);
  float width = 0.0f;
  for (const std::string& l : lines) {
    const std::size_t tab = l.find('\t');
    width = std::max(width, tab == std::string::npos ? width_of(l) : column + width_of(l.substr(tab + 1)));
  }
  const float height = scale * kLineHeight * static_cast<float>(lines.size()) + 10.0f;
  quad(x - 6.0f, y - 6.0f, x + scale * width + 6.0f, y + height - 6.0f, 0x90201810u);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const float py = y + scale * kLineHeight * static_cast<float>(i);
    const std::size_t tab = lines[i].find('\t');
    print(x, py, lines[i].substr(0, tab));
    if (tab != std::string::npos) print(x + scale * column, py, lines[i].substr(tab + 1));
  }
  return height;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace fluid::view
