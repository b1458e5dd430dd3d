// scene_frame.glsl - the push constants every 3D draw of the scene renderer shares
// (backend_vulkan/src/scene_draw.cpp, struct FramePush), and the final colour encoding.
layout(push_constant) uniform Frame {
  mat4 view_proj;  // world, relative to the domain's centre -> Vulkan clip space
  vec4 eye;        // xyz: camera position (relative); w: particle radius, m
  vec4 right;      // xyz: camera right (unit); w: 1 / the speed at the top of the colour ramp
  vec4 up;         // xyz: camera up (unit); w: unused
  vec4 light;      // xyz: unit direction towards the light; w: unused
} frame;

// Lighting is computed in linear colour; the targets are UNORM, so encode for display here.
vec4 display(vec3 linear) { return vec4(pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0); }

const vec3 kSky = vec3(0.55, 0.66, 0.80);  // what the water reflects at grazing angles
