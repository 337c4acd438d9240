// Extremes (issue 4), the CPU reference: the same cases as tests/gpu/extremes_test.cpp
// (tests/support/extreme_scenes.cpp names the naive formula each one catches), at a smaller image.
// The reference integrates the exact light field in double precision, so its bounds are tighter
// than the GPU's: median relative error <= 1e-5, p99 <= 1e-4, max <= 1e-3 against the closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "closed_form.h"
#include "extreme_scenes.h"
#include "image_stats.h"
#include "lightshafts/reference.h"
#include "lightshafts/surface.h"

namespace lightshafts::testing {
namespace {

ReferenceResult reference(const Scene& s, double tol = 1e-6) {
  ReferenceOptions o;
  o.threads = 2;
  o.relativeTolerance = tol;
  return renderReference(s, o);
}

class ReferenceExtremes : public ::testing::TestWithParam<ExtremeCase> {};

TEST_P(ReferenceExtremes, FiniteAndMatchesClosedForm) {
  const ExtremeCase& c = GetParam();
  RecordProperty("naive", c.naive);
  const Scene scene = c.scene(33, 25);
  const ReferenceResult r = reference(scene);
  ASSERT_TRUE(allFinite(r.image)) << "naive formula this catches: " << c.naive;
  ASSERT_TRUE(allNonNegative(r.image));
  EXPECT_TRUE(std::isfinite(r.stats.errorEstimate));
  const ImageRgb expected = flatWaterImage(scene);
  if (c.expectBlack) {
    EXPECT_EQ(imageMean(expected), 0.0);
    EXPECT_EQ(*std::max_element(r.image.rgb.begin(), r.image.rgb.end()), 0.0f) << "no light may enter";
    EXPECT_EQ(r.stats.volumes, 0u) << "no volume is lit";
    return;
  }
  const ErrorStats st = compareImages(r.image, expected, c.threshold);
  ASSERT_GT(st.pixels, r.image.pixelCount() / 4) << "too few lit pixels to test: " << st.describe();
  EXPECT_LE(st.median, 1e-5) << st.describe();
  EXPECT_LE(st.p99, 1e-4) << st.describe();
  EXPECT_LE(st.max, 1e-3) << st.describe();
  // The centre pixel, term by term (the shafts alone, where the degenerate ray is).
  const uint32_t ci = scene.camera.width / 2, cj = scene.camera.height / 2;
  const RadianceTerms t = referencePixel(scene, ci, cj, 1e-8);
  const ClosedFormTerms cf = flatWaterPixel(scene, ci, cj);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(std::isfinite(t.shafts[k]));
    if (cf.shafts[k] > 0) {
      EXPECT_NEAR(t.shafts[k] / cf.shafts[k], 1.0, 1e-6) << "centre pixel shafts, channel " << k;
    } else {
      EXPECT_EQ(t.shafts[k], 0.0);
    }
  }
  std::printf("[ extremes ] reference %-36s median %.1e p99 %.1e max %.1e (%.2f s)\n", c.name.c_str(), st.median, st.p99,
              st.max, r.stats.seconds);
}

INSTANTIATE_TEST_SUITE_P(Cases, ReferenceExtremes, ::testing::ValuesIn(flatExtremeCases()),
                         [](const ::testing::TestParamInfo<ExtremeCase>& i) {
                           std::string n = i.param.name;
                           std::replace_if(n.begin(), n.end(), [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); }, '_');
                           return n;
                         });

// 1024 x 1024 vertices over a 40 m patch (2.1 M volumes, cells of 4 cm): the reference's BVH and
// volume set at that size, against the closed form. Catches: 32-bit volume or chunk indices,
// and per-volume costs that make the grid unaffordable (about 5 s here, 0.9 GB).
TEST(ReferenceExtremesGrid, Grid1024MatchesClosedForm) {
  Scene s = flatExtremeScene(24, 16, 30.0);
  s.camera.position = {0, 0, -4};
  s.camera.lookAt = {6, 0, -2};
  s.surface.size = 40;
  s.surface.center = {10, 0};
  s.surface.resolution = 1024;
  const ReferenceResult r = reference(s, 1e-4);
  ASSERT_TRUE(allFinite(r.image));
  EXPECT_EQ(r.stats.volumes, 2u * 1023u * 1023u);
  const ErrorStats st = compareImages(r.image, flatWaterImage(s), 0.01);
  EXPECT_LE(st.max, 1e-3) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 1e-4) << st.describe();
  std::printf("[ extremes ] reference grid 1024: %.2f s, %s\n", r.stats.seconds, st.describe().c_str());
}

// Caustic foci and inverted cross-sections (steep short waves): the reference stays finite, and
// the sun's-disc regulariser's energy loss, measured through horizontal planes from just below the
// surface to below the foci, is bounded (<= 5% at any depth, <= 50% of the power near foci) and
// reported. Catches: E = f / |J| without the regulariser (Inf at J = 0: the unregularised plane
// power is still finite only because the quadrature never lands exactly on a focus, so the
// regularised one is checked against it), and J without |.| past the focus (negative power).
TEST(ReferenceExtremesWaves, CausticRegulariserLossIsBoundedAndReported) {
  const Scene s = steepWaveScene(32, 24, 24, 20.0);
  const ReferenceResult r = reference(s, 1e-3);
  ASSERT_TRUE(allFinite(r.image));
  ASSERT_TRUE(allNonNegative(r.image));
  EXPECT_GT(imageMean(r.image), 0.0);
  double worstLoss = 0.0;
  for (double depth : {0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0}) {
    const FluxReport f = fluxThroughPlane(s, depth);
    double plane = 0, expected = 0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(std::isfinite(f.planePower[k])) << depth;
      EXPECT_GE(f.planePower[k], 0.0) << depth;
      plane += f.planePower[k];
      expected += f.expectedPower[k];
    }
    std::printf("[ extremes ] caustics: depth %4.2f m: regulariser loss %.2e, near-focus share %.2e, loss there %.2e, "
                "plane/expected %.4f\n",
                depth, f.regularisationLoss, f.nearFocusFraction, f.nearFocusLoss, plane / expected);
    RecordProperty("loss_at_" + std::to_string(int(depth * 100)) + "cm", std::to_string(f.regularisationLoss));
    EXPECT_GE(f.regularisationLoss, -1e-9) << depth;
    EXPECT_LE(f.regularisationLoss, 0.05) << depth;
    EXPECT_LE(f.nearFocusLoss, 0.5) << depth;
    worstLoss = std::max(worstLoss, f.regularisationLoss);
  }
  EXPECT_GT(worstLoss, 0.0) << "the scene must focus (else this test tests nothing)";
}

// Facets facing away from a low sun (85 deg) over steep waves: the reference stays finite and
// non-negative, and those facets carry no flux. Catches: Snell at cos_i < 0 (sqrt of a negative
// 1 - eta^2 (1 - cos^2) is fine, but t then points up out of the water) and T cos_i without max(0, .).
TEST(ReferenceExtremesWaves, FacetsFacingAwayFromTheSun) {
  const Scene s = steepWaveScene(32, 24, 24, 85.0);
  const SurfaceModel model(s);
  uint32_t away = 0;
  for (uint32_t v = 0; v < model.vertexCount(); ++v) {
    const SurfaceVertex sv = model.vertex(v);
    if (sv.cosIncidence == 0.0) {
      ++away;
      EXPECT_EQ(sv.flux, 0.0);
    }
    EXPECT_LT(sv.refracted[2], 0.0) << "every refraction vector points down, vertex " << v;
    EXPECT_NEAR(std::hypot(sv.refracted[0], sv.refracted[1], sv.refracted[2]), 1.0, 1e-12);
  }
  ASSERT_GT(away, model.vertexCount() / 20);
  const ReferenceResult r = reference(s, 1e-3);
  EXPECT_TRUE(allFinite(r.image));
  EXPECT_TRUE(allNonNegative(r.image));
  EXPECT_GT(imageMean(r.image), 0.0);
}

}  // namespace
}  // namespace lightshafts::testing
