// input.h - the viewer's input: an orbit camera and the keys and mouse that drive it and the run.
#pragma once

#include "fluid/camera.h"

#include <glm/vec3.hpp>

struct GLFWwindow;

namespace fluid::view {

// Orbit camera around a target: yaw about +y, pitch above the horizon, distance.
struct Orbit {
  glm::dvec3 target{0.0};
  double yaw = 0.0, pitch = 0.0, distance = 1.0, fov_deg = 45.0;

  static Orbit from(const Camera& c);
  Camera camera() const;
};

// Input state, written by the GLFW callbacks.
struct Controls {
  Orbit orbit;
  bool paused = false, step_once = false, reset = false, quit = false;
  bool show_surface = true, show_particles = false, show_terrain = true;
  bool orbiting = false, panning = false;
  double last_x = 0.0, last_y = 0.0;
};

// Routes the window's keys, buttons, cursor and wheel into `controls` (which must outlive the
// window's use of it): left drag orbits, right drag pans, the wheel zooms; Space pauses, N steps
// once (paused), R resets, S / P / T toggle the surface, the particles and the terrain, Esc quits.
void attach_controls(GLFWwindow* window, Controls* controls);

}  // namespace fluid::view
