// The proposed method (GPU) against the CPU reference on a wavy scene with caustic focusing.
//
// Bounds: relative RMSE <= 4% and image means within 2% (measured: 2.8% and 0.2%, see
// docs/accuracy.md). Measured on the naive variants, both fail: without the flux ratio
// (D = |t_z|, a flat-water light field under waves) the RMSE is 17.5% and the mean 6.9% high;
// with one unsplit piece per volume (the tetrahedra's affine map over the whole length, which
// ignores how the cross-section changes along the rays) the RMSE is 5.1% and the mean 2.3% high.
//
// Choppy water on a coarse grid (docs/scenes/choppy.json, 64^2, 96x72): its foci lie a metre down,
// and a volume's corner rays cross at different depths. Split only where the cross-section
// inverts along the mean beam, a piece folds between those depths and the fragment counts the
// fold's light once: relative RMSE 6.9%, mean 0.9872. Split at every corner ray's focus too
// (hulls.comp, splitLevels), only the slabs between one corner's focus and another's fold: 3.3%,
// 0.9945. Those slabs integrated over s, every preimage counted (volumes.frag, foldedLight):
// 1.08%, 0.9992. Bounds 2% and 0.3%.
#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "image_stats.h"
#include "lightshafts/reference.h"
#include "lightshafts/scene.h"
#include "tool_run.h"

namespace lightshafts::testing {
namespace {

TEST_F(GpuTest, WavySceneMatchesReference) {
  const Scene s = smallDefaultScene(96, 64, 32);
  const ImageRgb gpu = renderGpu(s).image;
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ImageRgb ref = renderReference(s, ro).image;
  const ErrorStats st = compareImages(gpu, ref, 0.01);
  EXPECT_LE(st.relRmse, 0.04) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.02) << st.describe();
  RecordProperty("relRmse", std::to_string(st.relRmse));
  RecordProperty("meanRatio", std::to_string(st.meanA / st.meanB));
}

TEST_F(GpuTest, ChoppyCoarseGridCountsTheLightOfFoldedPieces) {
  Scene s = loadScene((dataDir().parent_path().parent_path() / "docs" / "scenes" / "choppy.json").string());
  s.camera.width = 96;
  s.camera.height = 72;
  s.surface.resolution = 64;
  const ErrorStats st = renderedAgainstReference(s, "choppy 64^2");
  EXPECT_LE(st.relRmse, 0.02) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.003) << st.describe();
}

}  // namespace
}  // namespace lightshafts::testing
