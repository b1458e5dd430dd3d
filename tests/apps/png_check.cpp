// png_check FILE [MIN_WIDTH MIN_HEIGHT]: passes (exit 0) when FILE is a readable PNG of at least
// the given size that is not a blank picture: at least 5% of its pixels differ from its most
// common colour (the background) by more than 16/255 in some channel, and it holds at least 50
// distinct colours (shading, not flat fills). Used by the app tests on fluidsim's frames and
// fluidview's screenshot.
#include "fluid/image.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <set>

int main(int argc, char** argv) {
  if (argc != 2 && argc != 4) {
    std::fprintf(stderr, "usage: png_check FILE [MIN_WIDTH MIN_HEIGHT]\n");
    return 2;
  }
  try {
    const fluid::Image img = fluid::read_png(argv[1]);
    const unsigned min_w = argc == 4 ? static_cast<unsigned>(std::atoi(argv[2])) : 1;
    const unsigned min_h = argc == 4 ? static_cast<unsigned>(std::atoi(argv[3])) : 1;
    if (img.width < min_w || img.height < min_h) {
      std::fprintf(stderr, "png_check: %s is %ux%u, expected at least %ux%u\n", argv[1], img.width, img.height, min_w,
                   min_h);
      return 1;
    }
    std::map<std::uint32_t, std::size_t> counts;
    for (std::size_t p = 0; p < img.rgba.size(); p += 4)
      ++counts[img.rgba[p] | img.rgba[p + 1] << 8 | img.rgba[p + 2] << 16];
    std::uint32_t background = 0;
    std::size_t most = 0;
    for (const auto& [c, n] : counts)
      if (n > most) most = n, background = c;
    std::size_t differing = 0;
    for (std::size_t p = 0; p < img.rgba.size(); p += 4) {
      int worst = 0;
      for (int c = 0; c < 3; ++c)
        worst = std::max(
            worst, std::abs(int(img.rgba[p + static_cast<std::size_t>(c)]) - int((background >> (8 * c)) & 0xFF)));
      differing += worst > 16 ? 1 : 0;
    }
    const double pixels = static_cast<double>(img.rgba.size() / 4);
    std::printf("png_check: %s: %ux%u, %zu colours, %.1f%% of pixels away from the background #%02x%02x%02x\n", argv[1],
                img.width, img.height, counts.size(), 100.0 * static_cast<double>(differing) / pixels,
                background & 0xFF, (background >> 8) & 0xFF, (background >> 16) & 0xFF);
    if (static_cast<double>(differing) < 0.05 * pixels || counts.size() < 50) {
      std::fprintf(stderr, "png_check: %s looks blank\n", argv[1]);
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "png_check: %s\n", e.what());
    return 1;
  }
}
