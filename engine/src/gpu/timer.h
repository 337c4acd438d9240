// Named GPU timer scopes over one timestamp query pool per frame slot.
#pragma once

#include <array>
#include <vector>

#include "gpu/device.h"

namespace lightshafts::gpu {

class GpuTimer {
 public:
  enum Scope : uint32_t { Surface, Decomposition, Raster, Composite, Frame, kScopeCount };

  GpuTimer() = default;
  GpuTimer(const DeviceRef& dev, uint32_t slots, float timestampPeriodNs, uint32_t validBits);

  void reset(VkCommandBuffer cmd, uint32_t slot);
  void begin(VkCommandBuffer cmd, uint32_t slot, Scope s) { write(cmd, slot, 2 * s, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT); }
  void end(VkCommandBuffer cmd, uint32_t slot, Scope s) { write(cmd, slot, 2 * s + 1, VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT); }
  // Milliseconds per scope; false if the results are not (yet) available.
  bool read(uint32_t slot, std::array<double, kScopeCount>& ms) const;

 private:
  void write(VkCommandBuffer cmd, uint32_t slot, uint32_t query, VkPipelineStageFlags2 stage);
  const DeviceRef* dev_ = nullptr;
  std::vector<OwnedQueryPool> pools_;
  std::vector<bool> used_;
  double periodMs_ = 1e-6;
  uint64_t mask_ = ~0ull;
};

}  // namespace lightshafts::gpu
