// terrain_spec.h - what a scene says about its terrain: the source of the height map
// (procedural shapes, a grayscale PNG, a triangle mesh) and its extents and resolution. Plain
// data, read and validated with the rest of the scene (scene.h); terrain.h builds the map from it.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace fluid {

// One procedural shape of the terrain; the terrain's height is the sum of its shapes' heights.
// Coordinates are world x and z; heights are world y.
enum class ShapeType { Plane, Slope, Step, Pit, Ridges, Spikes, Noise };
struct TerrainShape {
  ShapeType type = ShapeType::Plane;
  double height = 0.0;             // plane: its height; step: rise; spikes: spike height
  double angle_deg = 0.0;          // slope: angle to the horizontal, degrees, in [0, 89.9]
  glm::dvec2 point{0.0};           // slope: where its height is 0; step: a point on the edge; pit: centre
  glm::dvec2 direction{1.0, 0.0};  // slope: uphill; step: towards the raised side; ridges: across them
  double radius = 0.0;             // pit: radius; spikes: base radius of each cone
  double depth = 0.0;              // pit: depth (vertical walls)
  double wavelength = 0.0;         // ridges / noise: horizontal period
  double amplitude = 0.0;          // ridges / noise: peak height
  double spacing = 0.0;            // spikes: distance between spikes (square lattice)
  std::uint32_t seed = 1;          // noise
};

enum class TerrainSource { None, Shapes, Png, Mesh };
struct TerrainSpec {
  TerrainSource source = TerrainSource::None;
  glm::dvec2 min{0.0}, max{0.0};  // x and z extents of the map; both left {0, 0}: the domain's (extents())
  glm::uvec2 resolution{0u};      // texels along x and z (png: the image's, unless given)
  std::vector<TerrainShape> shapes;
  std::string path;           // png or obj file, resolved against the scene file's folder
  double height_scale = 1.0;  // png: height = height_offset + height_scale * value / max value
  double height_offset = 0.0;
  double mesh_scale = 1.0;  // mesh: vertices are scaled, then offset
  glm::dvec3 mesh_offset{0.0};
  bool gpu_render = true;  // mesh: render the height map on the GPU (else the CPU rasteriser)
  bool present() const { return source != TerrainSource::None; }
  // This spec with its extents: min and max as given, or, both left at {0, 0} (the C++ default,
  // as when the JSON has neither), the domain's x and z extents dmin - dmax, as the loader fills them.
  TerrainSpec extents(glm::dvec2 dmin, glm::dvec2 dmax) const {
    TerrainSpec t = *this;
    if (min == glm::dvec2(0.0) && max == glm::dvec2(0.0)) t.min = dmin, t.max = dmax;
    return t;
  }
};

}  // namespace fluid
