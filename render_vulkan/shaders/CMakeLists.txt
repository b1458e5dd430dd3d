# Graphics-pipeline shaders (looked up by file stem, not by ShaderId): the height-map render and
# the scene renderer (render_vulkan/src/scene_draw.cpp). Stems must be unique across stages.
fluid_embed_spirv(
  TARGET fluid_shaders_render
  FUNCTION render_spirv
  BY_NAME
  SOURCES height_map.vert
          mesh.vert ground.frag water.frag box_lines.vert box_edge.frag sprite.vert sprite_ball.frag
          sprite_device.vert overlay.vert overlay_fill.frag shadow.vert)
