#include "tonemap_pass.h"

#include <utility>

#include "view_spv/tonemap_frag.h"
#include "view_spv/tonemap_vert.h"

namespace lightshafts::view {

namespace {
struct Push {  // tonemap.frag's push-constant block
  float scale[2];  // radiance size / target size
  float exposure;
  uint32_t encodeSrgb;
};
static_assert(sizeof(Push) == 16);
}  // namespace

TonemapPass::TonemapPass(const WindowHost& host, uint32_t slots) : host_(host) {
  const gpu::HostFunctions& vk = host.vk();
  const VkDevice device = host.device();
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  gpu::check(vk.vkCreateSampler(device, &sci, nullptr, &sampler_), "vkCreateSampler");
  VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, &sampler_};
  VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  lci.bindingCount = 1;
  lci.pBindings = &b;
  gpu::check(vk.vkCreateDescriptorSetLayout(device, &lci, nullptr, &setLayout_), "vkCreateDescriptorSetLayout");
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, slots};
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.maxSets = slots;
  pci.poolSizeCount = 1;
  pci.pPoolSizes = &size;
  gpu::check(vk.vkCreateDescriptorPool(device, &pci, nullptr, &pool_), "vkCreateDescriptorPool");
  sets_.resize(slots);
  for (VkDescriptorSet& set : sets_) {
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &setLayout_;
    gpu::check(vk.vkAllocateDescriptorSets(device, &ai, &set), "vkAllocateDescriptorSets");
  }
  VkPushConstantRange pc{VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push)};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &setLayout_;
  plci.pushConstantRangeCount = 1;
  plci.pPushConstantRanges = &pc;
  gpu::check(vk.vkCreatePipelineLayout(device, &plci, nullptr, &layout_), "vkCreatePipelineLayout");
}

TonemapPass::~TonemapPass() {
  const gpu::HostFunctions& vk = host_.vk();
  const VkDevice device = host_.device();
  if (pipeline_) vk.vkDestroyPipeline(device, pipeline_, nullptr);
  if (layout_) vk.vkDestroyPipelineLayout(device, layout_, nullptr);
  if (pool_) vk.vkDestroyDescriptorPool(device, pool_, nullptr);
  if (setLayout_) vk.vkDestroyDescriptorSetLayout(device, setLayout_, nullptr);
  if (sampler_) vk.vkDestroySampler(device, sampler_, nullptr);
}

void TonemapPass::setTargetFormat(VkFormat format) {
  if (format == format_ && pipeline_) return;
  const gpu::HostFunctions& vk = host_.vk();
  const VkDevice device = host_.device();
  if (pipeline_) vk.vkDestroyPipeline(device, pipeline_, nullptr);
  pipeline_ = VK_NULL_HANDLE;

  VkShaderModule modules[2]{};
  const std::pair<const uint32_t*, size_t> code[2] = {{kTonemapVertSpv, sizeof kTonemapVertSpv}, {kTonemapFragSpv, sizeof kTonemapFragSpv}};
  for (int i = 0; i < 2; ++i) {
    VkShaderModuleCreateInfo mci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    mci.codeSize = code[i].second;
    mci.pCode = code[i].first;
    gpu::check(vk.vkCreateShaderModule(device, &mci, nullptr, &modules[i]), "vkCreateShaderModule");
  }
  VkPipelineShaderStageCreateInfo stages[2]{};
  for (int i = 0; i < 2; ++i) {
    stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[i].stage = i == 0 ? VK_SHADER_STAGE_VERTEX_BIT : VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[i].module = modules[i];
    stages[i].pName = "main";
  }
  VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vps{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vps.viewportCount = 1;
  vps.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineColorBlendAttachmentState att{};
  att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1;
  cb.pAttachments = &att;
  const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  ds.dynamicStateCount = 2;
  ds.pDynamicStates = dyn;
  VkPipelineRenderingCreateInfo rci{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rci.colorAttachmentCount = 1;
  rci.pColorAttachmentFormats = &format;
  VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rci};
  gci.stageCount = 2;
  gci.pStages = stages;
  gci.pVertexInputState = &vin;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vps;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.pColorBlendState = &cb;
  gci.pDynamicState = &ds;
  gci.layout = layout_;
  const VkResult r = vk.vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, nullptr, &pipeline_);
  for (VkShaderModule m : modules) vk.vkDestroyShaderModule(device, m, nullptr);
  gpu::check(r, "vkCreateGraphicsPipelines (tonemap)");
  format_ = format;
}

void TonemapPass::bindRadiance(uint32_t slot, VkImageView radiance) {
  VkDescriptorImageInfo ii{sampler_, radiance, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = sets_.at(slot);
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.pImageInfo = &ii;
  host_.vk().vkUpdateDescriptorSets(host_.device(), 1, &w, 0, nullptr);
}

void TonemapPass::record(VkCommandBuffer cmd, uint32_t slot, VkExtent2D target, VkExtent2D radiance, double exposure,
                         bool encodeSrgb) const {
  const gpu::HostFunctions& vk = host_.vk();
  const VkViewport vp{0, 0, float(target.width), float(target.height), 0, 1};
  const VkRect2D sc{{0, 0}, target};
  vk.vkCmdSetViewport(cmd, 0, 1, &vp);
  vk.vkCmdSetScissor(cmd, 0, 1, &sc);
  vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &sets_.at(slot), 0, nullptr);
  const Push push{{float(radiance.width) / float(target.width), float(radiance.height) / float(target.height)}, float(exposure),
                  encodeSrgb ? 1u : 0u};
  vk.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
  vk.vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace lightshafts::view
