// The HLSL tree (shaders_hlsl/, compiled by glslang's HLSL front end) on the Vulkan backend
// ("vulkan-hlsl") against the CPU reference and against the GLSL tree ("vulkan"): every pass of
// the step on the same mid-run states (with and without a terrain), whole runs of the bundled
// scenes, the surface mesh, and the compiled modules' interfaces against the plan. The
// validation layer is on throughout and must print nothing.
#include "backends.h"
#include "fluid/collision.h"
#include "fluid/compare.h"
#include "fluid/emitters.h"
#include "fluid/policy.h"
#include "fluid/terrain.h"
#include "pass_check.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <span>
#include <sstream>

using namespace fluid;
using namespace fluid::test;

namespace {

// ---- the compiled modules against the plan ------------------------------------------------------

// What a SPIR-V module declares, read from its instructions.
struct ModuleInfo {
  std::uint32_t model = ~0u;           // OpEntryPoint's execution model
  std::uint32_t local_size = 0;        // LocalSize x (compute)
  std::uint32_t output_vertices = 0;   // OutputVertices (geometry)
  bool triangle_strip = false;         // OutputTriangleStrip (geometry)
  bool xfb = false;                    // capability TransformFeedback or execution mode Xfb
  std::map<std::uint32_t, Access> bindings;  // slot -> uniform / read-only / read-write / sampled
  std::set<std::uint32_t> images;      // slots of sampled 2D float images (Access::Sampled)
  std::set<std::uint32_t> samplers;    // slots of samplers (Access::Sampled)
  // Slots declared twice, by a variable the code never uses beside the one it does (which is
  // the one in `bindings`): a Vulkan pipeline checks only what its shader uses.
  std::set<std::uint32_t> unused_aliases;
};

ModuleInfo inspect(std::span<const std::uint32_t> code) {
  REQUIRE(code.size() > 5);
  REQUIRE(code[0] == 0x07230203u);
  enum : std::uint32_t {
    kOpEntryPoint = 15, kOpExecutionMode = 16, kOpCapability = 17, kOpTypeFloat = 22, kOpTypeImage = 25,
    kOpTypeSampler = 26, kOpTypePointer = 32, kOpFunction = 54, kOpFunctionCall = 57, kOpVariable = 59,
    kOpImageTexelPointer = 60, kOpLoad = 61, kOpStore = 62, kOpAccessChain = 65, kOpInBoundsAccessChain = 66,
    kOpArrayLength = 68, kOpDecorate = 71, kOpMemberDecorate = 72, kOpAtomicFirst = 227, kOpAtomicLast = 242,
  };
  ModuleInfo m;
  std::map<std::uint32_t, std::uint32_t> binding_of, pointee_of, type_of, class_of;  // variable / pointer ids
  std::set<std::uint32_t> block, non_writable;                             // struct type ids
  std::set<std::uint32_t> floats, images_2d, samplers, used;  // type ids; ids used as pointers in code
  bool in_code = false;
  for (std::size_t i = 5; i < code.size();) {
    const std::uint32_t n = code[i] >> 16, op = code[i] & 0xffffu;
    if (n == 0 || i + n > code.size()) FAIL("malformed SPIR-V at word " << i);
    const std::uint32_t* w = &code[i];
    in_code = in_code || op == kOpFunction;
    // Where the code reads or writes through a pointer (a resource variable, directly).
    if (in_code) {
      if (op == kOpLoad || op == kOpAccessChain || op == kOpInBoundsAccessChain || op == kOpArrayLength ||
          op == kOpImageTexelPointer || (op >= kOpAtomicFirst && op <= kOpAtomicLast))
        used.insert(w[3]);
      if (op == kOpStore) used.insert(w[1]);
      if (op == kOpFunctionCall)
        for (std::uint32_t k = 4; k < n; ++k) used.insert(w[k]);
    }
    if (op == kOpTypeFloat && w[2] == 32) floats.insert(w[1]);
    // A sampled (Sampled = 1) 2D (Dim = 1) image of float, no array, single-sampled: Texture2D.
    if (op == kOpTypeImage && floats.count(w[2]) && w[3] == 1 && w[5] == 0 && w[6] == 0 && w[7] == 1)
      images_2d.insert(w[1]);
    if (op == kOpTypeSampler) samplers.insert(w[1]);
    if (op == kOpEntryPoint) m.model = w[1];
    if (op == kOpCapability && w[1] == 53) m.xfb = true;  // TransformFeedback
    if (op == kOpExecutionMode) {
      if (w[2] == 17) m.local_size = w[3];               // LocalSize
      if (w[2] == 26) m.output_vertices = w[3];          // OutputVertices
      if (w[2] == 29) m.triangle_strip = true;           // OutputTriangleStrip
      if (w[2] == 11) m.xfb = true;                      // Xfb
    }
    if (op == kOpDecorate) {
      if (w[2] == 33) binding_of[w[1]] = w[3];  // Binding
      if (w[2] == 2) block.insert(w[1]);        // Block: a uniform block (BufferBlock is 3)
      if (w[2] == 35 || w[2] == 36 || w[2] == 37) m.xfb = true;  // Offset (on a variable), XfbBuffer, XfbStride
    }
    if (op == kOpMemberDecorate && w[3] == 24) non_writable.insert(w[1]);  // NonWritable
    if (op == kOpTypePointer) pointee_of[w[1]] = w[3];
    if (op == kOpVariable) type_of[w[2]] = w[1], class_of[w[2]] = w[3];
    i += n;
  }
  std::set<std::uint32_t> taken;  // slots of a used variable
  for (const auto& [var, slot] : binding_of) {
    const std::uint32_t type = pointee_of.at(type_of.at(var));
    // A uniform block: storage class Uniform (2) with Block; storage buffers are Uniform with
    // BufferBlock (glslang's HLSL) or StorageBuffer (12) with Block (its GLSL, SPIR-V 1.3);
    // textures and samplers are UniformConstant (0) images and samplers.
    const bool uniform = class_of.at(var) == 2 && block.count(type);
    const bool image = images_2d.count(type) > 0, sampler = samplers.count(type) > 0;
    if (m.bindings.count(slot)) {  // a second variable at the slot: keep the used one
      m.unused_aliases.insert(slot);
      if (taken.count(slot) || !used.count(var)) continue;
      m.images.erase(slot), m.samplers.erase(slot);
    }
    if (used.count(var)) taken.insert(slot);
    if (image) m.images.insert(slot);
    if (sampler) m.samplers.insert(slot);
    m.bindings[slot] = uniform           ? Access::Uniform
                       : image || sampler ? Access::Sampled
                       : non_writable.count(type) ? Access::Read
                                                  : Access::ReadWrite;
  }
  return m;
}

// The plan (of the two) whose resource a binding names: the terrain's maps are only in the first.
const BufferDesc& plan_of(const Plan& terrain, const Plan& plain, const Binding& b) {
  for (const Plan* p : {&terrain, &plain})
    for (const BufferDesc& d : p->buffers)
      if (d.id == b.buffer) return d;
  FAIL("no plan has the resource of slot " << b.slot);
  throw std::logic_error("unreachable");
}

// The pass's bindings as a module declares them: glslang drops a parameter block that the shader
// never reads (in either language), so the plan's is left out where the module has none.
std::map<std::uint32_t, Access> plan_bindings(const PassDesc& pass, const ModuleInfo& m) {
  std::map<std::uint32_t, Access> out;
  for (const Binding& b : pass.bindings)
    if (b.access != Access::Uniform || m.bindings.count(b.slot)) out[b.slot] = b.access;
  return out;
}

std::string describe(const std::map<std::uint32_t, Access>& bindings) {
  std::ostringstream s;
  for (const auto& [slot, access] : bindings)
    s << " " << slot << (access == Access::Uniform ? "b" : access == Access::Read ? "t" : access == Access::Sampled ? "s" : "u");
  return s.str();
}

// Every pass of the step once on the CPU, vulkan and vulkan-hlsl from the same state (the CPU's
// output of the pass before, as in test_vulkan.cpp); returns the differences.
std::vector<Figure> compare_every_pass(const Scene& scene, const Plan& plan, State input) {
  CpuBackend cpu(plan);
  auto vk = validated_vulkan(plan);
  auto hl = validated_vulkan(plan, ShaderSet::Hlsl);
  REQUIRE(hl->name() == "vulkan-hlsl");
  std::vector<Figure> figures;
  for (std::size_t i = 0; i < plan.passes.size(); ++i) {
    const PassDesc& pass = plan.passes[i];
    for (Backend* b : {static_cast<Backend*>(&cpu), static_cast<Backend*>(vk.get()), static_cast<Backend*>(hl.get())}) {
      b->set_state(input);
      b->run_passes(i, i + 1);
    }
    const State ref = cpu.get_state(), glsl = vk->get_state(), hlsl = hl->get_state();
    INFO("vulkan-hlsl");
    check_pass(scene, plan, pass, input, ref, hlsl, "cpu", &figures);
    check_pass(scene, plan, pass, input, glsl, hlsl, "vulkan", &figures);
    input = ref;
  }
  require_no_validation_messages(*vk);
  require_no_validation_messages(*hl);
  return figures;
}

}  // namespace

TEST_CASE("the HLSL modules declare what the plan binds, with the plan's group sizes", "[hlsl]") {
  // A plan with every compute shader but the plain density and forces: terrain (with the
  // ground's share) and surface; and one without a terrain for those two.
  PlanOptions with_surface;
  with_surface.surface = true;
  const Plan terrain = build_plan(rough_ground_scene(), 64, with_surface);
  const Plan plain = build_plan(small_dam_break(), 64, with_surface);
  // And both without viscosity, for the forces variants without the term.
  Scene inviscid_terrain = rough_ground_scene(), inviscid_plain = small_dam_break();
  inviscid_terrain.fluid.viscosity = inviscid_plain.fluid.viscosity = 0.0;
  std::vector<PassDesc> passes = terrain.passes;
  passes.insert(passes.end(), terrain.surface_passes.begin(), terrain.surface_passes.end());
  passes.insert(passes.end(), plain.passes.begin(), plain.passes.end());
  for (const Scene& sc : {inviscid_terrain, inviscid_plain}) {
    const Plan p = build_plan(sc, 64);
    passes.insert(passes.end(), p.passes.begin(), p.passes.end());
  }
  std::set<ShaderId> seen;
  for (const PassDesc& pass : passes) {
    INFO("pass " << pass.name << " (" << shader_stem(pass.shader) << ")");
    const ModuleInfo h = inspect(hlsl_spirv(pass.shader)), g = inspect(glsl_spirv(pass.shader));
    CHECK(h.model == 5u);  // GLCompute
    CHECK(h.local_size == pass.group_size);
    INFO("HLSL:" << describe(h.bindings) << "; plan:" << describe(plan_bindings(pass, h)));
    // Read bindings are SRVs (NonWritable), ReadWrite ones UAVs, the parameters the cbuffer,
    // Sampled ones a Texture2D or a SamplerState (at its slot: glslang shifts s0 to
    // FLUID_SAMPLER_SLOT_BASE), as the plan's resource is a texture or a sampler.
    CHECK(h.bindings == plan_bindings(pass, h));
    std::set<std::uint32_t> textures, samplers;
    for (const Binding& b : pass.bindings) {
      if (plan_of(terrain, plain, b).kind == ResourceKind::Texture2D) textures.insert(b.slot);
      if (plan_of(terrain, plain, b).kind == ResourceKind::Sampler) samplers.insert(b.slot);
    }
    CHECK(h.images == textures);
    CHECK(h.samplers == samplers);
    // The same bindings as the GLSL module, of the same kinds.
    std::map<std::uint32_t, Access> hs, gs;
    for (const auto& [slot, access] : h.bindings) if (access != Access::Uniform) hs[slot] = access;
    for (const auto& [slot, access] : g.bindings) if (access != Access::Uniform) gs[slot] = access;
    CHECK(hs == gs);
    CHECK(g.images == textures);
    CHECK(g.samplers == samplers);
    // No slot is declared twice (Direct3D's compiler rejects two resources at one register).
    CHECK(h.unused_aliases.empty());
    CHECK(g.unused_aliases.empty());
    seen.insert(pass.shader);
  }
  // The geometry-shader route: points in, up to 15 vertices (5 triangles) out, the plan's bindings.
  const ModuleInfo vs = inspect(hlsl_spirv(ShaderId::SurfacePoints));
  const ModuleInfo gs = inspect(hlsl_spirv(ShaderId::SurfaceGeometry));
  CHECK(vs.model == 0u);  // Vertex
  CHECK(vs.bindings.empty());
  CHECK(gs.model == 3u);  // Geometry
  CHECK(gs.output_vertices == 15u);
  CHECK(gs.triangle_strip);
  CHECK(gs.bindings == plan_bindings(terrain.surface_geometry, gs));
  seen.insert(ShaderId::SurfacePoints);
  seen.insert(ShaderId::SurfaceGeometry);
  CHECK(seen.size() == kShaderIdCount - 1);  // all but SurfaceShade, the Vulkan-only drawn route
  // The finding of shaders_hlsl/README.md: the GLSL geometry stage says what transform feedback
  // captures; glslang's HLSL front end emits none of it from plain SM5 (should that change, the
  // vulkan-hlsl backend could offer the route).
  CHECK(inspect(glsl_spirv(ShaderId::SurfaceGeometry)).xfb);
  CHECK_FALSE(gs.xfb);
}

TEST_CASE("every pass on vulkan-hlsl matches the CPU reference and vulkan on a mid-run state", "[hlsl][passes]") {
  const Scene scene = small_dam_break();
  // 300 steps of real physics (a collapsing column with a surge along the floor), as test_vulkan.cpp.
  const State input = cpu_state_after(scene, 300);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
  report_figures("small dam break after 300 steps, every pass once", compare_every_pass(scene, plan, input));
}

TEST_CASE("every pass on vulkan-hlsl matches the CPU and vulkan with the paper's pressure force", "[hlsl][passes]") {
  Scene scene = small_dam_break();
  scene.fluid.pressure_force = PressureForce::Paper;
  const State input = cpu_state_after(scene, 300);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
  report_figures("small dam break, paper's pressure force, after 300 steps", compare_every_pass(scene, plan, input));
}

TEST_CASE("every pass on vulkan-hlsl matches the CPU reference and vulkan over rough terrain", "[hlsl][passes]") {
  for (const PressureForce force : {PressureForce::Conservative, PressureForce::Paper}) {
  DYNAMIC_SECTION(pressure_force_name(force)) {
  const TerrainSplash t = rough_ground_splash(force);
  report_figures(std::string("rough ground after 240 steps, every pass once, ") + pressure_force_name(force),
                 compare_every_pass(t.scene, t.plan, t.state));
  }
  }
}

namespace {

struct Summary {
  std::size_t n = 0;
  double kinetic = 0.0;
  glm::dvec3 com{0.0};
  std::uint64_t below = 0;
};

// `steps` fixed steps of the scene on one backend, emitters included, over the height map the
// CPU builds (so every backend sees the same world).
Summary run(const std::string& backend, const Scene& scene, const HeightField& terrain, int steps) {
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(scene.capacity()), terrain);
  auto b = make_backend(backend, plan, {true, -1});
  b->set_state(initial_state(seed_particles(scene)));
  EmitterSchedule sched(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  for (int i = 0; i < steps; ++i) {
    b->emit(sched.due(i * *scene.time.dt));
    b->step();
  }
  Summary s;
  const auto ps = b->snapshot().particles;
  s.n = ps.size();
  for (const auto& p : ps) {
    s.kinetic += 0.5 * scene.particle_mass() * glm::dot(p.velocity, p.velocity);
    s.com += p.position / static_cast<double>(ps.size());
  }
  s.below = below_terrain(plan.terrain, ps);
  if (auto* vk = dynamic_cast<VulkanBackend*>(b.get())) require_no_validation_messages(*vk);
  return s;
}

}  // namespace

TEST_CASE("whole runs on vulkan-hlsl agree with the CPU reference and vulkan", "[hlsl][run]") {
  // The dam break as test_vulkan.cpp (500 steps, smooth flow: 1% and 1e-4 m); the terrain scenes
  // as test_scenes.cpp (0.3 s, splashing on rough ground: 2% and 1 mm).
  struct Case {
    const char* name;
    Scene scene;
    int steps;
    double kinetic_tol, com_tol;
  };
  std::vector<Case> cases;
  cases.push_back({"dam break", small_dam_break(), 500, 0.01, 1e-4});
  for (const char* name : {"road_spill", "waterfall"}) {
    Scene scene = load_scene(std::string(FLUID_SOURCE_DIR "/scenes/") + name + ".json");
    scene.time.dt = 2.5e-4;  // fixed, so that all take the same steps
    cases.push_back({name, scene, 1200, 0.02, 1e-3});
  }
  for (const Case& c : cases) {
    SECTION(c.name) {
      const HeightField terrain = terrain_for(c.scene, "cpu");
      const Summary cpu = run("cpu", c.scene, terrain, c.steps), vk = run("vulkan", c.scene, terrain, c.steps),
                    hl = run("vulkan-hlsl", c.scene, terrain, c.steps);
      REQUIRE(hl.n == cpu.n);
      REQUIRE(hl.n == vk.n);
      REQUIRE(cpu.kinetic > 0.0);
      std::ostringstream s;
      s << c.name << ", " << c.steps << " steps, " << hl.n << " particles: kinetic energy " << cpu.kinetic << " (cpu), "
        << vk.kinetic << " (vulkan), " << hl.kinetic << " (vulkan-hlsl); centre of mass "
        << glm::length(hl.com - cpu.com) << " m from the CPU's, " << glm::length(hl.com - vk.com) << " m from vulkan's";
      INFO(s.str());
      CHECK(hl.below == 0);
      for (const Summary* ref : {&cpu, &vk}) {
        CHECK(std::abs(hl.kinetic - ref->kinetic) <= c.kinetic_tol * ref->kinetic);
        CHECK(glm::length(hl.com - ref->com) <= c.com_tol);
      }
      SUCCEED(s.str());
    }
  }
}

TEST_CASE("the surface on vulkan-hlsl is vulkan's, vertex for vertex", "[hlsl][surface]") {
  const Scene scene = small_dam_break();
  // A splashing state: the surge has hit the far wall.
  const State state = cpu_state_after(scene, 400);
  PlanOptions o;
  o.surface = true;
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(state.particles.size()), o);
  auto vk = validated_vulkan(plan);
  auto hl = validated_vulkan(plan, ShaderSet::Hlsl);
  vk->set_state(state);
  hl->set_state(state);
  const SurfaceMesh a = vk->extract_surface(), b = hl->extract_surface();
  REQUIRE(a.triangles.size() > 1000);
  // Every surface pass is deterministic (no atomics), so the two meshes come in the same order.
  REQUIRE(b.positions.size() == a.positions.size());
  REQUIRE(b.triangles.size() == a.triangles.size());
  REQUIRE(b.edges.size() == a.edges.size());
  std::size_t other_edge = 0, other_index = 0;
  double worst_position = 0.0, worst_normal = 0.0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    other_edge += a.edges[i] != b.edges[i];
    worst_position = std::max(worst_position, glm::length(a.positions[i] - b.positions[i]));
    worst_normal = std::max(worst_normal, glm::length(a.normals[i] - b.normals[i]));
  }
  for (std::size_t t = 0; t < a.triangles.size(); ++t) other_index += a.triangles[t] != b.triangles[t];
  std::ostringstream s;
  s << a.positions.size() << " vertices, " << a.triangles.size() << " triangles; max position difference "
    << worst_position << " m, normal " << worst_normal;
  INFO(s.str());
  CHECK(other_edge == 0);
  CHECK(other_index == 0);
  CHECK(worst_position <= 1e-6);
  CHECK(worst_normal <= 1e-5);
  SUCCEED(s.str());
  require_no_validation_messages(*vk);
  require_no_validation_messages(*hl);
}

TEST_CASE("vulkan-hlsl has no geometry-shader route, and says why", "[hlsl][surface]") {
  const Scene scene = small_dam_break();
  PlanOptions o;
  o.surface = true;
  const auto ps = seed_particles(scene);
  auto hl = validated_vulkan(build_plan(scene, static_cast<std::uint32_t>(ps.size()), o), ShaderSet::Hlsl);
  CHECK_FALSE(hl->has_geometry_shader_route());
  hl->set_state(initial_state(ps));
  CHECK_THROWS_WITH(hl->surface_geometry_shader(), Catch::Contains("vulkan-hlsl") && Catch::Contains("Xfb"));
  CHECK(hl->extract_surface().triangles.size() > 1000);  // the compute route is there
  require_no_validation_messages(*hl);
}
