// render.shafts_row_step: the shafts drawn at every k-th row only and interpolated between those
// rows by the composite (docs/accuracy.md, "What each simplification costs: the row step"). The
// drawn rows are the frame's own rays, the rows between are close to the full frame's, and a frame
// whose host gives a depth is drawn at every row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gpu_fixture.h"
#include "image_stats.h"
#include "tool_run.h"

namespace lightshafts::testing {
namespace {

// The default scene, small, with its ambient light and sky (the composite adds them at every row);
// `tolerance`: render.shafts_row_tolerance (0: the interpolation alone, no pixel drawn again).
Scene rows(uint32_t step, double tolerance = 0.0) {
  Scene s = smallDefaultScene(160, 120, 65);
  s.render.shaftsRowStep = step;
  s.render.shaftsRowTolerance = tolerance;
  return s;
}

// Choppy water (docs/scenes/choppy.json), small: caustics sharp in every direction near the sun.
Scene choppy(uint32_t step, double tolerance) {
  Scene s = loadScene((dataDir().parent_path().parent_path() / "docs" / "scenes" / "choppy.json").string());
  s.camera.width = 160;
  s.camera.height = 120;
  s.surface.resolution = 65;
  s.render.shaftsRowStep = step;
  s.render.shaftsRowTolerance = tolerance;
  return s;
}

// The pixels in which two images differ.
double differingFraction(const ImageRgb& a, const ImageRgb& b) {
  size_t n = 0;
  for (size_t p = 0; p < size_t(a.width) * a.height; ++p)
    n += a.rgb[3 * p] != b.rgb[3 * p] || a.rgb[3 * p + 1] != b.rgb[3 * p + 1] || a.rgb[3 * p + 2] != b.rgb[3 * p + 2];
  return double(n) / (double(a.width) * a.height);
}

double maxValue(const ImageRgb& im) {
  double m = 0.0;
  for (float v : im.rgb) m = std::max(m, double(v));
  return m;
}

// At k = 3 the drawn row i is the frame's row 3 i + 1 (its centre at y = (i + 1/2) 3), where the
// interpolation's weight is all on it: those rows equal the full frame's up to the order of the
// additions (the shafts and the composite's terms are summed in another order). Measured: 1.4e-5
// of the image's peak.
TEST_F(GpuTest, RowStepDrawsItsRowsWithTheFramesOwnRays) {
  const HeadlessContext::Frame full = renderGpu(rows(1)), step = renderGpu(rows(3));
  EXPECT_EQ(full.stats.shaftsRowStep, 1u);
  EXPECT_EQ(step.stats.shaftsRowStep, 3u);
  const ImageRgb &a = step.image, &b = full.image;
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  const double peak = maxValue(b);
  double worst = 0.0, between = 0.0;
  for (uint32_t j = 0; j < a.height; ++j)
    for (uint32_t i = 0; i < a.width * 3; ++i) {
      const double d = std::abs(double(a.rgb[size_t(j) * a.width * 3 + i]) - double(b.rgb[size_t(j) * a.width * 3 + i])) / peak;
      if (j % 3 == 1) worst = std::max(worst, d);
      else between = std::max(between, d);
    }
  EXPECT_LE(worst, 5e-5) << worst;
  EXPECT_GT(between, 1e-3);  // the rows between are interpolated, not drawn
  if (full.stats.pipelineStatisticsValid && step.stats.pipelineStatisticsValid)
    EXPECT_LT(double(step.stats.fragmentsShaded), 0.5 * double(full.stats.fragmentsShaded));
}

// Measured at 160 x 120, 65^2 (a small image: its shafts are thinner in pixels than at 640 x 480,
// where k = 2 adds 0.20 %): k = 2 relative RMSE 0.41 %, p99 4.1 %, means 1.00028; k = 4 0.74 %,
// p99 7.6 %, means 1.0011 (holding the first and last drawn rows' values instead of extrapolating
// them: 0.61 % and 1.56 %, the rows near the sun at the top).
TEST_F(GpuTest, RowStepStaysCloseToEveryRow) {
  const ImageRgb full = renderGpu(rows(1)).image;
  const ErrorStats two = compareImages(renderGpu(rows(2)).image, full, 0.01);
  EXPECT_LE(two.relRmse, 0.006) << two.describe();
  EXPECT_NEAR(two.meanA / two.meanB, 1.0, 6e-4) << two.describe();
  const ErrorStats four = compareImages(renderGpu(rows(4)).image, full, 0.01);
  EXPECT_LE(four.relRmse, 0.011) << four.describe();
  EXPECT_GT(four.relRmse, two.relRmse) << four.describe();
  EXPECT_NEAR(four.meanA / four.meanB, 1.0, 2e-3) << four.describe();
}

// Without ambient light and sky the composite only adds the rows (its early return): the drawn rows
// are the full frame's too.
TEST_F(GpuTest, RowStepDrawsItsRowsWithoutAmbientOrSky) {
  Scene one = rows(1), three = rows(3);
  for (Scene* s : {&one, &three}) {
    s->water.ambient = {0, 0, 0};
    s->sky.radiance = {0, 0, 0};
  }
  const ImageRgb a = renderGpu(three).image, b = renderGpu(one).image;
  const double peak = maxValue(b);
  double worst = 0.0;
  for (uint32_t j = 1; j < a.height; j += 3)
    for (uint32_t i = 0; i < a.width * 3; ++i)
      worst = std::max(worst, std::abs(double(a.rgb[size_t(j) * a.width * 3 + i]) - double(b.rgb[size_t(j) * a.width * 3 + i])) / peak);
  EXPECT_LE(worst, 5e-5) << worst;
}

// Heights that k does not divide: the last drawn row is the last whose centre lies inside the frame
// (an image row below the viewport's edge would hold nothing, and the bottom rows would fade toward
// it: k = 3 at 76 rows put 1.05 where every row has 2.54; holding the last drawn row's value, 6-8 %
// too much). Each of the last rows stays within a few per cent of the full frame's row mean; a frame
// a row tall draws that row.
TEST_F(GpuTest, RowStepKeepsTheBottomRowsAtAnyHeight) {
  const std::pair<uint32_t, uint32_t> cases[] = {{76, 3}, {75, 2}, {77, 4}, {1, 8}};
  for (const auto& [height, k] : cases) {
    Scene one = smallDefaultScene(101, height, 33), step = one;
    step.render.shaftsRowStep = k;
    step.render.shaftsRowTolerance = 0.0;
    const HeadlessContext::Frame a = renderGpu(step), b = renderGpu(one);
    const uint32_t w = b.image.width;
    for (uint32_t j = height >= 3 ? height - 3 : 0; j < height; ++j) {
      double sa = 0, sb = 0;
      for (uint32_t i = 0; i < w; ++i) {
        sa += a.image.at(i, j)[1];
        sb += b.image.at(i, j)[1];
      }
      EXPECT_NEAR(sa / sb, 1.0, 0.05) << "height " << height << ", k " << k << ", row " << j;
    }
    EXPECT_EQ(a.stats.shaftsRowStep, std::min(k, height)) << "height " << height;
  }
}

TEST_F(GpuTest, RowStepIsDeterministic) {
  const ImageRgb a = renderGpu(rows(2)).image, b = renderGpu(rows(2)).image;
  EXPECT_TRUE(a.rgb == b.rgb);
}

// A host depth ends rays at the host's geometry, whose edges the rows would blur: the frame is drawn
// at every row, bit for bit the frame without the row step.
TEST_F(GpuTest, RowStepDrawsEveryRowWithAHostDepth) {
  const Scene one = rows(1), two = rows(2);
  HostDepth depth;
  depth.zNear = 0.05f;
  depth.zFar = 0.0f;
  depth.reversed = false;
  depth.values.assign(size_t(one.camera.width) * one.camera.height, 1.0f - 0.05f / 6.0f);  // a wall 6 m away
  for (uint32_t j = 0; j < one.camera.height; ++j)
    for (uint32_t i = 0; i < one.camera.width / 2; ++i) depth.values[size_t(j) * one.camera.width + i] = 1.0f;  // nothing
  const HeadlessContext::Frame a = renderGpu(two, 1, &depth), b = renderGpu(one, 1, &depth);
  EXPECT_EQ(a.stats.shaftsRowStep, 1u);
  EXPECT_TRUE(a.image.rgb == b.image.rgb);
}

// ---- the refinement (render.shafts_row_tolerance) --------------------------------------------------
// A tolerance so small that every pixel whose drawn rows curve at all is drawn again at its own row:
// the frame is the one of every row (the refining draw's hulls, order and blending are every row's;
// the unmarked pixels are those where the rows are flat, which the interpolation reproduces).
TEST_F(GpuTest, RowRefinementAtATinyToleranceDrawsEveryRow) {
  for (uint32_t k : {3u, 4u}) {
    const ImageRgb full = renderGpu(rows(1)).image, refined = renderGpu(rows(k, 1e-12)).image;
    const ErrorStats st = compareImages(refined, full, 0.01);
    EXPECT_LE(st.relRmse, 1e-6) << "k " << k << ": " << st.describe();
    EXPECT_LE(differingFraction(refined, full), 0.01) << "k " << k;
  }
}

// On choppy water the interpolation alone errs where the caustics near the sun are sharp (2-3 % at
// 640 x 480); the refinement draws those pixels again. It changes only the pixels it marks (the
// others are the interpolation's, bit for bit), and it brings the error down. Measured at 160 x 120,
// 65^2, k = 4 (the caustics are thinner in pixels than at 640 x 480): the interpolation 6.8 %
// relative RMSE against every row, refined at 0.02 0.70 % (0.80 % before the extrapolated rows'
// estimate was weighed by |w (w - 1)| / 2; 1.2 % with the interior differences alone at the edges),
// 41 % of the pixels drawn again.
TEST_F(GpuTest, RowRefinementBoundsTheInterpolationsError) {
  const ImageRgb full = renderGpu(choppy(1, 0.0)).image;
  const ImageRgb plain = renderGpu(choppy(4, 0.0)).image, refined = renderGpu(choppy(4, 0.02)).image;
  const ErrorStats a = compareImages(plain, full, 0.01), b = compareImages(refined, full, 0.01);
  EXPECT_LE(b.relRmse, 0.5 * a.relRmse) << "interpolated " << a.describe() << "; refined " << b.describe();
  EXPECT_LE(b.relRmse, 0.009) << b.describe();
  const double changed = differingFraction(refined, plain);
  EXPECT_GT(changed, 0.005);  // some pixels were drawn again ...
  EXPECT_LT(changed, 0.6);    // ... not all
  // Every changed pixel is the full frame's own (drawn at its row).
  const double peak = maxValue(full);
  double worst = 0.0;
  for (size_t i = 0; i < refined.rgb.size(); ++i)
    if (refined.rgb[i] != plain.rgb[i]) worst = std::max(worst, std::abs(double(refined.rgb[i]) - double(full.rgb[i])) / peak);
  EXPECT_LE(worst, 1e-5) << worst;
}

// The default, "auto": every 4th row, refined, on waves without floor or objects; every row on flat
// water, with a floor, or with the refinement off (FrameStats says what was drawn).
TEST_F(GpuTest, AutoRowStepDrawsEveryFourthRowOnlyOnWavesWithoutReceivers) {
  Scene waves = smallDefaultScene(160, 120, 33);
  ASSERT_EQ(waves.render.shaftsRowStep, Render::kAutoRowStep);
  EXPECT_EQ(renderGpu(waves).stats.shaftsRowStep, Render::kAutoRowStepWaves);
  Scene flat = waves;
  for (Wave& w : flat.surface.waves) w.amplitude = 0.0;
  EXPECT_EQ(renderGpu(flat).stats.shaftsRowStep, 1u);
  Scene floor = waves;
  floor.floor = Floor{};
  EXPECT_EQ(renderGpu(floor).stats.shaftsRowStep, 1u);
  Scene off = waves;
  off.render.shaftsRowTolerance = 0.0;
  EXPECT_EQ(renderGpu(off).stats.shaftsRowStep, 1u);
}

TEST_F(GpuTest, RowRefinementIsDeterministic) {
  const ImageRgb a = renderGpu(choppy(4, 0.02)).image, b = renderGpu(choppy(4, 0.02)).image;
  EXPECT_TRUE(a.rgb == b.rgb);
}

}  // namespace
}  // namespace lightshafts::testing
