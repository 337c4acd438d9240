#include "frame/frame_uniforms.h"

#include <algorithm>
#include <cmath>

#include "lightshafts/surface.h"
#include "math/vec3.h"

namespace lightshafts::frame {

namespace {
using math::cross;
using math::normalize;
using math::operator-;

glm::vec3 v3(const Vec3& v) { return {float(v[0]), float(v[1]), float(v[2])}; }
}  // namespace

gpu::FrameUniforms makeFrameUniforms(const Scene& scene, uint32_t width, uint32_t height, const DepthTarget* depth,
                                     uint32_t batchCapacity) {
  gpu::FrameUniforms u{};
  const Camera& cam = scene.camera;
  const Vec3 f = normalize(cam.lookAt - cam.position);
  const Vec3 r = normalize(cross(f, cam.up));
  const double tanY = std::tan(0.5 * cam.fovYDeg * kPi / 180.0);
  u.eye = v3(cam.position);
  u.tanHalfFovX = float(tanY * double(width) / double(height));
  u.right = v3(r);
  u.tanHalfFovY = float(tanY);
  u.up = v3(cross(r, f));
  u.maxDistance = float(scene.render.maxDistance);
  u.forward = v3(f);
  u.nearPlane = gpu::kNearPlane;
  const SurfaceModel model(scene);
  u.toSun = v3(model.toSun());
  u.sunRadiusInWater = float(model.sunRadiusInWater());
  u.sunIrradiance = v3(scene.sun.irradiance);
  u.ior = float(scene.water.ior);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = scene.water.absorption[k] + scene.water.scattering[k];
  u.extinction = v3(c);
  u.minExtinction = float(std::min({c[0], c[1], c[2]}));
  u.scattering = v3(scene.water.scattering);
  u.hgG = float(scene.water.phase == PhaseModel::Isotropic ? 0.0 : scene.water.g);
  u.ambient = v3(scene.water.ambient);
  u.truncationBudget = float(std::log(1.0 / scene.render.tolerance));
  u.sky = v3(scene.sky.radiance);
  u.maxWaveHeight = float(model.maxHeight());
  u.viewport = {float(width), float(height)};
  u.invViewport = {1.0f / float(width), 1.0f / float(height)};
  const Surface& sf = scene.surface;
  u.surfaceSize = float(sf.size);
  u.surfaceCenterX = float(sf.center[0]);
  u.surfaceCenterY = float(sf.center[1]);
  u.gridStep = float(sf.size / double(sf.resolution - 1));
  u.gridN = sf.resolution;
  u.waveCount = uint32_t(std::min<size_t>(sf.waves.size(), gpu::kMaxWaves));  // == size: limits() is tied to kMaxWaves
  u.volumeCount = 2 * (sf.resolution - 1) * (sf.resolution - 1);
  u.batchCapacity = batchCapacity;
  u.minPieces = std::max<uint32_t>(scene.render.segments, 1);
  u.splitFoci = scene.render.splitFoci ? 1u : 0u;
  u.foldPreimages = scene.render.foldPreimages ? 1u : 0u;
  u.shapeTolerance = float(scene.render.shapeTolerance);
  u.focusTolerance = float(scene.render.focusTolerance);
  if (depth) {
    // Host depth d -> view depth z = b / (d - a) (renderer.h: DepthTarget).
    const double n = depth->zNear, fz = depth->zFar;
    double a = fz > 0.0 ? fz / (fz - n) : 1.0, b = fz > 0.0 ? -fz * n / (fz - n) : -n;
    if (depth->reversed) a = 1.0 - a, b = -b;
    u.depthA = float(a);
    u.depthB = float(b);
    u.hostDepth = depth->reversed ? 2u : 1u;
  }
  if (scene.floor) {
    u.floorAlbedo = v3(scene.floor->albedo);
    u.floorDepth = float(scene.floor->depth);
  }
  static_assert(limits().maxObjects == gpu::kMaxObjects);
  u.objectCount = uint32_t(std::min<size_t>(scene.objects.size(), gpu::kMaxObjects));
  for (uint32_t i = 0; i < u.objectCount; ++i) {
    const SceneObject& o = scene.objects[i];
    const bool box = o.shape == SceneObject::Shape::Box;
    u.objectShape[i] = glm::vec4(v3(box ? o.min : o.center), box ? gpu::kObjectBox : gpu::kObjectSphere);
    u.objectSize[i] = box ? glm::vec4(v3(o.max), 0.0f) : glm::vec4(float(o.radius), 0.0f, 0.0f, 0.0f);
    u.objectAlbedo[i] = glm::vec4(v3(o.albedo), 0.0f);
  }
  for (uint32_t i = 0; i < u.waveCount; ++i) {
    const Wave& w = sf.waves[i];
    const double k = 2.0 * kPi / w.wavelength;
    const double phase = w.phaseDeg * kPi / 180.0 + std::sqrt(kGravity * k) * sf.time;
    // Reduce the phase so float keeps its precision for long animations.
    u.waves[i] = {float(w.amplitude), float(k), float(w.directionDeg * kPi / 180.0), float(std::remainder(phase, 2.0 * kPi))};
  }
  return u;
}

}  // namespace lightshafts::frame
