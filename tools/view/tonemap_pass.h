// The viewer's tonemap pass: a full-screen triangle that reads a frame slot's RGBA32F radiance
// target (texelFetch, nearest-neighbour upscale) and writes the tone-mapped colour into the
// swapchain image (tonemap.frag: the curve of the tools' PNG output). Owns its sampler, layouts,
// descriptor sets (one per frame slot) and pipeline.
#pragma once

#include <vector>

#include "vk_host.h"

namespace lightshafts::view {

class TonemapPass {
 public:
  TonemapPass(const WindowHost& host, uint32_t slots);
  ~TonemapPass();
  TonemapPass(const TonemapPass&) = delete;
  TonemapPass& operator=(const TonemapPass&) = delete;

  // Builds the pipeline for the swapchain format (again only when it changed).
  void setTargetFormat(VkFormat format);
  // Points slot's descriptor at a radiance view (in SHADER_READ_ONLY_OPTIMAL when drawn).
  void bindRadiance(uint32_t slot, VkImageView radiance);
  // Inside a dynamic-rendering scope on the swapchain image: one full-screen draw.
  void record(VkCommandBuffer cmd, uint32_t slot, VkExtent2D target, VkExtent2D radiance, double exposure, bool encodeSrgb) const;

 private:
  const WindowHost& host_;
  VkSampler sampler_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
};

}  // namespace lightshafts::view
