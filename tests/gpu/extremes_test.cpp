// Extremes (issue 4), the proposed method on the GPU: every image finite and non-negative, and
// equal to the independent flat-water closed form (tests/support/closed_form.h) where it exists,
// to the CPU reference on waves. The cases and the naive formula each one catches are listed in
// tests/support/extreme_scenes.cpp; docs/accuracy.md ("Extremes") records the measured errors.
//
// Bounds on flat water, as in flat_water_test.cpp (pixels above 1% of the maximum): median
// relative error <= 1e-3, p99 <= 1e-2, max <= 5e-2, and the centre pixel (on the optical axis in
// the odd-sized images: exactly along a refraction vector in some cases) within 1e-2. Cases with a
// strongly peaked image (HG g = 0.99) compare pixels above 1e-4 of the maximum instead of 1%.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "closed_form.h"
#include "extreme_scenes.h"
#include "gpu_fixture.h"
#include "image_stats.h"
#include "lightshafts/reference.h"
#include "lightshafts/surface.h"

namespace lightshafts::testing {
namespace {

void expectMatchesClosedForm(const Scene& scene, const ImageRgb& image, const char* what, double threshold = 0.01) {
  SCOPED_TRACE(what);
  const ImageRgb expected = flatWaterImage(scene);
  const ErrorStats st = compareImages(image, expected, threshold);
  ASSERT_GT(st.pixels, image.pixelCount() / 4) << "too few lit pixels to test: " << st.describe();
  EXPECT_LE(st.median, 1e-3) << st.describe();
  EXPECT_LE(st.p99, 1e-2) << st.describe();
  EXPECT_LE(st.max, 5e-2) << st.describe();
  // The centre pixel, where the odd-sized cases put their degenerate ray.
  float peak = 0;
  for (float v : expected.rgb) peak = std::max(peak, v);
  const uint32_t ci = image.width / 2, cj = image.height / 2;
  for (int k = 0; k < 3; ++k) {
    const double want = expected.at(ci, cj)[k], got = image.at(ci, cj)[k];
    if (want > threshold * peak) {
      EXPECT_NEAR(got / want, 1.0, 1e-2) << "centre pixel, channel " << k;
    }
  }
  std::printf("[ extremes ] %-36s median %.1e p99 %.1e max %.1e mean ratio %.6f\n", what, st.median, st.p99, st.max,
              st.meanA / st.meanB);
  ::testing::Test::RecordProperty("median", std::to_string(st.median));
  ::testing::Test::RecordProperty("p99", std::to_string(st.p99));
  ::testing::Test::RecordProperty("max", std::to_string(st.max));
}

class FlatExtremes : public GpuTest, public ::testing::WithParamInterface<ExtremeCase> {};

TEST_P(FlatExtremes, FiniteAndMatchesClosedForm) {
  const ExtremeCase& c = GetParam();
  RecordProperty("naive", c.naive);
  const Scene scene = c.scene(65, 49);
  const HeadlessContext::Frame frame = renderGpu(scene);
  ASSERT_TRUE(allFinite(frame.image)) << "naive formula this catches: " << c.naive;
  ASSERT_TRUE(allNonNegative(frame.image));
  if (c.expectBlack) {
    EXPECT_EQ(imageMean(flatWaterImage(scene)), 0.0) << "the closed form itself must be black";
    const float worst = *std::max_element(frame.image.rgb.begin(), frame.image.rgb.end());
    EXPECT_EQ(worst, 0.0f) << "no light may enter; naive formula this catches: " << c.naive;
    EXPECT_EQ(frame.stats.volumesKept, 0u) << "unlit volumes are culled";
    return;
  }
  expectMatchesClosedForm(scene, frame.image, c.name.c_str(), c.threshold);
}

INSTANTIATE_TEST_SUITE_P(Cases, FlatExtremes, ::testing::ValuesIn(flatExtremeCases()),
                         [](const ::testing::TestParamInfo<ExtremeCase>& i) {
                           std::string n = i.param.name;
                           std::replace_if(n.begin(), n.end(), [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); }, '_');
                           return n;
                         });

// The sun exactly on the horizon with ambient light and a sky: the shafts vanish (exactly) and the
// rest of the image is the closed form's ambient + Snell's window. Catches: cos(pi/2) = 6e-17 used
// as cos(theta_i) (light enters), and a composite that skips the image when the sun is down.
TEST_F(GpuTest, SunOnTheHorizonLeavesAmbientAndSky) {
  Scene s = flatExtremeScene(65, 49, 90.0);
  s.camera.lookAt = {s.camera.position[0] + 10, s.camera.position[1], s.camera.position[2] + 5};
  s.water.ambient = {2, 3, 4};
  s.sky.radiance = {20, 30, 40};
  const HeadlessContext::Frame f = renderGpu(s);
  ASSERT_TRUE(allFinite(f.image));
  EXPECT_EQ(f.stats.volumesKept, 0u);
  expectMatchesClosedForm(s, f.image, "Sun90AmbientAndSky");
}

// 1024 x 1024 vertices (2.1 million volumes over a 40 m patch, cells of 4 cm), seen through a
// 5 deg field of view 25-30 m away, where a 48 x 32 image's pixels are ~5 cm: sub-pixel
// triangles. The image equals the closed form and its mean is within 0.5%. Catches: dropping
// sub-pixel regions by a size threshold (energy lost in the mean), a scan that assumes fewer
// volumes than one workgroup can hold, and a vertex buffer larger than maxStorageBufferRange (the
// validation layer fails the test). The full 60 deg view of this grid needs 8.4 M triangles
// (1.2 GB), beyond lavapipe's 128 MiB storage-buffer range: the renderer reports overflow there.
// Cost: ~6 s on lavapipe with 2 cores (2.1 M volumes decomposed, 73k kept, 747k triangles).
TEST_F(GpuTest, Grid1024MatchesClosedForm) {
  Scene s = flatExtremeScene(48, 32, 30.0);
  s.camera.position = {0, 0, -4};
  s.camera.lookAt = {30, 0, -6};
  s.camera.fovYDeg = 5;
  s.surface.size = 40;
  s.surface.center = {10, 0};
  s.surface.resolution = 1024;
  s.render.levelOfDetail = LevelOfDetail::Off;  // the 1024^2 grid itself (auto draws flat water as one square)
  const HeadlessContext::Frame f = renderGpu(s);
  ASSERT_TRUE(allFinite(f.image));
  ASSERT_TRUE(allNonNegative(f.image));
  EXPECT_EQ(f.stats.volumes, 2u * 1023u * 1023u);
  EXPECT_FALSE(f.stats.overflow);
  std::printf("[ extremes ] grid 1024: %u volumes kept, %u triangles\n", f.stats.volumesKept, f.stats.trianglesNeeded);
  const ErrorStats st = compareImages(f.image, flatWaterImage(s), 0.01);
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 5e-3) << st.describe();
  EXPECT_LE(st.median, 1e-3) << st.describe();
  EXPECT_LE(st.p99, 2e-2) << st.describe();
  std::printf("[ extremes ] grid 1024: %s\n", st.describe().c_str());
}

// Steep short waves: caustic foci 1-2 m down and inverted cross-sections below them. The proposed
// method stays finite and non-negative and keeps the reference's energy. Catches: E = f / |J| with
// no sun's-disc regulariser (Inf at a focus), J without the absolute value past a focus (negative
// radiance), and no split at the inversion (the tetrahedra's affine map folds).
TEST_F(GpuTest, CausticFociAndInvertedCrossSections) {
  const Scene s = steepWaveScene(48, 32, 32, 20.0);
  const HeadlessContext::Frame f = renderGpu(s);
  ASSERT_TRUE(allFinite(f.image));
  ASSERT_TRUE(allNonNegative(f.image));
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ImageRgb ref = renderReference(s, ro).image;
  const ErrorStats st = compareImages(f.image, ref, 0.01);
  std::printf("[ extremes ] caustics: %s\n", st.describe().c_str());
  // Measured: mean +6.3%, rel. RMSE 32% (the waves are 2-4 cells long: the method error of an
  // unresolved focusing surface, docs/accuracy.md "Extremes"); the bounds keep that margin.
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.10) << st.describe();
  EXPECT_LE(st.relRmse, 0.45) << st.describe();
  RecordProperty("meanRatio", std::to_string(st.meanA / st.meanB));
  RecordProperty("relRmse", std::to_string(st.relRmse));
}

// A sun 85 deg from the zenith over steep waves: many facets face away from it (cos_i <= 0).
// Catches: Snell's t = -eta w + (eta cos_i - cos_t) n applied at cos_i < 0 (refraction vectors
// pointing up out of the water, folded volumes) and a flux T cos_i without max(0, .) (negative light).
TEST_F(GpuTest, FacetsFacingAwayFromTheSun) {
  const Scene s = steepWaveScene(48, 32, 24, 85.0);
  const SurfaceModel model(s);
  uint32_t away = 0;
  for (uint32_t v = 0; v < model.vertexCount(); ++v) away += model.vertex(v).cosIncidence == 0.0 ? 1 : 0;
  ASSERT_GT(away, model.vertexCount() / 20) << "the scene must have facets facing away from the sun";
  ASSERT_LT(away, model.vertexCount()) << "and some facing it";
  const HeadlessContext::Frame f = renderGpu(s);
  ASSERT_TRUE(allFinite(f.image));
  ASSERT_TRUE(allNonNegative(f.image));
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ImageRgb ref = renderReference(s, ro).image;
  const ErrorStats st = compareImages(f.image, ref, 0.01);
  std::printf("[ extremes ] facets away (%u of %u vertices): %s\n", away, model.vertexCount(), st.describe().c_str());
  EXPECT_GT(st.meanB, 0.0);
  // Measured with the tetrahedra: mean +13%, rel. RMSE 48% (the grazing refraction vectors of the
  // unlit vertices make these volumes fan out fast, which the pieces' affine maps follow only
  // roughly); with the volumes (the default): mean -0.1%, rel. RMSE 60%, the error now in single
  // pixels near folds (docs/accuracy.md "Extremes"); the bounds keep that margin.
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.20) << st.describe();
  EXPECT_LE(st.relRmse, 0.65) << st.describe();
}

// Enormous sizes are refused by setScene with a message about memory, before the renderer
// allocates anything for them (the scene is validated first; a 10^6 grid would need 85 TiB).
TEST_F(GpuTest, RendererRefusesHugeScenesBeforeAllocating) {
  HeadlessContext& ctx = sharedContext();
  auto r = Renderer::create(ctx.deviceInfo(1));
  ASSERT_TRUE(r.ok()) << r.error().message;
  Scene s = smallDefaultScene(48, 32, 16);
  s.surface.resolution = 1000000;
  Status st = r.value()->setScene(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message.rfind("surface.resolution: 1000000 vertices per side would need ", 0), 0u) << st.error().message;
  EXPECT_NE(st.error().message.find("GPU memory"), std::string::npos) << st.error().message;
  EXPECT_EQ(r.value()->surfaceBytes(), 0u) << "nothing may have been allocated";
  s = smallDefaultScene(1000000, 32, 16);
  st = r.value()->setScene(s);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("camera.width: 1000000 x 32 pixels would need "), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("memory"), std::string::npos) << st.error().message;
  // The renderer is still usable afterwards.
  ASSERT_TRUE(r.value()->setScene(smallDefaultScene(48, 32, 16)).ok());
  const HeadlessContext::Frame f = ctx.render(*r.value(), 48, 32);
  EXPECT_TRUE(allFinite(f.image));
  EXPECT_GT(imageMean(f.image), 0.0);
}

}  // namespace
}  // namespace lightshafts::testing
