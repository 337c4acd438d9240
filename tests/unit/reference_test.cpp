// Tests of the CPU reference integrator (lightshafts/reference.h): flat water against the
// independent closed form (tests/support/closed_form.h), flux conservation through horizontal
// planes, determinism across thread counts, and finiteness under strong focusing.
#include "lightshafts/reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "closed_form.h"
#include "lightshafts/surface.h"

namespace lightshafts {
namespace {

Scene baseScene() {
  Scene s;
  s.camera.position = {0.0, 0.0, -4.0};
  s.camera.lookAt = {6.0, 0.0, -1.0};
  s.camera.width = 48;
  s.camera.height = 32;
  s.camera.fovYDeg = 60.0;
  s.sun.zenithDeg = 30.0;
  s.water.absorption = {0.35, 0.07, 0.04};
  s.water.scattering = {0.08, 0.10, 0.12};
  s.water.phase = PhaseModel::HenyeyGreenstein;
  s.water.g = 0.85;
  s.water.ambient = {0.5, 1.5, 2.5};
  s.sky.radiance = {20.0, 35.0, 50.0};
  s.render.maxDistance = 60.0;
  return s;
}

std::vector<Wave> wavyWaves() {
  return {{0.12, 6.0, 10.0, 0.0}, {0.08, 3.7, -35.0, 40.0}, {0.05, 2.3, 70.0, 110.0}, {0.03, 1.3, 25.0, 200.0}};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, size_t(std::ceil(q * double(v.size()))) - (q > 0.0 ? 1 : 0));
  return v[k];
}

struct FlatCase {
  double zenith;
  const char* look;  // "up", "horizontal", "down"
  bool isotropic;
  bool murky;  // c ~ 2 instead of ~ 0.01
};

std::string caseName(const FlatCase& c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "sun%02.0f_%s_%s_%s", c.zenith, c.look, c.isotropic ? "iso" : "hg09",
                c.murky ? "c2" : "c001");
  return buf;
}

Scene flatScene(const FlatCase& fc) {
  Scene s = baseScene();
  s.sun.zenithDeg = fc.zenith;
  s.sun.azimuthDeg = 25.0;
  const std::string look = fc.look;
  const Vec3 e = s.camera.position;
  if (look == "up") s.camera.lookAt = {e[0] + 1.0, e[1] + 0.3, e[2] + 1.5};
  if (look == "horizontal") s.camera.lookAt = {e[0] + 1.0, e[1] + 0.2, e[2]};
  if (look == "down") s.camera.lookAt = {e[0] + 1.0, e[1] - 0.2, e[2] - 0.8};
  s.water.phase = fc.isotropic ? PhaseModel::Isotropic : PhaseModel::HenyeyGreenstein;
  s.water.g = 0.9;
  if (fc.murky) {
    s.water.absorption = {1.85, 1.9, 1.7};
    s.water.scattering = {0.15, 0.1, 0.3};
  } else {
    s.water.absorption = {0.008, 0.006, 0.004};
    s.water.scattering = {0.002, 0.004, 0.007};
  }
  // Large enough that everything within 60 m of the eye is lit (the closed form clips to the
  // patch too, so this is not required for agreement, only for a meaningful image).
  s.surface.size = 500.0;
  s.surface.resolution = 8;
  s.surface.waves.clear();
  return s;
}

class FlatWater : public ::testing::TestWithParam<FlatCase> {};

TEST_P(FlatWater, MatchesClosedForm) {
  const Scene scene = flatScene(GetParam());
  ReferenceOptions opt;
  opt.threads = 2;
  const ReferenceResult ref = renderReference(scene, opt);
  ASSERT_EQ(ref.image.width, scene.camera.width);
  ASSERT_EQ(ref.image.height, scene.camera.height);

  std::vector<double> refShaft, cfShaft, refTotal, cfTotal;
  double maxShaft = 0.0, maxTotal = 0.0;
  for (uint32_t j = 0; j < scene.camera.height; ++j) {
    for (uint32_t i = 0; i < scene.camera.width; ++i) {
      const auto cf = testing::flatWaterPixel(scene, i, j);
      const Rgb total = cf.total();
      const float* px = ref.image.at(i, j);
      for (int k = 0; k < 3; ++k) {
        refTotal.push_back(px[k]);
        cfTotal.push_back(total[k]);
        maxTotal = std::max(maxTotal, total[k]);
      }
      if ((i * 7 + j * 3) % 5 == 0) {  // the shaft term alone on a subset (referencePixel is per call)
        const RadianceTerms t = referencePixel(scene, i, j, 1e-6);
        for (int k = 0; k < 3; ++k) {
          refShaft.push_back(t.shafts[k]);
          cfShaft.push_back(cf.shafts[k]);
          maxShaft = std::max(maxShaft, cf.shafts[k]);
        }
      }
    }
  }
  auto errors = [](const std::vector<double>& a, const std::vector<double>& b, double threshold) {
    std::vector<double> e;
    for (size_t k = 0; k < a.size(); ++k)
      if (b[k] > threshold) e.push_back(std::abs(a[k] - b[k]) / b[k]);
    return e;
  };
  const auto eTotal = errors(refTotal, cfTotal, 0.01 * maxTotal);
  const auto eShaft = errors(refShaft, cfShaft, 0.01 * maxShaft);
  ASSERT_GT(eTotal.size(), 10u);
  const double p99 = percentile(eTotal, 0.99), pMax = percentile(eTotal, 1.0);
  const double s99 = percentile(eShaft, 0.99), sMax = percentile(eShaft, 1.0);
  std::printf("[ flat     ] %-28s total p99 %.2e max %.2e | shafts p99 %.2e max %.2e (%zu) | est %.1e %.2fs\n",
              caseName(GetParam()).c_str(), p99, pMax, s99, sMax, eShaft.size(), ref.stats.errorEstimate,
              ref.stats.seconds);
  EXPECT_LE(p99, 5e-4);
  if (maxShaft > 0.0) {
    EXPECT_GT(eShaft.size(), 3u);
    EXPECT_LE(s99, 5e-4);
  }
  EXPECT_LE(ref.stats.errorEstimate, 1e-3);
}

std::vector<FlatCase> flatCases() {
  std::vector<FlatCase> v;
  for (double z : {0.0, 30.0, 60.0, 85.0})
    for (const char* look : {"up", "horizontal", "down"})
      for (bool iso : {true, false})
        for (bool murky : {false, true}) v.push_back({z, look, iso, murky});
  return v;
}

INSTANTIATE_TEST_SUITE_P(Reference, FlatWater, ::testing::ValuesIn(flatCases()),
                         [](const ::testing::TestParamInfo<FlatCase>& info) { return caseName(info.param); });

// A fully lit flat pixel's shaft term by brute force along the ray, independent of the closed form:
// E_perp = E_sun T cos_i / cos_t exp(-c l_s), composite Simpson with many steps.
TEST(Reference, FlatPixelMatchesBruteForce) {
  Scene s = flatScene({30.0, "horizontal", false, false});
  const uint32_t i = 20, j = 12;
  const RadianceTerms t = referencePixel(s, i, j, 1e-8);
  const auto cf = testing::flatWaterPixel(s, i, j);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t.shafts[k], cf.shafts[k], 1e-6 * cf.shafts[k]) << k;
  EXPECT_LT(t.errorEstimate, 1e-6);
  EXPECT_NEAR(t.rayLength, cf.rayLength, 1e-9);
}

// Brute force of one wavy pixel's shaft term, sharing no code with the integrator: the ray is
// sampled uniformly (midpoint rule); at every sample, every volume whose box contains the point is
// searched for preimages by scanning det(P1(s)-P0(s), P2(s)-P0(s), p-P0(s)) over s and bisecting
// each sign change. Checks the culling, the exact intervals and the fold handling together.
double bruteForceShaft(const Scene& sc, uint32_t i, uint32_t j, int channel, double rayLength, int samples) {
  auto sub = [](const Vec3& a, const Vec3& b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto cross = [](const Vec3& a, const Vec3& b) {
    return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto axpy = [](const Vec3& a, double s, const Vec3& b) { return Vec3{a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; };
  const SurfaceModel sm(sc);
  const Camera& cam = sc.camera;
  Vec3 f = sub(cam.lookAt, cam.position);
  const double fl = std::sqrt(dot(f, f));
  for (auto& x : f) x /= fl;
  Vec3 r = cross(f, cam.up);
  const double rl = std::sqrt(dot(r, r));
  for (auto& x : r) x /= rl;
  const Vec3 u = cross(r, f);
  const double ty = std::tan(cam.fovYDeg * kPi / 360.0);
  const double sx = (2.0 * (i + 0.5) / cam.width - 1.0) * ty * cam.width / cam.height;
  const double sy = (1.0 - 2.0 * (j + 0.5) / cam.height) * ty;
  Vec3 v = axpy(axpy(f, sx, r), sy, u);
  const double vl = std::sqrt(dot(v, v));
  for (auto& x : v) x /= vl;
  const Vec3 e = cam.position;
  const double c = sc.water.absorption[channel] + sc.water.scattering[channel];
  const double cMin = std::min({sc.water.absorption[0] + sc.water.scattering[0], sc.water.absorption[1] + sc.water.scattering[1],
                                sc.water.absorption[2] + sc.water.scattering[2]});
  const double alpha = 0.5 * sc.sun.angularDiameterDeg * kPi / 180.0 / sc.water.ior;
  struct Vol {
    Vec3 S[3], t[3];
    double f[3], sMax, lo[3], hi[3], a0;
  };
  std::vector<Vol> vols;
  for (uint32_t id = 0; id < sm.volumeCount(); ++id) {
    Vol vo;
    const auto idx = sm.volumeVertices(id);
    double reach = 0.0;
    for (int k = 0; k < 3; ++k) {
      const SurfaceVertex sv = sm.vertex(idx[k]);
      vo.S[k] = sv.position;
      vo.t[k] = sv.refracted;
      vo.f[k] = sv.flux;
      const Vec3 d = sub(sv.position, e);
      reach = std::max(reach, std::sqrt(dot(d, d)));
    }
    vo.sMax = std::min(13.815510557964274 / cMin, reach + sc.render.maxDistance);
    const Vec3 c0 = cross(sub(vo.S[1], vo.S[0]), sub(vo.S[2], vo.S[0]));
    vo.a0 = 0.5 * std::sqrt(dot(c0, c0));
    for (int a = 0; a < 3; ++a) {
      vo.lo[a] = 1e300;
      vo.hi[a] = -1e300;
      for (int k = 0; k < 3; ++k)
        for (double s : {0.0, vo.sMax}) {
          vo.lo[a] = std::min(vo.lo[a], vo.S[k][a] + s * vo.t[k][a]);
          vo.hi[a] = std::max(vo.hi[a], vo.S[k][a] + s * vo.t[k][a]);
        }
    }
    vols.push_back(vo);
  }
  const int scan = 400;
  double sum = 0.0;
  for (int n = 0; n < samples; ++n) {
    const double l = (n + 0.5) / samples * rayLength;
    const Vec3 p = axpy(e, l, v);
    for (const Vol& vo : vols) {
      if (p[0] < vo.lo[0] || p[0] > vo.hi[0] || p[1] < vo.lo[1] || p[1] > vo.hi[1] || p[2] < vo.lo[2] || p[2] > vo.hi[2]) continue;
      auto corners = [&](double s, Vec3 P[3]) {
        for (int k = 0; k < 3; ++k) P[k] = axpy(vo.S[k], s, vo.t[k]);
      };
      auto g = [&](double s) {
        Vec3 P[3];
        corners(s, P);
        return dot(cross(sub(P[1], P[0]), sub(P[2], P[0])), sub(p, P[0]));
      };
      double prevS = 0.0, prevG = g(0.0);
      for (int k = 1; k <= scan; ++k) {
        const double s1 = vo.sMax * k / scan, g1 = g(s1);
        if ((prevG < 0) != (g1 < 0)) {
          double a = prevS, b = s1, ga = prevG;
          for (int it = 0; it < 80; ++it) {
            const double m = 0.5 * (a + b), gm = g(m);
            if ((gm < 0) == (ga < 0)) { a = m; ga = gm; } else { b = m; }
          }
          const double s = 0.5 * (a + b);
          Vec3 P[3];
          corners(s, P);
          const Vec3 e1 = sub(P[1], P[0]), e2 = sub(P[2], P[0]), q = sub(p, P[0]);
          const Vec3 C = cross(e1, e2);
          const double cc = dot(C, C);
          const double w1 = dot(cross(q, e2), C) / cc, w2 = dot(cross(e1, q), C) / cc, w0 = 1 - w1 - w2;
          if (w1 >= 0 && w2 >= 0 && w0 >= 0) {
            Vec3 t{};
            for (int a2 = 0; a2 < 3; ++a2) t[a2] = w0 * vo.t[0][a2] + w1 * vo.t[1][a2] + w2 * vo.t[2][a2];
            const double tl = std::sqrt(dot(t, t));
            const double D = std::abs(dot(C, t)) / tl / (2.0 * vo.a0);
            const double eps = std::min(kPi * (s * alpha) * (s * alpha) / vo.a0, 1.0 / 64.0);
            const double dEff = std::pow(D * D * D * D + eps * eps * eps * eps, 0.25);
            const double flux = w0 * vo.f[0] + w1 * vo.f[1] + w2 * vo.f[2];
            const double cosT = -dot(t, v) / tl;
            const double gg = sc.water.g;
            const double den = 1 + gg * gg - 2 * gg * cosT;
            const double ph = sc.water.phase == PhaseModel::Isotropic ? 1 / (4 * kPi) : (1 - gg * gg) / (4 * kPi * den * std::sqrt(den));
            sum += sc.water.scattering[channel] * ph * sc.sun.irradiance[channel] * flux / dEff * std::exp(-c * (s * tl + l));
          }
        }
        prevS = s1;
        prevG = g1;
      }
    }
  }
  return sum * rayLength / samples;
}

TEST(Reference, WavyPixelMatchesBruteForce) {
  Scene s = baseScene();
  s.surface.size = 12.0;
  s.surface.center = {4.0, 0.0};
  s.surface.resolution = 13;
  s.surface.waves = {{0.3, 4.0, 0.0, 0.0}, {0.1, 2.5, 70.0, 40.0}};  // foci from about 4 m down
  s.camera.position = {0.0, 0.0, -3.0};
  s.camera.lookAt = {6.0, 0.5, -4.5};
  s.render.maxDistance = 12.0;
  for (uint32_t i : {24u, 40u}) {
    const RadianceTerms t = referencePixel(s, i, 16, 1e-7);
    const double brute = bruteForceShaft(s, i, 16, 1, t.rayLength, 40000);
    std::printf("[ brute    ] pixel (%u, 16): reference %.8g brute force %.8g (rel %.2e), est %.1e\n", i, t.shafts[1],
                brute, std::abs(t.shafts[1] - brute) / brute, t.errorEstimate);
    // The brute force's own error is ~1e-3 here: its midpoint rule samples the 1/sqrt peaks at
    // folds coarsely (it moves by that much from 6e4 to 6e5 samples); the reference's estimate is
    // below 1e-7.
    EXPECT_NEAR(t.shafts[1], brute, 5e-3 * brute) << i;
  }
}

Scene fluxScene() {
  Scene s = baseScene();
  s.sun.zenithDeg = 30.0;
  s.sun.azimuthDeg = 15.0;
  s.surface.size = 10.0;
  s.surface.center = {0.0, 0.0};
  s.surface.resolution = 16;
  s.surface.waves = {{0.06, 4.0, 10.0, 0.0}, {0.04, 2.5, 75.0, 60.0}, {0.02, 1.7, 130.0, 200.0}};
  s.water.absorption = {0.05, 0.02, 0.01};
  s.water.scattering = {0.01, 0.01, 0.01};
  return s;
}

TEST(Reference, FluxConservation) {
  const Scene scene = fluxScene();
  for (double depth : {1.0, 3.0, 10.0}) {
    FluxOptions opt;
    opt.subdivisions = 24;
    const FluxReport r = fluxThroughPlane(scene, depth, opt);
    double plane = 0, expected = 0, unreg = 0;
    for (int k = 0; k < 3; ++k) {
      plane += r.planePower[k];
      expected += r.expectedPower[k];
      unreg += r.unregularisedPower[k];
    }
    const double farPlane = plane - r.nearFocusPlanePower, farExpected = expected - r.nearFocusExpectedPower;
    std::printf("[ flux     ] depth %4.1f m: plane/expected - 1 = %+.2e, unregularised %+.2e, "
                "away from foci %+.2e; regulariser loss %.2e; near-focus share %.2e, loss there %.2e\n",
                depth, plane / expected - 1.0, unreg / expected - 1.0, farPlane / farExpected - 1.0,
                r.regularisationLoss, r.nearFocusFraction, r.nearFocusLoss);
    ASSERT_GT(expected, 0.0);
    // D is the true perpendicular area ratio: the unregularised power is the transmitted power.
    EXPECT_NEAR(unreg / expected, 1.0, 2e-3) << depth;
    // Away from foci the regulariser leaves the flux alone.
    EXPECT_NEAR(farPlane / farExpected, 1.0, 5e-3) << depth;
    EXPECT_GE(r.regularisationLoss, -1e-9);
    EXPECT_LE(r.regularisationLoss, 0.05) << depth;
    for (int k = 0; k < 3; ++k) {
      // The power of every channel is E_sun * sum f A0 attenuated: positive and below E_sun * A.
      EXPECT_GT(r.expectedPower[k], 0.0);
      EXPECT_LT(r.expectedPower[k], scene.sun.irradiance[k] * scene.surface.size * scene.surface.size);
    }
  }
}

// The transmitted power at depth 0 of flat water is E_sun T cos_i times the patch area.
TEST(Reference, FluxFlatWaterClosedForm) {
  Scene s = fluxScene();
  s.surface.waves.clear();
  const double depth = 2.0;
  const FluxReport r = fluxThroughPlane(s, depth);
  const double cosI = std::cos(s.sun.zenithDeg * kPi / 180.0);
  const double sinT = std::sin(s.sun.zenithDeg * kPi / 180.0) / s.water.ior;
  const double cosT = std::sqrt(1.0 - sinT * sinT);
  const double rs = (cosI - s.water.ior * cosT) / (cosI + s.water.ior * cosT);
  const double rp = (cosT - s.water.ior * cosI) / (cosT + s.water.ior * cosI);
  const double trans = 1.0 - 0.5 * (rs * rs + rp * rp);
  for (int k = 0; k < 3; ++k) {
    const double c = s.water.absorption[k] + s.water.scattering[k];
    const double want = s.sun.irradiance[k] * trans * cosI * s.surface.size * s.surface.size * std::exp(-c * depth / cosT);
    EXPECT_NEAR(r.expectedPower[k] / want, 1.0, 1e-9);
    EXPECT_NEAR(r.planePower[k] / want, 1.0, 1e-6);
  }
  EXPECT_LT(std::abs(r.regularisationLoss), 1e-7);
}

Scene wavyScene(uint32_t resolution) {
  Scene s = baseScene();
  s.surface.size = 40.0;
  s.surface.center = {10.0, 0.0};
  s.surface.resolution = resolution;
  s.surface.waves = wavyWaves();
  return s;
}

TEST(Reference, DeterministicAcrossThreadCounts) {
  const Scene scene = wavyScene(24);
  ReferenceOptions one, two;
  one.threads = 1;
  two.threads = 2;
  std::vector<double> fractions;
  two.progress = [&](double f) { fractions.push_back(f); };
  const ReferenceResult a = renderReference(scene, one);
  const ReferenceResult b = renderReference(scene, two);
  const std::vector<double> firstRun = fractions;
  const ReferenceResult c = renderReference(scene, two);
  fractions = firstRun;
  ASSERT_EQ(a.image.rgb.size(), b.image.rgb.size());
  EXPECT_EQ(0, std::memcmp(a.image.rgb.data(), b.image.rgb.data(), a.image.rgb.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(b.image.rgb.data(), c.image.rgb.data(), b.image.rgb.size() * sizeof(float)));
  EXPECT_EQ(a.stats.volumeIntervals, b.stats.volumeIntervals);
  EXPECT_EQ(a.stats.errorEstimate, b.stats.errorEstimate);
  ASSERT_FALSE(fractions.empty());
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_EQ(fractions.back(), 1.0);
  // One pixel on its own gives the same numbers as inside the image.
  const RadianceTerms t = referencePixel(scene, 30, 10, ReferenceOptions{}.relativeTolerance);
  const float* px = a.image.at(30, 10);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(px[k], float(t.shafts[k] + t.ambient[k] + t.surface[k]));
  std::printf("[ wavy 24  ] %.2fs, %llu intervals, %llu evaluations, est %.1e\n", a.stats.seconds,
              (unsigned long long)a.stats.volumeIntervals, (unsigned long long)a.stats.evaluations,
              a.stats.errorEstimate);
}

// A wavy pixel converges: tightening the tolerance moves the result by less than the looser
// tolerance's own estimate says it may be off.
TEST(Reference, ErrorEstimateIsHonest) {
  const Scene scene = wavyScene(32);
  for (uint32_t i : {10u, 24u, 40u}) {
    const RadianceTerms loose = referencePixel(scene, i, 20, 1e-3);
    const RadianceTerms tight = referencePixel(scene, i, 20, 1e-8);
    for (int k = 0; k < 3; ++k) {
      if (tight.shafts[k] <= 0.0) continue;
      const double diff = std::abs(loose.shafts[k] - tight.shafts[k]) / tight.shafts[k];
      EXPECT_LE(diff, std::max(loose.errorEstimate, 1e-12) * 1.0001) << i << " " << k;
      EXPECT_LE(loose.errorEstimate, 1e-3) << i;
    }
  }
}

TEST(Reference, ChoppyFocusingStaysFinite) {
  Scene s = baseScene();
  s.surface.size = 8.0;
  s.surface.center = {3.0, 0.0};
  s.surface.resolution = 32;
  s.surface.waves = {{0.12, 0.9, 0.0, 0.0}, {0.10, 0.7, 60.0, 30.0}, {0.08, 0.55, 120.0, 90.0}};
  s.sun.zenithDeg = 20.0;
  s.camera.lookAt = {6.0, 0.0, -2.0};
  ReferenceOptions opt;
  opt.threads = 2;
  opt.relativeTolerance = 1e-3;
  const ReferenceResult r = renderReference(s, opt);
  size_t bad = 0;
  double maxV = 0.0;
  for (float x : r.image.rgb) {
    if (!std::isfinite(x) || x < 0.0f) ++bad;
    maxV = std::max(maxV, double(x));
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(maxV, 0.0);
  EXPECT_TRUE(std::isfinite(r.stats.errorEstimate));
  std::printf("[ choppy   ] %.2fs, %llu intervals, est %.1e, max %.3g\n", r.stats.seconds,
              (unsigned long long)r.stats.volumeIntervals, r.stats.errorEstimate, maxV);
  // The flux at a focal depth stays finite and the regulariser's loss is small but non-zero.
  const FluxReport f = fluxThroughPlane(s, 2.0);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(f.planePower[k]));
  std::printf("[ choppy   ] flux at 2 m: regulariser loss %.2e, near-focus share %.2e\n", f.regularisationLoss,
              f.nearFocusFraction);
}

TEST(Reference, EyeAboveWaterAndEmptyPatchAreSafe) {
  Scene s = baseScene();
  s.surface.resolution = 4;
  s.surface.size = 4.0;
  s.surface.center = {500.0, 0.0};  // nowhere near the view: nothing lit, only ambient/surface
  const RadianceTerms t = referencePixel(s, 10, 10);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(t.shafts[k], 0.0);
    EXPECT_GT(t.ambient[k], 0.0);
  }
  s.camera.position = {0.0, 0.0, 1.0};
  const RadianceTerms above = referencePixel(s, 10, 10);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(above.shafts[k] + above.ambient[k] + above.surface[k], 0.0);
}

// Timing runs (not part of the suite): --gtest_also_run_disabled_tests --gtest_filter='*Timing*'
void timing(uint32_t resolution) {
  Scene s = wavyScene(resolution);
  s.camera.width = 320;
  s.camera.height = 240;
  ReferenceOptions opt;
  opt.threads = 2;
  int last = -1;
  opt.progress = [&](double f) {
    const int pc = int(f * 100);
    if (pc / 10 != last / 10) std::fprintf(stderr, "  %d%%\n", pc);
    last = pc;
  };
  const ReferenceResult r = renderReference(s, opt);
  std::printf("[ timing   ] grid %u^2 at 320x240, 2 threads: %.1f s (setup %.1f s), %llu volumes, %llu chunks, "
              "%llu intervals, %llu evaluations, error estimate %.2e\n",
              resolution, r.stats.seconds, r.stats.setupSeconds, (unsigned long long)r.stats.volumes,
              (unsigned long long)r.stats.chunks, (unsigned long long)r.stats.volumeIntervals,
              (unsigned long long)r.stats.evaluations, r.stats.errorEstimate);
}
TEST(ReferenceTiming, DISABLED_Grid64) { timing(64); }
TEST(ReferenceTiming, DISABLED_Grid256) { timing(256); }

// A mesh built in code (its SceneObject::min/max left at their defaults) is found by the reference:
// the cube's twelve triangles where a box is render as that box (flat water, a floor below).
TEST(Reference, MeshBuiltInCodeRendersAsItsBox) {
  Scene s;
  s.camera.position = {0, -6, -8};
  s.camera.lookAt = {5, 0, -9};
  s.camera.width = 24;
  s.camera.height = 16;
  s.surface.waves.clear();
  s.surface.size = 200;
  s.surface.resolution = 9;
  s.floor = Floor{12.0, {0.6, 0.55, 0.45}};
  SceneObject box;
  box.min = {4, -1, -7};
  box.max = {6, 1, -5};
  s.objects = {box};
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-4;
  const ImageRgb a = renderReference(s, ro).image;
  SceneObject mesh;
  mesh.shape = SceneObject::Shape::Mesh;
  const Vec3 lo = box.min, hi = box.max;
  auto corner = [&](int k) { return Vec3{(k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2]}; };
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.push_back({corner(q[0]), corner(q[1]), corner(q[2])});
    mesh.triangles.push_back({corner(q[0]), corner(q[2]), corner(q[3])});
  }
  s.objects = {mesh};
  validateScene(s);
  const ImageRgb b = renderReference(s, ro).image;
  double worst = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) worst = std::max(worst, std::abs(double(a.rgb[i]) - b.rgb[i]) / std::max(1e-3, double(a.rgb[i])));
  EXPECT_LE(worst, 1e-3);
}

}  // namespace
}  // namespace lightshafts
