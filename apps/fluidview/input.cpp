// input.cpp - the viewer's orbit camera and its GLFW callbacks (input.h).
#include "input.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace fluid::view {

Orbit Orbit::from(const Camera& c) {
  Orbit o;
  o.target = c.target;
  const glm::dvec3 off = c.position - c.target;
  o.distance = glm::length(off);
  o.yaw = std::atan2(off.x, off.z);
  o.pitch = std::asin(std::clamp(off.y / o.distance, -1.0, 1.0));
  o.fov_deg = c.fov_deg;
  return o;
}

Camera Orbit::camera() const {
  const glm::dvec3 dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  return {target + distance * dir, target, fov_deg};
}

namespace {

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  switch (key) {
    case GLFW_KEY_SPACE: c->paused = !c->paused; break;
    case GLFW_KEY_N: c->step_once = c->paused; break;
    case GLFW_KEY_R: c->reset = true; break;
    case GLFW_KEY_S: c->show_surface = !c->show_surface; break;
    case GLFW_KEY_P: c->show_particles = !c->show_particles; break;
    case GLFW_KEY_T: c->show_terrain = !c->show_terrain; break;
    case GLFW_KEY_ESCAPE: c->quit = true; break;
    default: break;
  }
}

void on_button(GLFWwindow* w, int button, int action, int) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  glfwGetCursorPos(w, &c->last_x, &c->last_y);
  if (button == GLFW_MOUSE_BUTTON_LEFT) c->orbiting = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_RIGHT) c->panning = action == GLFW_PRESS;
}

void on_cursor(GLFWwindow* w, double x, double y) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  const double dx = x - c->last_x, dy = y - c->last_y;
  c->last_x = x, c->last_y = y;
  Orbit& o = c->orbit;
  if (c->orbiting) {
    o.yaw -= 0.008 * dx;
    o.pitch = std::clamp(o.pitch + 0.008 * dy, -1.5, 1.5);
  } else if (c->panning) {
    const Camera cam = o.camera();
    const glm::dvec3 forward = glm::normalize(cam.target - cam.position);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0.0, 1.0, 0.0)));
    const glm::dvec3 up = glm::cross(right, forward);
    o.target += 0.0015 * o.distance * (-dx * right + dy * up);
  }
}

void on_scroll(GLFWwindow* w, double, double dy) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  c->orbit.distance *= std::pow(0.9, dy);
}

}  // namespace

void attach_controls(GLFWwindow* window, Controls* controls) {
  glfwSetWindowUserPointer(window, controls);
  glfwSetKeyCallback(window, on_key);
  glfwSetMouseButtonCallback(window, on_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
}

}  // namespace fluid::view
