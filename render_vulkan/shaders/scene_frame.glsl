// scene_frame.glsl - what every 3D draw of the scene renderer shares (render_vulkan/src/
// scene_draw.cpp): the push constants (struct FramePush), the lighting set (struct Lighting, the
// water's depth map seen from the light, the ground's heights), and the final colour encoding.
layout(push_constant) uniform Frame {
  mat4 view_proj;  // positions -> Vulkan clip space
  vec4 eye;        // xyz: camera position; w: particle radius, m
  vec4 right;      // xyz: camera right (unit); w: 1 / the speed at the top of the colour ramp
  vec4 up;         // xyz: camera up (unit); w: 1 when positions are world coordinates (the
                   // simulation's buffers), 0 when relative to the domain's centre
  vec4 light;      // xyz: unit direction towards the light; w: the water's draw (0 the faces
                   // towards the camera, 1 those away from it, seen through an open side)
} frame;

layout(set = 0, binding = 0) uniform Lighting {
  mat4 shadow_proj;    // relative position -> the water's depth map from the light (clip space)
  vec4 origin;         // xyz: the domain's centre (world); w: the depth map's depth range, m
  vec4 ground_grid;    // xy: the ground grid's first node (relative x, z); zw: cells per metre
  uvec4 ground_nodes;  // xy: nodes along x and z
} lighting;
layout(set = 0, binding = 1) uniform sampler2D water_depth;  // from the light, 1 where no water
layout(set = 0, binding = 2, std430) readonly buffer Ground {
  float heights[];  // relative y of the ground's nodes, x fastest
} ground;

// A shaded point relative to the domain's centre, from what the vertex shader passed on.
vec3 relative(vec3 p) { return p - frame.up.w * lighting.origin.xyz; }

// The ground's height (relative) under a relative point: bilinear between the drawn grid's
// nodes, the edge's height beyond the grid.
float ground_height(vec3 rel) {
  vec2 n = vec2(lighting.ground_nodes.xy) - 1.0;
  vec2 g = clamp((rel.xz - lighting.ground_grid.xy) * lighting.ground_grid.zw, vec2(0.0), n);
  ivec2 i = min(ivec2(g), ivec2(n) - 1);
  vec2 f = g - vec2(i);
  int nx = int(lighting.ground_nodes.x);
  int a = i.x + nx * i.y;
  float h0 = mix(ground.heights[a], ground.heights[a + 1], f.x);
  float h1 = mix(ground.heights[a + nx], ground.heights[a + nx + 1], f.x);
  return mix(h0, h1, f.y);
}

// Light reaches a point through the water above it (towards the light) as exp(-k t), t the
// length from the first water surface: the liquid's shadow, soft (3 x 3 texels).
const float kLightAbsorption = 9.0;  // 1/m
float light_through_water(vec3 rel) {
  vec4 c = lighting.shadow_proj * vec4(rel, 1.0);
  vec2 uv = c.xy * 0.5 + 0.5;
  vec2 texel = 1.0 / vec2(textureSize(water_depth, 0));
  float lit = 0.0;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) {
      float first = texture(water_depth, uv + vec2(i, j) * texel).r;
      float t = max(c.z - first, 0.0) * lighting.origin.w - 0.004;  // 4 mm against self-shadowing
      lit += exp(-kLightAbsorption * max(t, 0.0));
    }
  return lit / 9.0;
}

// Lighting is computed in linear colour; the targets are UNORM, so encode for display here.
vec4 display(vec3 linear) { return vec4(pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0); }

const vec3 kSky = vec3(0.55, 0.66, 0.80);  // what the water reflects at grazing angles
