// The viewer's camera: fly (look around from the eye) or orbit (around a target point), kept
// under the water surface. Angles in degrees; yaw from +x toward +y, pitch up from horizontal.
#pragma once

#include "lightshafts/scene.h"

namespace lightshafts::view {

class ViewCamera {
 public:
  enum class Mode { Fly, Orbit };

  explicit ViewCamera(const Camera& start);
  void reset();

  // Mouse drag [pixels]: turns the view (fly) or the eye around the target (orbit).
  void drag(double dxPixels, double dyPixels);
  // Movement in the camera frame [m]: forward, right, up (world z). In orbit mode forward moves
  // the eye toward the target (zoom) and right/up move the target.
  void move(double forward, double right, double up);
  void toggleMode();
  Mode mode() const { return mode_; }

  // Keeps the eye below z = ceiling (the wave crests minus a margin).
  void clampBelow(double ceiling);
  void clampAbove(double floor);
  // The scene camera (fov, up and the image size taken from `base`).
  Camera camera(const Camera& base) const;

 private:
  Vec3 forward() const;
  Camera start_;
  Mode mode_ = Mode::Fly;
  Vec3 eye_{};
  double yaw_ = 0, pitch_ = 0;  // [deg]
  double distance_ = 1;         // orbit: eye to target [m]
};

}  // namespace lightshafts::view
