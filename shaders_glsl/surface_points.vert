#version 450
// The paper's route to the surface (docs/method.md §3), vertex stage: one point per corner of the
// marked bricks (an indirect draw of SurfaceCounts::draw); the geometry stage does the rest.
layout(location = 0) flat out uint v_item;

void main() {
  v_item = uint(gl_VertexIndex);
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
