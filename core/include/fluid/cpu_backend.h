// cpu_backend.h - the double-precision CPU reference of every pass: the ground truth.
#pragma once

#include "fluid/backend.h"

#include <chrono>

namespace fluid {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(Plan plan);

  std::string name() const override { return "cpu"; }
  std::string device_name() const override;
  const Plan& plan() const override { return plan_; }
  void set_state(const State& state) override;
  State get_state() override { return state_; }
  Snapshot snapshot() override;
  std::vector<double> warm_starts() override;
  void emit(const std::vector<Particle>& fresh) override;
  void run_passes(std::size_t begin, std::size_t end) override;
  StepScalars step() override;
  void set_dt_cap(double seconds) override;
  SurfaceMesh extract_surface() override;
  std::vector<PassTiming> pass_timings() const override { return timings_; }
  void reset_timings() override;

  // The reference also answers the neighbour question directly, for tests.
  std::uint32_t cell_index(const glm::dvec3& x) const;
  glm::ivec3 cell_coords(const glm::dvec3& x) const;  // cell_index's (x, y, z)

 private:
  void run_pass(const PassDesc& pass);
  void grid_clear();
  void grid_count();
  void scan_local();
  void scan_blocks();
  void scan_add();
  void grid_scatter();
  void grid_order();
  void density();
  void record_neighbours(std::uint32_t i);  // sorted[i]'s neighbour masks and count (interop.h)
  void boundary_pressure();
  void particle_normals();
  void forces();
  void timestep();
  void integrate();
  void wall_collision();
  void terrain_collision();
  // DFSPH (dfsph_*.hlsl)
  void dfsph_factor();
  // 0 / 3: the density / divergence solve's accelerations, 1: the divergence solve's end, 2: the integration
  void dfsph_accel(int variant);
  void dfsph_update(bool divergence);
  void dfsph_check(bool divergence);
  void dfsph_density_init();
  void dfsph_boundary(bool divergence);
  double divergence_dt() const;
  gpu::SolveState solve() const;             // the running DFSPH solve's loop (State::solve)
  void set_solve(const gpu::SolveState& s);  // the last step's dt, or dt_max before the first (dfsph.hlsli)
  // f(j) for each liquid neighbour j != i of sorted[i] (within h), g(b) for each boundary sample
  // within h (the shaders' for_pairs, dfsph_pairs.hlsli)
  template <class F, class G>
  void for_pairs(std::uint32_t i, F&& f, G&& g) const;
  // f(j) alone (FLUID_PAIRS_LIQUID_ONLY: the boundary's share from dfsph_boundary_grad)
  template <class F>
  void for_liquid_pairs(std::uint32_t i, F&& f) const;

  template <class F>
  void for_cells(const glm::dvec3& x, F&& f) const;  // the (up to) 27 cells around x
  template <class F>
  void for_neighbours(const glm::dvec3& x, F&& f) const;
  template <class F>
  void for_boundary(const glm::dvec3& x, F&& f) const;  // the boundary samples in the 27 cells around x

  Plan plan_;
  State state_;
  double dt_cap_;  // set_dt_cap's, kDtMax until set

  std::vector<PassTiming> timings_;
};

}  // namespace fluid
