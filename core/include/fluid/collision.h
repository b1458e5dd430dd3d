// collision.h - collision of a moving particle with the height map (docs/method.md §2), in double:
// the CPU reference's terrain pass, mirrored step for step by shaders_hlsl/terrain_collision.hlsl.
#pragma once

#include "fluid/scene.h"
#include "fluid/state.h"
#include "fluid/terrain.h"

#include <glm/vec3.hpp>

namespace fluid {

struct TerrainCollision {
  double step = 0.0;       // longest horizontal distance between linear-search samples, m
  double tolerance = 0.0;  // bisection stops when its interval is shorter, m
  double eps = 0.0;        // corrected particles are put this far above the surface, m
  double c = 1.0;          // the paper's collision coefficient in [1, 2]
  Box domain;              // the result is kept inside it in x and z
};

// Height of x above the map (negative: below), less `contact`: the collision surface is the map
// raised by half the lift eps (see shaders_hlsl/terrain.hlsli for why).
double terrain_clearance(const HeightField& f, const glm::dvec3& x, double contact = 0.0);

// The crossing of A -> B (A above the map, B below) that a particle moving from A meets first:
// a linear search with samples at most `step` apart horizontally (along the segment that is
// step / cos(angle to the horizontal): long steps for steep motion, short ones for grazing
// motion) finds the first straddling pair, then bisection narrows it to `tolerance`. Returns
// the pair's above-side point C.
glm::dvec3 find_crossing(const HeightField& f, const glm::dvec3& a, const glm::dvec3& b, double step, double tolerance,
                         double contact = 0.0);

// Bisection between A and B alone (no linear search): what the paper warns against, for tests.
glm::dvec3 bisect_crossing(const HeightField& f, const glm::dvec3& a, const glm::dvec3& b, double tolerance,
                           double contact = 0.0);

// The whole response for a particle that moved from `a` to p.position: nothing if it ends above
// the map; else D = B + c ((C - B) . n) n, v' = v - c (v . n) n (when v . n < 0) with n the
// normal at C, then kept in the domain in x and z and lifted above the surface if still below.
// A particle already below at `a` goes straight up. Returns whether it was corrected.
bool collide_with_terrain(const HeightField& f, const TerrainCollision& k, const glm::dvec3& a, Particle& p);

}  // namespace fluid
