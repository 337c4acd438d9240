// lightshafts: a standalone headless Vulkan context for the tools and the tests.
//
// It plays the part of a host engine: it owns an instance, a device and a queue, and drives the
// Renderer through the same public API an embedding engine uses (DeviceInfo + record()).
// Environment: LIGHTSHAFTS_VALIDATION=1 enables the Khronos validation layer with a messenger
// (tests always set it); LIGHTSHAFTS_DEVICE=<substring or index> picks a physical device.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lightshafts/image.h"
#include "lightshafts/renderer.h"

namespace lightshafts {

struct ContextOptions {
  bool validation = false;               // also enabled by LIGHTSHAFTS_VALIDATION=1
  bool synchronizationValidation = false;// also enabled by LIGHTSHAFTS_VALIDATION=sync
  std::string device;                    // substring of the device name or an index; also LIGHTSHAFTS_DEVICE
  bool quiet = false;                    // do not print validation messages to stderr
  // Accumulation target of render(): VK_FORMAT_R32G32B32A32_SFLOAT (default) or
  // VK_FORMAT_R16G16B16A16_SFLOAT (half precision; a speed/accuracy knob of the bench).
  VkFormat colorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  // Called for every validation error/warning, including those the layer reports while the context
  // is destroyed (e.g. objects never destroyed), so that a caller can count leaks after the fact.
  std::function<void(const std::string&)> onValidationMessage;
  // Optional: wraps the loader's vkGetInstanceProcAddr before anything is loaded through it; the
  // context and every renderer on its deviceInfo() then call through the wrapper (the fault-injection
  // tests interpose failing calls here: tests/support/fault_injection.h).
  PFN_vkGetInstanceProcAddr (*interposeProcAddr)(PFN_vkGetInstanceProcAddr loader) = nullptr;
};

// A depth buffer for render(), as a host engine would have drawn it (renderer.h: DepthTarget):
// `values` holds width x height depths in [0, 1] (row 0 at the top), uploaded into a D32_SFLOAT image.
struct HostDepth {
  std::vector<float> values;
  float zNear = 0.1f, zFar = 0.0f;
  bool reversed = false;
};

// An occluder depth map for render(), as a host would have drawn it with the renderer's
// occluderProjection() (renderer.h: OccluderDepth): width x height depths in [0, 1] (row 0 first),
// uploaded into a D32_SFLOAT image.
struct HostOccluders {
  uint32_t width = 0, height = 0;
  std::vector<float> values;
  std::array<float, 16> worldToClip{};
};

class HeadlessContext {
 public:
  // Throws std::runtime_error with one clear sentence (no Vulkan loader, no device, missing layer...).
  static std::unique_ptr<HeadlessContext> create(const ContextOptions& options = {});
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  // Colour format: ContextOptions::colorFormat; depth format D32_SFLOAT; pipeline statistics on
  // where the device has them.
  DeviceInfo deviceInfo(uint32_t framesInFlight = 1) const;
  const std::string& deviceName() const;
  std::string driverInfo() const;
  bool validationEnabled() const;
  uint32_t validationErrors() const;  // errors and warnings reported by the layer so far
  std::string lastValidationMessage() const;

  struct Frame {
    ImageRgb image;
    FrameStats stats;
    double wallMs = 0;  // CPU wall time around submit + wait
    int attempts = 1;   // > 1 when the first frame overflowed the sub-volume buffer
  };
  // Renders the renderer's current scene into a fresh float target (cleared to 0) and reads it back.
  // Re-renders when the sub-volume buffer overflowed (the renderer grows it). Throws on failure.
  // With `depth`, the frame is cut at that host depth (renderer.h: FrameInputs::depth); with
  // `occluders`, the host's occluders stop the light (FrameInputs::occluders).
  // With `irradiance`, the renderer's irradiance output (FrameInputs::irradiance; needs `depth`) is
  // read back into it.
  Frame render(Renderer& renderer, uint32_t width, uint32_t height, const HostDepth* depth = nullptr,
               const HostOccluders* occluders = nullptr, ImageRgb* irradiance = nullptr);
  // Reads back the renderer's GPU surface buffer (after render()): 12 floats per vertex of the grid
  // drawn (render.level_of_detail "auto" draws flat water on a coarser grid; "off": the scene's).
  std::vector<float> readSurface(const Renderer& renderer);

  struct Impl;

 private:
  explicit HeadlessContext(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lightshafts
