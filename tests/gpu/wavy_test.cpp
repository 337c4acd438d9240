// Wavy water: finite, non-negative, bit-for-bit reproducible, validation-clean.
#include <gtest/gtest.h>

#include <cstring>

#include "gpu_fixture.h"
#include "image_stats.h"

namespace lightshafts::testing {
namespace {

Scene smallWavy() { return smallDefaultScene(96, 64, 32); }

TEST_F(GpuTest, WavySceneIsFiniteAndNonNegative) {
  const HeadlessContext::Frame f = renderGpu(smallWavy());
  EXPECT_TRUE(allFinite(f.image));
  EXPECT_TRUE(allNonNegative(f.image));
  EXPECT_GT(imageMean(f.image), 0.0);
  EXPECT_GT(f.stats.volumesKept, 0u);
  EXPECT_FALSE(f.stats.overflow);
}

// The decomposition writes at offsets from an integer scan, so the draw order and therefore the
// additive sum are independent of scheduling: two renders (two renderers) match to the bit.
TEST_F(GpuTest, WavySceneIsBitForBitReproducible) {
  const Scene s = smallWavy();
  const HeadlessContext::Frame a = renderGpu(s);
  const HeadlessContext::Frame b = renderGpu(s, 2);
  ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size());
  EXPECT_EQ(0, std::memcmp(a.image.rgb.data(), b.image.rgb.data(), a.image.rgb.size() * sizeof(float)));
  EXPECT_EQ(a.stats.trianglesNeeded, b.stats.trianglesNeeded);
}

}  // namespace
}  // namespace lightshafts::testing
