// terrain.h - the world as a height map H(x, z) with a matching normal map (docs/method.md §2).
//
// Whatever the source (procedural shapes, a grayscale PNG, a triangle mesh rendered from
// above), the liquid meets the world only through this map. Heights and normals sit at texel
// centres; lookups between them are bilinear, defined here once and mirrored exactly by
// shaders_hlsl/terrain.hlsli.
#pragma once

#include "fluid/scene.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {

struct HeightField {
  glm::dvec2 min{0.0}, max{0.0};  // x and z extents
  std::uint32_t nx = 0, nz = 0;   // texels
  std::vector<float> height;      // nx * nz, index x + nx * z; texel (i, k) centre at min + texel * (i + 1/2, k + 1/2)
  std::vector<glm::vec3> normal;  // unit normals, same layout
  glm::dvec2 texel() const { return {(max.x - min.x) / nx, (max.y - min.y) / nz}; }
  bool empty() const { return nx == 0 || nz == 0; }
};

// Bilinear lookups between texel centres; outside the centres' range the border texels' values
// extend (clamp to edge). The exact formula, for the HLSL mirror, is above sample_height in
// terrain.cpp. An empty field has height -infinity and normal +y.
double sample_height(const HeightField& f, double x, double z);
glm::dvec3 sample_normal(const HeightField& f, double x, double z);  // normalised after blending
// Fills f.normal from f.height by central differences (one-sided at the border).
void compute_normals(HeightField& f);

struct TriangleMesh {
  std::vector<glm::dvec3> vertices;
  std::vector<glm::uvec3> triangles;
};

// Reads a Wavefront OBJ (positions and faces; polygons are triangulated). Throws SceneError
// naming the file for a missing, unreadable or empty mesh.
TriangleMesh load_obj(const std::string& path);

// The height map of a mesh seen from above: at each texel centre the highest point of any
// triangle over it (orthographic, depth-only), and `floor` where no triangle is. The CPU
// rasteriser, reference for the GPU render.
HeightField rasterise_mesh(const TriangleMesh& mesh, glm::dvec2 min, glm::dvec2 max, glm::uvec2 resolution,
                           double floor);

// The height map a scene's terrain describes (shapes, png, or a mesh through rasterise_mesh);
// an empty field when the scene has no terrain. Throws SceneError for bad files or a map that
// does not fit the domain. PNG: image row 0 is z = min.z, pixel column 0 is x = min.x; 8- or
// 16-bit gray (alpha ignored). Mesh: always the CPU rasteriser, floor = domain.min.y.
HeightField build_height_field(const Scene& scene);

// Throws SceneError naming the block (its worst column: where the ground rises highest above its
// lowest seeded particles, and the min.y that clears it) or the emitter that lies inside the
// height map f: a liquid seeded in the ground is thrown out of it. build_plan calls it.
void check_above_terrain(const Scene& scene, const HeightField& f);

}  // namespace fluid
