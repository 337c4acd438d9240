#include "gpu/timer.h"

namespace lightshafts::gpu {

GpuTimer::GpuTimer(const DeviceRef& dev, uint32_t slots, float timestampPeriodNs, uint32_t validBits)
    : dev_(&dev), used_(slots, false), periodMs_(double(timestampPeriodNs) * 1e-6),
      mask_(validBits >= 64 ? ~0ull : ((1ull << validBits) - 1)) {
  for (uint32_t i = 0; i < slots; ++i) {
    VkQueryPoolCreateInfo ci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    ci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    ci.queryCount = 2 * kScopeCount;
    VkQueryPool pool;
    check(dev.fn->vkCreateQueryPool(dev.device, &ci, dev.allocator, &pool), "vkCreateQueryPool");
    pools_.emplace_back(dev, pool);
  }
}

void GpuTimer::reset(VkCommandBuffer cmd, uint32_t slot) {
  dev_->fn->vkCmdResetQueryPool(cmd, pools_[slot].get(), 0, 2 * kScopeCount);
  used_[slot] = true;
}

void GpuTimer::write(VkCommandBuffer cmd, uint32_t slot, uint32_t query, VkPipelineStageFlags2 stage) {
  dev_->fn->vkCmdWriteTimestamp2(cmd, stage, pools_[slot].get(), query);
}

bool GpuTimer::read(uint32_t slot, std::array<double, kScopeCount>& ms) const {
  if (!used_[slot]) return false;
  uint64_t data[2 * kScopeCount][2];
  VkResult r = dev_->fn->vkGetQueryPoolResults(dev_->device, pools_[slot].get(), 0, 2 * kScopeCount, sizeof(data), data,
                                               2 * sizeof(uint64_t),
                                               VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
  if (r != VK_SUCCESS && r != VK_NOT_READY) check(r, "vkGetQueryPoolResults");
  for (uint32_t s = 0; s < kScopeCount; ++s) {
    if (!data[2 * s][1] || !data[2 * s + 1][1]) return false;
    const uint64_t a = data[2 * s][0] & mask_, b = data[2 * s + 1][0] & mask_;
    ms[s] = double((b - a) & mask_) * periodMs_;
  }
  return true;
}

}  // namespace lightshafts::gpu
