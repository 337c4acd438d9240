// Fault injection for the Vulkan calls the renderer and the headless context make (issue: faults a
// host meets; docs/reliability.md). A vkGetInstanceProcAddr interposer: the functions below are
// wrapped, and the N-th call among them (counted from arm()) fails with the VkResult a driver
// returns for it; after a simulated device loss every call that can report it returns
// VK_ERROR_DEVICE_LOST. Plus host allocation callbacks that return null at the N-th allocation.
// One process-wide injector (the tests drive one device at a time).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>

namespace lightshafts::testing {

class FaultInjector {
 public:
  static FaultInjector& get();
  // Pass to ContextOptions::interposeProcAddr: wraps the loader's entry point.
  static PFN_vkGetInstanceProcAddr interpose(PFN_vkGetInstanceProcAddr real);

  // Fail the n-th (0-based) injectable call from now; -1: count only.
  void arm(int64_t n);
  void disarm() { failAt_ = -1; }
  int64_t calls() const { return calls_; }        // injectable calls since arm()
  const std::string& injected() const { return injected_; }  // the call that was failed, or empty
  VkResult injectedResult() const { return injectedResult_; }

  // Device loss: from the n-th (0-based) vkQueueSubmit / vkGetQueryPoolResults after armDeviceLoss(),
  // those calls and vkWaitForFences, vkDeviceWaitIdle, vkQueueWaitIdle return VK_ERROR_DEVICE_LOST.
  enum class LossAt { Submit, QueryRead };
  void armDeviceLoss(LossAt at, int64_t n);
  void restoreDevice() { lost_ = false; lossAt_ = -1; }
  bool deviceLost() const { return lost_; }

  // Called by the wrappers.
  bool shouldFail(const char* name, VkResult result);
  bool lose(LossAt at);

 private:
  int64_t failAt_ = -1, calls_ = 0;
  std::string injected_;
  VkResult injectedResult_ = VK_SUCCESS;
  bool lost_ = false;
  LossAt lossKind_ = LossAt::Submit;
  int64_t lossAt_ = -1, lossCalls_ = 0;
};

// Host allocation callbacks (DeviceInfo::allocator) that fail (return null) at the n-th allocation
// or reallocation from arm(); they count live allocations so a test can check that everything
// allocated was freed.
class FailingAllocator {
 public:
  FailingAllocator();
  const VkAllocationCallbacks* callbacks() const { return &cb_; }
  void arm(int64_t n) { failAt_ = n, calls_ = 0, failed_ = false; }
  void disarm() { failAt_ = -1; }
  int64_t calls() const { return calls_; }
  bool failed() const { return failed_; }
  int64_t live() const { return live_; }

 private:
  static void* VKAPI_CALL allocate(void* user, size_t size, size_t alignment, VkSystemAllocationScope);
  static void* VKAPI_CALL reallocate(void* user, void* original, size_t size, size_t alignment, VkSystemAllocationScope);
  static void VKAPI_CALL release(void* user, void* memory);
  bool next();
  VkAllocationCallbacks cb_{};
  int64_t failAt_ = -1, calls_ = 0, live_ = 0;
  bool failed_ = false;
};

}  // namespace lightshafts::testing
