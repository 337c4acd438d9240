// The sea floor (scene key "floor"): view rays end on it, and it is lit by the refracted sunlight
// of the illumination volumes (the caustics) and by the ambient light. On flat water against the
// independent closed form (tests/support/closed_form.cpp); on waves against the CPU reference.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"
#include "lightshafts/reference.h"
#include "tool_run.h"

namespace lightshafts::testing {
namespace {

struct FloorCase {
  const char* name;
  Vec3 eye, lookAt;
  bool ambient;
  double depth;
};

const FloorCase kCases[] = {
    {"DownAtTheFloor", {0, 0, -3}, {2, 0.5, -12}, false, 10.0},
    {"AcrossToTheFloor", {0, 0, -4}, {20, 3, -9}, false, 10.0},
    {"AcrossWithAmbientAndSky", {0, 0, -4}, {20, -3, -6}, true, 10.0},
    {"MurkyShallowFloor", {0, 0, -1}, {4, 1, -3}, true, 3.0},
};

Scene floorScene(const FloorCase& c, bool murky) {
  Scene s;
  s.camera.position = c.eye;
  s.camera.lookAt = c.lookAt;
  s.camera.width = 96;
  s.camera.height = 64;
  s.sun.zenithDeg = 35;
  s.sun.azimuthDeg = 20;
  s.sun.irradiance = {1000, 800, 600};
  s.water.absorption = murky ? Rgb{0.5, 0.3, 0.2} : Rgb{0.06, 0.03, 0.02};
  s.water.scattering = murky ? Rgb{0.3, 0.35, 0.4} : Rgb{0.01, 0.015, 0.02};
  s.water.phase = PhaseModel::HenyeyGreenstein;
  s.water.g = 0.8;
  s.water.ambient = c.ambient ? Rgb{2, 3, 4} : Rgb{0, 0, 0};
  s.sky.radiance = c.ambient ? Rgb{20, 30, 40} : Rgb{0, 0, 0};
  s.surface.size = 200;
  s.surface.center = {c.eye[0], c.eye[1]};
  s.surface.resolution = 9;
  s.floor = Floor{c.depth, {0.6, 0.5, 0.4}};
  return s;
}

class FlatFloor : public GpuTest, public ::testing::WithParamInterface<FloorCase> {};

// Measured: median <= 3.7e-7, p99 <= 7.4e-7 in every view (the bounds: 0.2 %, 2 %). With
// the volumes cut exactly at the floor's plane (their end cap in it) the floor lost its sunlight:
// median 99 %.
TEST_P(FlatFloor, MatchesTheClosedForm) {
  const FloorCase& c = GetParam();
  const Scene s = floorScene(c, c.depth < 5.0);
  const FlatComparison cmp = renderedAgainstFlatClosedForm(s);
  const ErrorStats& st = cmp.stats;
  ASSERT_GT(st.pixels, cmp.frame.image.pixelCount() / 4) << st.describe();
  EXPECT_LE(st.median, 2e-3) << st.describe();
  EXPECT_LE(st.p99, 2e-2) << st.describe();
  // The floor is in view and carries light: the closed form's floor term is part of the image.
  double floorSum = 0.0;
  for (uint32_t j = 0; j < s.camera.height; ++j)
    for (uint32_t i = 0; i < s.camera.width; ++i) floorSum += flatWaterPixel(s, i, j).floor[1];
  EXPECT_GT(floorSum, 0.0);
  std::printf("[ floor ] %s: %s\n", c.name, st.describe().c_str());
}

INSTANTIATE_TEST_SUITE_P(Views, FlatFloor, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<FloorCase>& i) { return std::string(i.param.name); });

// The floor ends the rays: what lay beyond it is gone, and the image differs from no floor.
TEST_F(GpuTest, TheFloorEndsTheViewRays) {
  Scene s = floorScene(kCases[0], false);
  const ImageRgb with = renderGpu(s).image;
  s.floor.reset();
  const ImageRgb without = renderGpu(s).image;
  const ErrorStats st = compareImages(with, without, 0.01);
  EXPECT_GT(st.median, 0.1) << st.describe();
}

// Waves: the floor's caustics through the volumes against the CPU reference, which finds every
// beam through each floor point exactly. Measured (96 x 64, 32^2 grid): relative RMSE 0.05 %,
// means within 0.04 %.
TEST_F(GpuTest, FloorCausticsMatchTheReference) {
  Scene s = smallDefaultScene(96, 64, 32);
  s.camera.position = {0, 0, -2};
  s.camera.lookAt = {4, 0, -8};
  s.floor = Floor{6.0, {0.6, 0.55, 0.45}};
  const ErrorStats st = renderedAgainstReference(s, "floor caustics");
  EXPECT_LE(st.relRmse, 0.01) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.005) << st.describe();
}

// docs/scenes/floor.json at 256² with the same eye and field of view (so the same level of detail
// and pieces) at 41 x 31, the centre pixel's ray through the 320 x 240 frame's pixel (101, 205).
Scene foldFocusScene() {
  Scene s = loadScene((dataDir().parent_path().parent_path() / "docs" / "scenes" / "floor.json").string());
  s.surface.resolution = 256;
  Camera frame = s.camera;  // the preset's 320 x 240 frame
  frame.width = 320;
  frame.height = 240;
  const Vec3 d = viewDirection(frame, 101, 205), e = s.camera.position;
  s.camera.lookAt = {e[0] + d[0], e[1] + d[1], e[2] + d[2]};
  s.camera.width = 41;
  s.camera.height = 31;
  return s;
}

// A caustic focus on the floor that a folded piece carries (docs/scenes/floor.json at 256², its
// 320 x 240 frame's pixel (101, 205): beams meet there through the fold of a piece the hits do not
// bound). The same eye and field of view (so the same level of detail and pieces) at 41 x 31, the
// centre pixel's ray through that pixel's, keeps the reference cheap. Measured: see below;
// counting the one preimage Newton converges to, in the piece the hits bound, gave 94 against
// 1081 (green) at the full frame's pixel.
TEST_F(GpuTest, FloorCausticThroughAFoldedPieceMatchesTheReference) {
  const Scene s = foldFocusScene();
  const ImageRgb gpu = renderGpu(s).image;
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ImageRgb ref = renderReference(s, ro).image;
  std::printf("[ floor caustic through a fold ] centre pixel: GPU %g, reference %g (green)\n", gpu.at(20, 15)[1], ref.at(20, 15)[1]);
  EXPECT_NEAR(gpu.at(20, 15)[1] / ref.at(20, 15)[1], 1.0, 0.01);
  const ErrorStats st = compareImages(gpu, ref, 0.01);
  std::printf("[ floor caustic through a fold ] against the reference: %s\n", st.describe().c_str());
  EXPECT_LE(st.relRmse, 0.01) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.005) << st.describe();
}

// The irradiance output sums the same preimages as the floor's receiver: the host's plane where the
// floor was (z = -7 m, as view depth) against the floor's own sunlight (albedo 1, no ambient light
// or sky), both at the fold's focus: (1/pi) sum_i E_i cos_i e^{-cL} against (1/pi) sum_i E_i
// cos(theta_t) e^{-cL}, equal to within the beams' tilt (cos_i / cos(theta_t) within a few per cent).
TEST_F(GpuTest, IrradianceOutputSumsEveryPreimageAtAFold) {
  Scene withFloor = foldFocusScene();
  withFloor.floor->albedo = {1, 1, 1};
  withFloor.water.ambient = {0, 0, 0};
  withFloor.sky.radiance = {0, 0, 0};
  Scene open = withFloor;
  open.floor.reset();
  const uint32_t w = open.camera.width, h = open.camera.height;
  HeadlessContext& ctx = sharedContext();
  // The view depth of the plane z = -7 along each pixel's ray (the closed form's ray length over flat
  // water: the plane lies below every wave).
  Scene flat = withFloor;
  flat.surface.waves.clear();
  HostDepth depth;
  depth.zNear = 0.1f;
  depth.values.assign(size_t(w) * h, 1.0f);
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      const double l = flatWaterPixel(flat, i, j).rayLength;
      depth.values[size_t(j) * w + i] = float(1.0 - 0.1 / (l / rayLengthPerViewDepth(flat, i, j)));
    }
  auto rf = Renderer::create(ctx.deviceInfo());
  ASSERT_TRUE(rf && rf.value()->setScene(withFloor));
  const ImageRgb floorImage = ctx.render(*rf.value(), w, h).image;
  auto ro = Renderer::create(ctx.deviceInfo());
  ASSERT_TRUE(ro && ro.value()->setScene(open));
  ImageRgb irradiance;
  const ImageRgb cut = ctx.render(*ro.value(), w, h, &depth, nullptr, &irradiance).image;
  // The floor's receiver term: the floor image less the in-scatter up to it.
  const double ct = std::sqrt(1.0 - std::pow(std::sin(open.sun.zenithDeg * M_PI / 180.0) / open.water.ior, 2.0));
  const uint32_t ci = 20, cj = 15;
  const double L = flatWaterPixel(flat, ci, cj).rayLength;
  const double c = open.water.absorption[1] + open.water.scattering[1];
  const double receiver = floorImage.at(ci, cj)[1] - cut.at(ci, cj)[1];
  const double fromIrradiance = irradiance.at(ci, cj)[1] * ct * std::exp(-c * L) / M_PI;
  std::printf("[ irradiance at a fold ] centre pixel: floor's sunlight %g, from the irradiance output %g\n", receiver, fromIrradiance);
  EXPECT_NEAR(fromIrradiance / receiver, 1.0, 0.05);
}

}  // namespace
}  // namespace lightshafts::testing
