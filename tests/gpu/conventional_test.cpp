// The conventional method (render.method = conventional, engine/src/passes/conventional_pass.cpp)
// against the flat-water closed form (tests/support/closed_form.cpp, independent of the engine) for
// K = 1, 4 and 16 slabs, and against the CPU reference on a small wavy scene.
//
// What the vertex interpolation gives on flat water. The intensities at the tetrahedra's vertices
// are exact (the light field and both attenuations evaluated at the point), so the only errors are
// the method's interpolations: (1) inside a tetrahedron the intensity g is interpolated linearly,
// while along the rays it falls as exp(-c s) and toward the eye as exp(-c l), and the phase function
// varies with the direction to the eye across the tetrahedron; (2) at the thick vertex the segment
// integral is the trapezoid |B - F| (g(F) + g(B)) / 2; (3) the thick vertex's radiance is
// interpolated linearly in screen space to 0 on the silhouette, while under perspective neither the
// thickness nor thickness x g is linear in screen space. (1) and (2) shrink as the slabs get
// thinner (O(1/K^2) for a smooth integrand), (3) shrinks with the tetrahedra's angular size. So
// flat water is NOT exact for any K here: the bounds below are measured errors (see the comment at
// each case) plus a margin, and they must fall with K.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include <cmath>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"
#include "lightshafts/reference.h"

namespace lightshafts::testing {
namespace {

Scene flatClearScene() {
  Scene s;
  s.camera.position = {0, 0, -6};
  s.camera.lookAt = {-10, -10, -3};
  s.camera.up = {0, 0, 1};
  s.camera.fovYDeg = 60;
  s.camera.width = 96;
  s.camera.height = 64;
  s.sun.zenithDeg = 30;
  s.sun.azimuthDeg = 45;
  s.sun.irradiance = {1000, 800, 600};
  s.water.absorption = {0.006, 0.005, 0.004};
  s.water.scattering = {0.004, 0.005, 0.006};
  s.water.phase = PhaseModel::Isotropic;
  s.water.ambient = {0, 0, 0};
  s.sky.radiance = {0, 0, 0};
  // Every point lit within max_distance of the eye gets its light from |x|, |y| < 90 m.
  s.surface.size = 200;
  s.surface.center = {0, 0};
  s.surface.resolution = 65;
  s.surface.waves.clear();
  s.render.maxDistance = 60;
  s.render.method = Method::Conventional;
  return s;
}

struct SlabCase {
  uint32_t slabs;
  bool hg;              // Henyey-Greenstein g = 0.9 (looking away from the sun: back scatter), else isotropic
  double maxRelRmse;    // bound on the relative RMSE against the closed form
  double maxMeanError;  // bound on |image mean / closed-form mean - 1|
};

class ConventionalFlat : public GpuTest, public ::testing::WithParamInterface<SlabCase> {};

TEST_P(ConventionalFlat, ErrorBoundedAndFallingWithSlabs) {
  Scene scene = flatClearScene();
  scene.render.slabs = GetParam().slabs;
  if (GetParam().hg) scene.water.phase = PhaseModel::HenyeyGreenstein;
  const ImageRgb expected = flatWaterImage(scene);
  const HeadlessContext::Frame frame = renderGpu(scene);
  ASSERT_TRUE(allFinite(frame.image));
  ASSERT_TRUE(allNonNegative(frame.image));
  EXPECT_GT(frame.stats.tetrahedra, 0u);
  EXPECT_GT(frame.stats.cpuPrepareMs, 0.0);
  const ErrorStats st = compareImages(frame.image, expected, 0.01);
  ASSERT_GT(st.pixels, frame.image.pixelCount() / 4) << st.describe();
  EXPECT_LE(st.relRmse, GetParam().maxRelRmse) << st.describe();
  EXPECT_LE(std::abs(st.meanA / st.meanB - 1.0), GetParam().maxMeanError) << st.describe();
  RecordProperty("relRmse", std::to_string(st.relRmse));
  RecordProperty("meanRatio", std::to_string(st.meanA / st.meanB));
}

// Measured (96x64, 65^2 grid over 200 m, clear water, eye 6 m down looking away from the sun):
//   isotropic  K = 1: rel. RMSE 0.201, mean +19.8%;  K = 4: 0.048, +4.8%;  K = 16: 0.026, +0.9%
//   HG g = 0.9 K = 1: 7.10, +577%;  K = 4: 2.19, +210%;  K = 16: 0.157, +15.1%
// The isotropic error is the interpolation along the rays (exp(-c s) over slabs of s_max / K, with
// s_max >= max_distance = 60 m) and the near-eye tetrahedra (see above); with HG the phase
// function, which changes by orders of magnitude across a tetrahedron's angular extent, is
// interpolated from its vertices as well, and dominates.
const SlabCase kSlabCases[] = {
    {1, false, 0.25, 0.25}, {4, false, 0.06, 0.06}, {16, false, 0.035, 0.02},
    {1, true, 8.0, 7.0},    {4, true, 2.5, 2.5},    {16, true, 0.2, 0.2},
};

INSTANTIATE_TEST_SUITE_P(Slabs, ConventionalFlat, ::testing::ValuesIn(kSlabCases),
                         [](const ::testing::TestParamInfo<SlabCase>& i) {
                           std::string name = i.param.hg ? "Hg" : "Iso";
                           name += "K";
                           name += std::to_string(i.param.slabs);
                           return name;
                         });

// Both methods on the same small wavy scene: the built-in default scene at 96x64 with a 32^2 grid
// and the isotropic phase function (with its HG g = 0.75 the conventional method's interpolation
// of the phase function across a tetrahedron adds an error of its own, docs/paper-table.md), image
// means within 2% of the CPU reference. The conventional method samples the light field at the
// slab corners only, and the swell focuses the light a few metres down: where a corner falls near
// a focus its intensity is interpolated over the whole tetrahedron, so the image mean converges
// with K, but not monotonically. Measured conventional mean / reference mean (rel. RMSE), with the
// truncation counted from the eye's depth (conventions.md; the slabs span [0, s_max], which grew by
// the eye's 8.6 m of beam): K = 16: 1.103 (13.3%), 32: 1.005 (4.4%), 64: 0.963 (5.3%),
// 96: 0.985 (3.4%), 128: 0.971 (4.4%), 192: 1.009 (2.5%), 256: 1.014 (2.7%).
TEST_F(GpuTest, ConventionalAndProposedMatchReferenceOnWaves) {
  Scene s = smallDefaultScene(96, 64, 32);
  s.water.phase = PhaseModel::Isotropic;
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ImageRgb ref = renderReference(s, ro).image;
  s.render.method = Method::Proposed;
  const ErrorStats prop = compareImages(renderGpu(s).image, ref, 0.01);
  s.render.method = Method::Conventional;
  s.render.slabs = 256;
  const HeadlessContext::Frame conv = renderGpu(s);
  ASSERT_TRUE(allFinite(conv.image));
  const ErrorStats st = compareImages(conv.image, ref, 0.01);
  EXPECT_NEAR(prop.meanA / prop.meanB, 1.0, 0.02) << "proposed: " << prop.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.02) << "conventional: " << st.describe();
  EXPECT_LE(st.relRmse, 0.06) << "conventional: " << st.describe();
  std::printf("[ conventional K=%u ] %s\n", s.render.slabs, st.describe().c_str());
  RecordProperty("conventionalRelRmse", std::to_string(st.relRmse));
  RecordProperty("conventionalMeanRatio", std::to_string(st.meanA / st.meanB));
  RecordProperty("proposedMeanRatio", std::to_string(prop.meanA / prop.meanB));
}

// A grid x slab count beyond the method's memory limit is refused by setScene with the key named,
// before anything is allocated (600^2 rays x 257 levels would need about 3.3 GB on the CPU).
TEST_F(GpuTest, ConventionalRefusesTooManySlabPoints) {
  Scene s = smallDefaultScene(96, 64, 600);
  s.render.method = Method::Conventional;
  s.render.slabs = 256;
  auto renderer = Renderer::create(sharedContext().deviceInfo());
  ASSERT_TRUE(renderer);
  const Status st = renderer.value()->setScene(s);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("render.slabs"), std::string::npos) << st.error().message;
  s.render.slabs = 8;  // 600^2 x 9 points: accepted
  EXPECT_TRUE(renderer.value()->setScene(s));
}

}  // namespace
}  // namespace lightshafts::testing
