// Level of detail of waves (render.lod_pixels, engine/src/lod/surface_lod.h): fewer volumes far
// from the eye, the light entering the water conserved, the image close to full detail, and
// deterministic. The quadtree's own properties (restricted, crack-free) are unit-tested
// (tests/unit/surface_lod_test.cpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "gpu_fixture.h"
#include "image_stats.h"

namespace lightshafts::testing {
namespace {

// The default scene, small; shafts only (no ambient, no sky: their terms do not depend on the
// volumes and would hide the shafts' error).
Scene shafts(double lodPixels) {
  Scene s = smallDefaultScene(160, 120, 65);
  s.water.ambient = {0, 0, 0};
  s.sky.radiance = {0, 0, 0};
  s.render.lodPixels = lodPixels;
  s.render.lodAttenuation = 0.0;  // the pixel budget alone (the attenuation's own test sets it)
  return s;
}

TEST_F(GpuTest, WaveLevelOfDetailDrawsFewerVolumesAsTheBudgetGrows) {
  const uint32_t grid = 2u * 64u * 64u;
  EXPECT_EQ(renderGpu(shafts(0.0)).stats.volumes, grid);
  const uint32_t v32 = renderGpu(shafts(32.0)).stats.volumes, v256 = renderGpu(shafts(256.0)).stats.volumes;
  EXPECT_LT(v32, grid);
  EXPECT_LT(v256, v32);
  Scene off = shafts(256.0);
  off.render.levelOfDetail = LevelOfDetail::Off;
  EXPECT_EQ(renderGpu(off).stats.volumes, grid);
  Scene tetrahedra = shafts(256.0);
  tetrahedra.render.decomposition = Decomposition::Tetrahedra;
  EXPECT_EQ(renderGpu(tetrahedra).stats.volumes, grid);
}

// The coarse blocks' flux is scaled to the power their cells let in (lod_flux.comp). A wave four
// cells long puts every coarse corner on the same point of its slope, where the facets face the
// sun more than the water does on average, so interpolating the corners' flux over a coarse
// triangle miscounts the light; the scale restores it. Looking down along the light with an
// isotropic phase function, the image mean follows the power, up to where the light goes: every
// coarse corner sends it along the same tilted refraction vector. Measured: image mean ratio
// 0.977 with the scales, 0.891 without them.
TEST_F(GpuTest, WaveLevelOfDetailConservesTheLightEnteringTheWater) {
  Scene full = shafts(0.0);
  const double step = full.surface.size / double(full.surface.resolution - 1);
  full.surface.waves = {Wave{0.2, 4.0 * step, 0.0, 90.0}};  // amplitude, wavelength, direction, phase: zero at the corners
  full.surface.time = 0.0;
  full.camera.position = {0, 0, -2};
  full.camera.lookAt = {0, 0.01, -10};
  full.camera.fovYDeg = 120.0;
  full.water.phase = PhaseModel::Isotropic;
  Scene coarse = full;
  coarse.render.lodPixels = 1e4;
  const HeadlessContext::Frame a = renderGpu(coarse), b = renderGpu(full);
  ASSERT_LT(a.stats.volumes, b.stats.volumes / 4);
  EXPECT_NEAR(imageMean(a.image) / imageMean(b.image), 1.0, 0.04);
}

// Measured at 160 x 120, 65^2, shafts only, lod_pixels 32 (pixels of a 480-line image: 8 of this
// one's; 6,008 of 8,192 volumes): relative RMSE
// 0.017 %, p99 of the per-pixel error 0.7 %, means equal to 5 digits, against full detail.
TEST_F(GpuTest, WaveLevelOfDetailStaysCloseToFullDetail) {
  const ImageRgb full = renderGpu(shafts(0.0)).image;
  const HeadlessContext::Frame lod = renderGpu(shafts(32.0));
  ASSERT_LT(lod.stats.volumes, 2u * 64u * 64u);
  const ErrorStats st = compareImages(lod.image, full, 0.01);
  EXPECT_LE(st.relRmse, 0.002) << st.describe();
  EXPECT_LE(st.p99, 0.02) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.001) << st.describe();
}

// render.lod_attenuation: the budget grows where the light reaches the eye dimmed (docs/accuracy.md:
// at the paper frame 1 adds 0.7 % against full detail). Measured here at 16 pixels (none of the
// 8,192 volumes coarsened without it): 3,040 volumes, relative RMSE 0.18 %, means 0.99995.
TEST_F(GpuTest, WaveLevelOfDetailGrowsWithTheAttenuation) {
  const ImageRgb full = renderGpu(shafts(0.0)).image;
  Scene s = shafts(16.0);
  const uint32_t plain = renderGpu(s).stats.volumes;
  s.render.lodAttenuation = 1.0;
  const HeadlessContext::Frame lod = renderGpu(s);
  EXPECT_LT(lod.stats.volumes, plain);
  const ErrorStats st = compareImages(lod.image, full, 0.01);
  std::printf("[ lod attenuation 1 ] %u of %u volumes; against full detail: %s\n", lod.stats.volumes, plain, st.describe().c_str());
  EXPECT_LE(st.relRmse, 0.01) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.005) << st.describe();
}

TEST_F(GpuTest, WaveLevelOfDetailIsBitForBitReproducible) {
  const Scene s = shafts(64.0);
  const HeadlessContext::Frame a = renderGpu(s), b = renderGpu(s, 2);
  ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size());
  EXPECT_EQ(0, std::memcmp(a.image.rgb.data(), b.image.rgb.data(), a.image.rgb.size() * sizeof(float)));
  EXPECT_EQ(a.stats.volumes, b.stats.volumes);
}

}  // namespace
}  // namespace lightshafts::testing
