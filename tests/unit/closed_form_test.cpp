// Checks the independent flat-water closed form (tests/support/closed_form.h) against brute-force
// numerical integration. The brute force below re-derives everything a second way: the camera ray
// through a point on an image plane, the refracted sun from angles (asin), Fresnel in its sin/tan
// form, the light path length from a ray-plane intersection, and the lit part of the ray by
// testing sample points against the patch and bisecting its edges (no slab clipping).
#include "closed_form.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lightshafts::testing {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kCutoff = 13.815510557964274;  // ln(1e6), conventions.md "Truncation"
constexpr int kSimpsonSteps = 200000;
constexpr int kScanSamples = 20000;
constexpr double kRelTol = 1e-6;
// Optical depth past which a brute-force integrand is dropped (e^-60 ~ 1e-26 of the peak).
constexpr double kNegligibleDepth = 60.0;

Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 unit(const Vec3& a) { return scale(a, 1.0 / std::sqrt(dot(a, a))); }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Ray from the eye through the pixel centre's point on an image plane 1 m in front of the eye.
Vec3 referenceRay(const Camera& cam, uint32_t i, uint32_t j) {
  const Vec3 f = unit(sub(cam.lookAt, cam.position));
  const Vec3 r = unit(cross(f, cam.up));
  const Vec3 u = cross(r, f);
  const double halfH = std::tan(cam.fovYDeg * kPi / 360.0);
  const double halfW = halfH * double(cam.width) / double(cam.height);
  const double x = -halfW + 2.0 * halfW * (i + 0.5) / cam.width;
  const double y = halfH - 2.0 * halfH * (j + 0.5) / cam.height;
  const Vec3 onPlane = add(add(add(cam.position, f), scale(r, x)), scale(u, y));
  return unit(sub(onPlane, cam.position));
}

// Unpolarised Fresnel transmittance n1 -> n2 at incidence angle thetaI, sin/tan form; 0 under TIR.
double referenceFresnel(double n1, double n2, double thetaI) {
  const double sinT = n1 / n2 * std::sin(thetaI);
  if (sinT >= 1.0) return 0.0;
  if (thetaI == 0.0) {
    const double r = (n1 - n2) / (n1 + n2);
    return 1.0 - r * r;
  }
  const double thetaT = std::asin(sinT);
  const double rs = std::sin(thetaI - thetaT) / std::sin(thetaI + thetaT);
  const double rp = std::tan(thetaI - thetaT) / std::tan(thetaI + thetaT);
  return 1.0 - 0.5 * (rs * rs + rp * rp);
}

double referencePhase(const Water& water, double mu) {
  if (water.phase == PhaseModel::Isotropic) return 0.25 / kPi;
  const double g = water.g;
  return (1.0 - g * g) / (4.0 * kPi) * std::pow(1.0 + g * g - 2.0 * g * mu, -1.5);
}

double simpson(const std::function<double(double)>& f, double a, double b, int n) {
  if (!(b > a)) return 0.0;
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int k = 1; k < n; ++k) sum += f(a + k * h) * (k % 2 == 1 ? 4.0 : 2.0);
  return sum * h / 3.0;
}

// Integral over [a, b] of w(l) exp(-g(l)) for a monotone optical depth g (affine here, being a
// depth along a straight line): the part where g exceeds its minimum by kNegligibleDepth is
// dropped (found by bisection) so that Simpson resolves even very murky water.
double integrateAttenuated(const std::function<double(double)>& w,
                           const std::function<double(double)>& g, double a, double b) {
  if (!(b > a)) return 0.0;
  const double ga = g(a);
  const double gb = g(b);
  if (std::abs(gb - ga) > kNegligibleDepth) {
    const bool fromA = ga < gb;
    const double target = std::min(ga, gb) + kNegligibleDepth;
    double inner = fromA ? a : b;
    double outer = fromA ? b : a;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (inner + outer);
      if (mid == inner || mid == outer) break;
      (g(mid) <= target ? inner : outer) = mid;
    }
    if (fromA) {
      b = outer;
    } else {
      a = outer;
    }
  }
  return simpson([&](double l) { return w(l) * std::exp(-g(l)); }, a, b, kSimpsonSteps);
}

struct Reference {
  Rgb shafts{}, ambient{}, surface{};
  double rayLength = 0.0;
  bool lit = false;
  double litBegin = 0.0, litEnd = 0.0;
};

Reference bruteForce(const Scene& scene, uint32_t i, uint32_t j) {
  const Water& water = scene.water;
  const double nw = water.ior;
  const Vec3 e = scene.camera.position;
  const Vec3 v = referenceRay(scene.camera, i, j);
  Reference ref;

  // Where the ray ends: plane z = 0 or max_distance.
  const double lSurface = v[2] > 0.0 ? -e[2] / v[2] : std::numeric_limits<double>::infinity();
  const bool reachesSurface = lSurface <= scene.render.maxDistance;
  const double len = std::min(lSurface, scene.render.maxDistance);
  ref.rayLength = len;

  Rgb c{};
  for (int k = 0; k < 3; ++k) c[k] = water.absorption[k] + water.scattering[k];

  for (int k = 0; k < 3; ++k) {
    const double ba = water.scattering[k] * water.ambient[k];
    ref.ambient[k] = integrateAttenuated([&](double) { return ba; },
                                         [&](double l) { return c[k] * l; }, 0.0, len);
  }

  if (reachesSurface) {
    const double theta = std::acos(std::min(1.0, v[2]));
    const double tWa = referenceFresnel(nw, 1.0, theta);
    for (int k = 0; k < 3; ++k) {
      const double deep = water.scattering[k] * water.ambient[k] / c[k];
      ref.surface[k] = (tWa * nw * nw * scene.sky.radiance[k] + (1.0 - tWa) * deep) *
                       std::exp(-c[k] * len);
    }
  }

  // The refracted sun from angles.
  const double thetaI = scene.sun.zenithDeg * kPi / 180.0;
  const double az = scene.sun.azimuthDeg * kPi / 180.0;
  const double thetaT = std::asin(std::sin(thetaI) / nw);
  const Vec3 t{-std::sin(thetaT) * std::cos(az), -std::sin(thetaT) * std::sin(az),
               -std::cos(thetaT)};
  const double trans = referenceFresnel(1.0, nw, thetaI);
  // Truncation counted from the eye's depth: d_e / cos(theta_t) + ln(1/tolerance) / c_min.
  const double sCut = std::max(0.0, -e[2]) / std::cos(thetaT) + std::log(1.0 / scene.render.tolerance) / std::min({c[0], c[1], c[2]});
  const double half = 0.5 * scene.surface.size;

  const auto point = [&](double l) { return add(e, scale(v, l)); };
  // Distance from x back along -t to the plane z = 0.
  const auto sunPath = [&](double l) { return point(l)[2] / t[2]; };
  const auto isLit = [&](double l) {
    const double s = sunPath(l);
    const Vec3 p = sub(point(l), scale(t, s));
    return s <= sCut && std::abs(p[0] - scene.surface.center[0]) <= half &&
           std::abs(p[1] - scene.surface.center[1]) <= half;
  };

  int first = -1;
  int last = -1;
  for (int k = 0; k <= kScanSamples; ++k) {
    if (isLit(len * k / kScanSamples)) {
      if (first < 0) first = k;
      last = k;
    }
  }
  if (first < 0) return ref;
  const auto edge = [&](double litL, double darkL) {
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (litL + darkL);
      if (mid == litL || mid == darkL) break;
      (isLit(mid) ? litL : darkL) = mid;
    }
    return litL;
  };
  const double l0 = first == 0 ? 0.0 : edge(len * first / kScanSamples, len * (first - 1) / kScanSamples);
  const double l1 = last == kScanSamples ? len
                                         : edge(len * last / kScanSamples, len * (last + 1) / kScanSamples);
  ref.lit = true;
  ref.litBegin = l0;
  ref.litEnd = l1;

  const double beta = referencePhase(water, -dot(t, v));
  for (int k = 0; k < 3; ++k) {
    const double weight = water.scattering[k] * beta * scene.sun.irradiance[k] * trans *
                          std::cos(thetaI) / std::cos(thetaT);
    ref.shafts[k] = integrateAttenuated([&](double) { return weight; },
                                        [&](double l) { return c[k] * (sunPath(l) + l); }, l0, l1);
  }
  return ref;
}

bool closeRel(double actual, double expected, double rel = kRelTol) {
  if (!std::isfinite(actual) || !std::isfinite(expected)) return false;
  return std::abs(actual - expected) <= rel * std::max(std::abs(actual), std::abs(expected));
}

// ---------------------------------------------------------------------------------------------
// Scenes.

Water clearWater(PhaseModel phase) {
  Water w;
  w.absorption = {0.009, 0.0075, 0.006};
  w.scattering = {0.002, 0.003, 0.004};  // c = 0.011, 0.0105, 0.010
  w.phase = phase;
  w.g = 0.9;
  w.ambient = {0.3, 0.5, 0.8};
  return w;
}

Water murkyWater(PhaseModel phase) {
  Water w;
  w.absorption = {1.5, 1.2, 1.0};
  w.scattering = {0.5, 0.8, 1.0};  // c = 2 in every channel
  w.phase = phase;
  w.g = 0.9;
  w.ambient = {0.3, 0.5, 0.8};
  return w;
}

Vec3 fromZenith(double zenithDeg, double azimuthDeg) {
  const double th = zenithDeg * kPi / 180.0;
  const double ph = azimuthDeg * kPi / 180.0;
  return {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
}

Scene baseScene(double sunZenithDeg, double sunAzimuthDeg, const Water& water) {
  Scene s;
  s.surface.waves.clear();
  s.surface.size = 16.0;
  s.surface.center = {0.0, 0.0};
  s.sun.zenithDeg = sunZenithDeg;
  s.sun.azimuthDeg = sunAzimuthDeg;
  s.sun.irradiance = {900.0, 1000.0, 1100.0};
  s.water = water;
  s.sky.radiance = {5.0, 8.0, 12.0};
  s.render.maxDistance = 60.0;
  return s;
}

// A 1 x 1 camera whose single pixel looks exactly along dir.
void aim(Scene& s, const Vec3& eye, const Vec3& dir) {
  s.camera.position = eye;
  s.camera.lookAt = add(eye, dir);
  s.camera.up = std::abs(unit(dir)[2]) > 0.99 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 0.0, 1.0};
  s.camera.width = 1;
  s.camera.height = 1;
  s.camera.fovYDeg = 60.0;
}

struct Case {
  std::string name;
  Scene scene;
  std::vector<std::pair<uint32_t, uint32_t>> pixels{{0, 0}};
};

std::vector<Case> cases() {
  std::vector<Case> out;
  {  // Sun at the zenith, looking straight up the beam: a(l) is constant, phi(0).
    Case c{"sun0_straight_up_hg_clear", baseScene(0.0, 0.0, clearWater(PhaseModel::HenyeyGreenstein))};
    aim(c.scene, {0.0, 0.0, -5.0}, {0.0, 0.0, 1.0});
    out.push_back(c);
  }
  {  // Looking up inside Snell's window.
    Case c{"sun30_up_inside_window_iso_clear", baseScene(30.0, 0.0, clearWater(PhaseModel::Isotropic))};
    aim(c.scene, {0.5, 0.2, -6.0}, fromZenith(30.0, 10.0));
    out.push_back(c);
  }
  {  // Looking up outside Snell's window (total internal reflection), murky.
    Case c{"sun60_up_outside_window_hg_murky",
           baseScene(60.0, 200.0, murkyWater(PhaseModel::HenyeyGreenstein))};
    aim(c.scene, {1.0, -2.0, -3.0}, fromZenith(60.0, 45.0));
    out.push_back(c);
  }
  {  // Low sun, horizontal ray that leaves the lit region.
    Case c{"sun85_horizontal_hg_clear", baseScene(85.0, 0.0, clearWater(PhaseModel::HenyeyGreenstein))};
    aim(c.scene, {0.0, 0.0, -4.0}, {1.0, 0.2, 0.0});
    out.push_back(c);
  }
  {  // Looking down, clear: the ray leaves the patch's light.
    Case c{"sun30_down_iso_clear", baseScene(30.0, 60.0, clearWater(PhaseModel::Isotropic))};
    aim(c.scene, {0.0, 0.0, -2.0}, {0.3, 0.0, -1.0});
    out.push_back(c);
  }
  {  // Looking straight down in murky water: the attenuation cut-off ends the lit interval.
    Case c{"sun0_down_cutoff_iso_murky", baseScene(0.0, 0.0, murkyWater(PhaseModel::Isotropic))};
    c.scene.surface.size = 100.0;
    aim(c.scene, {0.0, 0.0, -2.0}, {0.0, 0.0, -1.0});
    out.push_back(c);
  }
  {  // Looking back up the refracted beam (scattering angle 0, HG peak, a(l) ~ constant).
    Case c{"sun40_up_the_beam_hg_murky", baseScene(40.0, 30.0, murkyWater(PhaseModel::HenyeyGreenstein))};
    const double thetaT = std::asin(std::sin(40.0 * kPi / 180.0) / c.scene.water.ior);
    aim(c.scene, {0.0, 0.0, -3.0}, fromZenith(thetaT * 180.0 / kPi, 30.0));
    out.push_back(c);
  }
  {  // Eye outside the lit region looking into it: partial interval [l0 > 0, l1 < L].
    Case c{"eye_outside_patch_looking_in", baseScene(20.0, 0.0, clearWater(PhaseModel::HenyeyGreenstein))};
    c.scene.surface.size = 4.0;
    aim(c.scene, {-10.0, 0.3, -3.0}, {1.0, 0.0, 0.1});
    out.push_back(c);
  }
  {  // Eye inside the lit region looking out: [0, l1 < L].
    Case c{"eye_inside_patch_looking_out", baseScene(30.0, 90.0, clearWater(PhaseModel::Isotropic))};
    c.scene.surface.size = 4.0;
    c.scene.surface.center = {0.5, -0.5};
    aim(c.scene, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0});
    out.push_back(c);
  }
  {  // A ray that never sees lit water.
    Case c{"ray_misses_patch", baseScene(30.0, 0.0, clearWater(PhaseModel::HenyeyGreenstein))};
    c.scene.surface.size = 4.0;
    aim(c.scene, {-20.0, 0.0, -3.0}, {-1.0, 0.0, -0.2});
    out.push_back(c);
  }
  {  // Looking up but the surface is beyond max_distance: no surface term.
    Case c{"up_beyond_max_distance", baseScene(30.0, 0.0, clearWater(PhaseModel::HenyeyGreenstein))};
    c.scene.surface.size = 200.0;
    aim(c.scene, {0.0, 0.0, -20.0}, fromZenith(std::acos(0.2) * 180.0 / kPi, 0.0));
    out.push_back(c);
  }
  {  // Red very murky (c = 60), green and blue clear (so the cut-off, set by the clearest
     // channel, does not shorten the ray): in red a(L) - a(0) = -302 and a(0) = 902, so the
     // naive e^{-a(0)} underflows to 0; factoring out e^{-a(L)} = e^{-600} keeps the value.
    Water w = murkyWater(PhaseModel::Isotropic);
    w.absorption = {59.0, 0.005, 0.005};
    w.scattering = {1.0, 0.005, 0.005};
    Case c{"extreme_murky_negative_exponent_difference", baseScene(85.0, 0.0, w)};
    c.scene.surface.size = 100.0;
    aim(c.scene, {0.0, 0.0, -10.0}, {0.0, 0.0, 1.0});
    out.push_back(c);
  }
  {  // Very murky (c = 2000), horizontal just under the surface: a(L) - a(0) ~ 1.2e5.
    Water w = murkyWater(PhaseModel::HenyeyGreenstein);
    w.absorption = {1999.0, 1999.0, 1999.0};
    w.scattering = {1.0, 1.0, 1.0};
    Case c{"extreme_murky_positive_exponent_difference", baseScene(30.0, 0.0, w)};
    c.scene.surface.size = 200.0;
    aim(c.scene, {-30.0, 0.0, -0.001}, {1.0, 0.0, 0.0});
    out.push_back(c);
  }
  {  // A real perspective camera with a tilted up vector: corners, centre and an odd pixel.
    Case c{"perspective_camera_pixels", baseScene(35.0, 120.0, clearWater(PhaseModel::HenyeyGreenstein))};
    c.scene.camera.position = {1.0, -1.5, -5.0};
    c.scene.camera.lookAt = {6.0, 1.0, -1.0};
    c.scene.camera.up = {0.1, 0.0, 1.0};
    c.scene.camera.fovYDeg = 75.0;
    c.scene.camera.width = 32;
    c.scene.camera.height = 24;
    c.pixels = {{0, 0}, {31, 0}, {0, 23}, {31, 23}, {16, 12}, {5, 17}};
    out.push_back(c);
  }
  {  // Same camera looking steeply up and down, murky water, isotropic.
    Case c{"perspective_camera_murky", baseScene(60.0, -30.0, murkyWater(PhaseModel::Isotropic))};
    c.scene.camera.position = {0.0, 0.0, -3.0};
    c.scene.camera.lookAt = {1.0, 0.5, -1.0};
    c.scene.camera.fovYDeg = 120.0;
    c.scene.camera.width = 20;
    c.scene.camera.height = 30;
    c.pixels = {{0, 0}, {19, 29}, {10, 15}, {3, 25}};
    out.push_back(c);
  }
  return out;
}

void expectMatches(const std::string& where, const ClosedFormTerms& cf, const Reference& ref) {
  SCOPED_TRACE(where);
  EXPECT_TRUE(closeRel(cf.rayLength, ref.rayLength, 1e-12)) << cf.rayLength << " vs " << ref.rayLength;
  if (ref.lit) {
    const double tol = 1e-9 * (1.0 + ref.rayLength);
    EXPECT_NEAR(cf.litBegin, ref.litBegin, tol);
    EXPECT_NEAR(cf.litEnd, ref.litEnd, tol);
  } else {
    EXPECT_EQ(cf.litBegin, cf.litEnd);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(std::isfinite(cf.shafts[k]) && std::isfinite(cf.ambient[k]) && std::isfinite(cf.surface[k]));
    if (ref.lit) {
      EXPECT_TRUE(closeRel(cf.shafts[k], ref.shafts[k])) << "shafts[" << k << "] " << cf.shafts[k]
                                                         << " vs " << ref.shafts[k];
    } else {
      EXPECT_EQ(cf.shafts[k], 0.0) << "shafts[" << k << "]";
    }
    EXPECT_TRUE(closeRel(cf.ambient[k], ref.ambient[k])) << "ambient[" << k << "] " << cf.ambient[k]
                                                         << " vs " << ref.ambient[k];
    if (ref.surface[k] == 0.0) {
      EXPECT_EQ(cf.surface[k], 0.0) << "surface[" << k << "]";
    } else {
      EXPECT_TRUE(closeRel(cf.surface[k], ref.surface[k], 1e-10))
          << "surface[" << k << "] " << cf.surface[k] << " vs " << ref.surface[k];
    }
    EXPECT_DOUBLE_EQ(cf.total()[k], cf.shafts[k] + cf.ambient[k] + cf.surface[k]);
  }
}

// ---------------------------------------------------------------------------------------------

TEST(ClosedFormPhi, ExactAtZeroAndAccurateNearIt) {
  EXPECT_EQ(phi(0.0), 1.0);
  for (const double x : {1e-12, -1e-12, 1e-6, -1e-6, 9.999e-6, 1.0001e-5, -1.0001e-5, 1e-3}) {
    SCOPED_TRACE(x);
    // Series to x^5 in long double: exact to well below double precision for |x| <= 1e-3.
    const long double lx = x;
    const long double expected =
        1.0L - lx / 2 + lx * lx / 6 - lx * lx * lx / 24 + lx * lx * lx * lx / 120 -
        lx * lx * lx * lx * lx / 720;
    EXPECT_NEAR(phi(x), double(expected), 4e-16);
  }
}

TEST(ClosedFormPhi, ModerateValues) {
  for (const double x : {0.1, 0.5, 1.0, 3.0, -0.5, -3.0, 30.0}) {
    SCOPED_TRACE(x);
    const long double expected = (1.0L - std::exp(-(long double)x)) / x;
    EXPECT_TRUE(closeRel(phi(x), double(expected), 1e-14));
  }
}

TEST(ClosedFormPhi, LargeArgumentsNeverNaN) {
  EXPECT_TRUE(closeRel(phi(700.0), 1.0 / 700.0, 1e-15));
  EXPECT_TRUE(closeRel(phi(1e5), 1e-5, 1e-15));
  EXPECT_EQ(phi(std::numeric_limits<double>::infinity()), 0.0);
  // (e^700 - 1) / 700 ~ 1.45e301 still fits a double.
  EXPECT_TRUE(std::isfinite(phi(-700.0)));
  EXPECT_TRUE(closeRel(phi(-700.0), std::exp(700.0) / 700.0, 1e-13));
  // The true value of phi(-1e5) is ~e^1e5 and exceeds the double range: +inf, never NaN. The
  // closed form never calls phi with such arguments (it factors out the smaller exponent).
  EXPECT_FALSE(std::isnan(phi(-1e5)));
  EXPECT_EQ(phi(-1e5), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(std::isnan(phi(-std::numeric_limits<double>::infinity())));
}

TEST(ClosedFormPixel, MatchesBruteForceIntegration) {
  int checked = 0;
  int lit = 0;
  for (const Case& c : cases()) {
    for (const auto& [i, j] : c.pixels) {
      const std::string where = c.name + " pixel (" + std::to_string(i) + ", " + std::to_string(j) + ")";
      const ClosedFormTerms cf = flatWaterPixel(c.scene, i, j);
      const Reference ref = bruteForce(c.scene, i, j);
      expectMatches(where, cf, ref);
      ++checked;
      if (ref.lit) ++lit;
    }
  }
  EXPECT_GE(checked, 12);
  EXPECT_GE(lit, 10);
}

TEST(ClosedFormPixel, ScenesExerciseWhatTheyClaim) {
  const auto find = [](const std::string& name) {
    for (const Case& c : cases()) {
      if (c.name == name) return c;
    }
    throw std::logic_error("no case " + name);
  };
  {  // Patch edges: partial intervals strictly inside [0, L].
    const Case c = find("eye_outside_patch_looking_in");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    EXPECT_GT(cf.litBegin, 1.0);
    EXPECT_LT(cf.litEnd, cf.rayLength - 1.0);
    EXPECT_GT(cf.shafts[1], 0.0);
  }
  {
    const Case c = find("eye_inside_patch_looking_out");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    EXPECT_EQ(cf.litBegin, 0.0);
    EXPECT_LT(cf.litEnd, cf.rayLength);
  }
  {  // Straight down from 2 m, sun overhead, c = 2: l_s = 2 + l <= 2 + ln(1e6)/2 (the budget counts
     // from the eye's depth), so the lit part of the ray is ln(1e6)/2 long.
    const Case c = find("sun0_down_cutoff_iso_murky");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    EXPECT_EQ(cf.litBegin, 0.0);
    EXPECT_NEAR(cf.litEnd, kCutoff / 2.0, 1e-12);
  }
  {  // Outside Snell's window: only the deep water's reflected ambient, b A / c e^{-cL}.
    const Case c = find("sun60_up_outside_window_hg_murky");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    const Water& w = c.scene.water;
    for (int k = 0; k < 3; ++k) {
      const double ck = w.absorption[k] + w.scattering[k];
      EXPECT_TRUE(closeRel(cf.surface[k], w.scattering[k] * w.ambient[k] / ck * std::exp(-ck * 6.0), 1e-12));
    }
  }
  {  // Surface beyond max_distance.
    const Case c = find("up_beyond_max_distance");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    EXPECT_DOUBLE_EQ(cf.rayLength, 60.0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(cf.surface[k], 0.0);
  }
  {  // Straight up at normal incidence: T_wa = 1 - ((n-1)/(n+1))^2, and the shafts are
     // K L e^{-c d_e} exactly (phi(0) = 1).
    const Case c = find("sun0_straight_up_hg_clear");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    const Water& w = c.scene.water;
    const double n = w.ior;
    const double r = (n - 1.0) / (n + 1.0);
    const double tNormal = 1.0 - r * r;
    const double hgForward = (1.0 - w.g * w.g) / (4.0 * kPi * std::pow(1.0 - w.g, 3.0));
    for (int k = 0; k < 3; ++k) {
      const double ck = w.absorption[k] + w.scattering[k];
      const double iq = tNormal * n * n * c.scene.sky.radiance[k] +
                        (1.0 - tNormal) * w.scattering[k] * w.ambient[k] / ck;
      EXPECT_TRUE(closeRel(cf.surface[k], iq * std::exp(-5.0 * ck), 1e-12));
      const double shafts = w.scattering[k] * hgForward * c.scene.sun.irradiance[k] * tNormal *
                            5.0 * std::exp(-5.0 * ck);
      EXPECT_TRUE(closeRel(cf.shafts[k], shafts, 1e-12)) << cf.shafts[k] << " vs " << shafts;
    }
  }
  {  // Extremes stay finite; the negative-difference case keeps a non-zero, right value.
    const Case c = find("extreme_murky_negative_exponent_difference");
    const ClosedFormTerms cf = flatWaterPixel(c.scene, 0, 0);
    EXPECT_EQ(cf.litBegin, 0.0);
    EXPECT_GT(cf.shafts[0], 0.0);
    EXPECT_LT(cf.shafts[0], 1e-250);
  }
}

TEST(ClosedFormPixel, HugeExponentDifferencesAreFinite) {
  // Red c = 2e4 (green, blue clear) straight up from 10 m with the sun at 85 deg: in red
  // a(L) = 2e5 and a(L) - a(0) ~ -1e5. Red underflows to 0, but nothing may become inf or NaN.
  Water w = murkyWater(PhaseModel::HenyeyGreenstein);
  w.absorption = {19999.0, 0.005, 0.005};
  w.scattering = {1.0, 0.005, 0.005};
  Scene s = baseScene(85.0, 0.0, w);
  s.surface.size = 100.0;
  aim(s, {0.0, 0.0, -10.0}, {0.0, 0.0, 1.0});
  const ClosedFormTerms up = flatWaterPixel(s, 0, 0);
  EXPECT_EQ(up.litBegin, 0.0);
  EXPECT_GT(up.shafts[1], 0.0);
  // c = 2e4 everywhere, horizontal 0.1 mm under the surface: a(0) ~ 2.2 but a(L) - a(0) ~ 1.2e6.
  w.absorption = {19999.0, 19999.0, 19999.0};
  w.scattering = {1.0, 1.0, 1.0};
  s.water = w;
  aim(s, {-30.0, 0.0, -1e-4}, {1.0, 0.0, 0.0});
  const ClosedFormTerms across = flatWaterPixel(s, 0, 0);
  EXPECT_DOUBLE_EQ(across.litEnd, 60.0);
  for (int k = 0; k < 3; ++k) {
    for (const double value : {up.shafts[k], up.ambient[k], up.surface[k], across.shafts[k],
                               across.ambient[k], across.surface[k]}) {
      EXPECT_TRUE(std::isfinite(value));
      EXPECT_GE(value, 0.0);
    }
  }
  EXPECT_GT(across.shafts[0], 0.0);  // e^{-2} / c survives: phi(~1.2e6) ~ 1/x
}

TEST(ClosedFormPixel, SunOnTheHorizonGivesNoShafts) {
  Scene s = baseScene(90.0, 30.0, clearWater(PhaseModel::HenyeyGreenstein));
  aim(s, {0.0, 0.0, -3.0}, fromZenith(40.0, 210.0));
  const ClosedFormTerms cf = flatWaterPixel(s, 0, 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(cf.shafts[k], 0.0);
    EXPECT_GT(cf.ambient[k], 0.0);
  }
  EXPECT_EQ(cf.litBegin, cf.litEnd);
  // Just above the horizon the shafts are small and positive (T -> 0 continuously).
  s.sun.zenithDeg = 89.9;
  const ClosedFormTerms low = flatWaterPixel(s, 0, 0);
  s.sun.zenithDeg = 60.0;
  const ClosedFormTerms high = flatWaterPixel(s, 0, 0);
  EXPECT_GT(low.shafts[1], 0.0);
  EXPECT_LT(low.shafts[1], 1e-2 * high.shafts[1]);
}

TEST(ClosedFormSnellWindow, EdgeAtTheCriticalAngle) {
  Scene s = baseScene(30.0, 0.0, clearWater(PhaseModel::Isotropic));
  s.water.ambient = {0.0, 0.0, 0.0};  // only the transmitted sky remains in the surface term
  const double n = s.water.ior;
  const double critical = std::asin(1.0 / n) * 180.0 / kPi;
  EXPECT_NEAR(critical, 48.6066, 1e-3);
  const auto surfaceAt = [&](double zenithDeg) {
    aim(s, {0.0, 0.0, -1.0}, fromZenith(zenithDeg, 0.0));
    return flatWaterPixel(s, 0, 0);
  };
  // Outside: total internal reflection, no sky.
  for (const double d : {1e-9, 1e-6, 1e-3, 1.0, 20.0}) {
    const ClosedFormTerms cf = surfaceAt(critical + d);
    EXPECT_EQ(cf.surface[1], 0.0) << "outside by " << d;
  }
  // Inside: positive, matching the independent Fresnel, and going to 0 at the edge.
  double previous = std::numeric_limits<double>::infinity();
  for (const double d : {20.0, 1.0, 1e-3, 1e-6}) {
    const ClosedFormTerms cf = surfaceAt(critical - d);
    const Reference ref = bruteForce(s, 0, 0);
    EXPECT_GT(cf.surface[1], 0.0) << "inside by " << d;
    EXPECT_LT(cf.surface[1], previous);
    EXPECT_TRUE(closeRel(cf.surface[1], ref.surface[1], 1e-6)) << cf.surface[1] << " vs " << ref.surface[1];
    previous = cf.surface[1];
  }
  const double fullSky = n * n * s.sky.radiance[1];
  EXPECT_LT(surfaceAt(critical - 1e-6).surface[1], 0.01 * fullSky);
  EXPECT_LT(surfaceAt(critical - 1e-9).surface[1], 0.001 * fullSky);
}

TEST(ClosedFormImage, MatchesPixelsAndCameraSize) {
  Scene s = baseScene(30.0, 45.0, clearWater(PhaseModel::HenyeyGreenstein));
  s.camera.position = {0.0, 0.0, -4.0};
  s.camera.lookAt = {6.0, 0.0, -1.0};
  s.camera.width = 12;
  s.camera.height = 9;
  const ImageRgb image = flatWaterImage(s);
  ASSERT_EQ(image.width, 12u);
  ASSERT_EQ(image.height, 9u);
  ASSERT_EQ(image.rgb.size(), 12u * 9u * 3u);
  for (uint32_t j = 0; j < 9; ++j) {
    for (uint32_t i = 0; i < 12; ++i) {
      const Rgb total = flatWaterPixel(s, i, j).total();
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(image.at(i, j)[k], static_cast<float>(total[k]));
        EXPECT_TRUE(std::isfinite(image.at(i, j)[k]));
      }
    }
  }
  // Row 0 is the top: it looks up through Snell's window at the sky; the bottom row looks below
  // the horizon and never meets the surface.
  const ClosedFormTerms top = flatWaterPixel(s, 6, 0);
  const ClosedFormTerms bottom = flatWaterPixel(s, 6, 8);
  EXPECT_LT(top.rayLength, 10.0);
  EXPECT_GT(top.surface[1], 0.0);
  EXPECT_EQ(bottom.rayLength, s.render.maxDistance);
  EXPECT_EQ(bottom.surface[1], 0.0);
}

TEST(ClosedFormPreconditions, RejectsWhatItCannotModel) {
  Scene s = baseScene(30.0, 0.0, clearWater(PhaseModel::HenyeyGreenstein));
  aim(s, {0.0, 0.0, -3.0}, {1.0, 0.0, 0.2});
  EXPECT_NO_THROW(flatWaterPixel(s, 0, 0));
  EXPECT_THROW(flatWaterPixel(s, 1, 0), std::out_of_range);
  EXPECT_THROW(flatWaterPixel(s, 0, 1), std::out_of_range);
  Scene wavy = s;
  wavy.surface.waves.push_back(Wave{0.1, 4.0, 0.0, 0.0});
  EXPECT_THROW(flatWaterPixel(wavy, 0, 0), std::invalid_argument);
  EXPECT_THROW(flatWaterImage(wavy), std::invalid_argument);
  Scene above = s;
  above.camera.position[2] = 0.5;
  above.camera.lookAt[2] = 0.7;
  EXPECT_THROW(flatWaterPixel(above, 0, 0), std::invalid_argument);
  Scene degenerate = s;
  degenerate.camera.lookAt = degenerate.camera.position;
  EXPECT_THROW(flatWaterPixel(degenerate, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace lightshafts::testing
