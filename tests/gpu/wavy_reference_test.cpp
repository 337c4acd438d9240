// The proposed method (GPU) against the CPU reference on a wavy scene with caustic focusing.
//
// Bounds: relative RMSE <= 4% and image means within 2% (measured: 2.8% and 0.2%, see
// docs/accuracy.md). Measured on the naive variants, both fail: without the flux ratio
// (D = |t_z|, a flat-water light field under waves) the RMSE is 17.5% and the mean 6.9% high;
// with one unsplit piece per volume (the tetrahedra's affine map over the whole length, which
// ignores how the cross-section changes along the rays) the RMSE is 5.1% and the mean 2.3% high.
#include <gtest/gtest.h>

#include "gpu_fixture.h"
#include "image_stats.h"
#include "lightshafts/reference.h"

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

}  // namespace
}  // namespace lightshafts::testing
