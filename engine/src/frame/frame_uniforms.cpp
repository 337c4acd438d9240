#include "frame/frame_uniforms.h"

#include <algorithm>
#include <cmath>

#include "lightshafts/surface.h"

namespace lightshafts::frame {

namespace {
glm::vec4 v4(const Vec3& v, double w) { return {float(v[0]), float(v[1]), float(v[2]), float(w)}; }

Vec3 normalized(Vec3 v) {
  const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / l, v[1] / l, v[2] / l};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
}  // namespace

gpu::FrameUniforms makeFrameUniforms(const Scene& scene, uint32_t width, uint32_t height, const DepthTarget* depth,
                                     uint32_t batchCapacity) {
  gpu::FrameUniforms u{};
  const Camera& cam = scene.camera;
  const Vec3 f = normalized({cam.lookAt[0] - cam.position[0], cam.lookAt[1] - cam.position[1], cam.lookAt[2] - cam.position[2]});
  const Vec3 r = normalized(cross(f, cam.up));
  const Vec3 up = cross(r, f);
  const double tanY = std::tan(0.5 * cam.fovYDeg * kPi / 180.0);
  const double tanX = tanY * double(width) / double(height);
  u.eye = v4(cam.position, tanX);
  u.right = v4(r, tanY);
  u.up = v4(up, scene.render.maxDistance);
  u.forward = v4(f, gpu::kNearPlane);
  const SurfaceModel model(scene);
  u.toSun = v4(model.toSun(), model.sunRadiusInWater());
  u.sunIrradiance = v4(scene.sun.irradiance, scene.water.ior);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = scene.water.absorption[k] + scene.water.scattering[k];
  u.extinction = v4(c, std::min({c[0], c[1], c[2]}));
  u.scattering = v4(scene.water.scattering, scene.water.phase == PhaseModel::Isotropic ? 0.0 : scene.water.g);
  u.ambient = v4(scene.water.ambient, std::log(1.0 / scene.render.tolerance));
  u.sky = v4(scene.sky.radiance, model.maxHeight());
  u.viewport = {float(width), float(height), 1.0f / float(width), 1.0f / float(height)};
  const Surface& sf = scene.surface;
  u.surface = {float(sf.size), float(sf.center[0]), float(sf.center[1]), float(sf.size / double(sf.resolution - 1))};
  const uint32_t waveCount = uint32_t(std::min<size_t>(sf.waves.size(), gpu::kMaxWaves));  // == size: limits() is tied to kMaxWaves
  u.counts = {sf.resolution, waveCount, 2 * (sf.resolution - 1) * (sf.resolution - 1), batchCapacity};
  u.options = {std::max<uint32_t>(scene.render.segments, 1), scene.render.splitFoci ? 1u : 0u, 0u, 0u};
  u.tuning = {float(scene.render.shapeTolerance), float(scene.render.focusTolerance), 0.0f, 0.0f};
  if (depth) {
    // Host depth d -> view depth z = b / (d - a) (renderer.h: DepthTarget).
    const double n = depth->zNear, f = depth->zFar;
    double a = f > 0.0 ? f / (f - n) : 1.0, b = f > 0.0 ? -f * n / (f - n) : -n;
    if (depth->reversed) a = 1.0 - a, b = -b;
    u.tuning.z = float(a);
    u.tuning.w = float(b);
    u.options.z = depth->reversed ? 2u : 1u;
  }
  for (uint32_t i = 0; i < waveCount; ++i) {
    const Wave& w = sf.waves[i];
    const double k = 2.0 * kPi / w.wavelength;
    const double phase = w.phaseDeg * kPi / 180.0 + std::sqrt(kGravity * k) * sf.time;
    // Reduce the phase so float keeps its precision for long animations.
    u.waves[i] = {float(w.amplitude), float(k), float(w.directionDeg * kPi / 180.0), float(std::remainder(phase, 2.0 * kPi))};
  }
  return u;
}

}  // namespace lightshafts::frame
