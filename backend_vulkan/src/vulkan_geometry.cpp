// vulkan_geometry.cpp - the Vulkan backend's geometry-shader route (Plan::surface_geometry): the
// surface passes up to the field, then points through a geometry stage, captured by transform
// feedback as a triangle soup, or rasterised and shaded into a picture.
#include "vulkan_backend_impl.h"

#include <cstring>

namespace fluid {

// The geometry-shader route: points in, triangles out to a transform-feedback buffer, nothing
// rasterised (a render pass without attachments).
void VulkanBackend::Impl::create_geometry_pipeline() {
  const PassDesc& pass = plan.surface_geometry;
  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (const auto& b : pass.bindings)
    lb.push_back({b.slot, descriptor_type(b), 1, VK_SHADER_STAGE_GEOMETRY_BIT, nullptr});
  VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  lci.bindingCount = static_cast<std::uint32_t>(lb.size());
  lci.pBindings = lb.data();
  VK_CHECK(vkCreateDescriptorSetLayout(device, &lci, alloc, &gs.set_layout));
  // The geometry stage's view_proj (the identity when captured).
  const VkPushConstantRange push{VK_SHADER_STAGE_GEOMETRY_BIT, 0, sizeof(glm::mat4)};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &gs.set_layout;
  plci.pushConstantRangeCount = 1;
  plci.pPushConstantRanges = &push;
  VK_CHECK(vkCreatePipelineLayout(device, &plci, alloc, &gs.layout));
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = descriptor_pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &gs.set_layout;
  VK_CHECK(vkAllocateDescriptorSets(device, &ai, &gs.set));
  for (const auto& b : pass.bindings) write_descriptor(gs.set, b);

  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  VkRenderPassCreateInfo rci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rci.subpassCount = 1;
  rci.pSubpasses = &sub;
  VK_CHECK(vkCreateRenderPass(device, &rci, alloc, &gs_pass));
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = gs_pass;
  fci.width = 1, fci.height = 1, fci.layers = 1;
  VK_CHECK(vkCreateFramebuffer(device, &fci, alloc, &gs_framebuffer));

  std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
  const ShaderId ids[2] = {ShaderId::SurfacePoints, pass.shader};
  const VkShaderStageFlagBits kinds[2] = {VK_SHADER_STAGE_VERTEX_BIT, VK_SHADER_STAGE_GEOMETRY_BIT};
  for (int i = 0; i < 2; ++i) {
    stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[i].stage = kinds[i];
    stages[i].module = module_for(ids[i]);
    stages[i].pName = "main";
  }
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
  const VkViewport viewport{0.0f, 0.0f, 1.0f, 1.0f, 0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {1, 1}};
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1, vp.pViewports = &viewport, vp.scissorCount = 1, vp.pScissors = &scissor;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.rasterizerDiscardEnable = VK_TRUE;
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gci.stageCount = 2;
  gci.pStages = stages.data();
  gci.pVertexInputState = &vi;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vp;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.layout = gs.layout;
  gci.renderPass = gs_pass;
  VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, alloc, &gs.pipeline));

  // Drawn: a colour and a depth attachment, the fragment stage, depth test, viewport per draw.
  std::array<VkAttachmentDescription, 2> att{};
  att[0].format = kDrawColour;
  att[0].samples = VK_SAMPLE_COUNT_1_BIT;
  att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  att[1] = att[0];
  VkFormatProperties fp{};
  vkGetPhysicalDeviceFormatProperties(physical, VK_FORMAT_D32_SFLOAT, &fp);
  if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)) draw_depth = VK_FORMAT_D16_UNORM;
  att[1].format = draw_depth;
  att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  const VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription drawn{};
  drawn.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  drawn.colorAttachmentCount = 1;
  drawn.pColorAttachments = &colour_ref;
  drawn.pDepthStencilAttachment = &depth_ref;
  VkRenderPassCreateInfo dci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  dci.attachmentCount = static_cast<std::uint32_t>(att.size());
  dci.pAttachments = att.data();
  dci.subpassCount = 1;
  dci.pSubpasses = &drawn;
  VK_CHECK(vkCreateRenderPass(device, &dci, alloc, &draw_pass));
  std::array<VkPipelineShaderStageCreateInfo, 3> draw_stages{stages[0], stages[1], {}};
  draw_stages[2] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  draw_stages[2].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  draw_stages[2].module = module_for(ShaderId::SurfaceShade);
  draw_stages[2].pName = "main";
  VkPipelineRasterizationStateCreateInfo drs = rs;
  drs.rasterizerDiscardEnable = VK_FALSE;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = VK_TRUE;
  depth.depthWriteEnable = VK_TRUE;
  depth.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask =
      VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1;
  cb.pAttachments = &blend;
  const std::array<VkDynamicState, 2> dynamic{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dyn{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dyn.dynamicStateCount = static_cast<std::uint32_t>(dynamic.size());
  dyn.pDynamicStates = dynamic.data();
  gci.stageCount = static_cast<std::uint32_t>(draw_stages.size());
  gci.pStages = draw_stages.data();
  gci.pRasterizationState = &drs;
  gci.pDepthStencilState = &depth;
  gci.pColorBlendState = &cb;
  gci.pDynamicState = &dyn;
  gci.renderPass = draw_pass;
  VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, alloc, &draw_pipeline));

  VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  qci.queryType = VK_QUERY_TYPE_TRANSFORM_FEEDBACK_STREAM_EXT;
  qci.queryCount = 1;
  VK_CHECK(vkCreateQueryPool(device, &qci, alloc, &xfb_query));
  timings.push_back({pass.name, 0.0, 0});
}

void VulkanBackend::Impl::grow_xfb(std::uint64_t vertices) {
  destroy(xfb);
  xfb = make_buffer(vertices * sizeof(gpu::SurfaceVertex),
                    VK_BUFFER_USAGE_TRANSFORM_FEEDBACK_BUFFER_BIT_EXT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, false,
                    "the geometry shader's vertex buffer");
  xfb_vertices = vertices;
  if (staging.size < xfb.size) {
    destroy(staging);
    staging = make_buffer(xfb.size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true,
                          "the staging buffer");
  }
}

// The surface passes up to the field, then the draw of points through the geometry stage,
// captured. Returns the triangles as a soup: vertices 3i, 3i + 1, 3i + 2 make triangle i.
SurfaceMesh VulkanBackend::Impl::surface_geometry_shader() {
  if (plan.surface_passes.empty())
    throw std::logic_error(
        "surface_geometry_shader: the plan has no surface passes (build it with PlanOptions::surface; through "
        "fluid::Simulation, SimulationOptions::surface or the scene's output.surface)");
  if (!gs_supported)
    throw VulkanError("the geometry-shader surface needs " + gs_missing + ", which the device '" +
                      std::string(props.deviceName) + "' does not offer");
  const std::size_t field_end = n_step_passes + plan.field_passes();
  if (xfb_vertices == 0) grow_xfb(3ull * mesh.triangles);
  const auto q = static_cast<std::uint32_t>(2 * lowered.size());
  std::array<std::uint64_t, 2> prims{};  // written, needed
  for (int attempt = 0; attempt < 2; ++attempt) {
    // The compute passes in a submission of their own: lavapipe's timestamps of compute passes
    // recorded before a draw in one command buffer read ~0.
    run_once([&](VkCommandBuffer cmd) {
      record_passes(cmd, n_step_passes, field_end);
      compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                      VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                      VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
    });
    collect_timings(n_step_passes, field_end);
    run_once([&](VkCommandBuffer cmd) {
      vkCmdResetQueryPool(cmd, xfb_query, 0, 1);
      if (queries) {
        vkCmdResetQueryPool(cmd, queries, q, 2);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q);
      }
      VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
      rbi.renderPass = gs_pass;
      rbi.framebuffer = gs_framebuffer;
      rbi.renderArea = {{0, 0}, {1, 1}};
      vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gs.pipeline);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gs.layout, 0, 1, &gs.set, 0, nullptr);
      const glm::mat4 identity(1.0f);
      vkCmdPushConstants(cmd, gs.layout, VK_SHADER_STAGE_GEOMETRY_BIT, 0, sizeof identity, &identity);
      const VkDeviceSize zero = 0, size = xfb.size;
      vkCmdBindTransformFeedbackBuffersEXT(cmd, 0, 1, &xfb.buffer, &zero, &size);
      vkCmdBeginQueryIndexedEXT(cmd, xfb_query, 0, 0, 0);
      vkCmdBeginTransformFeedbackEXT(cmd, 0, 0, nullptr, nullptr);
      vkCmdDrawIndirect(cmd, buf(ResourceId::SurfCounts).buffer, offsetof(gpu::SurfaceCounts, draw), 1,
                        sizeof(VkDrawIndirectCommand));
      vkCmdEndTransformFeedbackEXT(cmd, 0, 0, nullptr, nullptr);
      vkCmdEndQueryIndexedEXT(cmd, xfb_query, 0, 0);
      vkCmdEndRenderPass(cmd);
      if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q + 1);
      compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFORM_FEEDBACK_BIT_EXT, VK_ACCESS_TRANSFORM_FEEDBACK_WRITE_BIT_EXT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    });
    if (queries) collect_timing_at(q, timings.size() - 1);
    VK_CHECK(vkGetQueryPoolResults(device, xfb_query, 0, 1, sizeof prims, prims.data(), sizeof prims,
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    if (prims[1] <= prims[0]) break;
    grow_xfb(3 * (prims[1] + prims[1] / 4));  // too small: grow past what is needed, draw again
  }
  const std::uint64_t n = prims[0];
  std::vector<std::byte> bytes(n * 3 * sizeof(gpu::SurfaceVertex));
  if (!bytes.empty()) {
    run_once([&](VkCommandBuffer cmd) {
      VkBufferCopy region{0, 0, bytes.size()};
      vkCmdCopyBuffer(cmd, xfb.buffer, staging.buffer, 1, &region);
      compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                      VK_ACCESS_HOST_READ_BIT);
    });
    std::memcpy(bytes.data(), staging.mapped, bytes.size());
  }
  return unpack_surface_soup(bytes);
}

// The route drawn: the surface passes up to the field, then the points through the geometry
// stage, rasterised through the camera and shaded, into a width x height RGBA8 picture.
Image VulkanBackend::Impl::draw_surface_geometry_shader(const glm::dmat4& view_proj, std::uint32_t width,
                                                        std::uint32_t height, const std::array<float, 4>& background) {
  if (plan.surface_passes.empty())
    throw std::logic_error(
        "draw_surface_geometry_shader: the plan has no surface passes (build it with PlanOptions::surface; through "
        "fluid::Simulation, SimulationOptions::surface or the scene's output.surface)");
  if (!gs_supported)
    throw VulkanError("the geometry-shader surface needs " + gs_missing + ", which the device '" +
                      std::string(props.deviceName) + "' does not offer");
  if (width == 0 || height == 0 || width > props.limits.maxFramebufferWidth ||
      height > props.limits.maxFramebufferHeight)
    throw std::invalid_argument("draw_surface_geometry_shader: a picture of " + std::to_string(width) + " x " +
                                std::to_string(height) + " pixels; the device draws 1 to " +
                                std::to_string(props.limits.maxFramebufferWidth) + " x " +
                                std::to_string(props.limits.maxFramebufferHeight));
  const std::size_t field_end = n_step_passes + plan.field_passes();
  Target t{*this};
  const VkFormat formats[2] = {kDrawColour, draw_depth};
  const VkImageUsageFlags usages[2] = {VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                       VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT};
  const VkImageAspectFlags aspects[2] = {VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_ASPECT_DEPTH_BIT};
  for (int i = 0; i < 2; ++i)
    make_image(t.image[i], formats[i], width, height, usages[i], aspects[i],
               i == 0 ? "the draw's colour image" : "the draw's depth image");
  const VkImageView views[2] = {t.image[0].view, t.image[1].view};
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = draw_pass;
  fci.attachmentCount = 2;
  fci.pAttachments = views;
  fci.width = width, fci.height = height, fci.layers = 1;
  VK_CHECK(vkCreateFramebuffer(device, &fci, alloc, &t.framebuffer));
  const VkDeviceSize bytes = VkDeviceSize(width) * height * 4;
  t.readback = make_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, "the draw's readback buffer");

  run_once([&](VkCommandBuffer cmd) {
    record_passes(cmd, n_step_passes, field_end);
    compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                    VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
    std::array<VkClearValue, 2> clear{};
    for (int c = 0; c < 4; ++c) clear[0].color.float32[c] = background[c];
    clear[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = draw_pass;
    rbi.framebuffer = t.framebuffer;
    rbi.renderArea = {{0, 0}, {width, height}};
    rbi.clearValueCount = static_cast<std::uint32_t>(clear.size());
    rbi.pClearValues = clear.data();
    vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, draw_pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gs.layout, 0, 1, &gs.set, 0, nullptr);
    const VkViewport viewport{0.0f, 0.0f, float(width), float(height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, {width, height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    const glm::mat4 m(view_proj);
    vkCmdPushConstants(cmd, gs.layout, VK_SHADER_STAGE_GEOMETRY_BIT, 0, sizeof m, &m);
    vkCmdDrawIndirect(cmd, buf(ResourceId::SurfCounts).buffer, offsetof(gpu::SurfaceCounts, draw), 1,
                      sizeof(VkDrawIndirectCommand));
    vkCmdEndRenderPass(cmd);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    vkCmdCopyImageToBuffer(cmd, t.image[0].image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1, &region);
    compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                    VK_ACCESS_HOST_READ_BIT);
  });
  collect_timings(n_step_passes, field_end);
  Image img;
  img.width = width, img.height = height;
  img.rgba.resize(bytes);
  std::memcpy(img.rgba.data(), t.readback.mapped, bytes);
  return img;
}

}  // namespace fluid
