// The extreme scenes of issue 4 (see extreme_scenes.h).
#include "extreme_scenes.h"

#include <cmath>
#include <numbers>

namespace lightshafts::testing {

namespace {

Vec3 add(const Vec3& a, const Vec3& b, double s = 1.0) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }

// The point at depth `depth` on the refracted sun ray through the surface point (x, y, 0).
Vec3 onRefractionVector(double x, double y, double depth, double zenithDeg) {
  const Vec3 t = flatRefractedSun(zenithDeg, 0.0, 1.333);
  return add({x, y, 0.0}, t, depth / -t[2]);
}

Scene withCamera(Scene s, const Vec3& eye, const Vec3& direction, const Vec3& up = {0, 0, 1}) {
  s.camera.position = eye;
  s.camera.lookAt = add(eye, direction);
  s.camera.up = up;
  return s;
}

void murky(Scene& s) {
  s.water.absorption = {1.2, 1.0, 0.9};
  s.water.scattering = {0.8, 1.0, 1.1};
}

// An eye well inside a cell of the 9-vertex grid (not on any face).
constexpr Vec3 kEye{3.1, 7.3, -4.0};

}  // namespace

Vec3 flatRefractedSun(double zenithDeg, double azimuthDeg, double ior) {
  const double th = zenithDeg * std::numbers::pi / 180.0, ph = azimuthDeg * std::numbers::pi / 180.0;
  const double st = std::sin(th) / ior, ct = std::sqrt(1.0 - st * st);
  return {-st * std::cos(ph), -st * std::sin(ph), -ct};
}

Scene flatExtremeScene(uint32_t width, uint32_t height, double zenithDeg) {
  Scene s;
  s.camera.position = kEye;
  s.camera.lookAt = add(kEye, {10, 2, 1});
  s.camera.up = {0, 0, 1};
  s.camera.fovYDeg = 60;
  s.camera.width = width;
  s.camera.height = height;
  s.sun.zenithDeg = zenithDeg;
  s.sun.azimuthDeg = 0;
  s.sun.irradiance = {1000, 800, 600};
  s.water.absorption = {0.006, 0.005, 0.004};
  s.water.scattering = {0.004, 0.005, 0.006};
  s.water.phase = PhaseModel::HenyeyGreenstein;
  s.water.g = 0.9;
  s.water.ambient = {0, 0, 0};
  s.sky.radiance = {0, 0, 0};
  s.surface.size = 400;
  s.surface.center = {0, 0};
  s.surface.resolution = 9;
  s.surface.waves.clear();
  s.render.maxDistance = 60;
  return s;
}

Scene steepWaveScene(uint32_t width, uint32_t height, uint32_t resolution, double sunZenithDeg) {
  Scene s = flatExtremeScene(width, height, sunZenithDeg);
  s.camera.position = {0, 0, -4};
  s.camera.lookAt = {6, 0, -2};
  s.water.absorption = {0.35, 0.07, 0.04};
  s.water.scattering = {0.08, 0.10, 0.12};
  s.water.g = 0.85;
  s.surface.size = 8;
  s.surface.center = {3, 0};
  s.surface.resolution = resolution;
  // Short steep waves (slopes up to ~0.8): foci 1-2 m down, inverted cross-sections below, and
  // facets tilted away from a low sun.
  s.surface.waves = {{0.12, 0.9, 0.0, 0.0}, {0.10, 0.7, 60.0, 30.0}, {0.08, 0.55, 120.0, 90.0}};
  return s;
}

const std::vector<ExtremeCase>& flatExtremeCases() {
  static const std::vector<ExtremeCase> kCases = [] {
    std::vector<ExtremeCase> c;
    // ---- the sun ----------------------------------------------------------------------------
    c.push_back({"SunAtZenith",
                 "Fresnel in the angle form sin^2(ti-tt)/sin^2(ti+tt): 0/0 at normal incidence; "
                 "normalise(omega_xy) for an azimuth frame: normalise a zero vector",
                 [](uint32_t w, uint32_t h) { return withCamera(flatExtremeScene(w, h, 0.0), kEye, {3, 10, -1}); }});
    c.push_back({"Sun89_9Grazing",
                 "Schlick's T = 1 - R0 - (1-R0)(1-cos)^5: 22% too little light at cos_i = 1.7e-3 (exact T = "
                 "0.0109); a clamp of cos_i away from 0 before dividing",
                 [](uint32_t w, uint32_t h) { return withCamera(flatExtremeScene(w, h, 89.9), kEye, {10, 1, 6}); }});
    c.push_back({"Sun90NoLightEnters",
                 "sun direction (sin z, 0, cos z) with cos(pi/2) = 6e-17 > 0 lets light in; "
                 "a flux per beam area E T / cos_i is 0 * inf = NaN",
                 [](uint32_t w, uint32_t h) { return withCamera(flatExtremeScene(w, h, 90.0), kEye, {10, 1, 6}); },
                 true});
    // ---- the eye and the volumes --------------------------------------------------------------
    c.push_back({"EyeOnSharedFace",
                 "inside tests with strict (or both non-strict) face-plane signs: an eye on the face two "
                 "volumes share is in neither (a crack) or in both (double light)",
                 [](uint32_t w, uint32_t h) {
                   // The sheet swept from the grid line x = 0 along t contains the eye; looking along +y
                   // the face is seen edge-on (it projects to a line through the image centre).
                   // An even width keeps pixel centres half a pixel off that line: on the line itself the
                   // GPU leaves a crack ~0.02 px wide (docs/accuracy.md, "Extremes": known limitation).
                   return withCamera(flatExtremeScene(w - w % 2, h, 30.0), onRefractionVector(0.0, 13.7, 4.0, 30.0),
                                     {0, 10, 0.5});
                 }});
    c.push_back({"EyeOnRefractionVector",
                 "the ray parameter of the entry face through the eye's own line: 0/0 for the six "
                 "volumes that share the refraction vector of grid vertex (0, 0)",
                 [](uint32_t w, uint32_t h) {
                   return withCamera(flatExtremeScene(w, h, 30.0), onRefractionVector(0.0, 0.0, 4.0, 30.0), {10, 4, 2});
                 }});
    c.push_back({"LookDownAlongRefractionVector",
                 "volumes through the line of sight project to a point: normalising the projected edge "
                 "(a zero vector) or dividing by the projected area 0",
                 [](uint32_t w, uint32_t h) {
                   // Even sizes: the faces through the eye's line project to the centre row and column,
                   // and a pixel centre exactly on them has its ray inside a shared face, which the
                   // reference counts for both volumes (docs/accuracy.md, "Extremes": known limitation).
                   return withCamera(flatExtremeScene(w - w % 2, h - h % 2, 30.0), onRefractionVector(0.0, 0.0, 4.0, 30.0),
                                     flatRefractedSun(30.0, 0.0, 1.333), {0, 1, 0});
                 }});
    c.push_back({"ExponentDifferenceExactlyZero",
                 "(e^-a - e^-b)/(b - a) at a == b: 0/0 (the centre pixel looks along -t, v_z = cos t_t, "
                 "so a(l) is constant along its ray)",
                 [](uint32_t w, uint32_t h) {
                   // The eye inside a cell (no face through it, see EyeOnSharedFace).
                   const Vec3 t = flatRefractedSun(30.0, 0.0, 1.333);
                   return withCamera(flatExtremeScene(w, h, 30.0), kEye, {-t[0], -t[1], -t[2]}, {0, 1, 0});
                 }});
    c.push_back({"EyeMillimetreUnderSurface",
                 "projecting volume vertices at or behind the eye without near-plane clipping: x/z with "
                 "z <= 0 flips or overflows (every volume near the eye starts 1 mm above it)",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), {3.1, 7.3, -0.001}, {10, 1, -1});
                   murky(s);
                   return s;
                 }});
    c.push_back({"EyeMillimetreUnderSurfaceLookingUp",
                 "Snell's window at 1 mm: a ray length d/v_z of ~1 mm against the 60 m maximum, "
                 "sqrt(1 - n^2 sin^2) < 0 outside the window (total internal reflection)",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), {3.1, 7.3, -0.001}, {10, 1, 8});
                   s.water.ambient = {2, 3, 4};
                   s.sky.radiance = {20, 30, 40};
                   return s;
                 }});
    c.push_back({"EyeTenKilometresFromOrigin",
                 "world positions in float minus the eye: view coordinates from a float view matrix "
                 "(R x + T with |T| = 1e4) keep only millimetres",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), {10003.1, -9997.3, -4.0}, {10, 2, 1});
                   s.surface.center = {10000.0, -10000.0};
                   return s;
                 }});
    c.push_back({"EyeTenKilometresDeep",
                 "e^{-c l} over 10 km (e^-100 < FLT_MIN) as its own factor: a black image; without the "
                 "ln(1e6)/c sun-path cut-off every volume is drawn 10 km down",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), {3.1, 7.3, -10000.0}, {1, 0.3, 8});
                   s.camera.fovYDeg = 20;
                   s.sun.irradiance = {1e30, 8e29, 6e29};
                   s.surface.size = 20000;
                   s.render.maxDistance = 20000;
                   return s;
                 }});
    // ---- the water ----------------------------------------------------------------------------
    c.push_back({"ClearWaterC1e-6",
                 "phi(x) = (1 - e^-x)/x in float at x ~ 1e-6: 1 - e^-x cancels to 0 or 1.2e-7 "
                 "(errors up to 100%); a cut-off ln(1e6)/c of 1.4e7 m as a float loop bound",
                 [](uint32_t w, uint32_t h) {
                   Scene s = flatExtremeScene(w, h, 30.0);
                   s.water.absorption = {0, 0, 0};
                   s.water.scattering = {1e-6, 1e-6, 1e-6};
                   return s;
                 }});
    c.push_back({"MurkyWaterC20",
                 "(e^-a0 - e^-a1)/(a1 - a0) with both exponentials below FLT_MIN: 0/0 = NaN a few "
                 "metres from the eye",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), {3.1, 7.3, -0.5}, {10, 1, -1});
                   s.water.absorption = {15, 16, 14};
                   s.water.scattering = {5, 4, 6};
                   return s;
                 }});
    c.push_back({"UnderflowInOneFactorOnly",
                 "K * e^-a as two float factors: e^-a < e^-103 is zero even as a float denormal while "
                 "the product K e^-a (~1e-20) is an ordinary float",
                 [](uint32_t w, uint32_t h) {
                   // Green and blue: c = 20/m, eye 3.6 m down, rays at most 30 deg above the horizon
                   // (v_z < cos t_t), so a >= 20 * 3.6 / cos t_t = 108.8 along every ray, with
                   // E_sun = 2e29. Red: c = 0.01/m (it sets the sun-path cut-off ln(1e6)/c_min) and
                   // E_sun = 2e-18, so that all three channels are of the same magnitude.
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), {3.1, 7.3, -3.6}, {10, 1, 0});
                   s.water.absorption = {0.005, 15, 15};
                   s.water.scattering = {0.005, 5, 5};
                   s.water.phase = PhaseModel::Isotropic;
                   s.sun.irradiance = {2e-18, 2e29, 2e29};
                   return s;
                 }});
    // ---- the grid -----------------------------------------------------------------------------
    c.push_back({"Grid2x2",
                 "screen triangles of two 400 m volumes reach far beyond the viewport (and behind the "
                 "eye): no guard band overflows the rasteriser's range",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), onRefractionVector(5.0, 3.0, 4.0, 30.0), {10, 10, 0.5});
                   s.surface.resolution = 2;
                   return s;
                 }});
    // ---- the phase function -------------------------------------------------------------------
    c.push_back({"HenyeyGreensteinG0",
                 "HG through a g-normalised form (inverse CDF, Schlick's k / g): 0/0 at g = 0",
                 [](uint32_t w, uint32_t h) {
                   Scene s = flatExtremeScene(w, h, 30.0);
                   s.water.g = 0.0;
                   return s;
                 }});
    c.push_back({"HenyeyGreensteinG099",
                 "1 + g^2 - 2 g cos in float near the forward peak: terms of size 2 cancel to 1e-4 "
                 "(the centre pixel looks into the peak, p = 1584/(4 pi))",
                 [](uint32_t w, uint32_t h) {
                   const Vec3 t = flatRefractedSun(30.0, 0.0, 1.333);
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), kEye, {-t[0], -t[1], -t[2]}, {0, 1, 0});
                   s.camera.fovYDeg = 30;
                   s.water.g = 0.99;
                   return s;
                 },
                 false, 1e-4});
    c.push_back({"HenyeyGreensteinGMinus05",
                 "the scattering angle with the wrong sign (t.v instead of -t.v) swaps forward and back "
                 "scattering; with g < 0 only the sign convention decides the image",
                 [](uint32_t w, uint32_t h) {
                   Scene s = withCamera(flatExtremeScene(w, h, 30.0), kEye, {-10, -2, -3});
                   s.water.g = -0.5;
                   return s;
                 }});
    return c;
  }();
  return kCases;
}

}  // namespace lightshafts::testing
