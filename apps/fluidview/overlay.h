// overlay.h - the viewer's text: lines drawn as overlay triangles (stb_easy_font) over a
// translucent panel, for the scene renderer's overlay (scene_draw.h, SceneDraw::set_overlay).
#pragma once

#include "fluid/scene_draw.h"

#include <string>
#include <vector>

namespace fluid::view {

inline constexpr float kLineHeight = 10.0f;  // pixels a line, unscaled (stb_easy_font's)

// Appends the lines at (x, y) pixels from the top-left corner, `scale` times stb_easy_font's
// size. A tab in a line starts its second column, which lines up after the widest first column.
// Returns the panel's height.
float add_text(std::vector<vk::OverlayVertex>& out, float x, float y, float scale,
               const std::vector<std::string>& lines);

// v with `digits` decimals.
std::string fixed(double v, int digits);

}  // namespace fluid::view
