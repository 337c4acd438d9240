// The host's depth buffer cuts the shafts at the scene's opaque geometry (renderer.h: DepthTarget).
//
// A wall at a known view depth covers part of a flat-water image through a depth buffer built here
// from the projection formula of renderer.h (independently of the renderer's own linearisation).
// Behind the wall a pixel must receive exactly the light in front of it: the closed form of the
// flat-water model with the ray cut at the wall's distance (its ray length is z_wall |d|, with d the
// pixel's ray scaled to unit forward component). Elsewhere the image must equal the image rendered
// without depth. A depth *test* instead of a cut would drop whole sub-volumes that straddle the
// wall (errors of tens of per cent near it), and ignoring the depth leaves pixels behind it at the
// full-ray value (wall pixels far brighter than the cut closed form).
#include <gtest/gtest.h>

#include <cmath>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"

namespace lightshafts::testing {
namespace {

Scene flatScene(bool ambientAndSky) {
  Scene s;
  s.camera.position = {0, 0, -3};
  s.camera.lookAt = {8, 0, -1.5};
  s.camera.width = 96;
  s.camera.height = 64;
  s.sun.zenithDeg = 30;
  s.sun.irradiance = {1000, 800, 600};
  s.water.absorption = {0.06, 0.05, 0.04};
  s.water.scattering = {0.04, 0.05, 0.06};
  s.water.phase = PhaseModel::HenyeyGreenstein;
  s.water.g = 0.8;
  s.water.ambient = ambientAndSky ? Rgb{2, 3, 4} : Rgb{0, 0, 0};
  s.sky.radiance = ambientAndSky ? Rgb{20, 30, 40} : Rgb{0, 0, 0};
  s.surface.size = 400;
  s.surface.center = {0, 0};
  s.surface.resolution = 8;
  s.surface.waves.clear();
  s.render.maxDistance = 60;
  return s;
}

// Depth of a point at view depth z: d = f/(f-n) - f n / ((f-n) z); zFar = 0: d = 1 - n / z.
double projectDepth(double z, double n, double f, bool reversed) {
  const double d = f > 0 ? f / (f - n) - f * n / ((f - n) * z) : 1.0 - n / z;
  return reversed ? 1.0 - d : d;
}

struct WallCase {
  const char* name;
  double zNear, zFar;
  bool reversed;
  bool ambientAndSky;
};

class HostDepth_ : public GpuTest, public ::testing::WithParamInterface<WallCase> {};

TEST_P(HostDepth_, ShaftsStopAtTheWall) {
  const WallCase& c = GetParam();
  const Scene scene = flatScene(c.ambientAndSky);
  const uint32_t w = scene.camera.width, h = scene.camera.height;
  // The wall covers the left half of the image at view depth 4 m; a second one at 9 m covers the
  // bottom-right quarter; the rest is at the clear value.
  HostDepth depth;
  depth.zNear = float(c.zNear);
  depth.zFar = float(c.zFar);
  depth.reversed = c.reversed;
  depth.values.assign(size_t(w) * h, c.reversed ? 0.0f : 1.0f);
  std::vector<double> wallZ(size_t(w) * h, 0.0);
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      double z = i < w / 2 ? 4.0 : (j >= h / 2 ? 9.0 : 0.0);
      if (z > 0) {
        wallZ[size_t(j) * w + i] = z;
        depth.values[size_t(j) * w + i] = float(projectDepth(z, c.zNear, c.zFar, c.reversed));
      }
    }
  const HeadlessContext::Frame cut = renderGpu(scene, 1, &depth);
  const HeadlessContext::Frame full = renderGpu(scene);
  ASSERT_TRUE(allFinite(cut.image));
  ASSERT_TRUE(allNonNegative(cut.image));

  // Expected: the closed form with the ray ending at the wall; where no wall, the uncut render.
  ImageRgb expectedWall(w, h), gotWall(w, h), expectedOpen(w, h), gotOpen(w, h);
  double sumCut = 0, sumFull = 0;
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      const size_t k = size_t(j) * w + i;
      const float* pc = cut.image.at(i, j);
      const float* pf = full.image.at(i, j);
      if (wallZ[k] > 0) {
        Scene cutScene = scene;
        // float32 depth of the wall: its quantisation is far below the bounds below.
        cutScene.render.maxDistance = std::min(scene.render.maxDistance, wallZ[k] * rayLengthPerViewDepth(scene, i, j));
        const Rgb e = flatWaterPixel(cutScene, i, j).total();
        for (int ch = 0; ch < 3; ++ch) {
          expectedWall.at(i, j)[ch] = float(e[ch]);
          gotWall.at(i, j)[ch] = pc[ch];
          sumCut += pc[ch];
          sumFull += pf[ch];
        }
      } else {
        for (int ch = 0; ch < 3; ++ch) {
          expectedOpen.at(i, j)[ch] = pf[ch];
          gotOpen.at(i, j)[ch] = pc[ch];
        }
      }
    }
  const ErrorStats wall = compareImages(gotWall, expectedWall, 0.01);
  ASSERT_GT(wall.pixels, size_t(w) * h / 3) << wall.describe();
  EXPECT_LE(wall.median, 1e-3) << wall.describe();
  EXPECT_LE(wall.p99, 1e-2) << wall.describe();
  EXPECT_LE(wall.max, 5e-2) << wall.describe();
  // The cut removes light: behind the walls the image is clearly darker than the uncut one.
  EXPECT_LT(sumCut, 0.9 * sumFull);
  const ErrorStats open = compareImages(gotOpen, expectedOpen, 0.0);
  EXPECT_LE(open.max, 1e-6) << "pixels without a wall changed: " << open.describe();
}

INSTANTIATE_TEST_SUITE_P(Projections, HostDepth_,
                         ::testing::Values(WallCase{"Standard", 0.1, 100.0, false, false},
                                           WallCase{"InfiniteFar", 0.05, 0.0, false, false},
                                           WallCase{"Reversed", 0.1, 200.0, true, false},
                                           WallCase{"ReversedInfiniteAmbientSky", 0.1, 0.0, true, true}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace lightshafts::testing
