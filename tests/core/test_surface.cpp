// The liquid surface (docs/method.md §3): marching-cubes tables, analytic fields, particle fields,
// the grid's border and the mesh writers.
#include "fluid/surface.h"
#include "fluid/atomic_file.h"
#include "fluid/kernels.h"
#include "mesh_util.h"
#include "test_util.h"

#include "../../core/src/reference/mc_tables.h"

#include <glm/geometric.hpp>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>

using namespace fluid;
using fluid::test::ball;
using fluid::test::ball_scene;
using fluid::test::mesh_stats;
using fluid::test::MeshStats;

namespace {

constexpr double kPi = std::numbers::pi;

// Corner values of f(x) on a grid.
template <class F>
std::vector<double> sample(const SurfaceGrid& g, F&& f) {
  std::vector<double> v(g.corners());
  for (std::size_t k = 0; k <= g.dims.z; ++k)
    for (std::size_t j = 0; j <= g.dims.y; ++j)
      for (std::size_t i = 0; i <= g.dims.x; ++i) v[g.corner_index(i, j, k)] = f(g.corner_position(i, j, k));
  return v;
}

}  // namespace

TEST_CASE("marching-cubes tables agree with the cube's corner signs", "[surface]") {
  // kEdgeTable is determined by the case (the edges whose corners differ); every kTriTable row
  // is whole triangles, -1-terminated, using exactly those edges.
  for (unsigned cube = 0; cube < 256; ++cube) {
    unsigned crossed = 0, used = 0;
    for (int e = 0; e < 12; ++e)
      if (((cube >> mc::kEdgeCorners[e][0]) & 1u) != ((cube >> mc::kEdgeCorners[e][1]) & 1u)) crossed |= 1u << e;
    int n = 0;
    while (n < 16 && mc::kTriTable[cube][n] >= 0) used |= 1u << mc::kTriTable[cube][n++];
    INFO("case " << cube);
    REQUIRE(mc::kEdgeTable[cube] == crossed);
    REQUIRE(used == crossed);
    REQUIRE(n % 3 == 0);
    REQUIRE(n < 16);
  }
  // A few entries by hand: one corner below (0), its complement (255 - 1), two opposite corners.
  CHECK(mc::kEdgeTable[1] == 0x109);
  CHECK(mc::kEdgeTable[254] == 0x109);
  CHECK(mc::kTriTable[1][0] == 0);
  CHECK(mc::kTriTable[1][1] == 8);
  CHECK(mc::kTriTable[1][2] == 3);
  CHECK(mc::kTriTable[254][0] == 0);
  CHECK(mc::kTriTable[254][1] == 3);
  CHECK(mc::kTriTable[254][2] == 8);
  CHECK(mc::kEdgeTable[0x41] == 0x569);  // corners 0 and 6: two separate triangles
}

TEST_CASE("marching cubes of a sphere's distance field is a closed, outward sphere", "[surface]") {
  // R = 10 cells, centre off the lattice. Linear interpolation of a distance field puts the
  // vertices up to cell^2 / (8 R) inside the sphere (the chord's sag), and the flat facets
  // between them cut it further: volume and area both come out low, by 0.59% and 0.31%
  // measured; checked to 1%.
  SurfaceGrid g;
  g.origin = {-1.0, -2.0, -3.0};
  g.cell = 1.0;
  g.dims = {32u, 32u, 32u};
  const glm::dvec3 c = g.origin + glm::dvec3(16.3, 15.7, 16.1);
  const double r = 10.0;
  const SurfaceMesh m = marching_cubes(g, sample(g, [&](glm::dvec3 x) { return r - glm::length(x - c); }), 0.0);
  REQUIRE(m.triangles.size() > 1000);
  REQUIRE(m.normals.size() == m.positions.size());
  const MeshStats s = mesh_stats(m);
  CHECK(s.closed());
  CHECK(s.min_area > 1e-12);
  const double v_exact = 4.0 / 3.0 * kPi * r * r * r, a_exact = 4.0 * kPi * r * r;
  INFO("volume " << s.volume << " vs " << v_exact << ", area " << s.area << " vs " << a_exact);
  CHECK(s.volume == Approx(v_exact).epsilon(0.01));
  CHECK(s.area == Approx(a_exact).epsilon(0.01));
  double worst_radius = 0.0, worst_normal = 1.0, worst_face = 1.0;
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const glm::dvec3 out = glm::normalize(m.positions[i] - c);
    worst_radius = std::max(worst_radius, std::abs(glm::length(m.positions[i] - c) - r));
    worst_normal = std::min(worst_normal, glm::dot(m.normals[i], out));
    CHECK(glm::length(m.normals[i]) == Approx(1.0).epsilon(1e-12));
  }
  for (const glm::uvec3& t : m.triangles) {  // winding: the face normal points out too
    const glm::dvec3 a = m.positions[t.x], b = m.positions[t.y], cc = m.positions[t.z];
    worst_face = std::min(worst_face,
                          glm::dot(glm::normalize(glm::cross(b - a, cc - a)), glm::normalize((a + b + cc) / 3.0 - c)));
  }
  INFO("radius error " << worst_radius << ", min n.out " << worst_normal << ", min face n.out " << worst_face);
  CHECK(worst_radius < g.cell * g.cell / (8.0 * r) + 1e-9);
  CHECK(worst_normal > 0.99);
  CHECK(worst_face > 0.5);
}

TEST_CASE("marching cubes closes every random field that stays inside the grid", "[surface]") {
  // Random corner signs hit every case, the ambiguous ones included: the table must resolve a
  // face the same way from both of its cells, or the mesh cracks.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SurfaceGrid g;
  g.cell = 0.5;
  g.dims = {10u, 9u, 8u};
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> v(g.corners());
    for (std::size_t k = 0; k <= g.dims.z; ++k)
      for (std::size_t j = 0; j <= g.dims.y; ++j)
        for (std::size_t i = 0; i <= g.dims.x; ++i) {
          const bool border = i == 0 || j == 0 || k == 0 || i == g.dims.x || j == g.dims.y || k == g.dims.z;
          v[g.corner_index(i, j, k)] = border ? -1.0 : u(rng);
        }
    const SurfaceMesh m = marching_cubes(g, v, 0.0);
    const MeshStats s = mesh_stats(m);
    INFO("trial " << trial << ": " << m.triangles.size() << " triangles, " << s.open_edges << " open, "
                  << s.excess_edges << " excess, " << s.flipped << " flipped");
    REQUIRE(m.triangles.size() > 100);
    CHECK(s.closed());
    CHECK(s.volume > 0.0);
  }
}

TEST_CASE("the surface of a ball of particles is a closed sphere of the particles' volume", "[surface]") {
  const Scene scene = ball_scene();
  const double sp = scene.fluid.spacing, r = 8.0 * sp;
  const glm::dvec3 c(0.3, 0.3, 0.3);
  const auto ps = ball(c, r, sp);
  const SurfaceMesh m = extract_surface(scene, ps);
  REQUIRE(m.triangles.size() > 1000);
  const MeshStats s = mesh_stats(m);
  CHECK(s.closed());
  CHECK(s.min_area > 1e-12);
  // The field integrates to N m / rho_0 = N sp^3 / 1.01 (kernels.h), and the number of lattice
  // points within r is (4/3) pi r^3 / sp^3 to within a surface term, so the liquid's volume is
  // that of a sphere of radius r_eff ~ r: the s/2 a flat block's face lies beyond its outer layer
  // is, on a ball, already counted in N.
  const double vol = double(ps.size()) * scene.particle_volume();
  const double r_eff = std::cbrt(3.0 * vol / (4.0 * kPi));
  // What is left is the iso level's shift on a curved surface: a blurred ball falls to half
  // its interior value sigma^2 / r inside its radius (sigma^2 = 3 h^2 / 33 for poly6 per axis,
  // 0.9 mm here), -1.7% in volume (measured -1.6%). Checked to 2.5%; the area, which that shift
  // and the lattice's bumps move in opposite directions, to 1.5% (measured +0.1%).
  INFO("N " << ps.size() << ", r_eff " << r_eff << ", volume " << s.volume << ", area " << s.area);
  CHECK(s.volume == Approx(4.0 / 3.0 * kPi * std::pow(r_eff, 3)).epsilon(0.025));
  CHECK(s.area == Approx(4.0 * kPi * r_eff * r_eff).epsilon(0.015));
  double rmin = INFINITY, rmax = 0.0, worst_normal = 1.0;
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const double d = glm::length(m.positions[i] - c);
    rmin = std::min(rmin, d);
    rmax = std::max(rmax, d);
    worst_normal = std::min(worst_normal, glm::dot(m.normals[i], (m.positions[i] - c) / d));
  }
  // The outer layer's bumps: within a quarter spacing of r measured (+-s/2 checked).
  INFO("radius " << rmin << " .. " << rmax << ", min n.out " << worst_normal);
  CHECK(rmin > r - sp / 2.0);
  CHECK(rmax < r + sp / 2.0);
  CHECK(worst_normal > 0.9);
  // Same mesh as marching the whole grid: the liquid-following cell list misses nothing.
  const SurfaceGrid g = make_surface_grid(scene, kSurfaceCellRatio);
  const SurfaceMesh full = marching_cubes(g, surface_field(scene, g, ps), kSurfaceIso);
  REQUIRE(full.triangles.size() == m.triangles.size());
  REQUIRE(full.positions.size() == m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) REQUIRE(full.positions[i] == m.positions[i]);
}

TEST_CASE("no particles give no surface; one particle is below the iso level", "[surface]") {
  Scene scene = ball_scene();
  CHECK(extract_surface(scene, {}).triangles.empty());
  CHECK(extract_surface(scene, {}).positions.empty());
  // At h = 2 s a lone particle's peak, (m / rho_0) W(0) = 315 / (64 pi 8 x 1.01) ~ 0.19, is
  // under kSurfaceIso: a particle that left the liquid is not drawn.
  const auto one = test::with_ids({{0.3, 0.3, 0.3}});
  const double peak = scene.particle_volume() * kernels::poly6(0.0, scene.h());
  CHECK(peak == Approx(0.194).margin(0.005));
  CHECK(extract_surface(scene, one).triangles.empty());
  // At h = s the lattice sum is W(0) alone, so the peak is exactly 1: a small closed blob of
  // radius ~0.45 s (where (1 - q^2)^3 = 1/2).
  scene.fluid.smoothing_ratio = 1.0;
  validate_scene(scene);
  const SurfaceMesh m = extract_surface(scene, one);
  REQUIRE(!m.triangles.empty());
  const MeshStats s = mesh_stats(m);
  CHECK(s.closed());
  CHECK(s.min_area > 1e-12);
  CHECK(s.volume > 0.0);
  for (const glm::dvec3& x : m.positions) CHECK(glm::length(x - one[0].position) < scene.h());
}

TEST_CASE("liquid reaching the grid's border leaves the surface open there", "[surface]") {
  // The grid ends h beyond the walls, so only liquid beyond the domain reaches it. Marching
  // cubes has no cells past the border and adds no caps: the surface is cut open along the
  // border planes, and only there.
  Scene scene = ball_scene();
  scene.domain = {{0.0, 0.0, 0.0}, {0.3, 0.3, 0.3}};
  scene.blocks = {{{0.1, 0.1, 0.1}, {0.2, 0.2, 0.2}}};
  validate_scene(scene);
  const double sp = scene.fluid.spacing;
  std::vector<glm::dvec3> xs;
  for (double x = -0.1; x < 0.45; x += sp)
    for (double z = -0.1; z < 0.45; z += sp)
      for (double y = 0.1; y < 0.2; y += sp) xs.push_back({x, y, z});
  const SurfaceMesh m = extract_surface(scene, test::with_ids(xs));
  const SurfaceGrid g = make_surface_grid(scene, kSurfaceCellRatio);
  const glm::dvec3 lo = g.origin, hi = g.origin + g.cell * glm::dvec3(g.dims);
  const MeshStats s = mesh_stats(m);
  CHECK(s.excess_edges == 0);
  CHECK(s.flipped == 0);
  CHECK(s.min_area > 1e-12);
  REQUIRE(s.open_edges > 0);
  const double eps = 1e-9 * g.cell;
  std::size_t off_border = 0;
  for (const auto& [a, b] : s.open) {
    const glm::dvec3 p = m.positions[a], q = m.positions[b];
    bool on_plane = false;
    for (int axis : {0, 2})
      for (double plane : {lo[axis], hi[axis]})
        on_plane |= std::abs(p[axis] - plane) < eps && std::abs(q[axis] - plane) < eps;
    off_border += !on_plane;
  }
  CHECK(off_border == 0);
  // Two sheets, the top facing up and the bottom down.
  for (std::size_t i = 0; i < m.positions.size(); ++i) CHECK(std::abs(m.normals[i].y) > 0.9);
}

TEST_CASE("OBJ and PLY surface meshes read back", "[surface]") {
  SurfaceGrid g;
  g.cell = 0.25;
  g.dims = {8u, 8u, 8u};
  const glm::dvec3 c(1.03, 0.98, 1.01);
  const SurfaceMesh m = marching_cubes(g, sample(g, [&](glm::dvec3 x) { return 0.6 - glm::length(x - c); }), 0.0);
  REQUIRE(m.triangles.size() > 20);
  const auto dir = std::filesystem::temp_directory_path() / "fluid_test_surface";
  std::filesystem::create_directories(dir);
  const std::string obj = (dir / "mesh.obj").string(), ply = (dir / "mesh.ply").string();
  write_obj(obj, m);
  write_mesh_ply(ply, m);
  CHECK(!std::filesystem::exists(temp_path_for(obj)));
  CHECK(!std::filesystem::exists(temp_path_for(ply)));

  {  // OBJ: shortest round-trip text, so the doubles come back exactly.
    std::ifstream in(obj);
    std::vector<glm::dvec3> v, vn;
    std::vector<glm::uvec3> f;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string tag;
      ls >> tag;
      glm::dvec3 x;
      if (tag == "v" || tag == "vn") {
        ls >> x.x >> x.y >> x.z;
        (tag == "v" ? v : vn).push_back(x);
      } else if (tag == "f") {
        glm::uvec3 t;
        for (int k = 0; k < 3; ++k) {
          std::string w;
          ls >> w;
          const auto cut = w.find("//");
          REQUIRE(cut != std::string::npos);
          CHECK(w.substr(0, cut) == w.substr(cut + 2));
          t[k] = unsigned(std::stoul(w.substr(0, cut))) - 1u;
        }
        f.push_back(t);
      }
    }
    REQUIRE(v.size() == m.positions.size());
    REQUIRE(vn.size() == m.normals.size());
    REQUIRE(f.size() == m.triangles.size());
    CHECK(v.front() == m.positions.front());
    CHECK(v.back() == m.positions.back());
    CHECK(vn[3] == m.normals[3]);
    CHECK(f.front() == m.triangles.front());
    CHECK(f.back() == m.triangles.back());
  }
  {  // PLY: the header's counts, then float vertices and uchar-counted int faces.
    std::ifstream in(ply, std::ios::binary);
    std::string line, header;
    while (std::getline(in, line) && line != "end_header") header += line + "\n";
    CHECK(header.find("format binary_little_endian 1.0\n") != std::string::npos);
    CHECK(header.find("element vertex " + std::to_string(m.positions.size()) + "\n") != std::string::npos);
    CHECK(header.find("element face " + std::to_string(m.triangles.size()) + "\n") != std::string::npos);
    CHECK(header.find("property list uchar int vertex_indices\n") != std::string::npos);
    const auto u32 = [&]() {
      unsigned char b[4];
      in.read(reinterpret_cast<char*>(b), 4);
      return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
    };
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      float x[6];
      for (float& f : x) f = std::bit_cast<float>(u32());
      if (i == 0 || i + 1 == m.positions.size()) {
        for (int a = 0; a < 3; ++a) {
          CHECK(x[a] == float(m.positions[i][a]));
          CHECK(x[3 + a] == float(m.normals[i][a]));
        }
      }
    }
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      char n = 0;
      in.read(&n, 1);
      REQUIRE(n == 3);
      glm::uvec3 tri;
      for (int k = 0; k < 3; ++k) tri[k] = u32();
      REQUIRE(tri == m.triangles[t]);
    }
    REQUIRE(in.good());
    CHECK(in.peek() == std::char_traits<char>::eof());
  }
  std::filesystem::remove_all(dir);
}

namespace {

// A block of nx x ny x nz particles on the lattice from `lo` (spacing sp), each moved by up to
// `noise` spacings per axis (a fixed seed).
std::vector<Particle> lattice_block(glm::dvec3 lo, int nx, int ny, int nz, double sp, double noise) {
  std::vector<Particle> ps;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        Particle p;
        p.position = lo + sp * glm::dvec3(i + 0.5, j + 0.5, k + 0.5) + noise * sp * glm::dvec3(u(rng), u(rng), u(rng));
        p.id = static_cast<std::uint32_t>(ps.size());
        ps.push_back(p);
      }
  return ps;
}

// The height range of the mesh's top face over the block's inner area (2 h from its sides).
std::pair<double, double> top_range(const SurfaceMesh& m, glm::dvec2 lo, glm::dvec2 hi, double above, double h) {
  double a = INFINITY, b = -INFINITY;
  for (const glm::dvec3& x : m.positions) {
    if (x.y < above || x.x < lo.x + 2 * h || x.x > hi.x - 2 * h || x.z < lo.y + 2 * h || x.z > hi.y - 2 * h) continue;
    a = std::min(a, x.y), b = std::max(b, x.y);
  }
  return {a, b};
}

}  // namespace

TEST_CASE("anisotropic kernels: round inside the liquid, within h of their particle, stretched along a sheet",
          "[surface]") {
  Scene scene = ball_scene();
  scene.surface.anisotropic = true;
  const double sp = scene.fluid.spacing, h = scene.h();
  const auto ps = lattice_block({0.1, 0.1, 0.1}, 12, 12, 12, sp, 0.0);
  const std::vector<AnisotropicKernel> ks = anisotropic_kernels(scene, ps);
  REQUIRE(ks.size() == ps.size());
  // A particle with a full neighbourhood: the round kernel W_poly6 at the particle itself.
  const std::size_t mid = 6 + 12 * (6 + 12 * 6);
  CHECK(glm::length(ks[mid].centre - ps[mid].position) < 1e-12);
  CHECK(ks[mid].amplitude == Approx(1.0).epsilon(1e-9));
  for (int e = 0; e < 6; ++e) CHECK(ks[mid].shape[e] * h * h == Approx(e < 3 ? 1.0 : 0.0).margin(1e-9));
  // Every kernel's ellipsoid q < 1 lies within h of its particle (so the round kernel's walks
  // serve it), on noisy blocks too; its amplitude is h^3 over its radii' product (volume kept).
  for (double noise : {0.0, 0.3}) {
    const auto noisy = lattice_block({0.1, 0.1, 0.1}, 8, 4, 8, sp, noise);
    const auto kn = anisotropic_kernels(scene, noisy);
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    double worst = 0.0;
    for (std::size_t i = 0; i < noisy.size(); ++i)
      for (int t = 0; t < 200; ++t) {
        // A point on the ellipsoid q = 1 along a random direction from the centre.
        glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
        d /= std::sqrt(kn[i].q(d));
        worst = std::max(worst, glm::length(kn[i].centre + d - noisy[i].position) / h);
      }
    INFO("noise " << noise << ": the farthest point of a kernel is " << worst << " h from its particle");
    CHECK(worst <= 1.0 + 1e-9);
  }
  // A particle of the block's top face: flattened along y, its normal, the longest radius in the plane.
  const std::size_t top = 6 + 12 * (11 + 12 * 6);
  const AnisotropicKernel& k = ks[top];
  CHECK(k.shape[1] > 1.5 * k.shape[0]);  // 1 / r_y^2 > 1 / r_x^2
  CHECK(k.shape[0] == Approx(k.shape[2]).epsilon(1e-6));
  CHECK(k.amplitude > 1.5);
  // The centre moved in, by lambda times the offset of the weighted mean.
  CHECK(k.centre.y < ps[top].position.y);
  CHECK(ps[top].position.y - k.centre.y < scene.surface.centre_smoothing * sp);
}

TEST_CASE("anisotropic kernels give a sheet one particle thick its volume, where round ones lose half", "[surface]") {
  Scene scene = ball_scene();
  const double sp = scene.fluid.spacing;
  // One layer of 16 x 16 particles: each particle's volume is sp^3 / 1.01 (kernels.h).
  const auto sheet = lattice_block({0.14, 0.3, 0.14}, 16, 1, 16, sp, 0.0);
  const double volume = double(sheet.size()) * scene.particle_volume();
  const SurfaceMesh round = extract_surface(scene, sheet);
  scene.surface.anisotropic = true;
  const SurfaceMesh m = extract_surface(scene, sheet);
  const MeshStats r = mesh_stats(round), s = mesh_stats(m);
  const MeshShape shape = mesh_shape(m);
  double ylo = INFINITY, yhi = -INFINITY;
  for (const glm::dvec3& x : m.positions) ylo = std::min(ylo, x.y), yhi = std::max(yhi, x.y);
  // Measured: round 49% of the particles' volume, anisotropic 104%, 1.1 spacings thick.
  INFO("sheet of " << volume << " m^3: round " << r.volume << ", anisotropic " << s.volume << " m^3, "
                   << shape.components << " components, " << (yhi - ylo) / sp << " spacings thick");
  CHECK(r.volume < 0.6 * volume);
  CHECK(s.closed());
  CHECK(shape.components == 1);
  CHECK(s.volume == Approx(volume).epsilon(0.1));
  CHECK(yhi - ylo < 1.5 * sp);
  // A line of particles a spacing apart, and a pair, keep the round kernel, whose field stays
  // below the iso level: spray is not drawn as needles.
  CHECK(extract_surface(scene, lattice_block({0.1, 0.3, 0.3}, 20, 1, 1, sp, 0.0)).triangles.empty());
  CHECK(extract_surface(scene, lattice_block({0.1, 0.3, 0.3}, 2, 1, 1, sp, 0.0)).triangles.empty());
}

TEST_CASE("anisotropic kernels keep a resting block's volume within 1% and its top as flat", "[surface]") {
  Scene scene = ball_scene();
  const double sp = scene.fluid.spacing, h = scene.h();
  // 20 x 10 x 20 particles, on the lattice and moved by up to 0.1 spacing.
  for (double noise : {0.0, 0.1}) {
    const auto ps = lattice_block({0.1, 0.1, 0.1}, 20, 10, 20, sp, noise);
    scene.surface.anisotropic = false;
    const SurfaceMesh round = extract_surface(scene, ps);
    scene.surface.anisotropic = true;
    const SurfaceMesh aniso = extract_surface(scene, ps);
    const MeshStats a = mesh_stats(round), b = mesh_stats(aniso);
    const auto ra = top_range(round, {0.1, 0.1}, {0.5, 0.5}, 0.25, h),
               rb = top_range(aniso, {0.1, 0.1}, {0.5, 0.5}, 0.25, h);
    INFO("noise " << noise << ": volume round " << a.volume << ", anisotropic " << b.volume << "; top bumps round "
                  << (ra.second - ra.first) / sp << ", anisotropic " << (rb.second - rb.first) / sp << " spacings");
    CHECK(b.closed());
    CHECK(b.volume == Approx(a.volume).epsilon(0.01));
    // On the lattice both are flat to a hundredth of a spacing; the noise's own bumps stay.
    if (noise == 0.0) CHECK(rb.second - rb.first < 0.02 * sp);
    CHECK(rb.second - rb.first < 1.5 * (ra.second - ra.first) + 0.02 * sp);
  }
}

TEST_CASE("Taubin smoothing flattens a noisy resting block and keeps its volume and a ball's", "[surface]") {
  Scene scene = ball_scene();
  const double sp = scene.fluid.spacing, h = scene.h();
  // Particles moved by up to 0.1 spacing: bumps of 0.19 (round) and 0.22 (anisotropic) spacings.
  const auto ps = lattice_block({0.1, 0.1, 0.1}, 20, 10, 20, sp, 0.1);
  for (bool aniso : {false, true}) {
    scene.surface.anisotropic = aniso;
    const SurfaceMesh base = extract_surface(scene, ps);
    SurfaceMesh m = base;
    smooth_mesh(m, 30);
    const auto r0 = top_range(base, {0.1, 0.1}, {0.5, 0.5}, 0.25, h),
               r1 = top_range(m, {0.1, 0.1}, {0.5, 0.5}, 0.25, h);
    const MeshStats a = mesh_stats(base), b = mesh_stats(m);
    INFO((aniso ? "anisotropic" : "round")
         << ": bumps " << (r0.second - r0.first) / sp << " -> " << (r1.second - r1.first) / sp << " spacings, volume "
         << a.volume << " -> " << b.volume);
    CHECK(b.closed());
    CHECK(b.volume == Approx(a.volume).epsilon(0.01));
    CHECK(r1.second - r1.first < 0.75 * (r0.second - r0.first));
    // The same vertices and triangles, every normal a unit vector out of the liquid's top.
    CHECK(m.positions.size() == base.positions.size());
    CHECK(m.triangles == base.triangles);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      CHECK(glm::length(m.normals[v]) == Approx(1.0).epsilon(1e-9));
      if (m.positions[v].y > 0.29 && glm::length(glm::dvec2(m.positions[v].x, m.positions[v].z) - 0.3) < 0.1)
        CHECK(m.normals[v].y > 0.8);
    }
  }
  // A ball's volume within 1% after 30 iterations (Taubin's filter does not shrink it).
  scene.surface.anisotropic = false;
  const SurfaceMesh ball_mesh = extract_surface(scene, ball({0.3, 0.3, 0.3}, 8.0 * sp, sp));
  SurfaceMesh m = ball_mesh;
  smooth_mesh(m, 30);
  CHECK(mesh_stats(m).volume == Approx(mesh_stats(ball_mesh).volume).epsilon(0.01));
  // No iterations: the mesh as it was, bit for bit.
  SurfaceMesh same = ball_mesh;
  smooth_mesh(same, 0);
  CHECK(same.positions == ball_mesh.positions);
  CHECK(same.normals == ball_mesh.normals);
}

TEST_CASE("Taubin smoothing keeps the vertices of an open border in place", "[surface]") {
  // A block cut by the grid's border (a scene whose liquid reaches past the domain): the open
  // edge's vertices stay where marching cubes put them.
  Scene scene = ball_scene();
  const double sp = scene.fluid.spacing;
  std::vector<Particle> ps = lattice_block({-0.06, 0.1, 0.1}, 12, 6, 12, sp, 0.05);
  SurfaceMesh m = extract_surface(scene, ps);
  REQUIRE_FALSE(mesh_stats(m).closed());
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const glm::uvec3& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<std::uint32_t> border;
  for (const auto& [e, n] : uses)
    if (n == 1) border.push_back(e.first), border.push_back(e.second);
  REQUIRE_FALSE(border.empty());
  const SurfaceMesh before = m;
  smooth_mesh(m, 10);
  for (std::uint32_t v : border) CHECK(m.positions[v] == before.positions[v]);
  std::size_t moved = 0;
  for (std::size_t v = 0; v < m.positions.size(); ++v) moved += m.positions[v] != before.positions[v];
  CHECK(moved > m.positions.size() / 2);
}
