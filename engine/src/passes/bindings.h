// A pass's own descriptors: each pass declares the bindings of shaders/shared/interface.h its
// shaders use (binding, type, stages), and PassBindings builds from that declaration the pass's
// set layout, pipeline layout, a pool and one descriptor set per frame slot, and writes each
// declared binding by its number from the frame's resources. The renderer never writes a pass's
// descriptors by position, so renumbering a kBinding* changes nothing here (docs/architecture.md).
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "gpu/device.h"

namespace lightshafts::passes {

struct BindingUse {
  uint32_t binding;  // gpu::kBinding*
  VkDescriptorType type;
  VkShaderStageFlags stages;
};

// What the frame's bindings point at in one slot, by binding number (interface.h). `version`
// changes whenever a buffer is replaced (a handle value can be reused after a destroy).
struct FrameResources {
  VkBuffer frame = VK_NULL_HANDLE;     // kBindingFrame (per slot)
  VkBuffer surface = VK_NULL_HANDLE;   // kBindingSurface
  VkBuffer counts = VK_NULL_HANDLE;    // kBindingCounts
  VkBuffer vertices = VK_NULL_HANDLE;  // kBindingVertices
  VkBuffer counters = VK_NULL_HANDLE;  // kBindingCounters (per slot)
  VkBuffer lodVolumes = VK_NULL_HANDLE;  // kBindingLodVolumes (per slot)
  VkBuffer lodBlocks = VK_NULL_HANDLE;   // kBindingLodBlocks (per slot)
  VkBuffer lodScale = VK_NULL_HANDLE;    // kBindingLodScale
  VkBuffer objectTriangles = VK_NULL_HANDLE;  // kBindingObjectTriangles
  VkBuffer occluderTiles = VK_NULL_HANDLE;    // kBindingOccluderTiles (per slot)
  VkBuffer rowTiles = VK_NULL_HANDLE;         // kBindingRowTiles (per slot; a placeholder without refinement)
  VkBuffer rowStencil = VK_NULL_HANDLE;       // kBindingRowStencil (per slot; the same placeholder)
  uint64_t version = 0;
  VkDescriptorImageInfo depth{};       // kBindingDepth: the host's depth or the placeholder
  VkDescriptorImageInfo occluders{};   // kBindingOccluders: the host's occluder depth or the placeholder
  VkDescriptorImageInfo shaftRows{};   // kBindingShaftRows: the shafts drawn at a row step, or the placeholder
  VkDescriptorImageInfo rowFlags{};    // kBindingRowFlags: the row step's refinement marks (GENERAL), or the placeholder
};

class PassBindings {
 public:
  PassBindings() = default;
  PassBindings(const gpu::DeviceRef& dev, std::span<const BindingUse> uses, uint32_t slots,
               std::optional<VkPushConstantRange> push = std::nullopt);

  VkPipelineLayout layout() const { return pipelineLayout_.get(); }
  VkDescriptorSet set(uint32_t slot) const { return slots_[slot].set; }
  // Points the slot's set at `res`: the buffers when `res.version` changed since the slot's last
  // update, the depth images always (the slot must not be in flight).
  void update(uint32_t slot, const FrameResources& res);
  void bind(VkCommandBuffer cmd, VkPipelineBindPoint point, uint32_t slot) const;

 private:
  struct Slot {
    VkDescriptorSet set = VK_NULL_HANDLE;
    uint64_t buffersVersion = ~0ull;
  };
  const gpu::DeviceRef* dev_ = nullptr;
  std::vector<BindingUse> uses_;
  gpu::OwnedDescriptorSetLayout setLayout_;
  gpu::OwnedPipelineLayout pipelineLayout_;
  gpu::OwnedDescriptorPool pool_;
  std::vector<Slot> slots_;
};

}  // namespace lightshafts::passes
