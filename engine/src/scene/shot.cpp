// Animated shots: the still scene of one frame (scene.h: sceneAtShotTime; docs/scene-format.md,
// "Shots"). Everything here is a pure function of the scene and the shot time, so a frame rendered
// in any chunk, on any machine, gets the same scene as in one sequential run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <string>

#include "lightshafts/scene.h"

namespace lightshafts {

namespace {

std::string fmtSeconds(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", t);
  return buf;
}

// Catmull-Rom tangent at keyframe i over non-uniform times (one-sided at the ends).
template <class Get>
double tangent(const std::vector<CameraKeyframe>& k, size_t i, Get get) {
  const size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, k.size() - 1);
  return (get(k[b]) - get(k[a])) / (k[b].time - k[a].time);
}

// The cubic Hermite segment [i, i+1] at s in [0, 1], each coordinate on its own.
template <class Get>
double hermite(const std::vector<CameraKeyframe>& k, size_t i, double s, Get get) {
  const double h = k[i + 1].time - k[i].time;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return h00 * get(k[i]) + h10 * h * tangent(k, i, get) + h01 * get(k[i + 1]) + h11 * h * tangent(k, i + 1, get);
}

}  // namespace

Scene sceneAtShotTime(const Scene& scene, double t) {
  if (!std::isfinite(t) || t < 0.0) throw SceneError("shot time: must be a finite number >= 0 s, got " + fmtSeconds(t));
  Scene s = scene;
  s.surface.time = scene.surface.time + t;
  const std::vector<CameraKeyframe>& k = scene.camera.keyframes;
  if (k.size() == 1 || (!k.empty() && t <= k.front().time)) {
    s.camera.position = k.front().position;
    s.camera.lookAt = k.front().lookAt;
    s.camera.fovYDeg = k.front().fovYDeg;
  } else if (!k.empty() && t >= k.back().time) {
    s.camera.position = k.back().position;
    s.camera.lookAt = k.back().lookAt;
    s.camera.fovYDeg = k.back().fovYDeg;
  } else if (!k.empty()) {
    const auto it = std::upper_bound(k.begin(), k.end(), t, [](double v, const CameraKeyframe& key) { return v < key.time; });
    const size_t i = size_t(it - k.begin()) - 1;  // k[i].time <= t < k[i+1].time
    const double u = (t - k[i].time) / (k[i + 1].time - k[i].time);
    for (size_t c = 0; c < 3; ++c) {
      s.camera.position[c] = hermite(k, i, u, [c](const CameraKeyframe& key) { return key.position[c]; });
      s.camera.lookAt[c] = hermite(k, i, u, [c](const CameraKeyframe& key) { return key.lookAt[c]; });
    }
    // The field of view never overshoots its two keyframes (a zoom that swings past its target reads
    // as a mistake).
    const double fov = hermite(k, i, u, [](const CameraKeyframe& key) { return key.fovYDeg; });
    s.camera.fovYDeg = std::clamp(fov, std::min(k[i].fovYDeg, k[i + 1].fovYDeg), std::max(k[i].fovYDeg, k[i + 1].fovYDeg));
  }
  s.camera.keyframes.clear();
  try {
    validateScene(s);
  } catch (const SceneError& e) {
    throw SceneError("camera.keyframes: at shot time " + fmtSeconds(t) + " s the scene is invalid: " + e.what());
  }
  return s;
}

}  // namespace lightshafts
