// Flat water: the proposed method on the GPU against the closed form of docs/conventions.md,
// computed independently in tests/support/closed_form.cpp (never by the renderer's code).
//
// Bounds (over pixels brighter than 1% of the image maximum): median relative error <= 0.1%,
// 99th percentile <= 1%, no pixel off by more than 5%. A crack between sub-volumes drops a whole
// volume's contribution from a pixel and double counting adds one: with these grids each pixel
// sees a handful of volumes, so either shows as a pixel error far above 5%.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"

namespace lightshafts::testing {
namespace {

struct FlatCase {
  const char* name;
  double sunZenith;
  double sunAzimuth;
  Vec3 eye;
  Vec3 lookAt;
  Vec3 up;
  bool hg;        // Henyey-Greenstein g = 0.9, else isotropic
  bool murky;     // c ~ 2/m, else c ~ 0.01/m
  uint32_t grid;  // surface vertices per side
  bool ambientAndSky = false;
};

Scene flatScene(const FlatCase& c) {
  Scene s;
  s.camera.position = c.eye;
  s.camera.lookAt = c.lookAt;
  s.camera.up = c.up;
  s.camera.fovYDeg = 60;
  s.camera.width = 96;
  s.camera.height = 64;
  s.sun.zenithDeg = c.sunZenith;
  s.sun.azimuthDeg = c.sunAzimuth;
  s.sun.irradiance = {1000, 800, 600};
  if (c.murky) {
    s.water.absorption = {1.2, 1.0, 0.9};
    s.water.scattering = {0.8, 1.0, 1.1};
  } else {
    s.water.absorption = {0.006, 0.005, 0.004};
    s.water.scattering = {0.004, 0.005, 0.006};
  }
  s.water.phase = c.hg ? PhaseModel::HenyeyGreenstein : PhaseModel::Isotropic;
  s.water.g = 0.9;
  s.water.ambient = c.ambientAndSky ? Rgb{2, 3, 4} : Rgb{0, 0, 0};
  s.sky.radiance = c.ambientAndSky ? Rgb{20, 30, 40} : Rgb{0, 0, 0};
  // The patch covers every point the camera can see within max_distance, lit or not.
  s.surface.size = 400;
  s.surface.center = {c.eye[0], c.eye[1]};
  s.surface.resolution = c.grid;
  s.surface.waves.clear();
  s.render.maxDistance = 60;
  return s;
}

class FlatWater : public GpuTest, public ::testing::WithParamInterface<FlatCase> {};

TEST_P(FlatWater, MatchesClosedForm) {
  const FlatComparison c = renderedAgainstFlatClosedForm(flatScene(GetParam()));
  const ErrorStats& st = c.stats;
  ASSERT_GT(st.pixels, c.frame.image.pixelCount() / 4) << "too few lit pixels to test: " << st.describe();
  EXPECT_LE(st.median, 1e-3) << st.describe();
  EXPECT_LE(st.p99, 1e-2) << st.describe();
  EXPECT_LE(st.max, 5e-2) << st.describe();
  RecordProperty("median", std::to_string(st.median));
  RecordProperty("p99", std::to_string(st.p99));
  RecordProperty("max", std::to_string(st.max));
}

// Refracted sun direction for aiming the camera along a refraction vector.
Vec3 alongRefraction(double zenithDeg, double sign) {
  const double st = std::sin(zenithDeg * M_PI / 180) / 1.333, ct = std::sqrt(1 - st * st);
  return {-sign * st * 10, 0, -sign * ct * 10};  // sun at azimuth 0: light travels toward -x, down
}

const FlatCase kCases[] = {
    {"Sun30LookDownIsoMurky", 30, 90, {0, 0, -2}, {0, 3, -8}, {0, 0, 1}, false, true, 17},
    {"Sun0HorizontalHgMurky", 0, 0, {0, 0, -4}, {0, 10, -4}, {0, 0, 1}, true, true, 9},
    {"Sun60LookUpAlongRefractionHgClear", 60, 0, {0, 0, -10}, {0, 0, 0}, {0, 1, 0}, true, false, 17},
    {"Sun60LookDownAwayHgMurky", 60, 0, {0, 0, -3}, {-5, 0, -6}, {0, 0, 1}, true, true, 17},
    {"Sun30DeepEyeLookDownHgMurky", 30, 0, {0, 0, -6}, {10, 0, -9}, {0, 0, 1}, true, true, 17},
    {"Sun0LookUpInsideWindowIsoClear", 0, 0, {0, 0, -5}, {1, 0, 0}, {1, 0, 0}, false, false, 17},
    {"Sun30LookUpOutsideWindowHgClear", 30, 0, {0, 0, -5}, {10, 0, 0.77}, {0, 0, 1}, true, false, 17},
    {"Sun60HorizontalTowardSunHgClear", 60, 0, {0, 0, -8}, {10, 0, -8}, {0, 0, 1}, true, false, 33},
    {"Sun85HorizontalAwayIsoMurky", 85, 0, {0, 0, -3}, {-10, 0, -3}, {0, 0, 1}, false, true, 33},
    {"Sun30AwayFromSunSlightlyUpIsoClear", 30, 45, {0, 0, -6}, {-10, -10, -3}, {0, 0, 1}, false, false, 33},
    {"Sun85LookUpInsideWindowHgClear", 85, 0, {0, 0, -5}, {0.5, 0, 0}, {1, 0, 0}, true, false, 17},
    {"Sun0LookStraightDownAlongRefractionIsoClear", 0, 0, {0, 0, -3}, {0, 0, -20}, {1, 0, 0}, false, false, 17},
    {"Sun30AmbientSkyLookUpHgClear", 30, 0, {0, 0, -4}, {6, 0, 0}, {0, 0, 1}, true, false, 17, true},
};

INSTANTIATE_TEST_SUITE_P(Cases, FlatWater, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<FlatCase>& i) { return std::string(i.param.name); });

// Looking straight down the refracted beam: every volume projects to a sliver or a point.
TEST_F(GpuTest, FlatWaterAlongRefractionVector) {
  FlatCase c{"along", 40, 0, {0, 0, -6}, {0, 0, 0}, {0, 1, 0}, true, false, 17};
  const Vec3 d = alongRefraction(40, -1);  // toward the sun's image
  c.lookAt = {c.eye[0] + d[0], c.eye[1] + d[1], c.eye[2] + d[2]};
  const Scene scene = flatScene(c);
  const ErrorStats st = renderedAgainstFlatClosedForm(scene).stats;
  EXPECT_LE(st.median, 1e-3) << st.describe();
  EXPECT_LE(st.p99, 1e-2) << st.describe();
  EXPECT_LE(st.max, 5e-2) << st.describe();
}

// Murky water with the eye 2 m down (absorption 20 /m, scattering 2 /m, HG g = 0.8, looking
// across): all its light is far below 1e-6 of the sun's, and a cut counted from the surface drew
// nothing (an image 1e5 times too dark). The truncation counts from the eye's depth, so the image
// equals the closed form with no truncation at all (tolerance 1e-30), pixel by pixel and in mean.
TEST_F(GpuTest, MurkyWaterKeepsTheLightAroundTheEye) {
  FlatCase c{"murky", 30, 0, {0, 0, -2}, {10, 0, -2}, {0, 0, 1}, true, true, 9};
  Scene scene = flatScene(c);
  scene.water.absorption = {20, 20, 20};
  scene.water.scattering = {2, 2, 2};
  scene.water.g = 0.8;
  const HeadlessContext::Frame frame = renderGpu(scene);
  Scene exact = scene;
  exact.render.tolerance = 1e-30;
  const ImageRgb expected = flatWaterImage(exact);
  ASSERT_TRUE(allFinite(frame.image));
  const double meanGpu = imageMean(frame.image), meanExact = imageMean(expected);
  ASSERT_GT(meanExact, 0.0);
  EXPECT_NEAR(meanGpu / meanExact, 1.0, 0.01) << "GPU mean " << meanGpu << ", closed form " << meanExact;
  const ErrorStats st = compareImages(frame.image, expected, 0.01);
  ASSERT_GT(st.pixels, frame.image.pixelCount() / 4) << st.describe();
  EXPECT_LE(st.median, 1e-3) << st.describe();
  EXPECT_LE(st.p99, 1e-2) << st.describe();
}

}  // namespace
}  // namespace lightshafts::testing
