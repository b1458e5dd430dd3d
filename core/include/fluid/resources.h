// resources.h - the ids of the device resources and the columns of their table
// (fluid/resources.def); plan.h holds the rest of the plan, state.h the host arrays.
#pragma once

#include <cstddef>
#include <cstdint>

namespace fluid {

// Every device resource a plan can hold, from the resource table (fluid/resources.def).
enum class ResourceId : std::uint32_t {
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) id,
#include "fluid/resources.def"
};
inline constexpr std::size_t kResourceIdCount = 0
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) +1
#include "fluid/resources.def"
    ;
inline constexpr std::uint32_t kNoSlot = ~0u;  // a resource bound only by role (resources.def)

// How many elements a resource has (resources.def's count), given the plan.
enum class ResourceCount : std::uint32_t {
  One,
  Particles,        // the capacity n
  ParticleRecords,  // n * FLUID_NEIGHBOUR_TEXELS: the neighbour record's texels
  Cells,            // the neighbour grid's cells
  ScanBlocks,       // ceil(cells / FLUID_SCAN_BLOCK)
  BoundarySamples,  // the boundary samples (at least one: a buffer of no bytes cannot be bound)
  TerrainTexels,    // nx * nz of the terrain's maps
  Bricks,           // the surface grid's bricks
  BrickScanBlocks,  // ceil(bricks / FLUID_SCAN_BLOCK)
  Corners,          // bricks * FLUID_GROUP_BRICK
  MeshVertices,     // initial_vertex_capacity(n)
  MeshIndices,      // 3 * initial_triangle_capacity(n)
  ParticleGroups,   // ceil(n / FLUID_GROUP_PARTICLES): a per-group partial sum each
};
// Which plans hold a resource (resources.def's part): every plan; one with a terrain; one with
// surface tension or adhesion; one with the surface passes; one with the DFSPH solver; one with
// the surface passes and surface.anisotropic.
enum class ResourcePart : std::uint32_t { Step, Terrain, Tension, Surface, Dfsph, Anisotropic };
// The host State's array of a resource (resources.def's host), and so its conversion to and
// from the device's elements: Particle (gpu::Particle), uint32 (as is), double (float), dvec3
// (float4, w 0); None: no state (an input of the plan, or a working buffer).
enum class HostArray : std::uint32_t { None, Particles, U32, F64, Vec3 };

}  // namespace fluid
