// lightshafts: the JSON scene format's validation (scene.h: validateScene; docs/scene-format.md
// lists every bound), the checks the reader shares before it narrows a value, and the wording of
// every SceneError message (scene_json.h).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "math/triangle.h"
#include "scene_json.h"

namespace lightshafts {
namespace scene_json {

namespace {

// Bounds that are not in Limits (docs/scene-format.md lists them all).
constexpr double kMaxCoordinate = 1e5;  // [m] camera points and surface centre: float32 on the GPU
constexpr double kMaxDistance = 1e5;    // [m] render.max_distance and surface.size
constexpr double kMaxLodPixels = 1e4;   // render.lod_pixels: beyond any screen
constexpr double kMaxLodAttenuation = 10.0;  // render.lod_attenuation: the growth's cap (e^4) is reached within 0.4 extinction lengths
constexpr double kMinExtinction = 1e-9; // [1/m] a + b in every channel

// Memory estimates used to refuse huge sizes before anything is allocated (they are deliberately
// generous upper bounds of what the renderer keeps per item, not exact figures):
//   surface: 48 B per vertex (position, normal, refraction vector, flux: 12 floats) plus 200 B per
//            triangle illumination volume (its decomposed screen geometry), i.e.
//            bytes(N) = 48 N^2 + 200 * 2 (N - 1)^2 for N vertices per side;
//   image:   32 B per pixel (an RGBA32F render target plus its host copy), bytes = 32 W H.
constexpr double kBytesPerVertex = 48.0;
constexpr double kBytesPerVolume = 200.0;
constexpr double kBytesPerPixel = 32.0;

double surfaceBytes(double n) { return kBytesPerVertex * n * n + kBytesPerVolume * 2.0 * (n - 1.0) * (n - 1.0); }

// A key a path shows as it is (camera.width), not quoted (camera["fov y"]).
bool isPlainKey(const std::string& key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Messages

// Vectors: "[1, 2, -3]". Static rather than in the unnamed namespace, so that it overloads
// fmt(double) instead of hiding it there.
template <size_t N>
static std::string fmt(const std::array<double, N>& v) {
  std::string s = "[";
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) s += ", ";
    s += fmt(v[i]);
  }
  return s + "]";
}

std::string sanitize(std::string_view s, bool asciiOnly) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f || (asciiOnly && u >= 0x80)) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw SceneError(sanitize((path.empty() ? std::string("scene") : path) + ": " + what, false));
}

// Shortest text that reads back as the same double: plain notation for ordinary magnitudes ("95",
// "0.35", "100000"), exponent notation for tiny and huge ones ("1e-09", "1e+21"); "nan", "inf".
std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  const double a = std::abs(v);
  const auto format = (a == 0.0 || (a >= 1e-5 && a < 1e15)) ? std::chars_format::fixed : std::chars_format::scientific;
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, format);
  return std::string(buf, r.ptr);
}

std::string formatBytes(double bytes) {
  static constexpr const char* kUnits[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  size_t u = 0;
  while (bytes >= 1024.0 && u + 1 < std::size(kUnits)) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[64];
  if (u == 0 || bytes >= 100.0) std::snprintf(buf, sizeof buf, "%.0f %s", bytes, kUnits[u]);
  else if (bytes >= 10.0) std::snprintf(buf, sizeof buf, "%.1f %s", bytes, kUnits[u]);
  else std::snprintf(buf, sizeof buf, "%.2f %s", bytes, kUnits[u]);
  return buf;
}

std::string quote(const std::string& s) {
  std::string q = Json(s).dump(-1, ' ', true, Json::error_handler_t::replace);
  if (q.size() > kMaxQuoted) q = q.substr(0, kMaxQuoted - 4) + "...\"";
  return q;
}

std::string child(const std::string& path, const std::string& key) {
  if (!isPlainKey(key)) return path + "[" + quote(key) + "]";
  return path.empty() ? key : path + "." + key;
}

std::string child(const std::string& path, size_t index) { return path + "[" + std::to_string(index) + "]"; }

// ---------------------------------------------------------------------------------------------
// Checks shared by the parser (before narrowing) and validateScene.

void checkImageSize(double w, double h, const std::string& wShown, const std::string& hShown) {
  constexpr Limits kLim = limits();
  const bool wideW = w > kLim.maxImageSide, wideH = h > kLim.maxImageSide;
  if (!wideW && !wideH && w * h <= static_cast<double>(kLim.maxPixels)) return;
  const std::string path = wideW ? "camera.width" : wideH ? "camera.height" : "camera";
  fail(path, wShown + " x " + hShown + " pixels would need " + formatBytes(kBytesPerPixel * w * h) +
                 " of memory; the limit is " + std::to_string(kLim.maxImageSide) + " per side and " +
                 std::to_string(kLim.maxPixels) + " pixels");
}

void checkResolution(double n, const std::string& shown) {
  constexpr Limits kLim = limits();
  if (n < 2.0) fail("surface.resolution", "must be >= 2 vertices per side, got " + shown);
  if (n > kLim.maxResolution) {
    fail("surface.resolution", shown + " vertices per side would need " + formatBytes(surfaceBytes(n)) +
                                   " of GPU memory; the limit is " + std::to_string(kLim.maxResolution));
  }
}

void checkWaveCount(size_t n) {
  if (n > limits().maxWaves) {
    fail("surface.waves", std::to_string(n) + " waves given; the limit is " + std::to_string(limits().maxWaves));
  }
}

void checkCountRange(const std::string& path, uint64_t v, uint64_t lo, uint64_t hi) {
  if (v < lo || v > hi) {
    fail(path, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  }
}

namespace {

// ---------------------------------------------------------------------------------------------
// Range checks on doubles (NaN fails every one of them).

std::string withUnit(const std::string& s, const char* unit) { return *unit ? s + " " + unit : s; }

void checkFinite(const std::string& path, double v) {
  if (!std::isfinite(v)) fail(path, "must be a finite number, got " + fmt(v));
}

void checkAtLeast(const std::string& path, double v, double lo, bool inclusive, const char* unit) {
  const bool ok = inclusive ? v >= lo : v > lo;
  if (!ok || !std::isfinite(v)) fail(path, withUnit(std::string("must be ") + (inclusive ? ">= " : "> ") + fmt(lo), unit) + ", got " + fmt(v));
}

void checkInterval(const std::string& path, double v, double lo, bool loIncl, double hi, bool hiIncl, const char* unit) {
  const bool ok = (loIncl ? v >= lo : v > lo) && (hiIncl ? v <= hi : v < hi);
  if (!ok) {
    fail(path, withUnit("must be in " + std::string(loIncl ? "[" : "(") + fmt(lo) + ", " + fmt(hi) + (hiIncl ? "]" : ")"), unit) +
                   ", got " + fmt(v));
  }
}

void checkRgb(const std::string& path, const Rgb& c, const char* unit) {
  for (const double v : c) {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(path, withUnit("must be >= 0", unit) + " in every channel, got " + fmt(c));
  }
}

template <size_t N>
void checkPoint(const std::string& path, const std::array<double, N>& p) {
  for (const double v : p) {
    if (!(std::abs(v) <= kMaxCoordinate)) {
      fail(path, "every coordinate must be in [-" + fmt(kMaxCoordinate) + ", " + fmt(kMaxCoordinate) + "] m, got " + fmt(p));
    }
  }
}

// Unit vector of v, scaled first so that tiny or huge (finite) vectors do not under/overflow.
// Returns false for the zero vector.
bool normalized(const Vec3& v, Vec3& out) {
  const double m = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  if (!(m > 0.0) || !std::isfinite(m)) return false;
  const Vec3 s{v[0] / m, v[1] / m, v[2] / m};
  const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  out = {s[0] / len, s[1] / len, s[2] / len};
  return true;
}

// The view of a camera (or a keyframe at `path`): look_at differs from position, up is neither
// zero nor parallel to the view direction.
void checkView(const std::string& path, const Vec3& position, const Vec3& lookAt, const Vec3& up, const std::string& upPath) {
  const Vec3 view{lookAt[0] - position[0], lookAt[1] - position[1], lookAt[2] - position[2]};
  Vec3 f{}, u{};
  if (!normalized(view, f) || std::sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]) < 1e-9) {
    fail(child(path, "look_at"), "must differ from " + path + ".position (the view direction is look_at - position), got " + fmt(lookAt));
  }
  if (!normalized(up, u)) fail(upPath, "must not be the zero vector");
  const Vec3 side{f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
  if (std::sqrt(side[0] * side[0] + side[1] * side[1] + side[2] * side[2]) < 1e-6) {
    fail(upPath, "must not be parallel to the view direction of " + path + " (look_at - position = " + fmt(view) + "), got " + fmt(up));
  }
}

// ---------------------------------------------------------------------------------------------
// The sections, in the order of the document (the first problem found is the one reported).

void validateKeyframes(const Camera& c) {
  if (c.keyframes.size() > limits().maxKeyframes)
    fail("camera.keyframes", std::to_string(c.keyframes.size()) + " keyframes given; the limit is " +
                                 std::to_string(limits().maxKeyframes));
  for (size_t i = 0; i < c.keyframes.size(); ++i) {
    const std::string path = child("camera.keyframes", i);
    const CameraKeyframe& k = c.keyframes[i];
    checkAtLeast(child(path, "time"), k.time, 0.0, true, "s");
    if (i > 0 && !(k.time > c.keyframes[i - 1].time))
      fail(child(path, "time"), "keyframe times must increase strictly, got " + fmt(k.time) + " s after " +
                                    fmt(c.keyframes[i - 1].time) + " s");
    checkPoint(child(path, "position"), k.position);
    checkPoint(child(path, "look_at"), k.lookAt);
    checkInterval(child(path, "fov_y_deg"), k.fovYDeg, 0.0, false, 179.0, true, "degrees");
    checkView(path, k.position, k.lookAt, c.up, "camera.up");
  }
}

void validateCamera(const Camera& c) {
  checkPoint("camera.position", c.position);
  checkPoint("camera.look_at", c.lookAt);
  for (const double v : c.up) checkFinite("camera.up", v);
  checkInterval("camera.fov_y_deg", c.fovYDeg, 0.0, false, 179.0, true, "degrees");
  if (c.width < 1) fail("camera.width", "expected a positive integer, got 0");
  if (c.height < 1) fail("camera.height", "expected a positive integer, got 0");
  checkImageSize(c.width, c.height, std::to_string(c.width), std::to_string(c.height));
  checkView("camera", c.position, c.lookAt, c.up, "camera.up");
  validateKeyframes(c);
}

void validateSun(const Sun& s) {
  checkInterval("sun.zenith_deg", s.zenithDeg, 0.0, true, 90.0, true, "degrees");
  checkFinite("sun.azimuth_deg", s.azimuthDeg);
  checkRgb("sun.irradiance", s.irradiance, "W/m^2");
  checkInterval("sun.angular_diameter_deg", s.angularDiameterDeg, 0.0, true, 10.0, true, "degrees");
}

void validateWater(const Water& w) {
  checkInterval("water.ior", w.ior, 1.0, true, 3.0, true, "");
  checkRgb("water.absorption", w.absorption, "1/m");
  checkRgb("water.scattering", w.scattering, "1/m");
  static constexpr const char* kChannel[] = {"red", "green", "blue"};
  for (size_t i = 0; i < 3; ++i) {
    const double ext = w.absorption[i] + w.scattering[i];
    if (!(ext >= kMinExtinction)) {
      fail("water.absorption", "absorption + scattering (the extinction) must be >= 1e-9 1/m in every channel, got " +
                                   fmt(ext) + " in the " + kChannel[i] + " channel");
    }
  }
  checkNamed("water.phase.model", w.phase);
  if (w.phase == PhaseModel::HenyeyGreenstein) checkInterval("water.phase.g", w.g, -1.0, false, 1.0, false, "");
  checkRgb("water.ambient", w.ambient, "W/(m^2 sr)");
}

void validateSurface(const Surface& sf) {
  checkInterval("surface.size", sf.size, 0.0, false, kMaxDistance, true, "m");
  checkPoint("surface.center", sf.center);
  checkResolution(sf.resolution, std::to_string(sf.resolution));
  checkWaveCount(sf.waves.size());
  for (size_t i = 0; i < sf.waves.size(); ++i) {
    const std::string path = child("surface.waves", i);
    const Wave& wv = sf.waves[i];
    checkAtLeast(child(path, "amplitude"), wv.amplitude, 0.0, true, "m");
    checkAtLeast(child(path, "wavelength"), wv.wavelength, 0.0, false, "m");
    checkFinite(child(path, "direction_deg"), wv.directionDeg);
    checkFinite(child(path, "phase_deg"), wv.phaseDeg);
  }
  checkAtLeast("surface.time", sf.time, 0.0, true, "s");
}

// The floor lies below every surface point (Σ|A_k| under the mean level) and below the eye.
void validateFloor(const Floor& f, const Scene& s) {
  double crest = 0.0;
  for (const Wave& w : s.surface.waves) crest += w.amplitude;
  checkInterval("floor.depth", f.depth, 0.0, false, kMaxDistance, true, "m");
  if (!(f.depth > crest))
    fail("floor.depth", "must be below the lowest possible surface point (the waves' amplitudes add up to " + fmt(crest) + " m), got " +
                            fmt(f.depth) + " m");
  for (const double a : f.albedo)
    if (!(a >= 0.0 && a <= 1.0)) fail("floor.albedo", "must be in [0, 1] in every channel, got " + fmt(f.albedo));
  if (!(s.camera.position[2] > -f.depth))
    fail("floor.depth", "the camera (z = " + fmt(s.camera.position[2]) + " m) is below the floor at z = " + fmt(-f.depth) + " m");
  for (size_t i = 0; i < s.camera.keyframes.size(); ++i)
    if (!(s.camera.keyframes[i].position[2] > -f.depth))
      fail("floor.depth", "camera.keyframes[" + std::to_string(i) + "] (z = " + fmt(s.camera.keyframes[i].position[2]) +
                              " m) is below the floor at z = " + fmt(-f.depth) + " m");
}

// Whether p lies inside object o (a mesh: an odd number of crossings along most of three directions).
bool insideObject(const SceneObject& o, const Vec3& p) {
  if (o.shape == SceneObject::Shape::Box)
    return p[0] >= o.min[0] && p[0] <= o.max[0] && p[1] >= o.min[1] && p[1] <= o.max[1] && p[2] >= o.min[2] && p[2] <= o.max[2];
  if (o.shape == SceneObject::Shape::Sphere) {
    const double dx = p[0] - o.center[0], dy = p[1] - o.center[1], dz = p[2] - o.center[2];
    return dx * dx + dy * dy + dz * dz <= o.radius * o.radius;
  }
  // Three directions off the axes and the diagonals; a ray through an edge or a vertex can miscount,
  // so the majority of the three parities decides.
  const Vec3 dirs[3] = {{0.48, 0.6, 0.64}, {-0.7, 0.1, 0.7071067811865476}, {0.3, -0.8, -0.5196152422706632}};
  int odd = 0;
  for (const Vec3& dir : dirs) {
    int crossings = 0;
    for (const auto& tri : o.triangles) {
      double t;
      if (math::hitTriangle(tri, p, dir, 0.0, t)) ++crossings;
    }
    odd += crossings % 2;
  }
  return odd >= 2;
}

// The object's shape checked (finite, in range); returns its highest point.
double checkObjectShape(const SceneObject& o, const std::string& path) {
  if (o.shape == SceneObject::Shape::Box) {
    for (int a = 0; a < 3; ++a) {
      checkFinite(child(child(path, "box"), "min"), o.min[a]);
      checkFinite(child(child(path, "box"), "max"), o.max[a]);
      if (!(std::abs(o.min[a]) <= kMaxCoordinate && std::abs(o.max[a]) <= kMaxCoordinate))
        fail(child(path, "box"), "coordinates must be within 1e5 m");
      if (!(o.min[a] < o.max[a])) fail(child(path, "box"), "min must be below max on every axis, got " + fmt(o.min) + " and " + fmt(o.max));
    }
    return o.max[2];
  }
  if (o.shape == SceneObject::Shape::Sphere) {
    for (int a = 0; a < 3; ++a) {
      checkFinite(child(child(path, "sphere"), "center"), o.center[a]);
      if (!(std::abs(o.center[a]) <= kMaxCoordinate)) fail(child(child(path, "sphere"), "center"), "coordinates must be within 1e5 m");
    }
    checkInterval(child(child(path, "sphere"), "radius"), o.radius, 0.0, false, kMaxDistance, true, "m");
    return o.center[2] + o.radius;
  }
  if (o.shape != SceneObject::Shape::Mesh) fail(path, "invalid shape " + std::to_string(int(o.shape)));
  const std::string mp = child(path, "mesh");
  if (o.triangles.empty()) fail(mp, "has no triangles");
  if (o.triangles.size() > limits().maxMeshTriangles)
    fail(mp, "more than " + std::to_string(limits().maxMeshTriangles) + " triangles");
  double top = -1e300;
  for (const auto& tri : o.triangles)
    for (const Vec3& p : tri)
      for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(p[a])) fail(mp, "a vertex is not finite (" + fmt(p[a]) + ")");
        if (!(std::abs(p[a]) <= kMaxCoordinate)) fail(mp, "vertices must be within 1e5 m, got " + fmt(p[a]));
        if (a == 2) top = std::max(top, p[a]);
      }
  return top;
}

// Opaque solids wholly below the lowest possible surface point, the camera outside every one.
void validateObjects(const Scene& s) {
  if (s.objects.size() > limits().maxObjects)
    fail("objects", "at most " + std::to_string(limits().maxObjects) + " objects, got " + std::to_string(s.objects.size()));
  double crest = 0.0;
  for (const Wave& w : s.surface.waves) crest += w.amplitude;
  size_t triangles = 0;
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    const std::string path = child("objects", i);
    const double top = checkObjectShape(o, path);
    triangles += o.triangles.size();
    if (triangles > limits().maxMeshTriangles)
      fail(path, "the meshes have more than " + std::to_string(limits().maxMeshTriangles) + " triangles together");
    if (!(top < -crest))
      fail(path, "must lie wholly below the lowest possible surface point z = " + fmt(-crest) + " m (its top is at z = " + fmt(top) + " m)");
    if (insideObject(o, s.camera.position)) fail(path, "the camera (" + fmt(s.camera.position) + ") is inside it");
    for (size_t k = 0; k < s.camera.keyframes.size(); ++k) {
      const Vec3& p = s.camera.keyframes[k].position;
      if (insideObject(o, p)) fail(path, "camera.keyframes[" + std::to_string(k) + "] (" + fmt(p) + ") is inside it");
    }
    for (const double a : o.albedo)
      if (!(a >= 0.0 && a <= 1.0)) fail(child(path, "albedo"), "must be in [0, 1] in every channel, got " + fmt(o.albedo));
  }
  if (!s.objects.empty()) {
    if (s.render.method == Method::Conventional) fail("objects", "render.method \"conventional\" draws no objects; use \"proposed\" or \"reference\"");
    if (s.render.method == Method::Proposed && s.render.decomposition == Decomposition::Tetrahedra)
      fail("objects", "render.decomposition \"tetrahedra\" draws no objects; use \"volumes\"");
  }
}

void validateRender(const Render& r) {
  checkInterval("render.max_distance", r.maxDistance, 0.0, false, kMaxDistance, true, "m");
  checkInterval("render.tolerance", r.tolerance, 1e-30, true, 0.1, true, "");
  checkNamed("render.method", r.method);
  checkNamed("render.decomposition", r.decomposition);
  checkNamed("render.quadrature", r.quadrature);
  checkNamed("render.level_of_detail", r.levelOfDetail);
  checkInterval("render.lod_pixels", r.lodPixels, 0.0, true, kMaxLodPixels, true, "pixels");
  checkInterval("render.lod_attenuation", r.lodAttenuation, 0.0, true, kMaxLodAttenuation, true, "");
  checkInterval("render.shape_tolerance", r.shapeTolerance, 0.01, true, 100.0, true, "");
  checkInterval("render.focus_tolerance", r.focusTolerance, 0.01, true, 100.0, true, "");
  checkCountRange("render.segments", r.segments, 1, kMaxSegments);
  checkCountRange("render.slabs", r.slabs, 1, kMaxSlabs);
  if (r.shaftsRowStep != Render::kAutoRowStep) checkCountRange("render.shafts_row_step", r.shaftsRowStep, 1, kMaxShaftsRowStep);
  checkInterval("render.shafts_row_tolerance", r.shaftsRowTolerance, 0.0, true, 1.0, true, "");
}

}  // namespace
}  // namespace scene_json

void validateScene(const Scene& s) {
  using namespace scene_json;
  validateCamera(s.camera);
  validateSun(s.sun);
  validateWater(s.water);
  validateSurface(s.surface);
  checkRgb("sky.radiance", s.sky.radiance, "W/(m^2 sr)");
  if (s.floor) {
    validateFloor(*s.floor, s);
    // The floor is drawn by the paper's decomposition and the reference (docs/scene-format.md).
    if (s.render.method == Method::Conventional) fail("floor", "render.method \"conventional\" draws no floor; use \"proposed\" or \"reference\"");
    if (s.render.method == Method::Proposed && s.render.decomposition == Decomposition::Tetrahedra)
      fail("floor", "render.decomposition \"tetrahedra\" draws no floor; use \"volumes\"");
  }
  validateObjects(s);
  validateRender(s.render);
  // The row step interpolates the in-scatter between rows: a receiver's edges and caustics are not
  // that smooth, and only the volumes' fragment stage draws at a row step (the reference, the
  // converged image, ignores it).
  if (s.render.shaftsRowStep > 1) {
    const std::string step = std::to_string(s.render.shaftsRowStep);
    if (s.floor || !s.objects.empty())
      fail("render.shafts_row_step", step + " interpolates the shafts between rows, which a floor's or objects' edges and caustics are not fit for; use 1 with a floor or objects");
    if (s.render.method == Method::Conventional || (s.render.method == Method::Proposed && s.render.decomposition == Decomposition::Tetrahedra))
      fail("render.shafts_row_step", step + " needs render.method \"proposed\" with render.decomposition \"volumes\"; use 1");
  }
}

}  // namespace lightshafts
