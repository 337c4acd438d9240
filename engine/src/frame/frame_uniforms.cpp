#include "frame/frame_uniforms.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "frame/occluder_projection.h"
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
                                     const OccluderDepth* occluders, uint32_t batchCapacity) {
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
  const Rgb c = scene.water.extinction();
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
  if (occluders) {
    std::memcpy(&u.occluderWorldToClip, occluders->worldToClip.data(), sizeof(u.occluderWorldToClip));  // both column-major
    u.occluderTexels = {float(occluders->width), float(occluders->height)};
    u.occluderTilesX = (occluders->width + gpu::kOccluderTile - 1) / gpu::kOccluderTile;
    OccluderProjection p;
    p.worldToClip = occluders->worldToClip;
    u.occluderBias = occluderBias(p, occluders->width, occluders->height);
  }
  if (scene.floor) {
    u.floorAlbedo = v3(scene.floor->albedo);
    u.floorDepth = float(scene.floor->depth);
  }
  static_assert(limits().maxObjects == gpu::kMaxObjects);
  u.objectCount = uint32_t(std::min<size_t>(scene.objects.size(), gpu::kMaxObjects));
  uint32_t firstTriangle = 0;
  for (uint32_t i = 0; i < u.objectCount; ++i) {
    const SceneObject& o = scene.objects[i];
    u.objectAlbedo[i] = glm::vec4(v3(o.albedo), 0.0f);
    if (o.shape == SceneObject::Shape::Box) {
      u.objectShape[i] = glm::vec4(v3(o.min), gpu::kObjectBox);
      u.objectSize[i] = glm::vec4(v3(o.max), 0.0f);
    } else if (o.shape == SceneObject::Shape::Sphere) {
      u.objectShape[i] = glm::vec4(v3(o.center), gpu::kObjectSphere);
      u.objectSize[i] = glm::vec4(float(o.radius), 0.0f, 0.0f, 0.0f);
    } else {
      // The bounding box of the float vertices, widened by a few ulps so that no hit is culled.
      glm::vec3 lo(3.0e38f), hi(-3.0e38f);
      for (const auto& tri : o.triangles)
        for (const Vec3& p : tri) {
          lo = glm::min(lo, v3(p));
          hi = glm::max(hi, v3(p));
        }
      const glm::vec3 pad = 1e-5f * (glm::vec3(1.0f) + glm::abs(lo) + glm::abs(hi));
      u.objectShape[i] = glm::vec4(lo - pad, gpu::kObjectMesh);
      u.objectSize[i] = glm::vec4(hi + pad, float(firstTriangle));
      u.objectAlbedo[i].w = float(o.triangles.size());
      firstTriangle += uint32_t(o.triangles.size());
    }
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

std::vector<glm::vec4> meshTriangleData(const Scene& scene) {
  std::vector<glm::vec4> data;
  for (const SceneObject& o : scene.objects)
    for (const auto& tri : o.triangles)
      for (const Vec3& p : tri) data.emplace_back(v3(p), 0.0f);
  if (data.empty()) data.resize(3, glm::vec4(0.0f));
  return data;
}

}  // namespace lightshafts::frame
