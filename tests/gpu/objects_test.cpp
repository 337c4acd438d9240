// Submerged objects (scene key "objects": boxes and spheres): view rays end on them, they shadow
// the shafts, the floor and each other, and they receive the refracted sunlight. On flat water
// against the independent closed form (tests/support/closed_form.cpp); on waves against the CPU
// reference, which tests the visibility of every point along its own beam.
#include <gtest/gtest.h>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"
#include "tool_run.h"

namespace lightshafts::testing {
namespace {

struct ObjectsCase {
  const char* name;
  Vec3 eye, lookAt;
  bool ambient;
};

const ObjectsCase kCases[] = {
    {"AcrossTheShadows", {0, -6, -8}, {5, 0, -9}, false},
    {"UpAtTheBoxAgainstSnellsWindow", {5.5, 0.3, -11}, {5, 0, -5}, true},
    {"DownAtTheFloor", {1, 0, -6}, {4, 0.5, -12}, false},
    {"AcrossWithAmbientAndSky", {-2, 3, -6}, {8, 0, -7}, true},
};

// The issue's example: a floor 12 m down, a box and a sphere, the sun 30 degrees from the zenith.
Scene objectsScene(const ObjectsCase& c) {
  Scene s = flatFloorScene(c.eye, c.lookAt, c.ambient);
  SceneObject box;
  box.shape = SceneObject::Shape::Box;
  box.min = {4, -1, -7};
  box.max = {6, 1, -5};
  box.albedo = {0.3, 0.3, 0.3};
  SceneObject sphere;
  sphere.shape = SceneObject::Shape::Sphere;
  sphere.center = {8, 2, -6};
  sphere.radius = 1.5;
  sphere.albedo = {0.5, 0.5, 0.5};
  s.objects = {box, sphere};
  return s;
}

class FlatObjects : public GpuTest, public ::testing::WithParamInterface<ObjectsCase> {};

// Measured: median <= 1.0e-6, p99 <= 1.8e-5 in every view (docs/accuracy.md, "Objects"); the
// issue's bounds are 0.2 % and 2 %.
TEST_P(FlatObjects, MatchTheClosedForm) {
  const ObjectsCase& c = GetParam();
  const Scene s = objectsScene(c);
  const FlatComparison cmp = renderedAgainstFlatClosedForm(s);
  const ErrorStats& st = cmp.stats;
  std::printf("[ objects ] %s: %s\n", c.name, st.describe().c_str());
  ASSERT_GT(st.pixels, cmp.frame.image.pixelCount() / 4) << st.describe();
  EXPECT_LE(st.median, 2e-3) << st.describe();
  EXPECT_LE(st.p99, 2e-2) << st.describe();
}

INSTANTIATE_TEST_SUITE_P(Views, FlatObjects, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ObjectsCase>& i) { return std::string(i.param.name); });

// The objects darken the shafts behind them (their shadows) and end the rays that meet them: the
// image with them differs from the one without, and the closed form says where.
TEST_F(GpuTest, ObjectsShadowTheShafts) {
  Scene s = objectsScene(kCases[0]);
  s.floor.reset();
  const ImageRgb with = renderGpu(s).image;
  s.objects.clear();
  const ImageRgb without = renderGpu(s).image;
  EXPECT_LT(imageMean(with), 0.99 * imageMean(without));
}

// Waves: shadows along every beam's own direction (the reference) against the GPU's per-piece
// mean direction. Measured: relative RMSE 0.26 %, means within 0.09 % (docs/accuracy.md, "Objects").
TEST_F(GpuTest, ObjectsOnWavesMatchTheReference) {
  Scene s = smallDefaultScene(96, 64, 32);
  s.camera.position = {0, 0, -3};
  s.camera.lookAt = {6, 0, -6};
  s.floor = Floor{10.0, {0.6, 0.55, 0.45}};
  SceneObject box;
  box.min = {4, -1, -7};
  box.max = {6, 1, -5};
  SceneObject sphere;
  sphere.shape = SceneObject::Shape::Sphere;
  sphere.center = {7, 2.5, -4};
  sphere.radius = 1.2;
  s.objects = {box, sphere};
  const ErrorStats st = renderedAgainstReference(s, "objects on waves");
  EXPECT_LE(st.relRmse, 0.01) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.005) << st.describe();
}

// Scene s with its objects replaced by meshes read from tests/data/meshes: each box becomes
// cube.obj (six quads) scaled and moved onto it.
Scene withBoxesAsMeshes(Scene s) {
  std::string objects;
  for (const SceneObject& o : s.objects) {
    if (!objects.empty()) objects += ", ";
    char buf[512];
    if (o.shape == SceneObject::Shape::Box) {
      EXPECT_EQ(o.max[0] - o.min[0], o.max[1] - o.min[1]);
      std::snprintf(buf, sizeof buf, R"({"mesh": {"file": "cube.obj", "scale": %.17g, "translate": [%.17g, %.17g, %.17g]}, "albedo": [%.17g, %.17g, %.17g]})",
                    o.max[0] - o.min[0], o.min[0], o.min[1], o.min[2], o.albedo[0], o.albedo[1], o.albedo[2]);
    } else {
      std::snprintf(buf, sizeof buf, R"({"sphere": {"center": [%.17g, %.17g, %.17g], "radius": %.17g}, "albedo": [%.17g, %.17g, %.17g]})",
                    o.center[0], o.center[1], o.center[2], o.radius, o.albedo[0], o.albedo[1], o.albedo[2]);
    }
    objects += buf;
  }
  const Scene read = parseScene("{\"objects\": [" + objects + "]}", (dataDir() / "meshes").string());
  s.objects = read.objects;
  return s;
}

class FlatMeshes : public GpuTest, public ::testing::WithParamInterface<ObjectsCase> {};

// The box drawn as a mesh (12 triangles: hits, normals, per-triangle shadow intervals merged into
// one) against the closed form of the analytic box, in every view of FlatObjects.
TEST_P(FlatMeshes, CubeMeshMatchesTheClosedFormOfTheBox) {
  const ObjectsCase& c = GetParam();
  const Scene boxes = objectsScene(c);
  const Scene meshes = withBoxesAsMeshes(boxes);
  ASSERT_EQ(meshes.objects[0].shape, SceneObject::Shape::Mesh);
  ASSERT_EQ(meshes.objects[0].triangles.size(), 12u);
  const ImageRgb gpu = renderGpu(meshes).image;
  EXPECT_TRUE(allFinite(gpu));
  const ErrorStats st = compareImages(gpu, flatWaterImage(boxes), 0.01);
  std::printf("[ meshes ] %s: %s\n", c.name, st.describe().c_str());
  ASSERT_GT(st.pixels, gpu.pixelCount() / 4) << st.describe();
  EXPECT_LE(st.median, 2e-3) << st.describe();
  EXPECT_LE(st.p99, 2e-2) << st.describe();
}

INSTANTIATE_TEST_SUITE_P(Views, FlatMeshes, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ObjectsCase>& i) { return std::string(i.param.name); });

// A non-convex mesh (tests/data/meshes/u_prism.obj, a U open to the sun) on waves: its inner
// walls shadow its own floor and the shafts through the gap; the GPU (per-triangle shadow
// intervals along each piece's mean direction) against the CPU reference (a shadow ray from every
// point along its own beam).
TEST_F(GpuTest, NonConvexMeshOnWavesMatchesTheReference) {
  Scene s = smallDefaultScene(96, 64, 32);
  s.camera.position = {0, -1, -3};
  s.camera.lookAt = {6, 0.5, -7};
  s.floor = Floor{10.0, {0.6, 0.55, 0.45}};
  s.objects = parseScene(R"({"objects": [{"mesh": {"file": "u_prism.obj", "scale": 1.5, "translate": [4, 0, -8]}, "albedo": 0.6}]})",
                         (dataDir() / "meshes").string())
                  .objects;
  // Measured: relative RMSE 0.13 %, means 1.0012; without its self-shadowing 1.35 %.
  const ErrorStats st = renderedAgainstReference(s, "non-convex mesh on waves");
  EXPECT_LE(st.relRmse, 0.005) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.005) << st.describe();
  // The mesh is there: without it the image differs.
  Scene empty = s;
  empty.objects.clear();
  EXPECT_GT(std::abs(imageMean(renderGpu(empty).image) / imageMean(renderGpu(s).image) - 1.0), 0.01);
}

}  // namespace
}  // namespace lightshafts::testing
