// Neighbour search: the counting-sort grid against brute force, on both backends, including
// particles exactly on cell faces, at the domain corners and clustered many to a cell.
#include "fluid/compare.h"
#include "fluid/kernels.h"
#include "pass_check.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <set>

using namespace fluid;
using namespace fluid::test;

namespace {

using Pairs = std::set<std::pair<std::uint32_t, std::uint32_t>>;  // (id_i, id_j), i != j, |r| < h

Pairs brute_force_pairs(const std::vector<Particle>& ps, double h) {
  Pairs out;
  for (const auto& a : ps)
    for (const auto& b : ps)
      if (a.id != b.id && glm::length(a.position - b.position) < h) out.insert({a.id, b.id});
  return out;
}

// The cell of x, clamped into the grid.
glm::ivec3 cell_of(const Grid& g, const glm::dvec3& x) {
  return glm::clamp(glm::ivec3(glm::floor((x - g.origin) / g.cell_size)), glm::ivec3(0), glm::ivec3(g.dims) - 1);
}

// The pairs the built grid yields: for each sorted particle, the 27 cells around its cell.
Pairs grid_pairs(const Plan& plan, const State& s) {
  Pairs out;
  const Grid& g = plan.grid;
  const double h = plan.scene.h();
  for (const auto& p : s.sorted) {
    const glm::ivec3 c = cell_of(g, p.position);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const glm::ivec3 n = c + glm::ivec3(dx, dy, dz);
          if (glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, glm::ivec3(g.dims))))
            continue;
          const std::uint32_t cell = n.x + g.dims.x * (n.y + g.dims.y * n.z);
          for (std::uint32_t j = s.cell_start[cell]; j < s.cell_start[cell] + s.cell_count[cell]; ++j)
            if (s.sorted[j].id != p.id && glm::length(s.sorted[j].position - p.position) < h)
              out.insert({p.id, s.sorted[j].id});
        }
  }
  return out;
}

std::vector<double> brute_force_density(const Plan& plan, const std::vector<Particle>& sorted) {
  std::vector<double> rho;
  for (const auto& a : sorted) {
    double sum = 0.0;
    for (const auto& b : sorted) {
      const glm::dvec3 r = a.position - b.position;
      sum += plan.scene.particle_mass() *
             kernels::density_kernel(plan.scene.density_kernel(), glm::dot(r, r), plan.scene.h());
    }
    for (const glm::dvec3& b : plan.boundary.positions) {  // the boundary samples, all of them
      const glm::dvec3 r = a.position - b;
      sum += plan.scene.particle_mass() *
             kernels::density_kernel(plan.scene.density_kernel(), glm::dot(r, r), plan.scene.h());
    }
    rho.push_back(sum);
  }
  return rho;
}

// The density pass's record of each particle's neighbours (interop.h: a 64-bit mask for each of
// its nine neighbour rows, FLUID_NEIGHBOURS_UNLISTED where a row has more candidates than a mask
// holds), decoded into pairs (id_i, id_j) for the particles it lists.
struct Record {
  Pairs pairs;
  std::set<std::uint32_t> listed;  // ids whose record holds all their neighbours
  std::size_t unlisted = 0;        // particles marked FLUID_NEIGHBOURS_UNLISTED
  std::size_t wrongly_marked = 0;  // marked without a crowded row, or crowded and not marked
  std::size_t bad_bits = 0;        // bits past a row's candidates, outside the grid, or not as many as the count
};

Record decode_record(const Plan& plan, const State& s) {
  Record out;
  const Grid& g = plan.grid;
  for (std::size_t i = 0; i < s.sorted.size(); ++i) {
    const glm::ivec3 c = cell_of(g, s.sorted[i].position);
    bool crowded = false;
    std::uint32_t bits = 0;
    Pairs mine;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy) {
        const int r = 3 * (dz + 1) + (dy + 1);
        const std::uint32_t* m = &s.neighbours[(i * FLUID_NEIGHBOUR_TEXELS + r / 2) * 4 + (r % 2) * 2];
        const int ny = c.y + dy, nz = c.z + dz;
        if (ny < 0 || nz < 0 || ny >= static_cast<int>(g.dims.y) || nz >= static_cast<int>(g.dims.z)) {
          out.bad_bits += (m[0] | m[1]) != 0;
          continue;
        }
        const std::uint32_t row = g.dims.x * (ny + g.dims.y * nz);
        const std::uint32_t first = row + std::max(c.x - 1, 0);
        const std::uint32_t last = row + std::min(c.x + 1, static_cast<int>(g.dims.x) - 1);
        const std::uint32_t start = s.cell_start[first], end = s.cell_start[last] + s.cell_count[last];
        crowded = crowded || end - start > FLUID_ROW_CANDIDATES;
        for (std::uint32_t k = 0; k < FLUID_ROW_CANDIDATES; ++k)
          if (m[k / 32] & (1u << (k % 32))) {
            ++bits;
            if (start + k >= end) ++out.bad_bits;
            else mine.insert({s.sorted[i].id, s.sorted[start + k].id});
          }
      }
    const std::uint32_t count = s.neighbour_count[i];
    const bool marked = (count & FLUID_NEIGHBOURS_UNLISTED) != 0;
    out.unlisted += marked;
    out.wrongly_marked += marked != crowded;
    if (marked) continue;
    out.bad_bits += bits != count;
    out.listed.insert(s.sorted[i].id);
    out.pairs.insert(mine.begin(), mine.end());
  }
  return out;
}

// The pairs of the listed particles, and those of the record, that are not in both and not
// within `slack` of h apart (a float test of |r|^2 < h^2 on the device).
std::size_t record_mismatches(const Record& rec, const Pairs& truth, const std::vector<Particle>& by_id, double h,
                              double slack) {
  std::size_t n = 0;
  const auto far_from_h = [&](const std::pair<std::uint32_t, std::uint32_t>& p) {
    return std::abs(glm::length(by_id[p.first].position - by_id[p.second].position) - h) > slack * h;
  };
  for (const auto& p : truth)
    if (rec.listed.count(p.first) && !rec.pairs.count(p) && far_from_h(p)) ++n;
  for (const auto& p : rec.pairs)
    if (!truth.count(p) && far_from_h(p)) ++n;
  return n;
}

struct Case {
  const char* name;
  std::vector<glm::dvec3> positions;
};

std::vector<Case> cases(const Grid& g) {
  std::vector<Case> out;
  const double c = g.cell_size;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  {  // on cell faces, edges and vertices, and just either side of them
    Case k{"cell faces", {}};
    for (int i = 1; i < 5; ++i)
      for (int j = 1; j < 4; ++j) {
        k.positions.push_back({i * c, j * c, 2 * c});
        k.positions.push_back({i * c + 1e-9, j * c, 2.5 * c});
        k.positions.push_back({i * c - 1e-9, j * c + 0.5 * c, 2 * c});
        k.positions.push_back({i * c + 0.3 * c, j * c, 3 * c});
      }
    out.push_back(k);
  }
  {  // the eight domain corners, and particles near them
    Case k{"domain corners", {}};
    const glm::dvec3 lo = g.origin, hi = g.origin + glm::dvec3(g.dims) * c;
    for (int m = 0; m < 8; ++m) {
      const glm::dvec3 corner((m & 1) ? hi.x : lo.x, (m & 2) ? hi.y : lo.y, (m & 4) ? hi.z : lo.z);
      k.positions.push_back(corner);
      const glm::dvec3 inward = glm::sign(g.origin + 0.5 * glm::dvec3(g.dims) * c - corner);
      k.positions.push_back(corner + 0.3 * c * inward);
      k.positions.push_back(corner + glm::dvec3(0.9 * c, 0.1 * c, 0.5 * c) * inward);
    }
    out.push_back(k);
  }
  {  // 400 particles in one cell, next to a sparse neighbourhood
    Case k{"clustered in one cell", {}};
    for (int i = 0; i < 400; ++i)
      k.positions.push_back(glm::dvec3(4.2 * c, 4.2 * c, 4.2 * c) + 0.6 * c * glm::dvec3(u(rng), u(rng), u(rng)));
    for (int i = 0; i < 100; ++i)
      k.positions.push_back(glm::dvec3(3 * c) + 3.0 * c * glm::dvec3(u(rng), u(rng), u(rng)));
    out.push_back(k);
  }
  return out;
}

}  // namespace

TEST_CASE("grid neighbour search matches brute force on the CPU reference", "[grid]") {
  const Scene scene = unit_box_scene();
  for (const Case& k : cases(make_grid(scene))) {
    SECTION(k.name) {
      const auto ps = with_ids(k.positions);
      const Plan plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()));
      CpuBackend cpu(plan);
      cpu.set_state(initial_state(ps));
      cpu.run_passes(0, plan.pass_index("density") + 1);
      const State s = cpu.get_state();
      CHECK(invalid_rank_cells(s) == 0);
      CHECK(diff_particles_by_id("sorted", ps, s.sorted)[0].max_abs == 0.0);  // a permutation
      const Pairs truth = brute_force_pairs(ps, scene.h());
      CHECK(grid_pairs(plan, s) == truth);
      const auto rho = brute_force_density(plan, s.sorted);
      for (std::size_t i = 0; i < rho.size(); ++i) REQUIRE(s.density[i] == Approx(rho[i]).epsilon(1e-12));
      // The record for the passes after: every listed particle's pairs, nothing else.
      const Record rec = decode_record(plan, s);
      CHECK(rec.bad_bits == 0);
      CHECK(rec.wrongly_marked == 0);
      CHECK(record_mismatches(rec, truth, ps, scene.h(), 0.0) == 0);
      if (std::string(k.name) == "clustered in one cell") CHECK(rec.unlisted > 0);  // the cells' walk after
      else CHECK(rec.unlisted == 0);
    }
  }
}

TEST_CASE("grid neighbour search matches brute force on Vulkan, and the forces pass the CPU reference",
          "[grid][vulkan]") {
  const Scene scene = unit_box_scene();
  for (const Case& k : cases(make_grid(scene))) {
    SECTION(k.name) {
      const auto ps = with_ids(k.positions);
      const Plan plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()));
      auto vk = validated_vulkan(plan);
      vk->set_state(initial_state(ps));
      vk->run_passes(0, plan.pass_index("density") + 1);
      const State s = vk->get_state();
      CHECK(invalid_rank_cells(s) == 0);
      // The device holds float positions: compare against brute force on those same positions.
      const auto dev = sort_by_id(s.sorted);
      CHECK(diff_particles_by_id("sorted", dev, s.sorted)[0].max_abs == 0.0);
      const Pairs truth = brute_force_pairs(dev, scene.h());
      CHECK(grid_pairs(plan, s) == truth);
      // The record: the pairs in float, so a pair within rounding of h apart may go either way.
      const Record rec = decode_record(plan, s);
      CHECK(rec.bad_bits == 0);
      CHECK(rec.wrongly_marked == 0);
      CHECK(record_mismatches(rec, truth, dev, scene.h(), 1e-6) == 0);
      if (std::string(k.name) == "clustered in one cell") CHECK(rec.unlisted > 0);
      else CHECK(rec.unlisted == 0);
      // Density in float against double brute force on the float positions: float sums of up to
      // 500 terms of size <= 1 (scaled poly6) carry a relative error of a few 1e-7 (bound 1e-5).
      const auto rho = brute_force_density(plan, s.sorted);
      for (std::size_t i = 0; i < rho.size(); ++i) REQUIRE(s.density[i] == Approx(rho[i]).epsilon(1e-5));
      // On through the forces pass, against the CPU reference from the same initial state: the
      // record's particles read its masks, the crowded ones (the clustered case) walk the cells.
      const std::size_t forces = plan.pass_index("forces") + 1;
      vk->run_passes(plan.pass_index("density") + 1, forces);
      CpuBackend cpu(plan);
      cpu.set_state(initial_state(ps));
      cpu.run_passes(0, forces);
      const State a = cpu.get_state(), b = vk->get_state();
      // By id: a cell of more than FLUID_MAX_ORDERED particles keeps the device's atomic order.
      std::vector<glm::dvec3> acc_a(ps.size()), acc_b(ps.size());
      for (std::size_t i = 0; i < ps.size(); ++i) {
        acc_a[a.sorted[i].id] = a.accel[i];
        acc_b[b.sorted[i].id] = b.accel[i];
      }
      double scale = 0.0, diff = 0.0;
      for (std::size_t i = 0; i < ps.size(); ++i) {
        scale = std::max(scale, glm::length(acc_a[i]));
        diff = std::max(diff, glm::length(acc_a[i] - acc_b[i]));
      }
      INFO("max |a| " << scale << ", max |a_cpu - a_vulkan| " << diff);
      CHECK(diff <= kTolerance.at("accel") * scale);
      require_no_validation_messages(*vk);
    }
  }
}
