// GPU test support: one headless context per test process (validation on), render helpers, and
// a check that no validation message appeared during a test.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "image_stats.h"
#include "lightshafts/context.h"
#include "lightshafts/image.h"
#include "lightshafts/scene.h"

namespace lightshafts::testing {

HeadlessContext& sharedContext();

// The built-in default scene at a test-sized image and grid.
Scene smallDefaultScene(uint32_t width, uint32_t height, uint32_t resolution);

// Flat water over a floor 12 m down, the sun 30 degrees from the zenith, 96 x 64 (the objects' and
// the host occluders' tests): the camera at `eye` toward `lookAt`; ambient light and sky or none.
Scene flatFloorScene(const Vec3& eye, const Vec3& lookAt, bool ambientAndSky);

// Renders with a fresh renderer through the public API; fails the test on any error.
// With `depth`, the frame is cut at that host depth buffer.
HeadlessContext::Frame renderGpu(const Scene& scene, uint32_t framesInFlight = 1, const HostDepth* depth = nullptr);

// Renders `scene` (fresh renderer) and compares it with the independent flat-water closed form
// (closed_form.h; pixels above 1% of its peak); fails the test on non-finite or negative pixels.
struct FlatComparison {
  HeadlessContext::Frame frame;
  ImageRgb expected;
  ErrorStats stats;
};
FlatComparison renderedAgainstFlatClosedForm(const Scene& scene);

// Renders `scene` on the GPU (fresh renderer) and with the CPU reference (relative tolerance 1e-3)
// and compares them (pixels above 1% of the reference's peak); prints the statistics under `label`.
ErrorStats renderedAgainstReference(const Scene& scene, const char* label);

// Test fixture: records the validation count at SetUp and asserts it unchanged at TearDown.
class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

 private:
  uint32_t errorsAtStart_ = 0;
};

}  // namespace lightshafts::testing
