// compare.h - how far one backend's buffers are from another's, buffer by buffer.
// Used by the cross-backend tests (with tolerances) and by the benchmark's report.
#pragma once

#include "fluid/plan.h"
#include "fluid/state.h"

#include <string>
#include <vector>

namespace fluid {

struct FieldDiff {
  std::string field;           // e.g. "density", "sorted.position"
  double max_abs = 0.0;        // largest |got - ref| over elements (for index fields: 0)
  double scale = 0.0;          // largest |ref|, to read max_abs against
  std::size_t mismatches = 0;  // index/count fields: elements that differ
  std::size_t count = 0;       // elements compared
  double relative() const { return scale > 0.0 ? max_abs / scale : max_abs; }
};

// Differences in the buffers that `pass` writes (its read-write bindings), got against ref.
// Particle arrays are matched element by element (same order), except "particles" after
// grid_count-dependent reordering, which callers can match by id with sort_by_id().
std::vector<FieldDiff> diff_pass_outputs(const PassDesc& pass, const State& ref, const State& got);

// Particle-array differences, particles matched by id.
std::vector<FieldDiff> diff_particles_by_id(const std::string& name, std::vector<Particle> ref,
                                            std::vector<Particle> got);

std::vector<Particle> sort_by_id(std::vector<Particle> v);

// Cells whose ranks are not exactly a permutation of 0..count-1 (a valid counting sort has none).
std::size_t invalid_rank_cells(const State& s);

}  // namespace fluid
