#include "frame/surface_lod_buffers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "lightshafts/surface.h"

namespace lightshafts::frame {

namespace {
constexpr VkBufferUsageFlags kUsage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
// render.lod_pixels counts pixels of the image, or of a 480-line image where the image is
// smaller: a thumbnail draws the volumes of the standard frame, so its light is the big image's
// (a 48 x 32 image of steep waves lost 14 % of its mean at 16 of its own pixels).
constexpr double kLodMinLines = 480.0;
// With receivers (a floor, objects, the host's surfaces through its irradiance output) the budget
// is at most this many pixels: a receiver shows the refraction field's caustic pattern directly,
// not averaged along a view ray through hundreds of volumes (the floor-caustics view of
// docs/accuracy.md: 8 pixels add 1.0 % relative RMSE against full detail, 16 add 17 %; 4 coarsen nothing there).
constexpr double kFloorLodPixels = 4.0;

lod::GridLodInput lodInput(const Scene& scene, uint32_t height, bool hostReceives) {
  const SurfaceModel model(scene);
  lod::GridLodInput in;
  in.n = scene.surface.resolution;
  in.size = scene.surface.size;
  in.centerX = scene.surface.center[0];
  in.centerY = scene.surface.center[1];
  in.maxWaveHeight = model.maxHeight();
  in.eye = scene.camera.position;
  in.refraction = refractSunlight({0, 0, 1}, model.toSun(), scene.water.ior).direction;
  in.pixelsPerRadian = std::max(double(height), kLodMinLines) / (2.0 * std::tan(0.5 * scene.camera.fovYDeg * kPi / 180.0));
  const bool receivers = scene.floor || !scene.objects.empty() || hostReceives;
  in.maxCellPixels = receivers ? std::min(scene.render.lodPixels, kFloorLodPixels) : scene.render.lodPixels;
  const Rgb c = scene.water.extinction();
  // Receivers show the beams' irradiance itself, caustics at full contrast wherever they lie: their
  // cap holds at every distance (render.lod_attenuation applies to the shafts alone).
  in.attenuation = receivers ? 0.0 : scene.render.lodAttenuation * std::min({c[0], c[1], c[2]});
  return in;
}

bool sameInput(const lod::GridLodInput& a, const lod::GridLodInput& b) {
  return a.n == b.n && a.size == b.size && a.centerX == b.centerX && a.centerY == b.centerY && a.maxWaveHeight == b.maxWaveHeight &&
         a.eye == b.eye && a.refraction == b.refraction && a.pixelsPerRadian == b.pixelsPerRadian && a.maxCellPixels == b.maxCellPixels && a.attenuation == b.attenuation;
}

// Grows `buf` to hold `bytes` (the slot is idle: the old buffer can go now); true if replaced.
bool fit(const gpu::DeviceRef& dev, gpu::Buffer& buf, VkDeviceSize bytes, const char* name) {
  if (buf && buf.size() >= bytes) return false;
  VkDeviceSize size = buf ? buf.size() : 16;
  while (size < bytes) size *= 2;
  buf = gpu::Buffer(dev, size, kUsage, gpu::MemoryKind::HostVisible, name);
  return true;
}
}  // namespace

SurfaceLodBuffers::SurfaceLodBuffers(const gpu::DeviceRef& dev, uint32_t slots) : dev_(dev), slots_(slots) {
  for (Slot& s : slots_) {  // bound even when unused: one element each
    fit(dev_, s.volumes, sizeof(gpu::LodVolumeGpu), "lod volumes");
    fit(dev_, s.blocks, sizeof(gpu::LodBlockGpu), "lod blocks");
  }
  scale_ = std::make_shared<gpu::Buffer>(dev_, sizeof(float), kUsage, gpu::MemoryKind::DeviceLocal, "lod flux scales");
}

FrameLod SurfaceLodBuffers::prepare(const Scene& scene, bool enabled, bool hostReceives, uint32_t slotIndex, uint32_t height,
                                    uint64_t sceneVersion, const Retire& retire) {
  FrameLod out;
  const uint32_t n = scene.surface.resolution;
  out.volumes = 2 * (n - 1) * (n - 1);
  if (!enabled) return out;
  const lod::GridLodInput in = lodInput(scene, height, hostReceives);
  if (sceneVersion != sceneVersion_ || !sameInput(in, input_)) {
    lod_ = lod::buildGridLod(in);
    input_ = in;
    sceneVersion_ = sceneVersion;
    ++stamp_;
  }
  if (lod_.empty()) return out;
  Slot& slot = slots_[slotIndex];
  out.replaced |= fit(dev_, slot.volumes, lod_.volumes.size() * sizeof(gpu::LodVolumeGpu), "lod volumes");
  out.replaced |= fit(dev_, slot.blocks, std::max<size_t>(lod_.blocks.size(), 1) * sizeof(gpu::LodBlockGpu), "lod blocks");
  if (out.replaced || slot.stamp != stamp_) {
    std::memcpy(slot.volumes.mapped(), lod_.volumes.data(), lod_.volumes.size() * sizeof(gpu::LodVolumeGpu));
    std::memcpy(slot.blocks.mapped(), lod_.blocks.data(), lod_.blocks.size() * sizeof(gpu::LodBlockGpu));
    slot.stamp = stamp_;
  }
  const VkDeviceSize scaleBytes = std::max<size_t>(lod_.blocks.size(), 1) * sizeof(float);
  if (scale_->size() < scaleBytes) {  // earlier frames may still read the old one
    VkDeviceSize size = scale_->size();
    while (size < scaleBytes) size *= 2;
    retire(std::exchange(scale_, std::make_shared<gpu::Buffer>(dev_, size, kUsage, gpu::MemoryKind::DeviceLocal, "lod flux scales")));
    out.replaced = true;
  }
  out.indexed = true;
  out.volumes = uint32_t(lod_.volumes.size());
  out.blocks = uint32_t(lod_.blocks.size());
  return out;
}

}  // namespace lightshafts::frame
