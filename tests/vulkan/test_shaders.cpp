// The compiled SPIR-V modules against the plan: every pass's module (from the one HLSL source of
// shaders_hlsl/) declares what the pass binds, with its group size, as the build reads them
// (tools/spirv/spirv_module.h, tools/shader_bindings); a module run for another pass is
// refused with both named; and the geometry-shader route's stages (GLSL for Vulkan, for the
// transform-feedback capture that plain SM5 HLSL cannot say).
#include "fluid/vulkan_backend.h"
#include "pass_check.h"
#include "spirv_module.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <map>
#include <set>

using namespace fluid;
using namespace fluid::test;
using fluid::vk::declared_bindings;
using fluid::vk::describe_bindings;
using fluid::vk::inspect_spirv;

namespace {

// The plan (of the two) whose resource a binding names: the terrain's maps are only in the first.
const BufferDesc& plan_of(const Plan& terrain, const Plan& plain, const Binding& b, const Plan* third = nullptr) {
  for (const Plan* p : {&terrain, &plain, third ? third : &plain})
    for (const BufferDesc& d : p->buffers)
      if (d.id == b.buffer) return d;
  FAIL("no plan has the resource of slot " << b.slot);
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("every pass's module declares what the plan binds, with the plan's group size", "[vulkan][shaders]") {
  // A plan with the terrain and the surface, one without a terrain, and (below) the variants:
  // without viscosity, with surface tension (its normals pass), with both. The plain plan holds
  // the tension's buffer, so that every binding has a plan to look its kind up in.
  PlanOptions with_surface;
  with_surface.surface = true;
  const Plan terrain = build_plan(rough_ground_scene(), 64, with_surface);
  Scene tense = small_dam_break();
  tense.fluid.surface_tension = 0.5;
  tense.surface.anisotropic = true;  // its surface passes: the anisotropy pass and the field's variant
  const Plan plain = build_plan(tense, 64, with_surface);
  // And both without viscosity, for the forces variants without the term.
  Scene inviscid_terrain = rough_ground_scene(), inviscid_plain = small_dam_break();
  inviscid_terrain.fluid.viscosity = inviscid_plain.fluid.viscosity = 0.0;
  std::vector<PassDesc> passes = terrain.passes;
  passes.insert(passes.end(), terrain.surface_passes.begin(), terrain.surface_passes.end());
  passes.insert(passes.end(), plain.passes.begin(), plain.passes.end());
  passes.insert(passes.end(), plain.surface_passes.begin(), plain.surface_passes.end());
  Scene tense_inviscid = tense, plain_dam = small_dam_break();
  tense_inviscid.fluid.viscosity = 0.0;
  // DFSPH's passes, with and without surface tension and viscosity.
  Scene dfsph = small_dam_break_dfsph(), dfsph_tense = dfsph, dfsph_inviscid = dfsph, dfsph_tense_inviscid = dfsph;
  dfsph_tense.fluid.surface_tension = dfsph_tense_inviscid.fluid.surface_tension = 0.5;
  dfsph_inviscid.fluid.viscosity = dfsph_tense_inviscid.fluid.viscosity = 0.0;
  const Plan dfsph_plan = build_plan(dfsph, 64);
  std::vector<BufferDesc> all_buffers = terrain.buffers;  // the terrain plan's and DFSPH's own
  for (const BufferDesc& d : dfsph_plan.buffers)
    if (resource_spec(d.id).part == ResourcePart::Dfsph) all_buffers.push_back(d);
  for (const BufferDesc& d : plain.buffers)
    if (resource_spec(d.id).part == ResourcePart::Anisotropic) all_buffers.push_back(d);
  for (const Scene& sc : {inviscid_terrain, inviscid_plain, tense_inviscid, plain_dam, dfsph, dfsph_tense,
                          dfsph_inviscid, dfsph_tense_inviscid}) {
    const Plan p = build_plan(sc, 64);
    passes.insert(passes.end(), p.passes.begin(), p.passes.end());
  }
  std::set<ShaderId> seen;
  for (const PassDesc& pass : passes) {
    INFO("pass " << pass.name << " (" << shader_stem(pass.shader) << ")");
    const vk::SpirvModule h = inspect_spirv(hlsl_spirv(pass.shader));
    CHECK(h.model == 5u);  // GLCompute
    CHECK(h.local_size == pass.group_size);
    INFO("module:" << describe_bindings(h.bindings) << "; plan:" << describe_bindings(declared_bindings(pass, h)));
    // Read bindings are SRVs (NonWritable), ReadWrite ones UAVs, the parameters the cbuffer,
    // Sampled ones a Texture2D or a SamplerState (at its slot: glslang shifts s0 to
    // FLUID_SAMPLER_SLOT_BASE), as the plan's resource is a texture or a sampler.
    CHECK(h.bindings == declared_bindings(pass, h));
    std::set<std::uint32_t> textures, samplers;
    for (const Binding& b : pass.bindings) {
      if (plan_of(terrain, plain, b, &dfsph_plan).kind == ResourceKind::Texture2D) textures.insert(b.slot);
      if (plan_of(terrain, plain, b, &dfsph_plan).kind == ResourceKind::Sampler) samplers.insert(b.slot);
    }
    CHECK(h.images == textures);
    CHECK(h.samplers == samplers);
    // Typed buffers are read and written through texel views of the plan's format for the binding.
    std::map<std::uint32_t, TexelFormat> typed;
    for (const Binding& b : pass.bindings)
      if (plan_of(terrain, plain, b, &dfsph_plan).kind == ResourceKind::Typed)
        typed[b.slot] = view_format(b, plan_of(terrain, plain, b, &dfsph_plan));
    CHECK(h.texel_buffers == typed);
    // No slot is declared twice (Direct3D's compiler rejects two resources at one register).
    CHECK(h.unused_aliases.empty());
    // The backend's own check at load time agrees.
    CHECK(vk::module_mismatch(pass, all_buffers, h) == "");
    seen.insert(pass.shader);
  }
  // The geometry-shader route: points in, up to 15 vertices (5 triangles) out, the plan's
  // bindings; in HLSL for Direct3D 11 and in GLSL for Vulkan.
  for (const bool glsl : {false, true}) {
    INFO((glsl ? "GLSL" : "HLSL") << " stages of the geometry-shader route");
    const vk::SpirvModule vs =
        inspect_spirv(glsl ? glsl_spirv(ShaderId::SurfacePoints) : hlsl_spirv(ShaderId::SurfacePoints));
    const vk::SpirvModule gs =
        inspect_spirv(glsl ? glsl_spirv(ShaderId::SurfaceGeometry) : hlsl_spirv(ShaderId::SurfaceGeometry));
    CHECK(vs.model == 0u);  // Vertex
    CHECK(vs.bindings.empty());
    CHECK(gs.model == 3u);  // Geometry
    CHECK(gs.output_vertices == 15u);
    CHECK(gs.triangle_strip);
    CHECK(gs.bindings == declared_bindings(terrain.surface_geometry, gs));
    CHECK(vk::module_mismatch(terrain.surface_geometry, terrain.buffers, gs) == "");
    // The finding of shaders_hlsl/README.md: the GLSL geometry stage says what transform feedback
    // captures; glslang's HLSL front end emits none of it from plain SM5, which is why Vulkan
    // runs the GLSL stages of this route.
    CHECK(gs.xfb == glsl);
  }
  seen.insert(ShaderId::SurfacePoints);
  seen.insert(ShaderId::SurfaceGeometry);
  CHECK(seen.size() == kShaderIdCount - 1);  // all but SurfaceShade, the Vulkan-only drawn route
}

TEST_CASE("a module run for another pass is refused, naming the pass, the shader and the bindings",
          "[vulkan][shaders]") {
  const Plan plan = build_plan(small_dam_break(), 64);
  const PassDesc& density = plan.passes[plan.pass_index("density")];
  const PassDesc& integrate = plan.passes[plan.pass_index("integrate")];
  const std::string wrong = vk::module_mismatch(density, plan.buffers, inspect_spirv(hlsl_spirv(integrate.shader)));
  INFO(wrong);
  CHECK_THAT(wrong, Catch::Contains("pass 'density' (shader 'density')") && Catch::Contains("the module binds") &&
                        Catch::Contains("the plan"));
  // Another group size.
  PassDesc other = density;
  other.group_size = 2 * density.group_size;
  CHECK_THAT(vk::module_mismatch(other, plan.buffers, inspect_spirv(hlsl_spirv(density.shader))),
             Catch::Contains("group size is " + std::to_string(density.group_size)));
  // A binding the plan makes read-only that the module writes.
  other = density;
  for (Binding& b : other.bindings)
    if (b.buffer == ResourceId::Density) b.access = Access::Read;
  CHECK_THAT(vk::module_mismatch(other, plan.buffers, inspect_spirv(hlsl_spirv(density.shader))),
             Catch::Contains("the module binds"));
  // A typed buffer (plan.h, ResourceKind::Typed) viewed in another format than the module's: the
  // density pass reads the particles as float4 texels, the plan's view here is R32_FLOAT.
  other = density;
  for (Binding& b : other.bindings)
    if (b.buffer == ResourceId::Sorted) b.format = TexelFormat::R32Float;
  CHECK_THAT(vk::module_mismatch(other, plan.buffers, inspect_spirv(hlsl_spirv(density.shader))),
             Catch::Contains("typed buffers") && Catch::Contains("R32G32B32A32_FLOAT") && Catch::Contains("R32_FLOAT"));
  // And a typed buffer the plan binds as a structured one.
  std::vector<BufferDesc> structured = plan.buffers;
  for (BufferDesc& d : structured)
    if (d.id == ResourceId::Sorted) d.kind = ResourceKind::Storage, d.format = TexelFormat::None;
  CHECK_THAT(vk::module_mismatch(density, structured, inspect_spirv(hlsl_spirv(density.shader))),
             Catch::Contains("typed buffers"));
  // Words that are not SPIR-V.
  const std::uint32_t junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK_THROWS_WITH(inspect_spirv(junk), Catch::Contains("not a SPIR-V module"));
}
