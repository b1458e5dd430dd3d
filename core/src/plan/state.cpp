// state.cpp - the host State and its device layout (interop.h).
#include "fluid/backend.h"
#include "fluid/layout.h"
#include "reference/mc_tables.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace fluid {

State initial_state(std::vector<Particle> particles) {
  State s;
  s.step.n_active = static_cast<std::uint32_t>(particles.size());
  s.particles = std::move(particles);
  return s;
}

namespace {

gpu::Particle to_gpu(const Particle& p) {
  return {{static_cast<float>(p.position.x), static_cast<float>(p.position.y), static_cast<float>(p.position.z)},
          p.id,
          {static_cast<float>(p.velocity.x), static_cast<float>(p.velocity.y), static_cast<float>(p.velocity.z)},
          0.0f};
}

Particle from_gpu(const gpu::Particle& p) {
  return {{p.position.x, p.position.y, p.position.z}, p.id, {p.velocity.x, p.velocity.y, p.velocity.z}};
}

template <class Dev, class Host, class F>
void pack(std::vector<std::byte>& out, const std::vector<Host>& v, F&& conv) {
  if (v.empty()) return;  // already zero-filled
  if (v.size() * sizeof(Dev) > out.size() || (!std::is_same_v<Host, Particle> && v.size() * sizeof(Dev) != out.size()))
    throw std::invalid_argument("pack_buffer: state array of " + std::to_string(v.size()) +
                                " elements does not match the plan's buffer of " +
                                std::to_string(out.size() / sizeof(Dev)));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Dev d = conv(v[i]);
    std::memcpy(out.data() + i * sizeof(Dev), &d, sizeof(Dev));
  }
}

template <class Dev, class Host, class F>
void unpack(const std::vector<std::byte>& in, std::vector<Host>& v, F&& conv) {
  v.resize(in.size() / sizeof(Dev));
  for (std::size_t i = 0; i < v.size(); ++i) {
    Dev d;
    std::memcpy(&d, in.data() + i * sizeof(Dev), sizeof(Dev));
    v[i] = conv(d);
  }
}

gpu::float4 to_gpu4(const glm::dvec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z), 0.0f};
}

static_assert(device_element_size(HostVector<Particle>{}) == sizeof(gpu::Particle) &&
              device_element_size(HostVector<std::uint32_t>{}) == sizeof(std::uint32_t) &&
              device_element_size(HostVector<double>{}) == sizeof(float) &&
              device_element_size(HostVector<glm::dvec3>{}) == sizeof(gpu::float4));  // state.h's, as packed here

// A host array's device elements (resources.def's host): Particle <-> gpu::Particle, uint32 as
// is, double <-> float, dvec3 <-> float4 (w 0).
void pack_array(std::vector<std::byte>& out, const std::vector<Particle>& v) { pack<gpu::Particle>(out, v, to_gpu); }
void pack_array(std::vector<std::byte>& out, const std::vector<std::uint32_t>& v) {
  pack<std::uint32_t>(out, v, [](std::uint32_t x) { return x; });
}
void pack_array(std::vector<std::byte>& out, const std::vector<double>& v) {
  pack<float>(out, v, [](double x) { return static_cast<float>(x); });
}
void pack_array(std::vector<std::byte>& out, const std::vector<glm::dvec3>& v) { pack<gpu::float4>(out, v, to_gpu4); }
void unpack_array(const std::vector<std::byte>& in, std::vector<Particle>& v) {
  unpack<gpu::Particle>(in, v, from_gpu);
}
void unpack_array(const std::vector<std::byte>& in, std::vector<std::uint32_t>& v) {
  unpack<std::uint32_t>(in, v, [](std::uint32_t x) { return x; });
}
void unpack_array(const std::vector<std::byte>& in, std::vector<double>& v) {
  unpack<float>(in, v, [](float x) { return static_cast<double>(x); });
}
void unpack_array(const std::vector<std::byte>& in, std::vector<glm::dvec3>& v) {
  unpack<gpu::float4>(in, v, [](const gpu::float4& a) { return glm::dvec3(a.x, a.y, a.z); });
}

}  // namespace

const char* dt_bound_name(std::uint32_t bound) {
  switch (bound) {
    case FLUID_DT_FIXED: return "fixed";
    case FLUID_DT_CFL: return "cfl";
    case FLUID_DT_FORCE: return "force";
    case FLUID_DT_VISCOUS: return "viscous";
    case FLUID_DT_TENSION: return "tension";
    case FLUID_DT_MAX: return "max";
  }
  return "?";
}

StepScalars step_scalars(const gpu::StepState& st) {
  StepScalars s;
  s.max_speed = std::bit_cast<float>(st.max_speed_bits);
  s.max_accel = std::bit_cast<float>(st.max_accel_bits);
  s.dt = st.dt;
  s.n_active = st.n_active;
  s.iterations_divergence = st.iterations_divergence;
  s.iterations_density = st.iterations_density;
  s.error_divergence = st.error_divergence;
  s.error_density = st.error_density;
  s.dt_bound = st.dt_bound;
  return s;
}

std::vector<std::byte> pack_buffer(const Plan& plan, const State& s, ResourceId id) {
  std::vector<std::byte> out(plan.buffer(id).bytes(), std::byte{0});
  switch (id) {
    case ResourceId::Params: std::memcpy(out.data(), &plan.params, sizeof(plan.params)); break;
    case ResourceId::Step: {
      const gpu::StepState st{std::bit_cast<std::uint32_t>(static_cast<float>(s.step.max_speed)),
                              std::bit_cast<std::uint32_t>(static_cast<float>(s.step.max_accel)),
                              static_cast<float>(s.step.dt),
                              s.step.n_active,
                              s.step.iterations_divergence,
                              s.step.iterations_density,
                              static_cast<float>(s.step.error_divergence),
                              static_cast<float>(s.step.error_density),
                              s.step.dt_bound,
                              0u,
                              0u,
                              0u};
      std::memcpy(out.data(), &st, sizeof(st));
      break;
    }
    // The terrain's maps: the textures' texels, rows of nx (texel (i, k) = [i + nx k]).
    case ResourceId::Heights: std::memcpy(out.data(), plan.terrain.height.data(), out.size()); break;
    case ResourceId::Normals:
      for (std::size_t i = 0; i < plan.terrain.normal.size(); ++i) {
        const glm::vec3& n = plan.terrain.normal[i];
        const gpu::float4 f{n.x, n.y, n.z, 0.0f};
        std::memcpy(out.data() + i * sizeof f, &f, sizeof f);
      }
      break;
    // The boundary samples, sorted by cell, and their cells' ranges.
    case ResourceId::Boundary:
      for (std::size_t i = 0; i < plan.boundary.positions.size(); ++i) {
        const gpu::float4 f = to_gpu4(plan.boundary.positions[i]);
        std::memcpy(out.data() + i * sizeof f, &f, sizeof f);
      }
      break;
    case ResourceId::BoundaryStart:
      std::memcpy(out.data(), plan.boundary.cell_start.data(), plan.boundary.cell_start.size() * 4);
      break;
    case ResourceId::BoundaryCount:
      std::memcpy(out.data(), plan.boundary.cell_count.data(), plan.boundary.cell_count.size() * 4);
      break;
    case ResourceId::BoundaryNear:
      std::memcpy(out.data(), plan.boundary.cell_near.data(), plan.boundary.cell_near.size() * 4);
      break;
    case ResourceId::McTables: {
      gpu::McTables t{};
      for (int c = 0; c < 256; ++c)
        for (int e = 0; e < 16; ++e) t.tri_table[16 * c + e] = mc::kTriTable[c][e];
      std::memcpy(out.data(), &t, sizeof(t));
      break;
    }
    default:
      // The State's arrays (resources.def's host); the surface passes' working buffers hold no
      // state: they start zeroed.
      for_each_array(
          [&](ResourceId a, const auto& v) {
            if (a == id) pack_array(out, v);
          },
          s);
      break;
  }
  return out;
}

void unpack_buffer(const Plan& plan, ResourceId id, const std::vector<std::byte>& in, State& s) {
  if (in.size() != plan.buffer(id).bytes())
    throw std::invalid_argument("unpack_buffer: " + plan.buffer(id).name + " has the wrong size");
  switch (id) {
    case ResourceId::Params:
    case ResourceId::Heights:
    case ResourceId::Normals:
    case ResourceId::TerrainSampler:
    case ResourceId::Boundary:
    case ResourceId::BoundaryStart:
    case ResourceId::BoundaryCount:
    case ResourceId::BoundaryNear: break;  // inputs of the plan, not state
    case ResourceId::Step: {
      gpu::StepState st;
      std::memcpy(&st, in.data(), sizeof(st));
      s.step = step_scalars(st);
      break;
    }
    default:
      for_each_array(
          [&](ResourceId a, auto& v) {
            if (a == id) unpack_array(in, v);
          },
          s);
      break;  // (a surface buffer: no state)
  }
}

namespace {

SurfaceMesh unpack_vertices(const std::vector<std::byte>& bytes) {
  const std::size_t count = bytes.size() / sizeof(gpu::SurfaceVertex);
  SurfaceMesh mesh;
  mesh.positions.resize(count);
  mesh.normals.resize(count);
  mesh.edges.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    gpu::SurfaceVertex v;
    std::memcpy(&v, bytes.data() + i * sizeof v, sizeof v);
    mesh.positions[i] = glm::dvec3(v.position.x, v.position.y, v.position.z);
    mesh.normals[i] = glm::dvec3(v.normal.x, v.normal.y, v.normal.z);
    mesh.edges[i] = std::bit_cast<std::uint32_t>(v.position.w);
  }
  return mesh;
}

}  // namespace

SurfaceMesh unpack_surface(const std::vector<std::byte>& vertices, const std::vector<std::byte>& indices) {
  SurfaceMesh mesh = unpack_vertices(vertices);
  mesh.triangles.resize(indices.size() / sizeof(glm::uvec3));
  std::memcpy(mesh.triangles.data(), indices.data(), mesh.triangles.size() * sizeof(glm::uvec3));
  for (const glm::uvec3& t : mesh.triangles)
    if (std::max({t.x, t.y, t.z}) >= mesh.positions.size())
      throw std::runtime_error("unpack_surface: a triangle names vertex " + std::to_string(std::max({t.x, t.y, t.z})) +
                               " of " + std::to_string(mesh.positions.size()));
  fill_flat_normals(mesh);
  return mesh;
}

SurfaceMesh unpack_surface_soup(const std::vector<std::byte>& vertices) {
  SurfaceMesh mesh = unpack_vertices(vertices);
  const auto n = static_cast<std::uint32_t>(mesh.positions.size() / 3);
  mesh.triangles.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) mesh.triangles[i] = glm::uvec3(3 * i, 3 * i + 1, 3 * i + 2);
  return mesh;
}

void check_state_fits(const Plan& plan, const State& s) {
  if (s.particles.size() > plan.n_particles || s.step.n_active > s.particles.size())
    throw std::invalid_argument("set_state: " + std::to_string(s.particles.size()) + " particles (" +
                                std::to_string(s.step.n_active) + " live) for a capacity of " +
                                std::to_string(plan.n_particles));
}

std::vector<std::byte> pack_emitted(const Plan& plan, const std::vector<Particle>& fresh, std::uint32_t n_active) {
  if (n_active + fresh.size() > plan.n_particles)
    throw std::length_error("emit: " + std::to_string(fresh.size()) + " particles do not fit the capacity of " +
                            std::to_string(plan.n_particles) + " (" + std::to_string(n_active) + " live)");
  State s;
  s.particles = fresh;
  std::vector<std::byte> bytes = pack_buffer(plan, s, ResourceId::Particles);
  bytes.resize(fresh.size() * sizeof(gpu::Particle));
  return bytes;
}

}  // namespace fluid
