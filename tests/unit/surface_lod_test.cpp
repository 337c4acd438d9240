// The level of detail of waves (engine/src/lod/surface_lod.h): a restricted quadtree over the grid
// whose triangles tile the patch without cracks or T-junctions.
#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "lod/surface_lod.h"

namespace lightshafts {
namespace {

lod::GridLodInput view(uint32_t n, double pixels) {
  lod::GridLodInput in;
  in.n = n;
  in.size = 40.0;
  in.maxWaveHeight = 0.1;
  in.eye = {-18.0, -18.0, -3.0};  // near one corner, looking across
  in.refraction = {0.3, 0.1, -0.95};
  in.pixelsPerRadian = 480.0 / (2.0 * 0.577);
  in.maxCellPixels = pixels;
  return in;
}

// Twice the signed area of triangle (a, b, c) in grid index units.
long area2(uint32_t n, uint32_t a, uint32_t b, uint32_t c) {
  const long ax = a % n, ay = a / n, bx = b % n, by = b / n, cx = c % n, cy = c / n;
  return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

TEST(SurfaceLod, TrianglesTileThePatchWithoutCracksOrTJunctions) {
  for (const uint32_t n : {9u, 33u, 100u, 129u, 257u}) {
    for (const double pixels : {2.0, 16.0, 64.0, 1e4}) {
      const lod::GridLodInput in = view(n, pixels);
      const lod::GridLod g = lod::buildGridLod(in);
      if (g.empty()) continue;
      SCOPED_TRACE("n " + std::to_string(n) + ", pixels " + std::to_string(pixels));
      long total = 0;
      std::map<std::pair<uint32_t, uint32_t>, int> edges;  // undirected edge -> triangles using it
      for (const gpu::LodVolumeGpu& v : g.volumes) {
        const long a = area2(n, v.v0, v.v1, v.v2);
        ASSERT_NE(a, 0) << "degenerate triangle";
        total += a > 0 ? a : -a;
        for (const auto& [p, q] : {std::pair{v.v0, v.v1}, std::pair{v.v1, v.v2}, std::pair{v.v2, v.v0}})
          ++edges[{std::min(p, q), std::max(p, q)}];
      }
      EXPECT_EQ(total, 2L * (n - 1) * (n - 1)) << "the triangles cover the patch once";
      // Conforming: an edge inside the patch is shared by exactly two triangles (a T-junction would
      // leave the coarse edge alone), an edge on its border belongs to one.
      for (const auto& [e, count] : edges) {
        const uint32_t ax = e.first % n, ay = e.first / n, bx = e.second % n, by = e.second / n;
        const bool border = (ax == bx && (ax == 0 || ax == n - 1)) || (ay == by && (ay == 0 || ay == n - 1));
        ASSERT_EQ(count, border ? 1 : 2) << "edge (" << ax << "," << ay << ")-(" << bx << "," << by << ")";
      }
      // Every coarse block's volumes are contiguous and point back at it, and every volume that
      // names a block is one of its own.
      ASSERT_FALSE(g.blocks.empty());
      size_t named = 0;
      for (const gpu::LodVolumeGpu& v : g.volumes) named += v.block != gpu::kLodFineVolume;
      size_t owned = 0;
      for (size_t b = 0; b < g.blocks.size(); ++b) {
        EXPECT_GE(g.blocks[b].cells, 2u);
        EXPECT_GE(g.blocks[b].volumeCount, 2u);
        EXPECT_LE(g.blocks[b].volumeCount, 8u);
        owned += g.blocks[b].volumeCount;
        for (uint32_t v = g.blocks[b].firstVolume; v < g.blocks[b].firstVolume + g.blocks[b].volumeCount; ++v)
          EXPECT_EQ(g.volumes[v].block, b);
      }
      EXPECT_EQ(named, owned);
    }
  }
}

TEST(SurfaceLod, NeighbouringLeavesDifferByAtMostOneLevel) {
  for (const uint32_t n : {33u, 129u, 257u}) {
    const lod::GridLodInput in = view(n, 1e4);
    const std::vector<uint8_t> L = lod::gridLodLevels(in);
    const uint32_t cells = n - 1;
    int coarsest = 0;
    for (uint32_t j = 0; j < cells; ++j)
      for (uint32_t i = 0; i < cells; ++i) {
        coarsest = std::max<int>(coarsest, L[j * cells + i]);
        if (i + 1 < cells) {
          ASSERT_LE(std::abs(int(L[j * cells + i]) - int(L[j * cells + i + 1])), 1) << i << "," << j;
        }
        if (j + 1 < cells) {
          ASSERT_LE(std::abs(int(L[j * cells + i]) - int(L[(j + 1) * cells + i])), 1) << i << "," << j;
        }
      }
    EXPECT_GE(coarsest, 3) << "a far view coarsens the far side";
  }
}

TEST(SurfaceLod, FinerNearTheEyeCoarserFarAway) {
  const lod::GridLodInput in = view(257, 16.0);
  const std::vector<uint8_t> L = lod::gridLodLevels(in);
  const uint32_t cells = 256;
  // The eye is above cell ~(5, 5) (seen along t); the far corner is 40 m away.
  EXPECT_EQ(L[5 * cells + 20], 0);
  EXPECT_GT(L[(cells - 1) * cells + (cells - 1)], 1);
}

// render.lod_attenuation only lets blocks grow: every cell's leaf is at least as coarse as without
// it, and the far corner's (about 53 m from the eye 3 m down: its light runs some 50 m farther than
// the light at the eye's depth) much coarser, while next to the eye, where the growth is e^0, the
// cells stay single.
TEST(SurfaceLod, AttenuationCoarsensOnlyWhereTheLightIsDim) {
  const lod::GridLodInput plain = view(257, 16.0);
  lod::GridLodInput dim = plain;
  dim.attenuation = 0.22;
  const std::vector<uint8_t> a = lod::gridLodLevels(plain), b = lod::gridLodLevels(dim);
  const uint32_t cells = 256;
  for (size_t i = 0; i < a.size(); ++i) ASSERT_GE(b[i], a[i]) << "cell " << i;
  EXPECT_EQ(b[5 * cells + 20], 0);
  EXPECT_GE(b[(cells - 1) * cells + (cells - 1)], a[(cells - 1) * cells + (cells - 1)] + 2);
  EXPECT_LT(lod::buildGridLod(dim).volumes.size(), lod::buildGridLod(plain).volumes.size() / 2);
}

// The light straight above a deep eye has run no farther to reach it than the light at the eye's
// depth has run from the surface: however far away, it is not dimmer, and keeps its detail. And an
// eye above the water sees the brightest light, just below the surface, through no water at all.
TEST(SurfaceLod, AttenuationCountsTheLightsPathNotTheDistance) {
  lod::GridLodInput deep = view(257, 16.0);
  deep.eye = {0.0, 0.0, -30.0};
  deep.refraction = {0.0, 0.0, -1.0};
  lod::GridLodInput dim = deep;
  dim.attenuation = 0.22;
  const std::vector<uint8_t> a = lod::gridLodLevels(deep), b = lod::gridLodLevels(dim);
  const uint32_t cells = 256;
  EXPECT_EQ(b[128 * cells + 128], a[128 * cells + 128]);  // 30 m away, straight above the eye
  EXPECT_GT(b[0], a[0]);                                   // the corner: 40 m away, 10 m beyond the eye's depth
  lod::GridLodInput above = view(257, 16.0);
  above.eye = {-18.0, -18.0, 2.0};
  lod::GridLodInput aboveDim = above;
  aboveDim.attenuation = 0.22;
  EXPECT_EQ(lod::gridLodLevels(aboveDim), lod::gridLodLevels(above));
}

TEST(SurfaceLod, NothingCoarsensWithoutABudgetOrCloseUp) {
  EXPECT_TRUE(lod::buildGridLod(view(129, 0.0)).empty());
  EXPECT_FALSE(lod::buildGridLod(view(129, 16.0)).empty());
  // Cells of 3.1 m project to 1300 / d pixels: 2 pixels only beyond 650 m, outside a 400 m patch.
  lod::GridLodInput wide = view(129, 2.0);
  wide.size = 400.0;
  wide.eye = {0, 0, -3};
  EXPECT_TRUE(lod::buildGridLod(wide).empty());
}

TEST(SurfaceLod, Deterministic) {
  const lod::GridLod a = lod::buildGridLod(view(257, 16.0)), b = lod::buildGridLod(view(257, 16.0));
  ASSERT_EQ(a.volumes.size(), b.volumes.size());
  for (size_t i = 0; i < a.volumes.size(); ++i) {
    EXPECT_EQ(a.volumes[i].v0, b.volumes[i].v0);
    EXPECT_EQ(a.volumes[i].block, b.volumes[i].block);
  }
}

}  // namespace
}  // namespace lightshafts
