// Tests of the JSON scene format (docs/scene-format.md): defaults, the example scenes, one file per
// failure kind in tests/data/bad/, numeric edge cases, memory limits, the canonical round trip and
// a seeded mutation fuzzer over tests/data/fuzz_seeds/.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightshafts/scene.h"

namespace lightshafts {
namespace {

namespace fs = std::filesystem;

fs::path dataDir() {
  if (const char* env = std::getenv("LIGHTSHAFTS_TEST_DATA"); env && *env) return fs::path(env);
  return fs::path(__FILE__).parent_path().parent_path() / "data";
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> jsonFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Field-by-field equality with a readable failure for each field.
void expectSceneEq(const Scene& a, const Scene& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.camera.position, b.camera.position);
  EXPECT_EQ(a.camera.lookAt, b.camera.lookAt);
  EXPECT_EQ(a.camera.up, b.camera.up);
  EXPECT_EQ(a.camera.fovYDeg, b.camera.fovYDeg);
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  ASSERT_EQ(a.camera.keyframes.size(), b.camera.keyframes.size());
  for (size_t i = 0; i < a.camera.keyframes.size(); ++i) {
    EXPECT_EQ(a.camera.keyframes[i].time, b.camera.keyframes[i].time) << i;
    EXPECT_EQ(a.camera.keyframes[i].position, b.camera.keyframes[i].position) << i;
    EXPECT_EQ(a.camera.keyframes[i].lookAt, b.camera.keyframes[i].lookAt) << i;
    EXPECT_EQ(a.camera.keyframes[i].fovYDeg, b.camera.keyframes[i].fovYDeg) << i;
  }
  EXPECT_EQ(a.sun.zenithDeg, b.sun.zenithDeg);
  EXPECT_EQ(a.sun.azimuthDeg, b.sun.azimuthDeg);
  EXPECT_EQ(a.sun.irradiance, b.sun.irradiance);
  EXPECT_EQ(a.sun.angularDiameterDeg, b.sun.angularDiameterDeg);
  EXPECT_EQ(a.water.ior, b.water.ior);
  EXPECT_EQ(a.water.absorption, b.water.absorption);
  EXPECT_EQ(a.water.scattering, b.water.scattering);
  EXPECT_EQ(a.water.phase, b.water.phase);
  // g means nothing for the isotropic model, and the format does not carry it then.
  if (a.water.phase == PhaseModel::HenyeyGreenstein) {
    EXPECT_EQ(a.water.g, b.water.g);
  }
  EXPECT_EQ(a.water.ambient, b.water.ambient);
  EXPECT_EQ(a.surface.size, b.surface.size);
  EXPECT_EQ(a.surface.center, b.surface.center);
  EXPECT_EQ(a.surface.resolution, b.surface.resolution);
  EXPECT_EQ(a.surface.time, b.surface.time);
  ASSERT_EQ(a.surface.waves.size(), b.surface.waves.size());
  for (size_t i = 0; i < a.surface.waves.size(); ++i) {
    SCOPED_TRACE("wave " + std::to_string(i));
    EXPECT_EQ(a.surface.waves[i].amplitude, b.surface.waves[i].amplitude);
    EXPECT_EQ(a.surface.waves[i].wavelength, b.surface.waves[i].wavelength);
    EXPECT_EQ(a.surface.waves[i].directionDeg, b.surface.waves[i].directionDeg);
    EXPECT_EQ(a.surface.waves[i].phaseDeg, b.surface.waves[i].phaseDeg);
  }
  EXPECT_EQ(a.sky.radiance, b.sky.radiance);
  EXPECT_EQ(a.render.maxDistance, b.render.maxDistance);
  EXPECT_EQ(a.render.method, b.render.method);
  EXPECT_EQ(a.render.quadrature, b.render.quadrature);
  EXPECT_EQ(a.render.splitFoci, b.render.splitFoci);
  EXPECT_EQ(a.render.foldPreimages, b.render.foldPreimages);
  EXPECT_EQ(a.render.shapeTolerance, b.render.shapeTolerance);
  EXPECT_EQ(a.render.focusTolerance, b.render.focusTolerance);
  EXPECT_EQ(a.render.segments, b.render.segments);
  EXPECT_EQ(a.render.slabs, b.render.slabs);
  EXPECT_EQ(a.render.lodPixels, b.render.lodPixels);
  EXPECT_EQ(a.render.lodAttenuation, b.render.lodAttenuation);
  EXPECT_EQ(a.render.shaftsRowStep, b.render.shaftsRowStep);
  ASSERT_EQ(a.floor.has_value(), b.floor.has_value());
  if (a.floor) {
    EXPECT_EQ(a.floor->depth, b.floor->depth);
    EXPECT_EQ(a.floor->albedo, b.floor->albedo);
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].shape, b.objects[i].shape);
    EXPECT_EQ(a.objects[i].shape == SceneObject::Shape::Box ? a.objects[i].min : a.objects[i].center,
              b.objects[i].shape == SceneObject::Shape::Box ? b.objects[i].min : b.objects[i].center);
    EXPECT_EQ(a.objects[i].max == b.objects[i].max || a.objects[i].shape == SceneObject::Shape::Sphere, true);
    EXPECT_EQ(a.objects[i].shape == SceneObject::Shape::Sphere ? a.objects[i].radius : 0.0,
              b.objects[i].shape == SceneObject::Shape::Sphere ? b.objects[i].radius : 0.0);
    EXPECT_EQ(a.objects[i].albedo, b.objects[i].albedo);
    EXPECT_EQ(a.objects[i].meshFile, b.objects[i].meshFile);
    EXPECT_EQ(a.objects[i].meshScale, b.objects[i].meshScale);
    EXPECT_EQ(a.objects[i].meshTranslate, b.objects[i].meshTranslate);
    EXPECT_EQ(a.objects[i].triangles, b.objects[i].triangles);
  }
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// Every message is one line "<key.path>: <what is wrong>".
void expectWellFormedMessage(const std::string& m) {
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(m.find('\r'), std::string::npos) << m;
  const size_t colon = m.find(": ");
  EXPECT_NE(colon, std::string::npos) << m;
  EXPECT_GT(colon, 0u) << m;
  EXPECT_LT(colon + 2, m.size()) << m;
}

// The message parseScene(text) fails with ("" plus a test failure if it does not fail).
std::string errorOf(const std::string& text, const std::string& baseDirectory = {}) {
  try {
    parseScene(text, baseDirectory);
  } catch (const SceneError& e) {
    expectWellFormedMessage(e.what());
    return e.what();
  }
  ADD_FAILURE() << "parsed without error: " << text;
  return "";
}

std::string validationErrorOf(const Scene& s) {
  try {
    validateScene(s);
  } catch (const SceneError& e) {
    expectWellFormedMessage(e.what());
    return e.what();
  }
  ADD_FAILURE() << "validated without error";
  return "";
}

#define LIGHTSHAFTS_EXPECT_PREFIX(message, prefix) EXPECT_PRED2(startsWith, message, prefix)

TEST(SceneJson, EmptyObjectKeepsTheStructDefaults) {
  const Scene def{};
  for (const char* text : {"{}", "  {\n}\n", "\xEF\xBB\xBF{}", R"({"camera": {}, "sun": {}, "water": {}, "surface": {}, "sky": {}, "render": {}})"}) {
    expectSceneEq(parseScene(text), def, text);
  }
  EXPECT_NO_THROW(validateScene(def));
}

TEST(SceneJson, DefaultSceneIsTheDocumentedOne) {
  const Scene s = defaultScene();
  EXPECT_NO_THROW(validateScene(s));
  EXPECT_EQ(s.camera.position, (Vec3{0, 0, -8}));
  EXPECT_EQ(s.camera.lookAt, (Vec3{10, 0, -3}));
  EXPECT_EQ(s.sun.zenithDeg, 30.0);
  EXPECT_EQ(s.water.absorption, (Rgb{0.35, 0.06, 0.03}));
  EXPECT_EQ(s.water.phase, PhaseModel::HenyeyGreenstein);
  EXPECT_EQ(s.water.g, 0.75);
  EXPECT_EQ(s.surface.waves.size(), 4u);
  EXPECT_EQ(s.surface.resolution, 128u);
  EXPECT_EQ(s.render.slabs, 8u);
  expectSceneEq(loadScene((dataDir() / "scenes" / "default.json").string()), s, "default.json");
}

// docs/scene-format.md lists these defaults (the Scene struct's): change both together.
TEST(SceneJson, StructDefaultsAreTheDocumentedOnes) {
  const Scene s{};
  EXPECT_EQ(s.camera.position, (Vec3{0, 0, -4}));
  EXPECT_EQ(s.camera.lookAt, (Vec3{6, 0, -1}));
  EXPECT_EQ(s.camera.up, (Vec3{0, 0, 1}));
  EXPECT_EQ(s.camera.fovYDeg, 60.0);
  EXPECT_EQ(s.camera.width, 640u);
  EXPECT_EQ(s.camera.height, 480u);
  EXPECT_EQ(s.sun.zenithDeg, 30.0);
  EXPECT_EQ(s.sun.azimuthDeg, 0.0);
  EXPECT_EQ(s.sun.irradiance, (Rgb{1000, 1000, 1000}));
  EXPECT_EQ(s.sun.angularDiameterDeg, 0.53);
  EXPECT_EQ(s.water.ior, 1.333);
  EXPECT_EQ(s.water.absorption, (Rgb{0.34, 0.0565, 0.00922}));
  EXPECT_EQ(s.water.scattering, (Rgb{0.0017, 0.0035, 0.0079}));
  EXPECT_EQ(s.water.phase, PhaseModel::HenyeyGreenstein);
  EXPECT_EQ(s.water.g, 0.9);
  EXPECT_EQ(s.water.ambient, (Rgb{0, 0, 0}));
  EXPECT_EQ(s.surface.size, 16.0);
  EXPECT_EQ(s.surface.center, (Vec2{0, 0}));
  EXPECT_EQ(s.surface.resolution, 128u);
  EXPECT_TRUE(s.surface.waves.empty());
  EXPECT_EQ(s.surface.time, 0.0);
  EXPECT_EQ(s.sky.radiance, (Rgb{0, 0, 0}));
  EXPECT_EQ(s.render.maxDistance, 60.0);
  EXPECT_EQ(s.render.method, Method::Proposed);
  EXPECT_EQ(s.render.quadrature, Quadrature::ClosedForm);
  EXPECT_TRUE(s.render.splitFoci);
  EXPECT_EQ(s.render.segments, 1u);
  EXPECT_EQ(s.render.slabs, 8u);
  EXPECT_EQ(s.render.shaftsRowStep, Render::kAutoRowStep);
  EXPECT_EQ(s.render.shaftsRowTolerance, 0.02);
}

// Every ```json block of the manual is a valid scene, and its copy of default.json is exact.
TEST(SceneJson, ManualExamplesAreValid) {
  const fs::path manual = dataDir().parent_path().parent_path() / "docs" / "scene-format.md";
  if (!fs::exists(manual)) GTEST_SKIP() << "no " << manual;
  const std::string text = readText(manual);
  std::vector<std::string> blocks;
  for (size_t at = text.find("```json\n"); at != std::string::npos; at = text.find("```json\n", at)) {
    const size_t begin = at + 8, end = text.find("```", begin);
    ASSERT_NE(end, std::string::npos);
    blocks.push_back(text.substr(begin, end - begin));
    at = end + 3;
  }
  ASSERT_GE(blocks.size(), 2u);
  const std::string meshes = (manual.parent_path() / "scenes").string();  // the examples' mesh files (rock.obj)
  for (const std::string& b : blocks) EXPECT_NO_THROW(parseScene(b, meshes)) << b;
  EXPECT_EQ(blocks.back(), readText(dataDir() / "scenes" / "default.json"));
  EXPECT_EQ(blocks.back(), sceneToJson(defaultScene()));
}

TEST(SceneJson, ExampleScenesParse) {
  const auto files = jsonFiles(dataDir() / "scenes");
  ASSERT_GE(files.size(), 3u) << "no example scenes under " << dataDir();
  for (const char* name : {"default.json", "flat.json", "choppy.json"}) {
    EXPECT_TRUE(fs::exists(dataDir() / "scenes" / name)) << name;
  }
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Scene s;
    ASSERT_NO_THROW(s = loadScene(f.string()));
    EXPECT_NO_THROW(validateScene(s));
  }
  const Scene flat = loadScene((dataDir() / "scenes" / "flat.json").string());
  EXPECT_TRUE(flat.surface.waves.empty());
  EXPECT_EQ(flat.water.phase, PhaseModel::Isotropic);
  EXPECT_EQ(flat.sun.irradiance, (Rgb{1000, 1000, 1000}));  // written as one number
  const Scene choppy = loadScene((dataDir() / "scenes" / "choppy.json").string());
  EXPECT_EQ(choppy.surface.waves.size(), 8u);
  EXPECT_EQ(choppy.surface.waves[3].phaseDeg, 0.0);      // omitted: 0
  EXPECT_EQ(choppy.surface.waves[6].directionDeg, 0.0);  // omitted: 0
  EXPECT_EQ(choppy.render.quadrature, Quadrature::Gauss4);
}

// One file per failure kind: the key path each must name, and text the message must contain.
struct BadCase {
  const char* prefix;
  const char* contains;
};
const std::map<std::string, BadCase>& badCases() {
  static const std::map<std::string, BadCase> kCases = {
      {"invalid_json.json", {"scene: invalid JSON at line 4, column 3: ", "expected string literal"}},
      {"empty.json", {"scene: ", "empty"}},
      {"not_object.json", {"scene: ", "expected a JSON object"}},
      {"unknown_top_key.json", {"camra: unknown key", ""}},
      {"unknown_level_of_detail.json", {"render.level_of_detail: unknown level of detail \"high\"", "\"auto\" or \"off\""}},
      {"negative_lod_pixels.json", {"render.lod_pixels: must be in [0, 10000] pixels", "got -1"}},
      {"large_lod_attenuation.json", {"render.lod_attenuation: must be in [0, 10]", "got 11"}},
      {"shafts_row_step_too_large.json", {"render.shafts_row_step: must be an integer in [1, 8]", "got 9"}},
      {"shafts_row_tolerance_too_large.json", {"render.shafts_row_tolerance: must be in [0, 1]", "got 2"}},
      {"shafts_row_tolerance_not_a_number.json", {"render.shafts_row_tolerance: expected a number", "\"fine\""}},
      {"shafts_row_step_not_auto.json", {"render.shafts_row_step: expected \"auto\" or an integer in [1, 8]", "\"sometimes\""}},
      {"shafts_row_step_with_floor.json", {"render.shafts_row_step: 2 interpolates the shafts between rows", "use 1 with a floor or objects"}},
      {"floor_above_the_waves.json", {"floor.depth: must be below the lowest possible surface point", "add up to 0.5 m"}},
      {"floor_albedo_above_one.json", {"floor.albedo: must be in [0, 1] in every channel", "1.5"}},
      {"floor_above_the_camera.json", {"floor.depth: the camera (z = -20 m) is below the floor", "z = -10 m"}},
      {"floor_with_tetrahedra.json", {"floor: render.decomposition \"tetrahedra\" draws no floor", "\"volumes\""}},
      {"floor_unknown_key.json", {"floor.colour: unknown key", ""}},
      {"object_above_the_waves.json", {"objects[0]: must lie wholly below the lowest possible surface point z = -0.1 m", "top is at z = -0.05 m"}},
      {"object_zero_radius.json", {"objects[0].sphere.radius: must be in (0, 100000] m", "got 0"}},
      {"object_box_inverted.json", {"objects[0].box: min must be below max on every axis", ""}},
      {"object_mesh_missing_file.json", {"objects[0].mesh: cannot read mesh file \"", "does_not_exist.obj\": No such file or directory"}},
      {"object_mesh_nan_vertex.json", {"objects[0].mesh: mesh file \"", "nan_vertex.obj\", line 2: vertex coordinate \"nan\" is not a finite number"}},
      {"object_mesh_bad_index.json", {"objects[0].mesh: mesh file \"", "face 1 refers to vertex 9 of 3"}},
      {"object_mesh_no_faces.json", {"objects[0].mesh: mesh file \"", "no_faces.obj\" has no faces"}},
      {"object_mesh_zero_scale.json", {"objects[0].mesh.scale: must be > 0, got 0", ""}},
      {"object_mesh_without_file.json", {"objects[0].mesh: needs \"file\"", "relative to the scene file's folder"}},
      {"object_mesh_above_the_waves.json", {"objects[0]: must lie wholly below the lowest possible surface point", "top is at z = 0.5 m"}},
      {"object_around_the_camera.json", {"objects[0]: the camera", "is inside it"}},
      {"object_two_shapes.json", {"objects[0]: expected exactly one of \"box\", \"sphere\" or \"mesh\"", ""}},
      {"object_albedo_above_one.json", {"objects[0].albedo: must be in [0, 1] in every channel", "2"}},
      {"objects_not_array.json", {"objects: expected an array of objects", ""}},
      {"unknown_nested_key.json", {"camera.fov: unknown key", "fov_y_deg"}},
      {"unknown_wave_key.json", {"surface.waves[1].speed: unknown key", ""}},
      {"duplicate_key.json", {"camera.width: duplicate key", ""}},
      {"section_not_object.json", {"sun: expected an object", "got 30"}},
      {"negative_integer.json", {"camera.width: expected a positive integer, got -3", ""}},
      {"fractional_integer.json", {"surface.resolution: ", "3.5"}},
      {"string_integer.json", {"render.segments: ", "\"3\""}},
      {"integer_out_of_range.json", {"render.slabs: ", "1000"}},
      {"wrong_type_number.json", {"camera.fov_y_deg: expected a number", ""}},
      {"wrong_type_bool.json", {"render.split_foci: expected true or false", ""}},
      {"wrong_type_fold_preimages.json", {"render.fold_preimages: expected true or false", ""}},
      {"vector_wrong_length.json", {"camera.position: expected an array of 3 numbers", ""}},
      {"number_out_of_range.json", {"sun.zenith_deg: must be in [0, 90] degrees, got 95", ""}},
      {"zero_wavelength.json", {"surface.waves[2].wavelength: must be > 0 m, got 0", ""}},
      {"missing_wave_key.json", {"surface.waves[0].amplitude: missing", ""}},
      {"waves_not_array.json", {"surface.waves: expected an array", ""}},
      {"too_many_waves.json", {"surface.waves: ", "limit is 64"}},
      {"rgb_wrong_length.json", {"water.absorption: expected a number or an array of 3 numbers", ""}},
      {"rgb_element_type.json", {"sky.radiance[1]: expected a number", ""}},
      {"rgb_negative.json", {"sun.irradiance: must be >= 0", ""}},
      {"nan_string.json", {"water.ior: expected a number, got \"NaN\"", ""}},
      {"nan_literal.json", {"scene: invalid JSON at line 1, column ", ""}},
      {"overflow_number.json", {"sun.irradiance[1]: expected a finite number", "1e400"}},
      {"zero_extinction.json", {"water.absorption: ", "1e-9"}},
      {"unknown_enum.json", {"render.method: unknown method \"fast\"", ""}},
      {"unknown_phase_model.json",
       {"water.phase.model: unknown model \"rayleigh\" (expected \"isotropic\" or \"henyey_greenstein\")", ""}},
      {"phase_missing_model.json", {"water.phase.model: missing", ""}},
      {"g_with_isotropic.json", {"water.phase.g: ", "henyey_greenstein"}},
      {"g_out_of_range.json", {"water.phase.g: must be in (-1, 1), got 1", ""}},
      {"camera_degenerate.json", {"camera.look_at: ", "camera.position"}},
      {"up_parallel.json", {"camera.up: ", "parallel"}},
      {"huge_resolution.json", {"surface.resolution: 1000000 vertices per side would need ", "GPU memory; the limit is 4096"}},
      {"huge_width.json", {"camera.width: 1000000 x 480 pixels would need ", "of memory; the limit is 16384 per side and 67108864 pixels"}},
      {"too_many_pixels.json", {"camera: 16384 x 16384 pixels", "memory"}},
      {"deep_nesting.json", {"camera.position[0]", "nested deeper"}},
      {"keyframes_not_increasing.json", {"camera.keyframes[1].time: keyframe times must increase strictly", ""}},
      {"keyframe_missing_look_at.json", {"camera.keyframes[0].look_at: missing", ""}},
      {"keyframes_not_array.json", {"camera.keyframes: expected an array of keyframes", ""}},
  };
  return kCases;
}

TEST(SceneJson, EveryBadFileFailsNamingItsKey) {
  const auto files = jsonFiles(dataDir() / "bad");
  ASSERT_FALSE(files.empty());
  std::set<std::string> seen;
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    SCOPED_TRACE(name);
    seen.insert(name);
    const auto it = badCases().find(name);
    if (it == badCases().end()) {
      ADD_FAILURE() << "tests/data/bad/" << name << " has no expected message in badCases()";
      continue;
    }
    std::string message;
    try {
      loadScene(f.string());
      ADD_FAILURE() << "loaded without error";
    } catch (const SceneError& e) {
      message = e.what();
    }
    expectWellFormedMessage(message);
    LIGHTSHAFTS_EXPECT_PREFIX(message, it->second.prefix);
    EXPECT_NE(message.find(it->second.contains), std::string::npos) << message;
    // parseScene on the same text says the same thing.
    EXPECT_EQ(errorOf(readText(f), f.parent_path().string()), message);
  }
  for (const auto& [name, c] : badCases()) EXPECT_TRUE(seen.count(name)) << "missing tests/data/bad/" << name;
}

// Meshes: read relative to the scene file's folder with scale and translate applied, quads
// triangulated; written back with the resolved path, so the written scene reads back from anywhere.
TEST(SceneJson, MeshesReadRelativeToTheSceneFileAndRoundTrip) {
  const Scene s = loadScene((dataDir() / "fuzz_seeds" / "meshes.json").string());
  ASSERT_EQ(s.objects.size(), 2u);
  const SceneObject& cube = s.objects[0];
  EXPECT_EQ(cube.shape, SceneObject::Shape::Mesh);
  EXPECT_EQ(cube.triangles.size(), 12u);  // six quads
  EXPECT_EQ(cube.min, (Vec3{4, -1, -7}));  // scale 2, translate (4, -1, -7)
  EXPECT_EQ(cube.max, (Vec3{6, 1, -5}));
  EXPECT_EQ(fs::path(cube.meshFile), (dataDir() / "meshes" / "cube.obj").lexically_normal());
  EXPECT_EQ(s.objects[1].triangles.size(), 28u);
  const std::string text = sceneToJson(s);
  EXPECT_NE(text.find((dataDir() / "meshes" / "cube.obj").lexically_normal().string()), std::string::npos) << text;
  expectSceneEq(parseScene(text, "/"), s, "written and read back");
  // The same text from another folder: the relative path no longer resolves, and the error says where it looked.
  const std::string msg = errorOf(readText(dataDir() / "fuzz_seeds" / "meshes.json"), "/nonexistent");
  EXPECT_EQ(msg.rfind("objects[0].mesh: cannot read mesh file \"/meshes/cube.obj\"", 0), 0u) << msg;
}

TEST(SceneJson, MeshesBuiltInCodeAreValidated) {
  Scene s = defaultScene();
  SceneObject m;
  m.shape = SceneObject::Shape::Mesh;
  m.triangles = {{Vec3{4, 0, -8}, Vec3{6, 0, -8}, Vec3{5, 1, -6}}};
  s.objects = {m};
  EXPECT_NO_THROW(validateScene(s));
  EXPECT_THROW(sceneToJson(s), SceneError);  // no file to write
  s.objects[0].triangles[0][1][2] = std::nan("");
  EXPECT_THROW(validateScene(s), SceneError);
  s.objects[0].triangles.clear();
  EXPECT_THROW(validateScene(s), SceneError);
  // A closed mesh around the camera: "inside it", found by the parity of crossings.
  const Scene cube = loadScene((dataDir() / "fuzz_seeds" / "meshes.json").string());
  s = cube;
  s.camera.position = {5, 0, -6};
  s.camera.lookAt = {10, 0, -6};
  try {
    validateScene(s);
    ADD_FAILURE() << "the camera inside the cube validated";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "objects[0]: the camera ([5, 0, -6]) is inside it");
  }
  s.camera.position = {5, 0, -4.9};  // just above it
  s.camera.lookAt = {10, 0, -4.9};
  EXPECT_NO_THROW(validateScene(s));
}

// The mesh reader's own checks on what tinyobjloader would accept: a file over the triangle limit is
// refused from its face lines before it is parsed; a "nan" in a file with CR-only line endings is
// found as on any other line.
TEST(SceneJson, MeshFilesAreCheckedBeforeTheyAreParsed) {
  const fs::path dir = fs::temp_directory_path() / ("lightshafts_mesh_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream big(dir / "big.obj");
    big << "v 0 0 -9\nv 1 0 -9\nv 0 1 -9\n";
    for (uint32_t i = 0; i <= limits().maxMeshTriangles; ++i) big << "f 1 2 3\n";
  }
  { std::ofstream(dir / "cr.obj") << "v 0 0 -9\rv nan 0 -9\rv 0 1 -9\rf 1 2 3\r"; }
  const std::string big = errorOf(R"({"objects": [{"mesh": {"file": "big.obj"}}]})", dir.string());
  EXPECT_NE(big.find("big.obj\": more than 65536 triangles"), std::string::npos) << big;
  const std::string cr = errorOf(R"({"objects": [{"mesh": {"file": "cr.obj"}}]})", dir.string());
  EXPECT_NE(cr.find("cr.obj\", line 2: vertex coordinate \"nan\" is not a finite number"), std::string::npos) << cr;
  fs::remove_all(dir);
}

TEST(SceneJson, BriefExampleMessagesVerbatim) {
  EXPECT_EQ(errorOf(R"({"camera": {"width": -3}})"), "camera.width: expected a positive integer, got -3");
  EXPECT_EQ(errorOf(R"({"surface": {"waves": [{"amplitude": 0, "wavelength": 1}, {"amplitude": 0, "wavelength": 1},
                      {"amplitude": 0, "wavelength": 0}]}})"),
            "surface.waves[2].wavelength: must be > 0 m, got 0");
  EXPECT_EQ(errorOf(R"({"sun": {"zenith_deg": 95}})"), "sun.zenith_deg: must be in [0, 90] degrees, got 95");
  EXPECT_EQ(errorOf(R"({"water": {"phase": {"model": "rayleigh"}}})"),
            R"(water.phase.model: unknown model "rayleigh" (expected "isotropic" or "henyey_greenstein"))");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"camera": {"fov": 60}})"), "camera.fov: unknown key");
}

// An unknown name lists every name (the lists come from the enumerations' mappings), a name that
// is only close is not taken for the first one, and every name reads back as its own value.
TEST(SceneJson, EnumerationNamesAreExactAndListedInFull) {
  EXPECT_EQ(errorOf(R"({"render": {"method": "fast"}})"),
            R"(render.method: unknown method "fast" (expected "proposed", "reference" or "conventional"))");
  EXPECT_EQ(errorOf(R"({"render": {"method": "Proposed"}})"),
            R"(render.method: unknown method "Proposed" (expected "proposed", "reference" or "conventional"))");
  EXPECT_EQ(errorOf(R"({"render": {"decomposition": "cubes"}})"),
            R"(render.decomposition: unknown decomposition "cubes" (expected "volumes" or "tetrahedra"))");
  EXPECT_EQ(errorOf(R"({"render": {"quadrature": ""}})"),
            R"(render.quadrature: unknown quadrature "" (expected "closed_form", "gauss2" or "gauss4"))");
  EXPECT_EQ(errorOf(R"({"render": {"level_of_detail": "on"}})"),
            R"(render.level_of_detail: unknown level of detail "on" (expected "auto" or "off"))");
  EXPECT_EQ(parseScene(R"({"render": {"level_of_detail": "off"}})").render.levelOfDetail, LevelOfDetail::Off);
  EXPECT_EQ(parseScene("{}").render.levelOfDetail, LevelOfDetail::Auto);
  EXPECT_EQ(errorOf(R"({"water": {"phase": {}}})"),
            R"(water.phase.model: missing (expected "isotropic" or "henyey_greenstein"))");
  EXPECT_EQ(errorOf(R"({"water": {"phase": {"model": "isotropic", "g": 0}}})"),
            R"(water.phase.g: only allowed with "model": "henyey_greenstein")");

  const Scene s = parseScene(R"({"render": {"method": "conventional", "decomposition": "tetrahedra", "quadrature": "gauss4"},
                                 "water": {"phase": {"model": "isotropic"}}})");
  EXPECT_EQ(s.render.method, Method::Conventional);
  EXPECT_EQ(s.render.decomposition, Decomposition::Tetrahedra);
  EXPECT_EQ(s.render.quadrature, Quadrature::Gauss4);
  EXPECT_EQ(s.water.phase, PhaseModel::Isotropic);
  EXPECT_EQ(parseScene(R"({"render": {"method": "reference", "quadrature": "gauss2"}})").render.quadrature, Quadrature::Gauss2);
  EXPECT_EQ(parseScene(R"({"render": {"method": "reference"}})").render.method, Method::Reference);

  Scene bad;
  bad.render.decomposition = static_cast<Decomposition>(2);
  EXPECT_EQ(validationErrorOf(bad), "render.decomposition: invalid value 2");
  bad = Scene{};
  bad.render.quadrature = static_cast<Quadrature>(3);
  EXPECT_EQ(validationErrorOf(bad), "render.quadrature: invalid value 3");
  bad = Scene{};
  bad.water.phase = static_cast<PhaseModel>(2);
  try {
    sceneToJson(bad);
    ADD_FAILURE() << "sceneToJson accepted an unnamed phase model";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "water.phase.model: invalid value 2");
  }
}

TEST(SceneJson, NonFiniteNumbersAreRejected) {
  // NaN/Infinity are not JSON: as strings they are the wrong type, as literals a syntax error.
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"water": {"ior": "NaN"}})"), "water.ior: expected a number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"zenith_deg": "Infinity"}})"), "sun.zenith_deg: expected a number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"zenith_deg": NaN}})"), "scene: invalid JSON");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"zenith_deg": Infinity}})"), "scene: invalid JSON");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"zenith_deg": -Infinity}})"), "scene: invalid JSON");
  // Literals that overflow a double, wherever they are.
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"zenith_deg": 1e400}})"), "sun.zenith_deg: expected a finite number, got 1e400");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"azimuth_deg": -1e400}})"), "sun.azimuth_deg: expected a finite number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sky": {"radiance": 1e400}})"), "sky.radiance: expected a finite number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sky": {"radiance": [1, 2, 1E+999]}})"), "sky.radiance[2]: expected a finite number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"camera": {"width": 1e400}})"), "camera.width: expected a finite number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"surface": {"waves": [{"amplitude": 1e400, "wavelength": 1}]}})"),
                "surface.waves[0].amplitude: expected a finite number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"camra": 1e400})"), "camra: expected a finite number");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("1e400"), "scene: expected a finite number");
  // Underflow is harmless: it reads as 0.
  EXPECT_EQ(parseScene(R"({"sun": {"azimuth_deg": 1e-400}})").sun.azimuthDeg, 0.0);
  // Large but finite values reach the range checks.
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sun": {"irradiance": 1e308, "zenith_deg": 1e308}})"), "sun.zenith_deg: must be in [0, 90]");
  EXPECT_NO_THROW(parseScene(R"({"sun": {"irradiance": 1e308}})"));

  // Scenes built in code go through the same checks.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Scene s;
  s.sun.azimuthDeg = nan;
  EXPECT_EQ(validationErrorOf(s), "sun.azimuth_deg: must be a finite number, got nan");
  s = Scene{};
  s.water.ior = nan;
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "water.ior: must be in [1, 3], got nan");
  s = Scene{};
  s.sky.radiance[1] = inf;
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "sky.radiance: must be >= 0");
  s = Scene{};
  s.camera.up[2] = inf;
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "camera.up: must be a finite number");
  s = Scene{};
  s.surface.waves = {{0.1, nan, 0, 0}};
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "surface.waves[0].wavelength: must be > 0 m, got nan");
  s = Scene{};
  s.surface.time = -inf;
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "surface.time: must be >= 0 s");
}

// Every key of the format, taken from the canonical document of the default scene (so a key added
// later is covered automatically): a value of the wrong type, the string "NaN", a literal that
// overflows a double and the extremes +-1e308 are each either accepted or refused with a message
// that names that very key (or one element of it); range messages state the key's unit.
TEST(SceneJson, EveryKeyIsValidatedNamingIt) {
  using Json = nlohmann::json;
  const Json doc = Json::parse(sceneToJson(defaultScene()));
  // Leaf values with their JSON pointer and their key path as the messages write it.
  struct Leaf {
    Json::json_pointer ptr;
    std::string path;
  };
  std::vector<Leaf> leaves;
  const std::function<void(const Json&, const Json::json_pointer&, const std::string&)> walk =
      [&](const Json& j, const Json::json_pointer& ptr, const std::string& path) {
        const bool numberArray = j.is_array() && !j.empty() && j[0].is_number();
        if (j.is_object()) {
          for (const auto& [k, v] : j.items()) walk(v, ptr / k, path.empty() ? k : path + "." + k);
        } else if (j.is_array() && !numberArray) {
          for (size_t i = 0; i < j.size(); ++i) walk(j[i], ptr / i, path + "[" + std::to_string(i) + "]");
        } else {
          leaves.push_back({ptr, path});
        }
      };
  walk(doc, Json::json_pointer(), "");
  ASSERT_GE(leaves.size(), 30u);
  const std::map<std::string, std::string> units = {
      {"fov_y_deg", "degrees"}, {"zenith_deg", "degrees"}, {"angular_diameter_deg", "degrees"}, {"irradiance", "W/m^2"},
      {"absorption", "1/m"}, {"scattering", "1/m"}, {"ambient", "W/(m^2 sr)"}, {"radiance", "W/(m^2 sr)"},
      {"size", " m"}, {"amplitude", " m"}, {"wavelength", " m"}, {"max_distance", " m"}, {"time", " s"}};
  size_t refused = 0;
  for (const Leaf& leaf : leaves) {
    SCOPED_TRACE(leaf.path);
    const std::string key = leaf.path.substr(leaf.path.find_last_of(".]") + 1);
    const bool isNumber = doc.at(leaf.ptr).is_number() || doc.at(leaf.ptr).is_array();
    std::vector<std::string> texts;
    for (const Json& bad : {Json::object({{"x", 1}}), Json("NaN"), Json(1e308), Json(-1e308), Json::array({Json::array()})}) {
      Json d = doc;
      d.at(leaf.ptr) = bad;
      texts.push_back(d.dump());
    }
    {  // a literal beyond the double range, written into the text
      Json d = doc;
      d.at(leaf.ptr) = "@@";
      std::string t = d.dump();
      t.replace(t.find("\"@@\""), 4, "1e400");
      texts.push_back(t);
    }
    for (size_t v = 0; v < texts.size(); ++v) {
      std::string message;
      try {
        parseScene(texts[v]);
      } catch (const SceneError& e) {
        message = e.what();
      }
      const bool mustFail = v == 0 || v == 4 || v == 5 || (v == 1 && isNumber);
      if (message.empty()) {
        EXPECT_FALSE(mustFail) << "accepted variant " << v;
        continue;
      }
      ++refused;
      expectWellFormedMessage(message);
      LIGHTSHAFTS_EXPECT_PREFIX(message, leaf.path);
      if (message.find("must be") != std::string::npos) {
        if (const auto u = units.find(key); u != units.end()) {
          EXPECT_NE(message.find(u->second), std::string::npos) << "no unit in: " << message;
        }
      }
    }
  }
  RecordProperty("keys", std::to_string(leaves.size()));
  RecordProperty("refused", std::to_string(refused));
}

TEST(SceneJson, RgbIsANumberOrThreeNumbers) {
  EXPECT_EQ(parseScene(R"({"sky": {"radiance": 7}})").sky.radiance, (Rgb{7, 7, 7}));
  EXPECT_EQ(parseScene(R"({"sky": {"radiance": 0.5}})").sky.radiance, (Rgb{0.5, 0.5, 0.5}));
  EXPECT_EQ(parseScene(R"({"sky": {"radiance": [1, 2.5, 3]}})").sky.radiance, (Rgb{1, 2.5, 3}));
  EXPECT_EQ(parseScene(R"({"water": {"absorption": 0.1, "scattering": [0, 0.2, 0]}})").water.absorption, (Rgb{0.1, 0.1, 0.1}));
  for (const char* bad : {"[]", "[1]", "[1, 2]", "[1, 2, 3, 4]", "\"red\"", "true", "null", "{}", "{\"r\": 1}"}) {
    LIGHTSHAFTS_EXPECT_PREFIX(errorOf(std::string(R"({"sky": {"radiance": )") + bad + "}}"),
                  "sky.radiance: expected a number or an array of 3 numbers");
  }
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sky": {"radiance": [1, [2], 3]}})"), "sky.radiance[1]: expected a number, got an array");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sky": {"radiance": [1, 2, null]}})"), "sky.radiance[2]: expected a number, got null");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sky": {"radiance": -1}})"), "sky.radiance: must be >= 0");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"water": {"scattering": [0.1, -0.01, 0.1]}})"), "water.scattering: must be >= 0 1/m");
}

TEST(SceneJson, UnknownKeysAtEveryLevel) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"extra": 1})", "extra: unknown key"},
      {R"({"Camera": {}})", "Camera: unknown key"},
      {R"({"camera": {"fov": 60}})", "camera.fov: unknown key"},
      {R"({"sun": {"elevation_deg": 60}})", "sun.elevation_deg: unknown key"},
      {R"({"water": {"turbidity": 1}})", "water.turbidity: unknown key"},
      {R"({"water": {"phase": {"model": "isotropic", "k": 1}}})", "water.phase.k: unknown key"},
      {R"({"surface": {"wind": 5}})", "surface.wind: unknown key"},
      {R"({"surface": {"waves": [{"amplitude": 1, "wavelength": 2, "steepness": 0.5}]}})", "surface.waves[0].steepness: unknown key"},
      {R"({"sky": {"sun": 1}})", "sky.sun: unknown key"},
      {R"({"render": {"samples": 4}})", "render.samples: unknown key"},
      {R"({"camera": {"fov y": 60}})", R"(camera["fov y"]: unknown key)"},
      {R"({"camera": {"": 60}})", R"(camera[""]: unknown key)"},
      {R"({"camera": {"a\nb": 60}})", R"(camera["a\nb"]: unknown key)"},
  };
  for (const auto& [text, prefix] : cases) LIGHTSHAFTS_EXPECT_PREFIX(errorOf(text), prefix);
}

TEST(SceneJson, IntegersMustBeWholeAndPositive) {
  for (const char* v : {"-3", "0", "3.5", "\"3\"", "true", "null", "[3]", "-0.5", "1e-3"}) {
    LIGHTSHAFTS_EXPECT_PREFIX(errorOf(std::string(R"({"camera": {"width": )") + v + "}}"), "camera.width: expected a positive integer, got ");
  }
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"surface": {"resolution": 1}})"), "surface.resolution: expected an integer >= 2, got 1");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"render": {"segments": 0}})"), "render.segments: expected a positive integer, got 0");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"render": {"segments": 65}})"), "render.segments: must be an integer in [1, 64], got 65");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"render": {"slabs": 257}})"), "render.slabs: must be an integer in [1, 256], got 257");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"render": {"slabs": -9223372036854775808}})"), "render.slabs: expected a positive integer");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"render": {"slabs": 18446744073709551615}})"), "render.slabs: must be an integer in [1, 256]");
  // A number without a fractional part is an integer however it is written.
  EXPECT_EQ(parseScene(R"({"camera": {"width": 320.0, "height": 2.4e2}})").camera.width, 320u);
  EXPECT_EQ(parseScene(R"({"camera": {"width": 320.0, "height": 2.4e2}})").camera.height, 240u);
  EXPECT_EQ(parseScene(R"({"render": {"segments": 64, "slabs": 1}})").render.segments, 64u);
}

TEST(SceneJson, HugeSizesAreRefusedMentioningMemory) {
  const std::string res = errorOf(R"({"surface": {"resolution": 1000000}})");
  LIGHTSHAFTS_EXPECT_PREFIX(res, "surface.resolution: 1000000 vertices per side would need ");
  EXPECT_NE(res.find("TiB of GPU memory; the limit is 4096"), std::string::npos) << res;
  const std::string width = errorOf(R"({"camera": {"width": 1000000}})");
  LIGHTSHAFTS_EXPECT_PREFIX(width, "camera.width: 1000000 x 480 pixels would need ");
  EXPECT_NE(width.find("of memory; the limit is 16384 per side and 67108864 pixels"), std::string::npos) << width;
  // Far beyond 32 and 64 bits, in every notation (the value is quoted back as parsed).
  const std::vector<std::pair<std::string, std::string>> huge = {
      {"4097", "4097"}, {"4294967296", "4294967296"}, {"18446744073709551615", "18446744073709551615"},
      {"99999999999999999999999", "1e+23"}, {"1e30", "1e+30"}, {"1.0e300", "1e+300"}};
  for (const auto& [text, shown] : huge) {
    const std::string m = errorOf(R"({"surface": {"resolution": )" + text + "}}");
    LIGHTSHAFTS_EXPECT_PREFIX(m, "surface.resolution: " + shown + " vertices per side would need ");
    EXPECT_NE(m.find("GPU memory"), std::string::npos) << m;
    if (text == "4097") continue;  // a fine image height
    const std::string h = errorOf(R"({"camera": {"height": )" + text + "}}");
    LIGHTSHAFTS_EXPECT_PREFIX(h, "camera.height: 640 x " + shown + " pixels would need ");
    EXPECT_NE(h.find("memory"), std::string::npos) << h;
  }
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"camera": {"width": 16385, "height": 1}})"), "camera.width: 16385 x 1 pixels");
  const std::string pixels = errorOf(R"({"camera": {"width": 16384, "height": 4097}})");
  LIGHTSHAFTS_EXPECT_PREFIX(pixels, "camera: 16384 x 4097 pixels would need ");
  EXPECT_NE(pixels.find("memory"), std::string::npos);
  // Exactly at the limits is fine.
  EXPECT_EQ(parseScene(R"({"surface": {"resolution": 4096}})").surface.resolution, 4096u);
  EXPECT_EQ(parseScene(R"({"camera": {"width": 16384, "height": 4096}})").camera.height, 4096u);
  EXPECT_EQ(parseScene(R"({"camera": {"width": 1, "height": 16384}})").camera.width, 1u);

  Scene s;
  s.surface.resolution = 5000;
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "surface.resolution: 5000 vertices per side would need ");
  s = Scene{};
  s.camera.width = 20000;
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "camera.width: 20000 x 480 pixels would need ");
  s = Scene{};
  s.surface.waves.assign(65, Wave{});
  EXPECT_EQ(validationErrorOf(s), "surface.waves: 65 waves given; the limit is 64");
  s.surface.waves.assign(64, Wave{});
  EXPECT_NO_THROW(validateScene(s));
}

TEST(SceneJson, RangesAndCrossChecks) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"camera": {"fov_y_deg": 0}})", "camera.fov_y_deg: must be in (0, 179] degrees, got 0"},
      {R"({"camera": {"fov_y_deg": 179.5}})", "camera.fov_y_deg: must be in (0, 179] degrees, got 179.5"},
      {R"({"camera": {"position": [0, 0, 1e6]}})", "camera.position: every coordinate must be in"},
      {R"({"camera": {"look_at": [0, 0, -4]}})", "camera.look_at: must differ from camera.position"},
      {R"({"camera": {"up": [0, 0, 0]}})", "camera.up: must not be the zero vector"},
      {R"({"camera": {"position": [0, 0, -4], "look_at": [0, 0, -10]}})", "camera.up: must not be parallel"},
      {R"({"sun": {"zenith_deg": -0.1}})", "sun.zenith_deg: must be in [0, 90] degrees"},
      {R"({"sun": {"angular_diameter_deg": 10.5}})", "sun.angular_diameter_deg: must be in [0, 10] degrees"},
      {R"({"sun": {"angular_diameter_deg": -1}})", "sun.angular_diameter_deg: must be in [0, 10] degrees"},
      {R"({"water": {"ior": 0.9}})", "water.ior: must be in [1, 3], got 0.9"},
      {R"({"water": {"ior": 3.01}})", "water.ior: must be in [1, 3], got 3.01"},
      {R"({"water": {"absorption": 0, "scattering": 0}})", "water.absorption: absorption + scattering (the extinction) must be >= 1e-9"},
      {R"({"water": {"phase": {"model": "henyey_greenstein", "g": -1}}})", "water.phase.g: must be in (-1, 1), got -1"},
      {R"({"water": {"phase": {"model": 1}}})", "water.phase.model: expected a string, got 1"},
      {R"({"water": {"phase": "isotropic"}})", "water.phase: expected an object, got \"isotropic\""},
      {R"({"water": {"ambient": -0.5}})", "water.ambient: must be >= 0"},
      {R"({"surface": {"size": 0}})", "surface.size: must be in (0, 100000] m, got 0"},
      {R"({"surface": {"center": [0, 0, 0]}})", "surface.center: expected an array of 2 numbers"},
      {R"({"surface": {"time": -1}})", "surface.time: must be >= 0 s, got -1"},
      {R"({"surface": {"waves": [{"amplitude": -0.1, "wavelength": 1}]}})", "surface.waves[0].amplitude: must be >= 0 m, got -0.1"},
      {R"({"surface": {"waves": [{"amplitude": 0.1}]}})", "surface.waves[0].wavelength: missing"},
      {R"({"surface": {"waves": [3]}})", "surface.waves[0]: expected an object, got 3"},
      {R"({"render": {"max_distance": 0}})", "render.max_distance: must be in (0, 100000] m, got 0"},
      {R"({"render": {"max_distance": 100001}})", "render.max_distance: must be in (0, 100000] m, got 100001"},
      {R"({"render": {"quadrature": "gauss3"}})", "render.quadrature: unknown quadrature \"gauss3\""},
      {R"({"render": {"method": null}})", "render.method: expected a string, got null"},
  };
  for (const auto& [text, prefix] : cases) LIGHTSHAFTS_EXPECT_PREFIX(errorOf(text), prefix);

  // Accepted edges.
  EXPECT_NO_THROW(parseScene(R"({"camera": {"fov_y_deg": 179}, "sun": {"zenith_deg": 90, "angular_diameter_deg": 0}})"));
  EXPECT_NO_THROW(parseScene(R"({"water": {"ior": 1, "absorption": 0, "scattering": 1e-9}})"));
  EXPECT_NO_THROW(parseScene(R"({"camera": {"position": [0, 0, -4], "look_at": [0, 0, -10], "up": [1, 0, 0]}})"));
  EXPECT_NO_THROW(parseScene(R"({"sun": {"azimuth_deg": -1e300}})"));

  // Invalid enumerators in code-built scenes.
  Scene s;
  s.render.method = static_cast<Method>(7);
  EXPECT_EQ(validationErrorOf(s), "render.method: invalid value 7");
  EXPECT_THROW(sceneToJson(s), SceneError);
  s = Scene{};
  s.water.phase = static_cast<PhaseModel>(-1);
  LIGHTSHAFTS_EXPECT_PREFIX(validationErrorOf(s), "water.phase.model: invalid value");
}

TEST(SceneJson, PhaseFunctionRules) {
  const Scene iso = parseScene(R"({"water": {"phase": {"model": "isotropic"}}})");
  EXPECT_EQ(iso.water.phase, PhaseModel::Isotropic);
  const Scene hgDefault = parseScene(R"({"water": {"phase": {"model": "henyey_greenstein"}}})");
  EXPECT_EQ(hgDefault.water.phase, PhaseModel::HenyeyGreenstein);
  EXPECT_EQ(hgDefault.water.g, 0.9);
  EXPECT_EQ(parseScene(R"({"water": {"phase": {"model": "henyey_greenstein", "g": -0.3}}})").water.g, -0.3);
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"water": {"phase": {"model": "isotropic", "g": 0}}})"), "water.phase.g: only allowed with");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"water": {"phase": {}}})"), "water.phase.model: missing");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"water": {"phase": {"model": "henyey_greenstein", "g": "0.5"}}})"), "water.phase.g: expected a number");
}

TEST(SceneJson, WavesDefaultsAndLimits) {
  const Scene s = parseScene(R"({"surface": {"waves": [{"amplitude": 0.2, "wavelength": 3}]}})");
  ASSERT_EQ(s.surface.waves.size(), 1u);
  EXPECT_EQ(s.surface.waves[0].amplitude, 0.2);
  EXPECT_EQ(s.surface.waves[0].wavelength, 3.0);
  EXPECT_EQ(s.surface.waves[0].directionDeg, 0.0);
  EXPECT_EQ(s.surface.waves[0].phaseDeg, 0.0);
  EXPECT_TRUE(parseScene(R"({"surface": {"waves": []}})").surface.waves.empty());
  std::string many = R"({"surface": {"waves": [)";
  for (int i = 0; i < 64; ++i) many += std::string(i ? ", " : "") + R"({"amplitude": 0.01, "wavelength": 1})";
  EXPECT_EQ(parseScene(many + "]}}").surface.waves.size(), 64u);
  EXPECT_EQ(errorOf(many + R"(, {"amplitude": 0.01, "wavelength": 1}]}})"), "surface.waves: 65 waves given; the limit is 64");
}

TEST(SceneJson, MalformedDocuments) {
  // Line and column point at the offending character (1-based).
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("{\n  \"camera\": {\n    \"width\": 640,\n  }\n}\n"), "scene: invalid JSON at line 4, column 3: ");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("{\"camera\": {\"width\": 640}} x"), "scene: invalid JSON at line 1, column 28: ");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("{\"camera\": "), "scene: invalid JSON at line 1, column ");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("{\"a\": \"\xff\"}"), "scene: invalid JSON at line 1, column 8: ");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("{\"a\": \"unterminated\n"), "scene: invalid JSON at line 1, column ");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf("{\"camera\": {} /* comment */}"), "scene: invalid JSON");
  EXPECT_EQ(errorOf(std::string("{\"a\": 1}\0 x", 11)), "scene: invalid JSON at line 1, column 9: NUL byte");
  EXPECT_EQ(errorOf(std::string("{\n\"a\"\0: 1}", 11)), "scene: invalid JSON at line 2, column 4: NUL byte");
  for (const char* text : {"", " ", "\n\t\r\n"}) LIGHTSHAFTS_EXPECT_PREFIX(errorOf(text), "scene: the document is empty");
  for (const char* text : {"null", "[]", "3", "\"{}\"", "true"}) LIGHTSHAFTS_EXPECT_PREFIX(errorOf(text), "scene: expected a JSON object at the top level");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"camera": {"width": 640, "width": 640}})"), "camera.width: duplicate key");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"surface": {"waves": [{}, {"amplitude": 1, "amplitude": 1}]}})"), "surface.waves[1].amplitude: duplicate key");
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(R"({"sky": {}, "sky": {}})"), "sky: duplicate key");
  // Hostile nesting neither crashes nor recurses deeply.
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(std::string(200000, '[') + std::string(200000, ']')), "[0][0]");
  std::string deepObject = "{\"camera\": ";
  for (int i = 0; i < 100000; ++i) deepObject += "{\"a\": ";
  LIGHTSHAFTS_EXPECT_PREFIX(errorOf(deepObject), "camera.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a: nested deeper than 16 levels");
  // A long string is quoted back shortened.
  const std::string m = errorOf(R"({"render": {"method": ")" + std::string(5000, 'x') + "\"}}");
  EXPECT_LT(m.size(), 300u);
}

TEST(SceneJson, LoadSceneReportsUnreadableFiles) {
  const std::string missing = (dataDir() / "no_such_dir" / "missing.json").string();
  try {
    loadScene(missing);
    ADD_FAILURE() << "loaded a missing file";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "scene: cannot read file \"" + missing + "\": No such file or directory");
  }
  try {
    loadScene(dataDir().string());  // a directory
    ADD_FAILURE() << "loaded a directory";
  } catch (const SceneError& e) {
    LIGHTSHAFTS_EXPECT_PREFIX(std::string(e.what()), "scene: cannot read file \"" + dataDir().string() + "\": ");
  }
  const fs::path tmp = fs::temp_directory_path() / ("lightshafts_scene_test_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + ".json");
  { std::ofstream(tmp) << ""; }
  EXPECT_THROW(
      {
        try {
          loadScene(tmp.string());
        } catch (const SceneError& e) {
          LIGHTSHAFTS_EXPECT_PREFIX(std::string(e.what()), "scene: the document is empty");
          throw;
        }
      },
      SceneError);
  fs::remove(tmp);
}

// Random valid scenes, to exercise the exact printing of doubles in the round trip.
Scene randomScene(std::mt19937& rng) {
  const auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const auto rgb = [&](double hi) { return Rgb{uni(0, hi), uni(0, hi), uni(0, hi)}; };
  Scene s;
  s.camera.position = {uni(-50, 50), uni(-50, 50), uni(-30, -0.1)};
  s.camera.lookAt = {s.camera.position[0] + uni(1, 10), s.camera.position[1] + uni(-5, 5), s.camera.position[2] + uni(-3, 3)};
  s.camera.up = {uni(-0.1, 0.1), uni(-0.1, 0.1), uni(0.5, 2)};
  s.camera.fovYDeg = uni(1, 179);
  s.camera.width = 1 + pick(4000);
  s.camera.height = 1 + pick(4000);
  double t = 0.0;
  s.camera.keyframes.resize(static_cast<size_t>(pick(3) == 0 ? pick(6) : 0));
  for (CameraKeyframe& k : s.camera.keyframes) {
    t += uni(1e-3, 10);
    k.time = t;
    k.position = {uni(-50, 50), uni(-50, 50), uni(-30, -0.1)};
    k.lookAt = {k.position[0] + uni(1, 10), k.position[1] + uni(-5, 5), k.position[2] + uni(-3, 3)};
    k.fovYDeg = uni(1, 179);
  }
  s.sun.zenithDeg = uni(0, 90);
  s.sun.azimuthDeg = uni(-720, 720);
  s.sun.irradiance = rgb(2000);
  s.sun.angularDiameterDeg = uni(0, 10);
  s.water.ior = uni(1, 3);
  s.water.absorption = rgb(1);
  s.water.scattering = {uni(1e-6, 1), uni(1e-6, 1), uni(1e-6, 1)};
  s.water.phase = pick(2) ? PhaseModel::HenyeyGreenstein : PhaseModel::Isotropic;
  s.water.g = uni(-0.999, 0.999);
  s.water.ambient = rgb(5);
  s.surface.size = uni(0.01, 1000);
  s.surface.center = {uni(-1000, 1000), uni(-1000, 1000)};
  s.surface.resolution = 2 + pick(4095);
  s.surface.waves.resize(static_cast<size_t>(pick(65)));
  for (Wave& w : s.surface.waves) w = {uni(0, 2), uni(1e-3, 100), uni(-360, 360), uni(-1e4, 1e4)};
  s.surface.time = uni(0, 1e6);
  s.sky.radiance = rgb(100);
  s.render.maxDistance = uni(1e-3, 1e5);
  s.render.method = static_cast<Method>(pick(3));
  s.render.quadrature = static_cast<Quadrature>(pick(3));
  s.render.splitFoci = pick(2) != 0;
  s.render.foldPreimages = pick(2) != 0;
  s.render.segments = 1 + pick(64);
  s.render.slabs = 1 + pick(256);
  return s;
}

TEST(SceneJson, RoundTripThroughCanonicalJson) {
  std::vector<std::pair<std::string, Scene>> scenes = {{"Scene{}", Scene{}}, {"defaultScene()", defaultScene()}};
  for (const auto& f : jsonFiles(dataDir() / "scenes")) scenes.emplace_back(f.filename().string(), loadScene(f.string()));
  std::mt19937 rng(20240611u);
  for (int i = 0; i < 300; ++i) scenes.emplace_back("random " + std::to_string(i), randomScene(rng));
  Scene awkward = defaultScene();
  awkward.camera.position = {0.1 + 0.2, -0.0, 1e-300};
  awkward.sun.irradiance = {5e-324, 1.7976931348623157e308, 0};
  awkward.surface.waves = {{0, 1e-300, -0.0, 1e300}};
  scenes.emplace_back("awkward doubles", awkward);
  Scene withFloor = defaultScene();
  withFloor.floor = Floor{12.5, {0.6, 0.0, 1.0}};
  scenes.emplace_back("with a floor", withFloor);
  Scene withObjects = withFloor;
  SceneObject box, sphere;
  box.min = {4, -1, -7.25};
  box.max = {6, 1.5, -5};
  box.albedo = {0.3, 0.2, 0.1};
  sphere.shape = SceneObject::Shape::Sphere;
  sphere.center = {8, 2, -6};
  sphere.radius = 1.5;
  withObjects.objects = {box, sphere};
  scenes.emplace_back("with objects", withObjects);

  for (const auto& [name, s] : scenes) {
    ASSERT_NO_THROW(validateScene(s)) << name;
    const std::string json = sceneToJson(s);
    Scene back;
    ASSERT_NO_THROW(back = parseScene(json)) << name << "\n" << json;
    expectSceneEq(back, s, name);
    EXPECT_EQ(sceneToJson(back), json) << name;  // canonical: a fixed point
  }
  // Every key is written, even the ones that equal the defaults.
  const std::string json = sceneToJson(Scene{});
  for (const char* key : {"position", "look_at", "up", "fov_y_deg", "width", "height", "zenith_deg", "azimuth_deg", "irradiance",
                          "angular_diameter_deg", "ior", "absorption", "scattering", "phase", "model", "\"g\"", "ambient", "size",
                          "center", "resolution", "waves", "time", "radiance", "max_distance", "method", "quadrature",
                          "split_foci", "fold_preimages", "segments", "slabs"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_EQ(json.find("\"g\""), json.rfind("\"g\""));
}

// ---------------------------------------------------------------------------------------------
// Fuzzing: random byte-level mutations of valid scenes must either parse into a scene that
// validates or fail with a well-formed SceneError; nothing else may escape, nothing may crash.

std::string mutate(std::string s, std::mt19937& rng) {
  static const std::vector<std::string> kTokens = {
      "{", "}", "[", "]", ",", ":", "\"", " ", "\n", "0", "-", "-1", "1", "2", "3.5", "1e400", "-1e400", "1e-400", "1e308",
      "4096", "4097", "16384", "65", "99999999999999999999999", "-9223372036854775809", "18446744073709551616", "null",
      "true", "false", "\"NaN\"", "\"Infinity\"", "NaN", "\"\"", "\"x\"", "\"isotropic\"", "\"henyey_greenstein\"", "\"g\"",
      "\"model\"", "\"waves\"", "\"amplitude\"", "\"wavelength\"", "\"camera\"", "\"width\"", "\"resolution\"",
      "\"phase\"", "[]", "{}", "[1, 2, 3]", "\\u0000", "\\ud800", "\xff", "\xc3\xa9", "\x00", "/*", "e", ".", "+"};
  const auto below = [&](size_t n) { return n == 0 ? size_t{0} : std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  const int count = below(4) == 0 ? 2 + static_cast<int>(below(3)) : 1;  // mostly one edit
  for (int m = 0; m < count; ++m) {
    const size_t pos = below(s.size() + 1);
    switch (below(7)) {
      case 0:  // insert a random byte
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(pos), static_cast<char>(below(256)));
        break;
      case 1:  // delete a short run
        if (pos < s.size()) s.erase(pos, 1 + below(std::min<size_t>(16, s.size() - pos)));
        break;
      case 2:  // flip a bit
        if (pos < s.size()) s[pos] = static_cast<char>(s[pos] ^ (1 << below(8)));
        break;
      case 3:  // replace a short run by a token
        if (pos < s.size()) s.replace(pos, 1 + below(std::min<size_t>(8, s.size() - pos)), kTokens[below(kTokens.size())]);
        break;
      case 4:  // insert a token
        s.insert(pos, kTokens[below(kTokens.size())]);
        break;
      case 5: {  // copy a chunk elsewhere (duplicates keys, nests structures)
        const size_t from = below(s.size() + 1), len = below(std::min<size_t>(64, s.size() - from) + 1);
        s.insert(pos, s.substr(from, len));
        break;
      }
      default:  // replace a number by a token
        for (size_t i = pos; i < s.size(); ++i) {
          if ((s[i] >= '0' && s[i] <= '9') || s[i] == '-') {
            size_t end = i;
            while (end < s.size() && std::string_view("0123456789.eE+-").find(s[end]) != std::string_view::npos) ++end;
            s.replace(i, end - i, kTokens[below(kTokens.size())]);
            break;
          }
        }
        break;
    }
  }
  return s;
}

// Structure-aware mutation: edits of the parsed document (values of other types and extreme
// magnitudes, removed and added keys and elements), to reach the checks behind the syntax.
std::string mutateDom(const std::string& seed, std::mt19937& rng) {
  using Json = nlohmann::json;
  static const std::vector<Json> kValues = {
      Json(-1), Json(0), Json(1), Json(2), Json(0.5), Json(-0.0), Json(89.999), Json(179), Json(1e-12), Json(1e308),
      Json(-1e308), Json(4096), Json(4097), Json(16384), Json(65536), Json(std::numeric_limits<int64_t>::min()),
      Json(std::numeric_limits<uint64_t>::max()), Json(1e19), Json(3.5), Json(nullptr), Json(true), Json(""),
      Json("isotropic"), Json("henyey_greenstein"), Json("reference"), Json("gauss2"), Json::array(), Json::object(),
      Json::array({1, 2, 3}), Json::array({0, 0, 0}), Json::array({1, 2}), Json::array({0, 0, 1}),
      Json::object({{"model", "isotropic"}}), Json::object({{"amplitude", 1}, {"wavelength", 0.01}}),
      // NaN-ish strings, huge and tiny magnitudes, integers at the edges of every width
      Json("NaN"), Json("nan"), Json("-nan"), Json("Infinity"), Json("-Infinity"), Json("inf"), Json("1e999"), Json("0x10"),
      Json(1e300), Json(-1e300), Json(1e-320), Json(5e-324), Json(1e6), Json(1e30), Json(2147483648.0), Json(4294967296.0),
      Json(std::numeric_limits<int64_t>::max()), Json(-1e-300), Json(1e5), Json(100001), Json(89.9), Json(90), Json(90.0000001),
      Json::array({1e308, 1e308, 1e308}), Json::array({-1e308, 0, 1e308}), Json::array({"NaN", 0, 0}),
      Json::array({Json::array({1}), 2, 3}), Json::object({{"amplitude", 1e300}, {"wavelength", 1e-300}}),
      Json("../meshes/cube.obj"), Json("../meshes/u_prism.obj"), Json("../meshes/nan_vertex.obj"), Json(".."),
      Json::object({{"file", "../meshes/cube.obj"}, {"translate", Json::array({5, 0, -8})}})};
  static const std::vector<std::string> kKeys = {"camera", "sun", "water", "surface", "sky", "render", "position", "look_at",
                                                 "up", "width", "height", "g", "model", "phase", "waves", "amplitude",
                                                 "wavelength", "resolution", "slabs", "segments", "radiance", "bogus",
                                                 "mesh", "file", "scale", "translate"};
  const auto below = [&](size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  Json doc = Json::parse(seed);
  const int edits = 1 + static_cast<int>(below(3));
  for (int e = 0; e < edits; ++e) {
    std::vector<Json*> nodes;
    std::vector<Json*> stack{&doc};
    while (!stack.empty()) {
      Json* n = stack.back();
      stack.pop_back();
      nodes.push_back(n);
      if (n->is_structured()) {
        for (auto& c : *n) stack.push_back(&c);
      }
    }
    Json& n = *nodes[below(nodes.size())];
    const size_t op = below(6);
    if (op == 4 && &n != &doc) {  // deep nesting: wrap the value in up to 24 arrays or objects
      const size_t depth = 1 + below(24);
      const bool arrays = below(2) != 0;
      for (size_t d = 0; d < depth; ++d) n = arrays ? Json::array({n}) : Json::object({{kKeys[below(kKeys.size())], n}});
      continue;
    }
    if (op == 5 && n.is_number()) {  // the same number as a string, or a much larger one
      n = below(2) ? Json(n.dump()) : Json(n.get<double>() * 1e300);
      continue;
    }
    if (op == 0 && n.is_object() && !n.empty()) {
      auto it = n.begin();
      std::advance(it, static_cast<std::ptrdiff_t>(below(n.size())));
      n.erase(it);
    } else if (op == 1 && n.is_object()) {
      n[kKeys[below(kKeys.size())]] = kValues[below(kValues.size())];
    } else if (op == 2 && n.is_array() && !n.empty()) {
      if (below(2)) n.push_back(n[below(n.size())]);
      else n.erase(below(n.size()));
    } else if (&n != &doc) {
      n = kValues[below(kValues.size())];
    }
  }
  std::string text = doc.dump(below(2) ? -1 : 2);
  if (below(8) == 0) text.resize(below(text.size() + 1));  // truncation anywhere
  return text;
}

TEST(SceneJson, FuzzMutatedSeedsNeverEscapeAsAnythingButSceneError) {
  std::vector<std::string> seeds;
  const std::string seedDir = (dataDir() / "fuzz_seeds").string();  // meshes.json's file is relative to it
  for (const auto& f : jsonFiles(dataDir() / "fuzz_seeds")) {
    seeds.push_back(readText(f));
    EXPECT_NO_THROW(parseScene(seeds.back(), seedDir)) << "seed " << f << " must be valid";
  }
  ASSERT_FALSE(seeds.empty()) << "no seeds under " << dataDir() / "fuzz_seeds";

  // Default: 20000 mutations, at most 5 s. LIGHTSHAFTS_FUZZ_SECONDS=N: run for N seconds instead.
  double seconds = 5.0;
  long maxIterations = 20000;
  if (const char* env = std::getenv("LIGHTSHAFTS_FUZZ_SECONDS"); env && *env) {
    seconds = std::max(0.0, std::atof(env));
    maxIterations = std::numeric_limits<long>::max();
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);

  std::mt19937 rng(0x5ce4e5u);
  long iterations = 0, accepted = 0, syntaxErrors = 0, failures = 0;
  for (; iterations < maxIterations && failures < 5; ++iterations) {
    if ((iterations & 63) == 0 && std::chrono::steady_clock::now() > deadline) break;
    std::string text = seeds[static_cast<size_t>(iterations) % seeds.size()];
    if (iterations % 2 == 0) text = mutateDom(text, rng);
    // Byte-level edits, occasionally stacked to get further from valid input.
    const int rounds = iterations % 2 == 0 ? static_cast<int>(rng() % 2) : rng() % 8 == 0 ? 2 + static_cast<int>(rng() % 3) : 1;
    for (int r = 0; r < rounds; ++r) text = mutate(std::move(text), rng);
    try {
      const Scene s = parseScene(text, seedDir);
      ++accepted;
      validateScene(s);
      Scene back = parseScene(sceneToJson(s));
      if (sceneToJson(back) != sceneToJson(s)) {
        ++failures;
        ADD_FAILURE() << "round trip differs for input:\n" << text;
      }
    } catch (const SceneError& e) {
      const std::string m = e.what();
      if (startsWith(m, "scene: invalid JSON")) ++syntaxErrors;
      if (m.empty() || m.find('\n') != std::string::npos || m.find(": ") == std::string::npos) {
        ++failures;
        ADD_FAILURE() << "malformed message \"" << m << "\" for input:\n" << text;
      }
    } catch (const std::exception& e) {
      ++failures;
      ADD_FAILURE() << "non-SceneError exception " << e.what() << " for input:\n" << text;
    } catch (...) {
      ++failures;
      ADD_FAILURE() << "unknown exception for input:\n" << text;
    }
  }
  EXPECT_GE(iterations, std::min<long>(maxIterations, 100)) << "the fuzzer barely ran";
  RecordProperty("iterations", std::to_string(iterations));
  RecordProperty("accepted", std::to_string(accepted));
  RecordProperty("syntax_errors", std::to_string(syntaxErrors));
  std::printf("[          ] fuzz: %ld mutations: %ld valid scenes, %ld invalid JSON, %ld other errors\n", iterations, accepted,
              syntaxErrors, iterations - accepted - syntaxErrors);
}

}  // namespace
}  // namespace lightshafts
