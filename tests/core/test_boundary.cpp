// The boundary samples (boundary.h), the round emitter, and surface tension and adhesion
// (Akinci et al. 2013) on the CPU reference.
#include "fluid/boundary.h"
#include "fluid/cpu_backend.h"
#include "fluid/emitters.h"
#include "fluid/kernels.h"
#include "fluid/plan.h"
#include "fluid/policy.h"

#include "test_util.h"

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

using namespace fluid;
using namespace fluid::test;

namespace {

Scene terrain_box(TerrainShape shape) {
  Scene s;
  s.name = "boundary_box";
  s.domain = {{0.0, 0.0, 0.0}, {0.4, 0.3, 0.2}};
  s.fluid.spacing = 0.02;
  s.blocks = {{{0.0, 0.2, 0.0}, {0.1, 0.28, 0.1}}};
  s.time.duration = 0.1;
  s.terrain.source = TerrainSource::Shapes;
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {0.4, 0.2};
  s.terrain.resolution = {80, 40};
  s.terrain.shapes = {shape};
  validate_scene(s);
  return s;
}

// Every sample lies in the solid (beyond a wall, or at least half a spacing below the map), once,
// with x and z on the seeding lattice or beyond a wall.
void check_samples(const Plan& plan) {
  const Scene& s = plan.scene;
  const double sp = s.fluid.spacing;
  std::set<std::tuple<long, long, long>> seen;
  for (const glm::dvec3& x : plan.boundary.positions) {
    const glm::dvec3 l = (x - s.domain.min) / sp - 0.5;
    for (int a : {0, 2}) REQUIRE(std::abs(l[a] - std::round(l[a])) < 1e-9);
    REQUIRE(seen.insert({std::lround(x.x * 1e6), std::lround(x.y * 1e6), std::lround(x.z * 1e6)}).second);  // once
    const bool outside = glm::any(glm::lessThan(x, s.domain.min)) || glm::any(glm::greaterThan(x, s.domain.max));
    const bool below = !plan.terrain.empty() && x.y <= sample_height(plan.terrain, x.x, x.z) - 0.5 * sp + 1e-9;
    REQUIRE((outside || below));
  }
  // Sorted by cell: the per-cell ranges tile the array.
  std::uint32_t total = 0;
  for (std::size_t c = 0; c < plan.boundary.cell_count.size(); ++c) {
    REQUIRE(plan.boundary.cell_start[c] == total);
    total += plan.boundary.cell_count[c];
  }
  CHECK(total == plan.boundary.positions.size());
}

}  // namespace

TEST_CASE("boundary samples: the box alone without a terrain, none when switched off", "[boundary]") {
  Scene s = small_dam_break();
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(seed_particles(s).size()));
  check_samples(plan);
  CHECK(plan.boundary.terrain == 0);
  // Two layers of the lattice beyond each wall reach within h = 2 spacings: at least the six
  // faces' two layers, at most the whole shell two layers thick (edges and corners included,
  // less the corners' points further than h from the box).
  const glm::dvec3 e = (s.domain.max - s.domain.min) / 0.02;
  const double faces = 2.0 * (e.x * e.y + e.y * e.z + e.x * e.z);
  const double shell = (e.x + 4) * (e.y + 4) * (e.z + 4) - e.x * e.y * e.z;
  CHECK(plan.boundary.box >= static_cast<std::size_t>(2.0 * faces));
  CHECK(plan.boundary.box < static_cast<std::size_t>(shell));
  s.boundary.particles = false;
  const Plan off = build_plan(s, 100);
  CHECK(off.boundary.empty());
  CHECK(off.params.n_boundary == 0);
  CHECK((off.params.flags & FLUID_FLAG_BOUNDARY) == 0u);
  CHECK_THROWS(off.pass_index("boundary_pressure"));
}

TEST_CASE("boundary samples: each cell's count of samples in its 3 x 3 x 3 block, by brute force", "[boundary]") {
  // What lets the GPU passes skip a particle's boundary rows (boundary_near): exact, and zero
  // only where no sample lies in the 27 cells a particle of the cell visits.
  const Scene s = small_dam_break();
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(seed_particles(s).size()));
  const BoundarySamples& b = plan.boundary;
  const glm::ivec3 d(plan.grid.dims);
  REQUIRE(b.cell_near.size() == plan.grid.cells());
  std::vector<std::uint32_t> brute(plan.grid.cells(), 0u);
  for (const glm::dvec3& x : b.positions) {
    const std::uint32_t c = plan.grid.cell_of(x);
    const glm::ivec3 at(static_cast<int>(c % d.x), static_cast<int>(c / d.x % d.y), static_cast<int>(c / d.x / d.y));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const glm::ivec3 n = at + glm::ivec3(dx, dy, dz);
          if (n.x >= 0 && n.y >= 0 && n.z >= 0 && n.x < d.x && n.y < d.y && n.z < d.z)
            ++brute[static_cast<std::size_t>(n.x + d.x * (n.y + d.y * n.z))];
        }
  }
  CHECK(b.cell_near == brute);
  const auto empty = std::count(b.cell_near.begin(), b.cell_near.end(), 0u);
  CHECK(empty > 0);  // the liquid's inside: cells two or more from every wall
  CHECK(static_cast<std::size_t>(empty) < b.cell_near.size());
  Scene off = s;
  off.boundary.particles = false;
  const Plan none = build_plan(off, 100);
  CHECK(std::all_of(none.boundary.cell_near.begin(), none.boundary.cell_near.end(),
                    [](std::uint32_t v) { return v == 0u; }));
}

TEST_CASE("boundary samples: a flat terrain replaces the floor, never counted twice", "[boundary]") {
  TerrainShape plane;
  plane.type = ShapeType::Plane;
  plane.height = 0.1;  // five spacings above the box floor
  const Scene s = terrain_box(plane);
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(seed_particles(s).size()));
  check_samples(plan);
  CHECK(plan.boundary.terrain > 0);
  // Nothing deeper than h + a spacing below the terrain: the box floor's layers are gone.
  for (const glm::dvec3& x : plan.boundary.positions) CHECK(x.y > 0.1 - s.h() - s.fluid.spacing);
  // A particle resting on the terrain at half a spacing starts at rho_0 (the samples continue
  // the lattice: the plane is at a lattice half-step), gravity off.
  Scene g = s;
  g.gravity = glm::dvec3(0.0);
  g.blocks = {{{0.1, 0.1, 0.0}, {0.3, 0.2, 0.2}}};
  const auto ps = seed_particles(g);
  const Plan pg = build_plan(g, static_cast<std::uint32_t>(ps.size()));
  CpuBackend cpu(pg);
  cpu.set_state(initial_state(ps));
  cpu.run_passes(0, pg.pass_index("density") + 1);
  const State st = cpu.get_state();
  std::size_t floor_layer = 0;
  for (std::size_t i = 0; i < st.sorted.size(); ++i)
    if (const glm::dvec3 x = st.sorted[i].position; x.y < 0.12 && x.x > 0.1 + g.h() && x.x < 0.3 - g.h()) {
      ++floor_layer;
      CHECK(st.density[i] == Approx(1000.0).epsilon(1e-6));  // the map holds its heights in float
    }
  CHECK(floor_layer > 10);
}

TEST_CASE("boundary samples: a cliff's face is sampled down to its foot", "[boundary]") {
  TerrainShape step;
  step.type = ShapeType::Step;
  step.height = 0.12;
  step.point = {0.2, 0.0};
  step.direction = {1.0, 0.0};  // raised for x > 0.2
  const Scene s = terrain_box(step);
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(seed_particles(s).size()));
  check_samples(plan);
  // The column just inside the cliff (x = 0.21) has samples from its top down to the low side's
  // level and below: every lattice height between 0.01 and 0.11 at some z.
  std::set<long> heights;
  for (const glm::dvec3& x : plan.boundary.positions)
    if (std::abs(x.x - 0.21) < 1e-9) heights.insert(std::lround((x.y - 0.01) / 0.02));
  for (long j = 0; j <= 5; ++j) CHECK(heights.count(j) == 1);
}

TEST_CASE("the emitter's stream is round: a sunflower spiral over its disc", "[emitters]") {
  Scene s = load_scene(FLUID_SOURCE_DIR "/scenes/road_spill.json");
  Emitter& e = s.emitters.at(0);
  e.rate = 20000.0;
  EmitterSchedule sched(s, 0);
  const double area = 3.14159265358979 * e.radius * e.radius, sp = s.fluid.spacing;
  const auto n = static_cast<std::size_t>(std::max(1.0, std::round(area / (sp * sp))));
  const auto batch = sched.due(static_cast<double>(2 * n) / e.rate);
  REQUIRE(batch.size() >= 2 * n);
  // Across the stream: one pass over the disc has its points within the radius, none closer to
  // another than 0.4 spacings, and their mean at the disc's centre (round, not square).
  glm::dvec3 mean(0.0);
  double worst = 1e9, reach = 0.0;
  std::vector<glm::dvec3> across;
  for (std::size_t k = 0; k < n; ++k) {
    const glm::dvec3 r = batch[k].position - e.position;
    across.push_back(r - glm::dot(r, glm::normalize(e.direction)) * glm::normalize(e.direction));
    mean += across.back() / static_cast<double>(n);
    reach = std::max(reach, glm::length(across.back()));
  }
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) worst = std::min(worst, glm::length(across[a] - across[b]));
  CHECK(reach <= e.radius + 1e-9);
  CHECK(reach > 0.9 * e.radius);
  CHECK(worst > 0.4 * sp);
  CHECK(glm::length(mean) < 0.1 * sp);
  // The next pass is the same spiral turned: its first point is not where the first pass's was.
  const glm::dvec3 r0 = batch[0].position - e.position, rn = batch[n].position - e.position;
  const glm::dvec3 d = glm::normalize(e.direction);
  CHECK(glm::length((r0 - glm::dot(r0, d) * d) - (rn - glm::dot(rn, d) * d)) > 0.1 * sp);
}

TEST_CASE("surface tension rounds a cube of liquid off", "[boundary][tension]") {
  // Without gravity, a cube of 8^3 particles: its corners pulled in by surface tension (the
  // spread of the distances from its centre falls), not without it.
  const auto spread = [](double gamma) {
    Scene s;
    s.name = "tension_cube";
    s.domain = {{0.0, 0.0, 0.0}, {0.4, 0.4, 0.4}};
    s.gravity = glm::dvec3(0.0);
    s.fluid.spacing = 0.02;
    s.fluid.viscosity = 0.5;
    s.fluid.surface_tension = gamma;
    s.blocks = {{{0.12, 0.12, 0.12}, {0.28, 0.28, 0.28}}};
    s.time.dt = 2e-4;
    validate_scene(s);
    const auto ps = seed_particles(s);
    const Plan plan = build_plan(s, static_cast<std::uint32_t>(ps.size()));
    REQUIRE((gamma > 0) == (plan.passes[plan.pass_index("forces")].shader == ShaderId::ForcesTension));
    CpuBackend cpu(plan);
    cpu.set_state(initial_state(ps));
    for (int i = 0; i < 500; ++i) cpu.step();  // 0.1 s
    const State st = cpu.get_state();
    glm::dvec3 c(0.0);
    for (const Particle& p : st.particles) c += p.position / static_cast<double>(st.particles.size());
    double m = 0.0, m2 = 0.0;
    for (const Particle& p : st.particles) {
      const double r = glm::length(p.position - c);
      m += r / static_cast<double>(st.particles.size());
      m2 += r * r / static_cast<double>(st.particles.size());
    }
    return std::sqrt(m2 - m * m) / m;  // relative spread of the radii: 0 for a spherical shell
  };
  const double plain = spread(0.0), tense = spread(1.0);
  INFO("relative spread of the radii: without " << plain << ", with surface tension " << tense);
  CHECK(tense < 0.9 * plain);
}
