// VK_LAYER_LIGHTSHAFTS_fault: a Vulkan layer for tests that simulates device loss in unmodified
// programs (lightshafts-render, -bench, -view; docs/reliability.md). Enabled through the loader:
//
//   VK_LAYER_PATH=<build>/tests/fault_layer VK_INSTANCE_LAYERS=VK_LAYER_LIGHTSHAFTS_fault \
//   LIGHTSHAFTS_FAULT_LAYER=device_lost_at_submit=N  lightshafts-render ...
//
// From the N-th (0-based) queue submission on, vkQueueSubmit(2), vkQueuePresentKHR,
// vkAcquireNextImageKHR, vkWaitForFences, vkGetFenceStatus, vkGetQueryPoolResults,
// vkDeviceWaitIdle and vkQueueWaitIdle return VK_ERROR_DEVICE_LOST without reaching the driver, as
// a lost device does. Nothing waits: the work the lost submission held never runs. One instance and
// one device per process (what the tools make).
#include <vulkan/vk_layer.h>
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

PFN_vkGetInstanceProcAddr g_nextGipa = nullptr;
PFN_vkGetDeviceProcAddr g_nextGdpa = nullptr;
std::atomic<long> g_submits{0};
std::atomic<bool> g_lost{false};
long g_loseAt = -1;

void readConfig() {
  const char* c = std::getenv("LIGHTSHAFTS_FAULT_LAYER");
  const char* key = "device_lost_at_submit=";
  if (c && std::strncmp(c, key, std::strlen(key)) == 0) g_loseAt = std::strtol(c + std::strlen(key), nullptr, 10);
}

bool lostNow(bool submitting) {
  if (g_lost) return true;
  if (submitting && g_loseAt >= 0 && g_submits.fetch_add(1) >= g_loseAt) {
    g_lost = true;
    std::fprintf(stderr, "[VK_LAYER_LIGHTSHAFTS_fault] simulating VK_ERROR_DEVICE_LOST from this submission on\n");
    return true;
  }
  return false;
}

template <class PFN>
PFN next(VkDevice d, const char* name) {
  return reinterpret_cast<PFN>(g_nextGdpa(d, name));
}

// The device-level entry points are looked up per call (cheap enough for a test layer, and correct
// for whichever device the call names).
VKAPI_ATTR VkResult VKAPI_CALL QueueSubmit(VkQueue q, uint32_t n, const VkSubmitInfo* s, VkFence f);
VKAPI_ATTR VkResult VKAPI_CALL QueueSubmit2(VkQueue q, uint32_t n, const VkSubmitInfo2* s, VkFence f);
VkDevice g_device = VK_NULL_HANDLE;

VKAPI_ATTR VkResult VKAPI_CALL QueueSubmit(VkQueue q, uint32_t n, const VkSubmitInfo* s, VkFence f) {
  if (lostNow(true)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkQueueSubmit>(g_device, "vkQueueSubmit")(q, n, s, f);
}
VKAPI_ATTR VkResult VKAPI_CALL QueueSubmit2(VkQueue q, uint32_t n, const VkSubmitInfo2* s, VkFence f) {
  if (lostNow(true)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkQueueSubmit2>(g_device, "vkQueueSubmit2")(q, n, s, f);
}
VKAPI_ATTR VkResult VKAPI_CALL QueuePresentKHR(VkQueue q, const VkPresentInfoKHR* p) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkQueuePresentKHR>(g_device, "vkQueuePresentKHR")(q, p);
}
VKAPI_ATTR VkResult VKAPI_CALL AcquireNextImageKHR(VkDevice d, VkSwapchainKHR s, uint64_t t, VkSemaphore sem, VkFence f, uint32_t* i) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkAcquireNextImageKHR>(d, "vkAcquireNextImageKHR")(d, s, t, sem, f, i);
}
VKAPI_ATTR VkResult VKAPI_CALL WaitForFences(VkDevice d, uint32_t n, const VkFence* f, VkBool32 all, uint64_t t) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkWaitForFences>(d, "vkWaitForFences")(d, n, f, all, t);
}
VKAPI_ATTR VkResult VKAPI_CALL GetFenceStatus(VkDevice d, VkFence f) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkGetFenceStatus>(d, "vkGetFenceStatus")(d, f);
}
VKAPI_ATTR VkResult VKAPI_CALL GetQueryPoolResults(VkDevice d, VkQueryPool p, uint32_t first, uint32_t count, size_t size,
                                                   void* data, VkDeviceSize stride, VkQueryResultFlags flags) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkGetQueryPoolResults>(d, "vkGetQueryPoolResults")(d, p, first, count, size, data, stride, flags);
}
VKAPI_ATTR VkResult VKAPI_CALL DeviceWaitIdle(VkDevice d) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkDeviceWaitIdle>(d, "vkDeviceWaitIdle")(d);
}
VKAPI_ATTR VkResult VKAPI_CALL QueueWaitIdle(VkQueue q) {
  if (lostNow(false)) return VK_ERROR_DEVICE_LOST;
  return next<PFN_vkQueueWaitIdle>(g_device, "vkQueueWaitIdle")(q);
}

PFN_vkVoidFunction intercepted(const char* name);

VKAPI_ATTR VkResult VKAPI_CALL CreateInstance(const VkInstanceCreateInfo* ci, const VkAllocationCallbacks* a, VkInstance* out) {
  auto* link = static_cast<const VkLayerInstanceCreateInfo*>(ci->pNext);
  while (link && !(link->sType == VK_STRUCTURE_TYPE_LOADER_INSTANCE_CREATE_INFO && link->function == VK_LAYER_LINK_INFO))
    link = static_cast<const VkLayerInstanceCreateInfo*>(link->pNext);
  if (!link) return VK_ERROR_INITIALIZATION_FAILED;
  g_nextGipa = link->u.pLayerInfo->pfnNextGetInstanceProcAddr;
  const_cast<VkLayerInstanceCreateInfo*>(link)->u.pLayerInfo = link->u.pLayerInfo->pNext;
  auto create = reinterpret_cast<PFN_vkCreateInstance>(g_nextGipa(VK_NULL_HANDLE, "vkCreateInstance"));
  readConfig();
  return create(ci, a, out);
}

VKAPI_ATTR VkResult VKAPI_CALL CreateDevice(VkPhysicalDevice pd, const VkDeviceCreateInfo* ci, const VkAllocationCallbacks* a,
                                            VkDevice* out) {
  auto* link = static_cast<const VkLayerDeviceCreateInfo*>(ci->pNext);
  while (link && !(link->sType == VK_STRUCTURE_TYPE_LOADER_DEVICE_CREATE_INFO && link->function == VK_LAYER_LINK_INFO))
    link = static_cast<const VkLayerDeviceCreateInfo*>(link->pNext);
  if (!link) return VK_ERROR_INITIALIZATION_FAILED;
  PFN_vkGetInstanceProcAddr gipa = link->u.pLayerInfo->pfnNextGetInstanceProcAddr;
  g_nextGdpa = link->u.pLayerInfo->pfnNextGetDeviceProcAddr;
  const_cast<VkLayerDeviceCreateInfo*>(link)->u.pLayerInfo = link->u.pLayerInfo->pNext;
  auto create = reinterpret_cast<PFN_vkCreateDevice>(gipa(VK_NULL_HANDLE, "vkCreateDevice"));
  const VkResult r = create(pd, ci, a, out);
  if (r == VK_SUCCESS) g_device = *out;
  return r;
}

}  // namespace

extern "C" {

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL lightshafts_fault_GetDeviceProcAddr(VkDevice d, const char* name) {
  if (PFN_vkVoidFunction f = intercepted(name)) return f;
  return g_nextGdpa ? g_nextGdpa(d, name) : nullptr;
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL lightshafts_fault_GetInstanceProcAddr(VkInstance i, const char* name) {
  if (std::strcmp(name, "vkCreateInstance") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&CreateInstance);
  if (std::strcmp(name, "vkCreateDevice") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&CreateDevice);
  if (std::strcmp(name, "vkGetInstanceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&lightshafts_fault_GetInstanceProcAddr);
  if (PFN_vkVoidFunction f = intercepted(name)) return f;
  return g_nextGipa ? g_nextGipa(i, name) : nullptr;
}

}  // extern "C"

namespace {
PFN_vkVoidFunction intercepted(const char* name) {
#define LIGHTSHAFTS_HOOK(fn, impl) \
  if (std::strcmp(name, #fn) == 0) return reinterpret_cast<PFN_vkVoidFunction>(&impl);
  LIGHTSHAFTS_HOOK(vkGetDeviceProcAddr, lightshafts_fault_GetDeviceProcAddr)
  LIGHTSHAFTS_HOOK(vkQueueSubmit, QueueSubmit)
  LIGHTSHAFTS_HOOK(vkQueueSubmit2, QueueSubmit2)
  LIGHTSHAFTS_HOOK(vkQueueSubmit2KHR, QueueSubmit2)
  LIGHTSHAFTS_HOOK(vkQueuePresentKHR, QueuePresentKHR)
  LIGHTSHAFTS_HOOK(vkAcquireNextImageKHR, AcquireNextImageKHR)
  LIGHTSHAFTS_HOOK(vkWaitForFences, WaitForFences)
  LIGHTSHAFTS_HOOK(vkGetFenceStatus, GetFenceStatus)
  LIGHTSHAFTS_HOOK(vkGetQueryPoolResults, GetQueryPoolResults)
  LIGHTSHAFTS_HOOK(vkDeviceWaitIdle, DeviceWaitIdle)
  LIGHTSHAFTS_HOOK(vkQueueWaitIdle, QueueWaitIdle)
#undef LIGHTSHAFTS_HOOK
  return nullptr;
}
}  // namespace
