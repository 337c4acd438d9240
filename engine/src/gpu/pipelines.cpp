#include "gpu/pipelines.h"

namespace lightshafts::gpu {

namespace {

struct SpecInfo {
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> data;
  VkSpecializationInfo info{};
  explicit SpecInfo(const std::vector<SpecConstant>& spec) {
    for (size_t i = 0; i < spec.size(); ++i) {
      entries.push_back({spec[i].id, uint32_t(i * sizeof(uint32_t)), sizeof(uint32_t)});
      data.push_back(spec[i].value);
    }
    info.mapEntryCount = uint32_t(entries.size());
    info.pMapEntries = entries.data();
    info.dataSize = data.size() * sizeof(uint32_t);
    info.pData = data.data();
  }
  const VkSpecializationInfo* get() const { return entries.empty() ? nullptr : &info; }
};

}  // namespace

OwnedShaderModule createShaderModule(const DeviceRef& dev, std::span<const uint32_t> spirv) {
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = spirv.size_bytes();
  ci.pCode = spirv.data();
  VkShaderModule m;
  check(dev.fn->vkCreateShaderModule(dev.device, &ci, dev.allocator, &m), "vkCreateShaderModule");
  return OwnedShaderModule(dev, m);
}

OwnedPipeline createComputePipeline(const DeviceRef& dev, VkPipelineCache cache, VkPipelineLayout layout,
                                    std::span<const uint32_t> spirv, const std::vector<SpecConstant>& spec) {
  OwnedShaderModule module = createShaderModule(dev, spirv);
  SpecInfo si(spec);
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module.get();
  ci.stage.pName = "main";
  ci.stage.pSpecializationInfo = si.get();
  ci.layout = layout;
  VkPipeline p;
  check(dev.fn->vkCreateComputePipelines(dev.device, cache, 1, &ci, dev.allocator, &p), "vkCreateComputePipelines");
  return OwnedPipeline(dev, p);
}

OwnedPipeline createGraphicsPipeline(const DeviceRef& dev, VkPipelineCache cache, VkPipelineLayout layout,
                                     const GraphicsPipelineDesc& desc) {
  OwnedShaderModule vs = createShaderModule(dev, desc.vertexSpirv);
  OwnedShaderModule fs = createShaderModule(dev, desc.fragmentSpirv);
  SpecInfo si(desc.spec);
  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vs.get();
  stages[0].pName = "main";
  stages[0].pSpecializationInfo = si.get();
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = fs.get();
  stages[1].pName = "main";
  stages[1].pSpecializationInfo = si.get();

  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = uint32_t(desc.vertexBindings.size());
  vi.pVertexBindingDescriptions = desc.vertexBindings.data();
  vi.vertexAttributeDescriptionCount = uint32_t(desc.vertexAttributes.size());
  vi.pVertexAttributeDescriptions = desc.vertexAttributes.data();
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  if (desc.stencilFormat != VK_FORMAT_UNDEFINED) {
    ds.stencilTestEnable = VK_TRUE;
    ds.front = {VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, VK_COMPARE_OP_EQUAL, 0xff, 0, 1};
    ds.back = ds.front;
  }
  VkPipelineColorBlendAttachmentState att{};
  att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT;
  if (desc.additive) {
    att.blendEnable = VK_TRUE;
    att.srcColorBlendFactor = VK_BLEND_FACTOR_ONE;
    att.dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
    att.colorBlendOp = VK_BLEND_OP_ADD;
    att.srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
    att.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    att.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  const VkPipelineColorBlendAttachmentState atts[2] = {att, att};
  const VkFormat formats[2] = {desc.colorFormat, desc.colorFormat};
  if (desc.colorAttachments < 1 || desc.colorAttachments > 2) throw VulkanError("createGraphicsPipeline: 1 or 2 colour attachments", VK_ERROR_INITIALIZATION_FAILED);
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = desc.colorAttachments;
  cb.pAttachments = atts;
  const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dyn;
  VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  ri.colorAttachmentCount = desc.colorAttachments;
  ri.pColorAttachmentFormats = formats;
  ri.stencilAttachmentFormat = desc.stencilFormat;

  VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  ci.pNext = &ri;
  ci.stageCount = 2;
  ci.pStages = stages;
  ci.pVertexInputState = &vi;
  ci.pInputAssemblyState = &ia;
  ci.pViewportState = &vp;
  ci.pRasterizationState = &rs;
  ci.pMultisampleState = &ms;
  ci.pDepthStencilState = &ds;
  ci.pColorBlendState = &cb;
  ci.pDynamicState = &dy;
  ci.layout = layout;
  VkPipeline p;
  check(dev.fn->vkCreateGraphicsPipelines(dev.device, cache, 1, &ci, dev.allocator, &p), "vkCreateGraphicsPipelines");
  return OwnedPipeline(dev, p);
}

}  // namespace lightshafts::gpu
