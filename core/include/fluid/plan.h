// plan.h - the SPH step as data: buffers and passes that a backend lowers.
//
// The core assembles, for a scene, the list of device resources (buffers, and with a terrain its
// two maps as textures and their sampler) and the ordered list of passes of one time step. Each
// pass names its shader, its thread-group size, what it is dispatched over and every resource it
// reads or writes with the binding slot of interop.h. Backends create their resources and
// pipelines from this description and do not know the method. The method's numbers (the step's
// bounds, seeding, blow-up limits, the uniform block's physics) are policy.h's.
#pragma once

#include "fluid/boundary.h"
#include "fluid/interop.h"
#include "fluid/resources.h"
#include "fluid/scene.h"
#include "fluid/surface.h"
#include "fluid/terrain.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace fluid {

// Every shader of the plan (fluid/shaders.def: the geometry-shader route's stages are
// SurfacePoints, SurfaceGeometry and, drawn, SurfaceShade; the variants ForcesInviscid,
// ForcesTension and ForcesTensionInviscid are forces without the viscosity term and / or with
// surface tension and adhesion).
enum class ShaderId : std::uint32_t {
#define FLUID_SHADER(id, stem, file, defines) id,
#include "fluid/shaders.def"
#undef FLUID_SHADER
};
inline constexpr std::size_t kShaderIdCount = 0
#define FLUID_SHADER(id, stem, file, defines) +1
#include "fluid/shaders.def"
#undef FLUID_SHADER
    ;

// The shader's stem (shaders.def): its name in the embedded tables, a file's name up to its
// first dot or a variant's own.
const char* shader_stem(ShaderId id);

// How a pass uses a resource: the parameter block; a buffer it only reads, or reads and writes;
// a texture or a sampler it reads through that sampler (SRV t<slot> / SPIR-V sampled image, and
// sampler s<slot - FLUID_SAMPLER_SLOT_BASE> / SPIR-V sampler).
enum class Access : std::uint32_t { Uniform, Read, ReadWrite, Sampled };

// What a pass is dispatched over: one thread per element of that domain. MarkedBricks is an
// indirect dispatch of one group per marked surface brick (SurfaceCounts::dispatch), known only
// on the device.
// MarkedCorners is an indirect draw of one point per corner of the marked bricks
// (SurfaceCounts::draw), for the geometry-shader route.
enum class Domain : std::uint32_t {
  Particles,
  ParticleQuads,  // a thread per four particles (the density pass: sorted[4t .. 4t + 3])
  Cells,
  ScanBlocks,
  Single,
  Bricks,
  BrickScanBlocks,
  MarkedBricks,
  MarkedCorners,
  // An indirect dispatch of SolveState::dispatch groups of the particles (the live ones, or none
  // once the DFSPH solve it belongs to has converged), known only on the device.
  SolveParticles,
  // An indirect dispatch of SolveState::check: the solve's check, one group, or none once converged.
  SolveCheck,
  // An indirect dispatch of SolveState::cells: groups over the grid's cells, or none once converged.
  SolveCells
};

// Passes [begin, end) of the step, recorded `count` times in a row: a DFSPH solve's iterations,
// each ending in the pass that decides whether the next ones dispatch anything (SolveParticles).
struct PassLoop {
  std::size_t begin = 0, end = 0;
  std::uint32_t count = 0;
};

// A texture's or a typed buffer's texel format: 32-bit channels, so that texels hold the host's
// floats exactly (R32Uint, R32G32B32A32Uint: typed buffers only).
enum class TexelFormat : std::uint32_t { None, R32Float, R32G32B32A32Float, R32Uint, R32G32B32A32Uint };
inline constexpr std::size_t kTexelFormatCount = 5;  // a backend's views of a typed buffer, by format
const char* format_name(TexelFormat f);  // "R32_FLOAT", "R32G32B32A32_FLOAT", "R32_UINT", ... (the DXGI names), "none"
std::uint32_t texel_bytes(TexelFormat f);  // 4, 16, 4, 16, 0

struct Binding {
  std::uint32_t slot;  // SPIR-V binding (set 0), interop.h's FLUID_SLOT_*
  ResourceId buffer;
  Access access;
  // The HLSL register index under Direct3D 11 (set by build_plan, assign_registers): a pass's
  // read-write buffers are its UAVs u0, u1, ... in the order of its bindings (feature level 11_0
  // has 8 UAV registers, u0-u7); what it reads is the SRV t<slot> (t0-t127), a sampler
  // s<slot - FLUID_SAMPLER_SLOT_BASE> (s0-s15), the parameters b0. (Vulkan binds by slot.)
  std::uint32_t reg = 0;
  // A typed buffer's view for this binding, where it differs from the buffer's own format (a
  // pass that loads and stores a typed buffer in place views it as R32_FLOAT: Direct3D 11 at
  // feature level 11_0 loads typed UAVs of single 32-bit channels only); None: the buffer's.
  TexelFormat format = TexelFormat::None;
};

// Direct3D 11's register files at feature level 11_0 (the paper's hardware class): the limits
// that assign_registers holds every pass to.
inline constexpr std::uint32_t kMaxUavRegisters = 8;       // D3D11_PS_CS_UAV_REGISTER_COUNT
inline constexpr std::uint32_t kMaxSrvRegisters = 128;     // D3D11_COMMONSHADER_INPUT_RESOURCE_SLOT_COUNT
inline constexpr std::uint32_t kMaxSamplerRegisters = 16;  // D3D11_COMMONSHADER_SAMPLER_SLOT_COUNT

// A role slot of a pass's shader (resources.def's FLUID_SLOT_ROLE) and the resource the pass
// binds there: the prefix sums' values, prefix and block totals.
struct RoleBinding {
  std::uint32_t slot;
  ResourceId buffer;
};

// A pass is what its shader cannot say: its name, shader, group size, what it is dispatched
// over, the resources at its shader's role slots. Its bindings are its shader's
// (fluid/shader_bindings.h, read from the compiled shader at build time), each slot resolved to
// its resource by the resource table or by the pass's roles; build_plan fills them.
struct PassDesc {
  std::string name;  // e.g. "density"
  ShaderId shader;
  std::uint32_t group_size;  // must equal the shader's local size (build_plan checks it)
  Domain domain;
  std::vector<Binding> bindings;  // filled by build_plan (bind_pass) from the shader's
  std::string method;             // what the pass computes, citing docs/method.md
  std::vector<RoleBinding> roles = {};
};

// What a resource is on the device, so that a backend creates it without knowing what it holds:
//   Storage    a storage buffer (SSBO; StructuredBuffer / RWStructuredBuffer)
//   Typed      a buffer of `format` texels (Buffer<T> / RWBuffer<T>; Vulkan: a uniform texel
//              buffer read, a storage texel buffer written), an element a whole number of
//              texels (a Particle: two float4). The hot loops read it so: on lavapipe a texel
//              fetch gathers the SIMD lanes in one vector load, where a storage-buffer load
//              loads each lane's each float alone (docs/results.md, "What lavapipe's costs are")
//   Uniform    a parameter block (UBO; cbuffer)
//   Texture2D  width x height texels of `format`, one mip level, only sampled (texel (x, y) at
//              byte (x + width y) element_size of its contents, rows tightly packed)
//   Sampler    point (nearest) filtering, clamp-to-edge addressing on every axis, LOD 0 only,
//              normalised coordinates: the one sampler state the shaders need (they blend the
//              texels they fetch in their own arithmetic; see shaders_hlsl/terrain.hlsli)
enum class ResourceKind : std::uint32_t { Storage, Uniform, Texture2D, Sampler, Typed };

const char* resource_kind_name(ResourceKind k);  // "buffer", "uniform", "texture 2D", "sampler", "typed buffer"

struct BufferDesc {
  ResourceId id;
  std::string name;
  std::uint32_t element_size;  // bytes (a texture: of a texel; a sampler: 0)
  std::uint64_t count;         // elements (a texture: width x height texels; a sampler: 1)
  ResourceKind kind = ResourceKind::Storage;
  bool indirect = false;                                        // also read as indirect dispatch / draw arguments
  std::uint32_t width = 0, height = 0;                          // a texture's texels per row, and rows
  TexelFormat format = TexelFormat::None;                       // a texture's or a typed buffer's texel format
  std::uint64_t bytes() const { return element_size * count; }  // a texture: its texels' bytes
  bool is_buffer() const {
    return kind == ResourceKind::Storage || kind == ResourceKind::Uniform || kind == ResourceKind::Typed;
  }
  // A typed buffer's texels in the view format f (None: its own format).
  std::uint64_t texels(TexelFormat f = TexelFormat::None) const;
};

// One line of the resource table (fluid/resources.def).
struct ResourceSpec {
  ResourceId id;
  const char* name;
  std::uint32_t slot;  // kNoSlot: bound only by role
  ResourceKind kind;
  TexelFormat format;
  std::uint32_t element_size;
  ResourceCount count;
  ResourcePart part;
  HostArray host;
  bool checkpoint;
};
const ResourceSpec& resource_spec(ResourceId id);
std::span<const ResourceSpec> resource_table();  // in the table's order, which is ResourceId's
// The resource at a slot; throws std::logic_error for a role slot or a slot of none.
ResourceId resource_at_slot(std::uint32_t slot);

// The uniform grid of the neighbour search: cubic cells of h (make_grid) covering the domain and
// a layer of cells outside each of its faces, where the walls' boundary samples lie.
struct Grid {
  glm::dvec3 origin{0.0};
  double cell_size = 0.0;
  glm::uvec3 dims{1u};
  std::uint32_t cells() const { return dims.x * dims.y * dims.z; }
  std::uint32_t scan_blocks() const { return (cells() + FLUID_SCAN_BLOCK - 1) / FLUID_SCAN_BLOCK; }
  // The cell of x, numbered x-fastest, clamped into the grid (as the shaders' cell_coord): a
  // stray particle or boundary sample lands in a valid cell, a NaN in cell 0.
  std::uint32_t cell_of(const glm::dvec3& x) const;
};

// The format a binding views its typed buffer in (the binding's, else the buffer's own).
TexelFormat view_format(const Binding& b, const BufferDesc& d);

struct Plan {
  Scene scene;
  Grid grid;
  std::uint32_t n_particles = 0;
  gpu::SimParams params{};          // the uniform block, as uploaded to the device
  HeightField terrain;              // empty without a terrain
  BoundarySamples boundary;         // the box's and the terrain's boundary samples (boundary.h)
  std::vector<BufferDesc> buffers;  // every device resource: buffers, textures, samplers
  std::vector<PassDesc> passes;     // one time step, in order, each loop's body once
  std::vector<PassLoop> loops;      // the step's repeated runs of passes, in order, disjoint
  // The surface extraction, run on demand (per output or frame), empty when the scene needs no
  // surface: the grid passes on the current positions, then marking, compaction, field,
  // classification, prefix sums and generation over the bricks near the liquid.
  std::vector<PassDesc> surface_passes;
  // The paper's route to the same triangles: after the surface passes up to surface_field, a
  // draw of points whose geometry stage runs marching cubes per cube (shader SurfaceGeometry,
  // with SurfacePoints as its vertex stage); its triangles are captured by transform feedback
  // for tests, or drawn.
  PassDesc surface_geometry;
  SurfaceGrid surface_grid;   // as make_surface_grid(scene, surface.cell_ratio)
  glm::uvec3 brick_dims{0u};  // bricks of FLUID_BRICK^3 corners per axis

  bool has_surface() const { return !surface_passes.empty(); }
  // The surface passes up to and including the field's (surface_field): the geometry route's
  // compute part. Throws without surface passes.
  std::size_t field_passes() const;
  std::uint32_t bricks() const { return brick_dims.x * brick_dims.y * brick_dims.z; }
  std::uint32_t brick_scan_blocks() const { return (bricks() + FLUID_SCAN_BLOCK - 1) / FLUID_SCAN_BLOCK; }

  const BufferDesc& buffer(ResourceId id) const;
  std::uint64_t threads(Domain d) const;                  // elements of a dispatch domain
  std::uint32_t groups(const PassDesc& p) const;          // for MarkedBricks: the most there can be
  std::size_t pass_index(const std::string& name) const;  // throws if absent
  // One step's passes in the order they run, each loop's body `count` times (Backend::step).
  std::vector<std::size_t> step_sequence() const;
  bool has_dfsph() const { return scene.fluid.solver == Solver::Dfsph; }
  std::uint64_t device_bytes() const;  // buffers and textures (a texture as its texels' bytes)
  // The bytes of device memory each particle of the capacity takes in the buffers that have one
  // element (or FLUID_NEIGHBOUR_TEXELS) per particle: the state, its sorted copy, the grid's
  // per-particle cell and rank, density, pressure, acceleration, the neighbour record, normals.
  std::uint64_t particle_bytes() const;
};

// The elements of a resource with this count in the plan (resources.def's count; a plan's
// BufferDesc::count).
std::uint64_t resource_count(const Plan& plan, ResourceCount c);

// Whether the buffer has one element (the neighbour masks: FLUID_NEIGHBOUR_TEXELS) per particle.
bool is_per_particle(ResourceId id);

Grid make_grid(const Scene& scene);
// Builds the plan for a scene with n_particles (the seeded count, or a capacity). The terrain's
// height map is built from the scene (build_height_field) unless one is given (e.g. rendered
// on the GPU).
struct PlanOptions {
  // Build the surface passes and buffers. By default, when the scene writes surfaces.
  std::optional<bool> surface;
};
Plan build_plan(const Scene& scene, std::uint32_t n_particles, const PlanOptions& options = {});
Plan build_plan(const Scene& scene, std::uint32_t n_particles, HeightField terrain, const PlanOptions& options = {});

// Sets every binding's Direct3D 11 register (Binding::reg) from the pass's binding list, and
// holds the pass to feature level 11_0's register files: at most kMaxUavRegisters read-write
// buffers, SRV slots below kMaxSrvRegisters, samplers within s0-s15, one parameter block.
// Throws std::logic_error naming the pass and the limit (a pass list that breaks them is a bug
// of the plan, not of a scene). build_plan calls it for every pass; `buffers` tells samplers
// from textures.
void assign_registers(PassDesc& pass, const std::vector<BufferDesc>& buffers);

// Fills the pass's bindings from its shader's (shader_interface), each slot's resource from the
// pass's roles or the resource table, and sets their Direct3D 11 registers (assign_registers).
// Throws std::logic_error naming the pass when its group size is not its shader's, when a role
// slot is left without a resource, or when a resource it binds is not among `buffers`.
void bind_pass(PassDesc& pass, const std::vector<BufferDesc>& buffers);

// Initial capacities of the surface mesh buffers for n particles; a backend grows them when a
// surface needs more (SurfaceCounts holds the exact totals).
std::uint32_t initial_vertex_capacity(std::uint32_t n_particles);
std::uint32_t initial_triangle_capacity(std::uint32_t n_particles);

}  // namespace fluid
