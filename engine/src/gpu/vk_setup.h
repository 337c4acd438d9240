// A host's Vulkan set-up, shared by the headless context (engine/src/context) and lightshafts-view
// (tools/view/vk_host): the instance with the validation layer and its debug messenger, the choice
// of a physical device and queue family, and a device with what the renderer needs. With
// vk_functions.h (HostFunctions), device.h (buffers, images, errors) and requirements.h it is the
// internal target lightshafts_vk_setup (engine/CMakeLists.txt), never installed.
//
// Environment: LIGHTSHAFTS_VALIDATION=1 turns validation on, =sync adds synchronization validation;
// LIGHTSHAFTS_DEVICE=<name substring or index> picks the device when the host names none.
// Failures throw std::runtime_error (VulkanError where a call failed) with one sentence.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "gpu/device.h"
#include "gpu/vk_functions.h"

namespace lightshafts::gpu {

// What the debug messenger reports: errors and validation warnings are counted and the last one
// kept; each is printed to stderr ("[vulkan error] ...") unless `quiet`, and passed to `onMessage`.
class ValidationLog {
 public:
  bool quiet = false;
  std::function<void(const std::string&)> onMessage;

  uint32_t count() const { return count_.load(); }
  std::string last() const;
  void report(bool error, const char* message);

 private:
  std::atomic<uint32_t> count_{0};
  mutable std::mutex mutex_;
  std::string last_;
};

struct InstanceOptions {
  PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;  // the loader's, or an interposer
  const char* applicationName = "lightshafts";
  bool validation = false;                 // also LIGHTSHAFTS_VALIDATION=1
  bool synchronizationValidation = false;  // also LIGHTSHAFTS_VALIDATION=sync
  std::vector<const char*> extensions;     // the host's own (e.g. GLFW's surface extensions)
  ValidationLog* log = nullptr;            // receives the messenger's reports; must outlive the instance
};

struct Instance {
  VkInstance handle = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;  // with validation
  bool validation = false;
};

// Loads fn's global and instance-level functions (the surface group where VK_KHR_surface is among
// the extensions). Fills `out` as it goes, so that destroyInstance releases what was made when it
// throws. The messenger also covers instance creation.
void createInstance(HostFunctions& fn, const InstanceOptions& options, Instance& out);
void destroyInstance(const HostFunctions& fn, Instance& instance);  // the messenger, then the instance

struct PhysicalDeviceChoice {
  VkPhysicalDevice handle = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;  // graphics + compute (+ present to `surface` where one was given)
  std::string name;
};

// The Vulkan 1.3 device matching `want` (a name substring or an index; empty: LIGHTSHAFTS_DEVICE,
// or any) that has a graphics+compute queue family (that can present to `surface`, if given);
// discrete GPUs first, then integrated, virtual, other. Throws naming every device there is.
PhysicalDeviceChoice pickPhysicalDevice(const HostFunctions& fn, VkInstance instance, const std::string& want,
                                        VkSurfaceKHR surface = VK_NULL_HANDLE);

struct Device {
  DeviceRef ref;  // device, physical device, memory properties, fn: for Buffer and Image
  VkQueue queue = VK_NULL_HANDLE;
  bool pipelineStatistics = false;  // pipelineStatisticsQuery is enabled (the device has it)
};

// A device with one queue of the chosen family, the Vulkan 1.3 features the renderer needs and
// `extensions`; loads fn's device-level functions (the swapchain group with VK_KHR_swapchain). Sets
// out.ref.device as soon as it exists: the caller destroys it (fn.vkDestroyDevice) also after a throw.
void createDevice(HostFunctions& fn, const PhysicalDeviceChoice& choice, const std::vector<const char*>& extensions, Device& out);

}  // namespace lightshafts::gpu
