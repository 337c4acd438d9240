#include "fault_injection.h"

#include <cstdlib>
#include <cstring>
#include <new>

namespace lightshafts::testing {

namespace {

PFN_vkGetInstanceProcAddr g_realGipa = nullptr;
PFN_vkGetDeviceProcAddr g_realGdpa = nullptr;

// One wrapped function: its name, the result a driver returns when it fails, the real entry point.
struct Entry {
  const char* name;
  VkResult failure;  // VK_SUCCESS: not injectable (device-loss only)
  PFN_vkVoidFunction real = nullptr;
  PFN_vkVoidFunction wrapper = nullptr;
};

// The failing call's outputs must be what a driver leaves: null handles for pipelines.
template <class... A>
void clearOutputs(A...) {}
inline void clearOutputs(VkDevice, VkPipelineCache, uint32_t n, const VkComputePipelineCreateInfo*, const VkAllocationCallbacks*,
                         VkPipeline* out) {
  for (uint32_t i = 0; i < n; ++i) out[i] = VK_NULL_HANDLE;
}
inline void clearOutputs(VkDevice, VkPipelineCache, uint32_t n, const VkGraphicsPipelineCreateInfo*, const VkAllocationCallbacks*,
                         VkPipeline* out) {
  for (uint32_t i = 0; i < n; ++i) out[i] = VK_NULL_HANDLE;
}

template <int Id, class... A>
VKAPI_ATTR VkResult VKAPI_CALL injectable(A... a);

template <int Id, class... A>
VKAPI_ATTR VkResult VKAPI_CALL lossAware(A... a);

// Ids: the injectable calls first, then the ones that only report device loss.
enum : int {
  kAllocateMemory, kBindBufferMemory, kBindImageMemory, kMapMemory, kCreateBuffer, kCreateImage, kCreateImageView,
  kCreateSampler, kCreateShaderModule, kCreatePipelineLayout, kCreateDescriptorSetLayout, kCreateComputePipelines,
  kCreateGraphicsPipelines, kCreateDescriptorPool, kAllocateDescriptorSets, kCreateQueryPool,
  kQueueSubmit, kGetQueryPoolResults, kWaitForFences, kDeviceWaitIdle, kQueueWaitIdle, kCount
};

Entry g_entries[kCount] = {
    {"vkAllocateMemory", VK_ERROR_OUT_OF_DEVICE_MEMORY},
    {"vkBindBufferMemory", VK_ERROR_OUT_OF_DEVICE_MEMORY},
    {"vkBindImageMemory", VK_ERROR_OUT_OF_DEVICE_MEMORY},
    {"vkMapMemory", VK_ERROR_MEMORY_MAP_FAILED},
    {"vkCreateBuffer", VK_ERROR_OUT_OF_DEVICE_MEMORY},
    {"vkCreateImage", VK_ERROR_OUT_OF_DEVICE_MEMORY},
    {"vkCreateImageView", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreateSampler", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreateShaderModule", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreatePipelineLayout", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreateDescriptorSetLayout", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreateComputePipelines", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreateGraphicsPipelines", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkCreateDescriptorPool", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkAllocateDescriptorSets", VK_ERROR_OUT_OF_POOL_MEMORY},
    {"vkCreateQueryPool", VK_ERROR_OUT_OF_HOST_MEMORY},
    {"vkQueueSubmit", VK_SUCCESS},
    {"vkGetQueryPoolResults", VK_SUCCESS},
    {"vkWaitForFences", VK_SUCCESS},
    {"vkDeviceWaitIdle", VK_SUCCESS},
    {"vkQueueWaitIdle", VK_SUCCESS},
};

template <int Id, class... A>
VKAPI_ATTR VkResult VKAPI_CALL injectable(A... a) {
  const Entry& e = g_entries[Id];
  if (FaultInjector::get().shouldFail(e.name, e.failure)) {
    clearOutputs(a...);
    return e.failure;
  }
  return reinterpret_cast<VkResult(VKAPI_PTR*)(A...)>(e.real)(a...);
}

template <int Id, class... A>
VKAPI_ATTR VkResult VKAPI_CALL lossAware(A... a) {
  FaultInjector& f = FaultInjector::get();
  if (Id == kQueueSubmit && f.lose(FaultInjector::LossAt::Submit)) return VK_ERROR_DEVICE_LOST;
  if (Id == kGetQueryPoolResults && f.lose(FaultInjector::LossAt::QueryRead)) return VK_ERROR_DEVICE_LOST;
  if (f.deviceLost()) return VK_ERROR_DEVICE_LOST;
  return reinterpret_cast<VkResult(VKAPI_PTR*)(A...)>(g_entries[Id].real)(a...);
}

template <int Id, class... A>
PFN_vkVoidFunction makeInjectable(VkResult(VKAPI_PTR*)(A...)) {
  return reinterpret_cast<PFN_vkVoidFunction>(&injectable<Id, A...>);
}
template <int Id, class... A>
PFN_vkVoidFunction makeLossAware(VkResult(VKAPI_PTR*)(A...)) {
  return reinterpret_cast<PFN_vkVoidFunction>(&lossAware<Id, A...>);
}

void initWrappers() {
  static bool done = false;
  if (done) return;
  done = true;
#define LIGHTSHAFTS_INJECT(id, fn) g_entries[id].wrapper = makeInjectable<id>(PFN_##fn{});
#define LIGHTSHAFTS_LOSS(id, fn) g_entries[id].wrapper = makeLossAware<id>(PFN_##fn{});
  LIGHTSHAFTS_INJECT(kAllocateMemory, vkAllocateMemory)
  LIGHTSHAFTS_INJECT(kBindBufferMemory, vkBindBufferMemory)
  LIGHTSHAFTS_INJECT(kBindImageMemory, vkBindImageMemory)
  LIGHTSHAFTS_INJECT(kMapMemory, vkMapMemory)
  LIGHTSHAFTS_INJECT(kCreateBuffer, vkCreateBuffer)
  LIGHTSHAFTS_INJECT(kCreateImage, vkCreateImage)
  LIGHTSHAFTS_INJECT(kCreateImageView, vkCreateImageView)
  LIGHTSHAFTS_INJECT(kCreateSampler, vkCreateSampler)
  LIGHTSHAFTS_INJECT(kCreateShaderModule, vkCreateShaderModule)
  LIGHTSHAFTS_INJECT(kCreatePipelineLayout, vkCreatePipelineLayout)
  LIGHTSHAFTS_INJECT(kCreateDescriptorSetLayout, vkCreateDescriptorSetLayout)
  LIGHTSHAFTS_INJECT(kCreateComputePipelines, vkCreateComputePipelines)
  LIGHTSHAFTS_INJECT(kCreateGraphicsPipelines, vkCreateGraphicsPipelines)
  LIGHTSHAFTS_INJECT(kCreateDescriptorPool, vkCreateDescriptorPool)
  LIGHTSHAFTS_INJECT(kAllocateDescriptorSets, vkAllocateDescriptorSets)
  LIGHTSHAFTS_INJECT(kCreateQueryPool, vkCreateQueryPool)
  LIGHTSHAFTS_LOSS(kQueueSubmit, vkQueueSubmit)
  LIGHTSHAFTS_LOSS(kGetQueryPoolResults, vkGetQueryPoolResults)
  LIGHTSHAFTS_LOSS(kWaitForFences, vkWaitForFences)
  LIGHTSHAFTS_LOSS(kDeviceWaitIdle, vkDeviceWaitIdle)
  LIGHTSHAFTS_LOSS(kQueueWaitIdle, vkQueueWaitIdle)
#undef LIGHTSHAFTS_INJECT
#undef LIGHTSHAFTS_LOSS
}

PFN_vkVoidFunction wrapped(const char* name, PFN_vkVoidFunction real) {
  if (!real) return real;
  for (Entry& e : g_entries) {
    if (std::strcmp(e.name, name) == 0) {
      e.real = real;  // one device at a time: the latest device's entry point
      return e.wrapper;
    }
  }
  return real;
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL faultyGetDeviceProcAddr(VkDevice device, const char* name) {
  if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&faultyGetDeviceProcAddr);
  return wrapped(name, g_realGdpa(device, name));
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL faultyGetInstanceProcAddr(VkInstance instance, const char* name) {
  if (std::strcmp(name, "vkGetInstanceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&faultyGetInstanceProcAddr);
  if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) {
    g_realGdpa = reinterpret_cast<PFN_vkGetDeviceProcAddr>(g_realGipa(instance, name));
    return g_realGdpa ? reinterpret_cast<PFN_vkVoidFunction>(&faultyGetDeviceProcAddr) : nullptr;
  }
  return g_realGipa(instance, name);
}

}  // namespace

FaultInjector& FaultInjector::get() {
  static FaultInjector f;
  return f;
}

PFN_vkGetInstanceProcAddr FaultInjector::interpose(PFN_vkGetInstanceProcAddr real) {
  initWrappers();
  g_realGipa = real;
  return &faultyGetInstanceProcAddr;
}

void FaultInjector::arm(int64_t n) {
  failAt_ = n;
  calls_ = 0;
  injected_.clear();
  injectedResult_ = VK_SUCCESS;
}

bool FaultInjector::shouldFail(const char* name, VkResult result) {
  const int64_t k = calls_++;
  if (k != failAt_) return false;
  injected_ = name;
  injectedResult_ = result;
  return true;
}

void FaultInjector::armDeviceLoss(LossAt at, int64_t n) {
  lost_ = false;
  lossKind_ = at;
  lossAt_ = n;
  lossCalls_ = 0;
}

bool FaultInjector::lose(LossAt at) {
  if (lost_) return true;
  if (lossAt_ < 0 || at != lossKind_) return false;
  if (lossCalls_++ != lossAt_) return false;
  lost_ = true;
  return true;
}

FailingAllocator::FailingAllocator() {
  cb_.pUserData = this;
  cb_.pfnAllocation = &FailingAllocator::allocate;
  cb_.pfnReallocation = &FailingAllocator::reallocate;
  cb_.pfnFree = &FailingAllocator::release;
}

bool FailingAllocator::next() {
  const int64_t k = calls_++;
  if (k != failAt_) return true;
  failed_ = true;
  return false;
}

// Size-prefixed blocks: the header keeps the pointer aligned to `alignment` (a power of two <= 4096).
namespace {
constexpr size_t kHeader = 64;
void* alignedBlock(size_t size, size_t alignment) {
  alignment = alignment < 16 ? 16 : alignment;
  const size_t header = alignment > kHeader ? alignment : kHeader;
  void* base = nullptr;
  if (posix_memalign(&base, alignment < kHeader ? kHeader : alignment, size + header) != 0) return nullptr;
  char* p = static_cast<char*>(base) + header;
  reinterpret_cast<size_t*>(p)[-1] = size;
  reinterpret_cast<size_t*>(p)[-2] = header;
  return p;
}
size_t blockSize(void* p) { return reinterpret_cast<size_t*>(p)[-1]; }
void freeBlock(void* p) { std::free(static_cast<char*>(p) - reinterpret_cast<size_t*>(p)[-2]); }
}  // namespace

void* VKAPI_CALL FailingAllocator::allocate(void* user, size_t size, size_t alignment, VkSystemAllocationScope) {
  auto* self = static_cast<FailingAllocator*>(user);
  if (!self->next()) return nullptr;
  void* p = alignedBlock(size, alignment);
  if (p) ++self->live_;
  return p;
}

void* VKAPI_CALL FailingAllocator::reallocate(void* user, void* original, size_t size, size_t alignment,
                                              VkSystemAllocationScope scope) {
  auto* self = static_cast<FailingAllocator*>(user);
  if (!original) return allocate(user, size, alignment, scope);
  if (size == 0) {
    release(user, original);
    return nullptr;
  }
  if (!self->next()) return nullptr;
  void* p = alignedBlock(size, alignment);
  if (!p) return nullptr;
  const size_t old = blockSize(original);
  std::memcpy(p, original, old < size ? old : size);
  freeBlock(original);
  return p;
}

void VKAPI_CALL FailingAllocator::release(void* user, void* memory) {
  if (!memory) return;
  --static_cast<FailingAllocator*>(user)->live_;
  freeBlock(memory);
}

}  // namespace lightshafts::testing
