# Graphics-pipeline shaders (looked up by file stem, not by ShaderId): the height-map render.
fluid_embed_spirv(
  TARGET fluid_shaders_render
  FUNCTION render_spirv
  BY_NAME
  SOURCES height_map.vert)
