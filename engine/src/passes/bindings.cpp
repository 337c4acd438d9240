#include "passes/bindings.h"

#include <map>

#include "interface.h"

namespace lightshafts::passes {

PassBindings::PassBindings(const gpu::DeviceRef& dev, std::span<const BindingUse> uses, uint32_t slots,
                           std::optional<VkPushConstantRange> push)
    : dev_(&dev), uses_(uses.begin(), uses.end()), slots_(slots) {
  const auto& fn = *dev.fn;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  if (!uses_.empty()) {  // a pass without descriptors (vertex input only) gets an empty layout
    std::vector<VkDescriptorSetLayoutBinding> b;
    std::map<VkDescriptorType, uint32_t> perType;
    for (const BindingUse& u : uses_) {
      b.push_back({u.binding, u.type, 1, u.stages, nullptr});
      perType[u.type] += slots;
    }
    VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    lci.bindingCount = uint32_t(b.size());
    lci.pBindings = b.data();
    gpu::check(fn.vkCreateDescriptorSetLayout(dev.device, &lci, dev.allocator, &setLayout), "vkCreateDescriptorSetLayout");
    setLayout_ = gpu::OwnedDescriptorSetLayout(dev, setLayout);

    std::vector<VkDescriptorPoolSize> sizes;
    for (const auto& [type, count] : perType) sizes.push_back({type, count});
    VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pci.maxSets = slots;
    pci.poolSizeCount = uint32_t(sizes.size());
    pci.pPoolSizes = sizes.data();
    VkDescriptorPool pool;
    gpu::check(fn.vkCreateDescriptorPool(dev.device, &pci, dev.allocator, &pool), "vkCreateDescriptorPool");
    pool_ = gpu::OwnedDescriptorPool(dev, pool);
    for (Slot& s : slots_) {
      VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      ai.descriptorPool = pool;
      ai.descriptorSetCount = 1;
      ai.pSetLayouts = &setLayout;
      gpu::check(fn.vkAllocateDescriptorSets(dev.device, &ai, &s.set), "vkAllocateDescriptorSets");
    }
  }
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = setLayout ? 1 : 0;
  plci.pSetLayouts = &setLayout;
  plci.pushConstantRangeCount = push ? 1 : 0;
  plci.pPushConstantRanges = push ? &*push : nullptr;
  VkPipelineLayout pl;
  gpu::check(fn.vkCreatePipelineLayout(dev.device, &plci, dev.allocator, &pl), "vkCreatePipelineLayout");
  pipelineLayout_ = gpu::OwnedPipelineLayout(dev, pl);
}

namespace {
VkBuffer bufferAt(const FrameResources& res, uint32_t binding) {
  switch (binding) {
    case gpu::kBindingFrame: return res.frame;
    case gpu::kBindingSurface: return res.surface;
    case gpu::kBindingCounts: return res.counts;
    case gpu::kBindingVertices: return res.vertices;
    case gpu::kBindingCounters: return res.counters;
    case gpu::kBindingLodVolumes: return res.lodVolumes;
    case gpu::kBindingLodBlocks: return res.lodBlocks;
    case gpu::kBindingLodScale: return res.lodScale;
    case gpu::kBindingObjectTriangles: return res.objectTriangles;
    case gpu::kBindingOccluderTiles: return res.occluderTiles;
    case gpu::kBindingRowTiles: return res.rowTiles;
    case gpu::kBindingRowStencil: return res.rowStencil;
    default: return VK_NULL_HANDLE;
  }
}
}  // namespace

void PassBindings::update(uint32_t slotIndex, const FrameResources& res) {
  if (uses_.empty()) return;
  Slot& slot = slots_[slotIndex];
  // Buffers are replaced only by the renderer, which changes `version`; the image bindings are
  // written every frame: a host may destroy its depth view and get the same handle value back for
  // a new image (the headless context does, every frame), and a descriptor of the freed one must
  // not survive.
  const bool buffers = slot.buffersVersion != res.version;
  std::vector<VkDescriptorBufferInfo> infos;
  infos.reserve(uses_.size());  // stable addresses for the writes below
  std::vector<VkWriteDescriptorSet> writes;
  for (const BindingUse& u : uses_) {
    const bool image = u.type == VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER || u.type == VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    if (!image && !buffers) continue;
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = slot.set;
    w.dstBinding = u.binding;
    w.descriptorCount = 1;
    w.descriptorType = u.type;
    if (image) {
      w.pImageInfo = u.binding == gpu::kBindingOccluders   ? &res.occluders
                     : u.binding == gpu::kBindingShaftRows ? &res.shaftRows
                     : u.binding == gpu::kBindingRowFlags  ? &res.rowFlags
                                                           : &res.depth;
    } else {
      infos.push_back({bufferAt(res, u.binding), 0, VK_WHOLE_SIZE});
      w.pBufferInfo = &infos.back();
    }
    writes.push_back(w);
  }
  if (!writes.empty()) dev_->fn->vkUpdateDescriptorSets(dev_->device, uint32_t(writes.size()), writes.data(), 0, nullptr);
  slot.buffersVersion = res.version;
}

void PassBindings::bind(VkCommandBuffer cmd, VkPipelineBindPoint point, uint32_t slotIndex) const {
  if (uses_.empty()) return;
  dev_->fn->vkCmdBindDescriptorSets(cmd, point, pipelineLayout_.get(), 0, 1, &slots_[slotIndex].set, 0, nullptr);
}

}  // namespace lightshafts::passes
