// Shader modules and pipelines built from embedded SPIR-V, with specialization constants.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gpu/device.h"

namespace lightshafts::gpu {

struct SpecConstant {
  uint32_t id;
  uint32_t value;  // bool and uint constants are both 32-bit
};

OwnedShaderModule createShaderModule(const DeviceRef& dev, std::span<const uint32_t> spirv);

OwnedPipeline createComputePipeline(const DeviceRef& dev, VkPipelineCache cache, VkPipelineLayout layout,
                                    std::span<const uint32_t> spirv, const std::vector<SpecConstant>& spec);

struct GraphicsPipelineDesc {
  std::span<const uint32_t> vertexSpirv;
  std::span<const uint32_t> fragmentSpirv;
  std::vector<SpecConstant> spec;  // both stages (an id a stage does not declare is ignored)
  VkFormat colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  uint32_t colorAttachments = 1;  // all of colorFormat, all blended alike (2: the shafts with the host's irradiance output)
  bool additive = true;  // ONE + ONE on colour, alpha untouched
  // A stencil attachment of this format (VK_FORMAT_UNDEFINED: none): fragments pass where it holds
  // 1 (the row step's refining draw; nothing written to it).
  VkFormat stencilFormat = VK_FORMAT_UNDEFINED;
  // Optional vertex input (empty: vertex pulling from storage buffers).
  std::vector<VkVertexInputBindingDescription> vertexBindings;
  std::vector<VkVertexInputAttributeDescription> vertexAttributes;
};

// Vertex input as described (none by default), no depth, dynamic viewport/scissor, dynamic rendering.
OwnedPipeline createGraphicsPipeline(const DeviceRef& dev, VkPipelineCache cache, VkPipelineLayout layout,
                                     const GraphicsPipelineDesc& desc);

}  // namespace lightshafts::gpu
