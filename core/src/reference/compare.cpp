#include "fluid/compare.h"

#include "fluid/plan.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <stdexcept>

namespace fluid {

namespace {

// Largest |got - ref| and largest |ref|, with `norm` the magnitude of a value or difference.
template <class T, class Norm>
FieldDiff diff_values(const std::string& name, const std::vector<T>& ref, const std::vector<T>& got, Norm&& norm) {
  if (ref.size() != got.size()) throw std::invalid_argument("diff: " + name + " sizes differ");
  FieldDiff d{name, 0.0, 0.0, 0, ref.size()};
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double e = norm(got[i] - ref[i]);
    d.max_abs = std::isnan(e) ? INFINITY : std::max(d.max_abs, e);
    d.scale = std::max(d.scale, norm(ref[i]));
  }
  return d;
}

FieldDiff diff_scalars(const std::string& name, const std::vector<double>& ref, const std::vector<double>& got) {
  return diff_values(name, ref, got, [](double x) { return std::abs(x); });
}

FieldDiff diff_vectors(const std::string& name, const std::vector<glm::dvec3>& ref,
                       const std::vector<glm::dvec3>& got) {
  return diff_values(name, ref, got, [](const glm::dvec3& v) { return glm::length(v); });
}

FieldDiff diff_uints(const std::string& name, const std::vector<std::uint32_t>& ref,
                     const std::vector<std::uint32_t>& got) {
  if (ref.size() != got.size()) throw std::invalid_argument("diff: " + name + " sizes differ");
  FieldDiff d{name, 0.0, 0.0, 0, ref.size()};
  for (std::size_t i = 0; i < ref.size(); ++i) d.mismatches += ref[i] != got[i];
  return d;
}

void diff_particles(const std::string& name, const std::vector<Particle>& ref, const std::vector<Particle>& got,
                    std::vector<FieldDiff>& out) {
  if (ref.size() != got.size()) throw std::invalid_argument("diff: " + name + " sizes differ");
  std::vector<glm::dvec3> rx, gx, rv, gv;
  std::vector<std::uint32_t> ri, gi;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    rx.push_back(ref[i].position), gx.push_back(got[i].position);
    rv.push_back(ref[i].velocity), gv.push_back(got[i].velocity);
    ri.push_back(ref[i].id), gi.push_back(got[i].id);
  }
  out.push_back(diff_vectors(name + ".position", rx, gx));
  out.push_back(diff_vectors(name + ".velocity", rv, gv));
  out.push_back(diff_uints(name + ".id", ri, gi));
}

void diff_array(const std::string& name, const std::vector<Particle>& ref, const std::vector<Particle>& got,
                std::vector<FieldDiff>& out) {
  diff_particles(name, ref, got, out);
}
void diff_array(const std::string& name, const std::vector<std::uint32_t>& ref, const std::vector<std::uint32_t>& got,
                std::vector<FieldDiff>& out) {
  out.push_back(diff_uints(name, ref, got));
}
void diff_array(const std::string& name, const std::vector<double>& ref, const std::vector<double>& got,
                std::vector<FieldDiff>& out) {
  out.push_back(diff_scalars(name, ref, got));
}
void diff_array(const std::string& name, const std::vector<glm::dvec3>& ref, const std::vector<glm::dvec3>& got,
                std::vector<FieldDiff>& out) {
  out.push_back(diff_vectors(name, ref, got));
}

}  // namespace

std::vector<Particle> sort_by_id(std::vector<Particle> v) {
  std::sort(v.begin(), v.end(), [](const Particle& a, const Particle& b) { return a.id < b.id; });
  return v;
}

std::vector<FieldDiff> diff_particles_by_id(const std::string& name, std::vector<Particle> ref,
                                            std::vector<Particle> got) {
  std::vector<FieldDiff> out;
  diff_particles(name, sort_by_id(std::move(ref)), sort_by_id(std::move(got)), out);
  return out;
}

std::size_t invalid_rank_cells(const State& s) {
  std::vector<std::vector<std::uint32_t>> ranks(s.cell_count.size());
  for (std::size_t i = 0; i < s.cell_of.size(); ++i) {
    if (s.cell_of[i] >= ranks.size()) return s.cell_of.size();
    ranks[s.cell_of[i]].push_back(s.rank[i]);
  }
  std::size_t bad = 0;
  for (std::size_t c = 0; c < ranks.size(); ++c) {
    auto& r = ranks[c];
    std::sort(r.begin(), r.end());
    bool ok = r.size() == s.cell_count[c];
    for (std::size_t k = 0; ok && k < r.size(); ++k) ok = r[k] == k;
    bad += !ok;
  }
  return bad;
}

std::vector<FieldDiff> diff_pass_outputs(const PassDesc& pass, const State& ref, const State& got) {
  std::vector<FieldDiff> out;
  for (const Binding& b : pass.bindings) {
    if (b.access != Access::ReadWrite) continue;
    switch (b.buffer) {
      case ResourceId::Rank: {
        // Any permutation within a cell is a valid rank: count the cells where it is not one.
        FieldDiff d{"rank (invalid cells)", 0.0, 0.0, invalid_rank_cells(got), got.cell_count.size()};
        out.push_back(d);
        break;
      }
      case ResourceId::Step:
        out.push_back(diff_scalars("step.max_speed", {ref.step.max_speed}, {got.step.max_speed}));
        out.push_back(diff_scalars("step.max_accel", {ref.step.max_accel}, {got.step.max_accel}));
        out.push_back(diff_scalars("step.dt", {ref.step.dt}, {got.step.dt}));
        out.push_back(diff_uints("step.iterations",
                                 {ref.step.iterations_divergence, ref.step.iterations_density, ref.step.dt_bound},
                                 {got.step.iterations_divergence, got.step.iterations_density, got.step.dt_bound}));
        out.push_back(diff_scalars("step.error_divergence", {ref.step.error_divergence}, {got.step.error_divergence}));
        out.push_back(diff_scalars("step.error_density", {ref.step.error_density}, {got.step.error_density}));
        break;
      case ResourceId::Solve: {
        // A DFSPH solve's loop: its counts and dispatches exact, its error estimate a float.
        gpu::SolveState r{}, g{};
        if (ref.solve.size() * 4 == sizeof r) std::memcpy(&r, ref.solve.data(), sizeof r);
        if (got.solve.size() * 4 == sizeof g) std::memcpy(&g, got.solve.data(), sizeof g);
        out.push_back(diff_uints("solve.counts", {r.dispatch.x, r.check.x, r.cells.x, r.iteration},
                                 {g.dispatch.x, g.check.x, g.cells.x, g.iteration}));
        out.push_back(diff_scalars("solve.error", {r.error}, {g.error}));
        break;
      }
      // The neighbour record is decoded and held to brute force (tests/vulkan/test_grid.cpp): its
      // bits name candidates by their place in the cell order, not values to compare.
      case ResourceId::Neighbours:
      case ResourceId::NeighbourCount: break;
      default:
        // Every other array of the State (resources.def's host); inputs and the surface passes'
        // buffers have none (the surface is compared as a mesh: compare.h).
        for_each_array(
            [&](ResourceId id, const auto& r, const auto& g) {
              if (id == b.buffer) diff_array(resource_spec(id).name, r, g, out);
            },
            ref, got);
        break;
    }
  }
  return out;
}

}  // namespace fluid
