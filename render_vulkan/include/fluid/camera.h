// camera.h - the perspective camera pictures of a scene are taken with: where it stands, and the
// matrices that take world points to Vulkan's clip space. No graphics-API type.
#pragma once

#include "fluid/scene.h"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace fluid {

struct Camera {
  glm::dvec3 position{0.0};
  glm::dvec3 target{0.0};
  double fov_deg = 45.0;  // vertical
};

// Looking from the front-right and above (+x, +y, +z of the domain's centre) at the domain, as
// close as it can be (but outside the box's bounding sphere) while all eight corners of the box
// stay inside the middle 90% of an image of `aspect` (width / height) pixels, with the box's
// picture centred (the target is the domain's centre moved across the view to centre it). Throws std::invalid_argument
// for an empty box, a fov outside (0, 180) or a non-positive aspect.
Camera default_camera(const Box& domain, double fov_deg, double aspect);

// The scene's render.camera, or default_camera of its domain at its fov and picture size.
Camera scene_camera(const Scene& scene);

// The unit direction towards the sun that lights a picture taken by `camera`: from above (at
// about 55 degrees' elevation) and over the camera's right shoulder, so that the faces the
// camera sees are lit and the shadows fall away from it, to the left.
glm::dvec3 camera_light(const Camera& camera);

// World -> view (right-handed, looking down -z, y up). The up direction is +y, or +z when the
// camera looks straight up or down.
glm::dmat4 view_matrix(const Camera& camera);

// View -> Vulkan clip space: x right, y down in the image, depth 0 at `near` to 1 at `far`.
glm::dmat4 projection_matrix(const Camera& camera, double aspect, double near, double far);

// Near and far planes that hold the whole domain (its bounding sphere) with float depth to spare.
struct ClipRange {
  double near = 0.0, far = 0.0;
};
ClipRange clip_range(const Camera& camera, const Box& domain);

// Pixel coordinates (x right, y down, origin at the image's top-left corner) and depth in [0, 1]
// of a world point; z < 0 or > 1 outside the clip range, and w <= 0 (returned) behind the camera.
struct Projected {
  double x = 0.0, y = 0.0, depth = 0.0, w = 0.0;
};
Projected project(const Camera& camera, const Box& domain, double width, double height, const glm::dvec3& p);

}  // namespace fluid
