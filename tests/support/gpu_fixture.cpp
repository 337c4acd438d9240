#include "gpu_fixture.h"

#include <cstdio>
#include <cstdlib>

#include "closed_form.h"
#include "lightshafts/reference.h"

namespace lightshafts::testing {

HeadlessContext& sharedContext() {
  static std::unique_ptr<HeadlessContext> ctx = [] {
    ContextOptions o;
    o.validation = true;  // tests always run with the Khronos validation layer
    return HeadlessContext::create(o);
  }();
  return *ctx;
}

Scene smallDefaultScene(uint32_t width, uint32_t height, uint32_t resolution) {
  Scene s = defaultScene();
  s.camera.width = width;
  s.camera.height = height;
  s.surface.resolution = resolution;
  return s;
}

Scene flatFloorScene(const Vec3& eye, const Vec3& lookAt, bool ambientAndSky) {
  Scene s;
  s.camera.position = eye;
  s.camera.lookAt = lookAt;
  s.camera.width = 96;
  s.camera.height = 64;
  s.sun.zenithDeg = 30;
  s.sun.azimuthDeg = 0;
  s.sun.irradiance = {1000, 900, 800};
  s.water.absorption = {0.08, 0.04, 0.03};
  s.water.scattering = {0.03, 0.04, 0.05};
  s.water.phase = PhaseModel::HenyeyGreenstein;
  s.water.g = 0.8;
  s.water.ambient = ambientAndSky ? Rgb{2, 3, 4} : Rgb{0, 0, 0};
  s.sky.radiance = ambientAndSky ? Rgb{20, 30, 40} : Rgb{0, 0, 0};
  s.surface.size = 200;
  s.surface.center = {0, 0};
  s.surface.resolution = 9;
  s.floor = Floor{12.0, {0.6, 0.55, 0.45}};
  return s;
}

HeadlessContext::Frame renderGpu(const Scene& scene, uint32_t framesInFlight, const HostDepth* depth) {
  HeadlessContext& ctx = sharedContext();
  auto renderer = Renderer::create(ctx.deviceInfo(framesInFlight));
  if (!renderer) throw std::runtime_error(renderer.error().message);
  Status s = renderer.value()->setScene(scene);
  if (!s) throw std::runtime_error(s.error().message);
  return ctx.render(*renderer.value(), scene.camera.width, scene.camera.height, depth);
}

FlatComparison renderedAgainstFlatClosedForm(const Scene& scene) {
  FlatComparison c{renderGpu(scene), flatWaterImage(scene), {}};
  EXPECT_TRUE(allFinite(c.frame.image));
  EXPECT_TRUE(allNonNegative(c.frame.image));
  c.stats = compareImages(c.frame.image, c.expected, 0.01);
  return c;
}

ErrorStats renderedAgainstReference(const Scene& scene, const char* label) {
  const ImageRgb gpu = renderGpu(scene).image;
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ErrorStats st = compareImages(gpu, renderReference(scene, ro).image, 0.01);
  std::printf("[ %s ] against the reference: %s\n", label, st.describe().c_str());
  return st;
}

void GpuTest::SetUp() {
  HeadlessContext& ctx = sharedContext();
  ASSERT_TRUE(ctx.validationEnabled());
  errorsAtStart_ = ctx.validationErrors();
}

void GpuTest::TearDown() {
  HeadlessContext& ctx = sharedContext();
  EXPECT_EQ(ctx.validationErrors(), errorsAtStart_) << "validation: " << ctx.lastValidationMessage();
}

}  // namespace lightshafts::testing
