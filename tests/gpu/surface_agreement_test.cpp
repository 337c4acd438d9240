// The GPU surface pass (shaders/surface.comp) and the CPU surface generator (SurfaceModel) agree:
// the reference and the GPU path share the surface definition, not its implementation.
#include <gtest/gtest.h>

#include <cmath>

#include "gpu_fixture.h"
#include "lightshafts/surface.h"

namespace lightshafts::testing {
namespace {

TEST_F(GpuTest, SurfacePassMatchesCpuSurfaceModel) {
  Scene s = smallDefaultScene(32, 24, 48);
  s.surface.time = 3.7;  // moving waves: the phase advance omega t must agree too
  s.sun.zenithDeg = 70;  // some facets face away from the sun at this angle and steepness
  s.surface.waves.push_back({0.2, 1.0, 120, 30});
  HeadlessContext& ctx = sharedContext();
  auto r = Renderer::create(ctx.deviceInfo());
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_TRUE(r.value()->setScene(s));
  ctx.render(*r.value(), s.camera.width, s.camera.height);
  const std::vector<float> gpu = ctx.readSurface(*r.value());
  const SurfaceModel cpu(s);
  ASSERT_EQ(gpu.size(), size_t(cpu.vertexCount()) * 12);
  double worstPos = 0, worstDir = 0, worstFlux = 0;
  uint32_t unlit = 0;
  for (uint32_t v = 0; v < cpu.vertexCount(); ++v) {
    const SurfaceVertex c = cpu.vertex(v);
    const float* g = &gpu[size_t(v) * 12];
    for (int k = 0; k < 3; ++k) {
      worstPos = std::max(worstPos, std::abs(g[k] - c.position[k]));
      worstDir = std::max(worstDir, std::abs(g[4 + k] - c.refracted[k]));
      worstDir = std::max(worstDir, std::abs(g[8 + k] - c.normal[k]));
    }
    worstFlux = std::max(worstFlux, std::abs(g[3] - c.flux));
    worstFlux = std::max(worstFlux, std::abs(g[7] - c.transmittance));
    unlit += c.flux == 0.0;
  }
  EXPECT_GT(unlit, 0u) << "the scene should have facets facing away from the sun";
  // float on the GPU against double on the CPU, heights up to 0.4 m and phases up to ~100 rad
  EXPECT_LT(worstPos, 2e-5);
  EXPECT_LT(worstDir, 2e-4);
  EXPECT_LT(worstFlux, 2e-4);
  RecordProperty("worstPos", std::to_string(worstPos));
  RecordProperty("worstDir", std::to_string(worstDir));
}

}  // namespace
}  // namespace lightshafts::testing
