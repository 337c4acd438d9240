#include "camera.h"

#include <algorithm>
#include <cmath>

#include "lightshafts/surface.h"

namespace lightshafts::view {

namespace {
constexpr double kDegPerPixel = 0.2;
constexpr double kMaxPitch = 89.0;
double rad(double deg) { return deg * kPi / 180.0; }
}  // namespace

ViewCamera::ViewCamera(const Camera& start) : start_(start) { reset(); }

void ViewCamera::reset() {
  eye_ = start_.position;
  Vec3 d{start_.lookAt[0] - eye_[0], start_.lookAt[1] - eye_[1], start_.lookAt[2] - eye_[2]};
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  distance_ = len > 0 ? len : 1.0;
  yaw_ = len > 0 ? std::atan2(d[1], d[0]) * 180.0 / kPi : 0.0;
  pitch_ = len > 0 ? std::asin(std::clamp(d[2] / len, -1.0, 1.0)) * 180.0 / kPi : 0.0;
}

Vec3 ViewCamera::forward() const {
  const double cp = std::cos(rad(pitch_));
  return {cp * std::cos(rad(yaw_)), cp * std::sin(rad(yaw_)), std::sin(rad(pitch_))};
}

void ViewCamera::drag(double dx, double dy) {
  if (mode_ == Mode::Fly) {
    yaw_ -= dx * kDegPerPixel;
    pitch_ = std::clamp(pitch_ - dy * kDegPerPixel, -kMaxPitch, kMaxPitch);
    return;
  }
  // Orbit: keep the target, swing the eye around it.
  const Vec3 f = forward();
  const Vec3 target{eye_[0] + f[0] * distance_, eye_[1] + f[1] * distance_, eye_[2] + f[2] * distance_};
  yaw_ -= dx * kDegPerPixel;
  pitch_ = std::clamp(pitch_ + dy * kDegPerPixel, -kMaxPitch, kMaxPitch);
  const Vec3 g = forward();
  eye_ = {target[0] - g[0] * distance_, target[1] - g[1] * distance_, target[2] - g[2] * distance_};
}

void ViewCamera::move(double fwd, double right, double up) {
  const Vec3 f = forward();
  const Vec3 r{std::sin(rad(yaw_)), -std::cos(rad(yaw_)), 0.0};  // horizontal, f x z
  if (mode_ == Mode::Orbit && fwd != 0) {
    const double d = std::clamp(distance_ - fwd, 0.5, 200.0);
    const double step = distance_ - d;  // the eye moves toward the target, which stays put
    distance_ = d;
    for (int k = 0; k < 3; ++k) eye_[k] += f[k] * step;
    fwd = 0;
  }
  for (int k = 0; k < 3; ++k) eye_[k] += f[k] * fwd + r[k] * right;
  eye_[2] += up;
}

void ViewCamera::toggleMode() { mode_ = mode_ == Mode::Fly ? Mode::Orbit : Mode::Fly; }

void ViewCamera::clampBelow(double ceiling) { eye_[2] = std::min(eye_[2], ceiling); }
void ViewCamera::clampAbove(double floor) { eye_[2] = std::max(eye_[2], floor); }

Camera ViewCamera::camera(const Camera& base) const {
  Camera c = base;
  c.position = eye_;
  const Vec3 f = forward();
  c.lookAt = {eye_[0] + f[0] * distance_, eye_[1] + f[1] * distance_, eye_[2] + f[2] * distance_};
  c.up = {0.0, 0.0, 1.0};
  return c;
}

}  // namespace lightshafts::view
