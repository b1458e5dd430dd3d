// height_render.h - a triangle mesh rendered from above into a height map on the GPU, as the
// paper does: an orthographic, depth-only draw with the Vulkan graphics pipeline. The CPU
// rasteriser fluid::rasterise_mesh (terrain.h) is its reference.
#pragma once

#include "fluid/terrain.h"
#include "fluid/vulkan_backend.h"

#include <glm/vec2.hpp>

#include <string>
#include <vector>

namespace fluid {

// The height map of `mesh` over [min, max] (x and z) at `resolution` texels: at each texel
// centre, min + texel * (i + 1/2, k + 1/2), the highest triangle over it (both windings), and
// `floor` where none is. Heights are clamped to [floor, top]; a device without depthClamp
// rejects vertices above `top`. Normals come from compute_normals.
//
// Makes its own instance and device (a graphics queue is needed). Throws NoVulkanDeviceError
// without a loader or device, DeviceCapacityError for a map larger than the device's images or
// memory, VulkanError for an unsupported depth format or a failed call, std::invalid_argument
// for a bad box, resolution, range or index. With options.validation the layer's messages are
// appended to *validation_messages (when given).
HeightField render_height_field_vulkan(const TriangleMesh& mesh, glm::dvec2 min, glm::dvec2 max, glm::uvec2 resolution,
                                       double floor, double top, const VulkanOptions& options = {},
                                       std::vector<std::string>* validation_messages = nullptr);

}  // namespace fluid
