// Continuity (issue 4): sweeping the sun's zenith, the eye's depth and the view direction in small
// steps changes the image mean smoothly. One renderer per sweep (setScene between frames, as a
// host animating the scene would), a 32 x 24 image of the wavy default scene on a 16^2 grid.
//
// A jump is a step whose change of the mean is more than 3x the larger of its neighbours' changes
// plus 0.5% of the sweep's largest mean: a smooth function sampled finely changes by similar
// amounts in neighbouring steps, while a discontinuity (a volume culled by a threshold, a branch
// that switches formulas) puts its whole size into one step. Naive formulas this catches: a flux
// cut-off `f > eps` instead of `f > 0` (volumes pop in as the sun sinks), refraction vectors of
// facets facing away set to straight down instead of the grazing limit (their lit neighbours'
// volumes change shape abruptly), a near plane that drops a volume once its top crosses it (eye
// depth), a Snell's window edge where T jumps instead of falling to 0 (view direction).
// On flat water the same sweeps are compared step by step with the closed form (within 0.1%).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"

namespace lightshafts::testing {
namespace {

struct Sweep {
  std::vector<double> x, mean, expected;  // expected: closed form (flat water only)
};

Sweep sweep(const Scene& base, const std::vector<double>& xs, const std::function<void(Scene&, double)>& apply, bool flat) {
  HeadlessContext& ctx = sharedContext();
  auto r = Renderer::create(ctx.deviceInfo(1));
  if (!r) throw std::runtime_error(r.error().message);
  Sweep out;
  for (double x : xs) {
    Scene s = base;
    apply(s, x);
    Status st = r.value()->setScene(s);
    if (!st) throw std::runtime_error(st.error().message);
    const HeadlessContext::Frame f = ctx.render(*r.value(), s.camera.width, s.camera.height);
    EXPECT_TRUE(allFinite(f.image)) << "at " << x;
    EXPECT_TRUE(allNonNegative(f.image)) << "at " << x;
    out.x.push_back(x);
    out.mean.push_back(imageMean(f.image));
    if (flat) out.expected.push_back(imageMean(flatWaterImage(s)));
  }
  return out;
}

void expectSmooth(const Sweep& s, const char* what) {
  SCOPED_TRACE(what);
  const double top = *std::max_element(s.mean.begin(), s.mean.end());
  ASSERT_GT(top, 0.0);
  std::vector<double> d;
  for (size_t i = 0; i + 1 < s.mean.size(); ++i) d.push_back(s.mean[i + 1] - s.mean[i]);
  double worst = 0.0;
  for (size_t i = 0; i < d.size(); ++i) {
    const double before = i > 0 ? std::abs(d[i - 1]) : 0.0, after = i + 1 < d.size() ? std::abs(d[i + 1]) : 0.0;
    const double allowed = 3.0 * std::max(before, after) + 5e-3 * top;
    worst = std::max(worst, std::abs(d[i]) / allowed);
    EXPECT_LE(std::abs(d[i]), allowed) << "jump between " << s.x[i] << " and " << s.x[i + 1] << ": mean " << s.mean[i]
                                       << " -> " << s.mean[i + 1] << " (neighbouring changes " << before << ", " << after << ")";
  }
  for (size_t i = 0; i < s.expected.size(); ++i) {
    if (s.expected[i] > 1e-3 * top) EXPECT_NEAR(s.mean[i] / s.expected[i], 1.0, 1e-3) << "closed form at " << s.x[i];
    else EXPECT_LE(s.mean[i], 2e-3 * top) << "closed form (dark) at " << s.x[i];
  }
  std::printf("[ continuity ] %-28s %zu steps, mean %.4g .. %.4g, worst step / allowed %.2f\n", what, s.mean.size(),
              *std::min_element(s.mean.begin(), s.mean.end()), top, worst);
}

std::vector<double> range(double a, double b, double step) {
  std::vector<double> v;
  for (double x = a; x <= b + 1e-9; x += step) v.push_back(x);
  return v;
}

Scene wavy() { return smallDefaultScene(32, 24, 16); }

Scene flat() {
  Scene s = wavy();
  s.surface.waves.clear();
  s.surface.size = 400;
  s.surface.center = {0, 0};
  return s;
}

void pitch(Scene& s, double deg) {
  const double a = deg * M_PI / 180;
  s.camera.lookAt = {s.camera.position[0] + 10 * std::cos(a), s.camera.position[1] + 1.0, s.camera.position[2] + 10 * std::sin(a)};
}

// The sun from the zenith to the horizon in 2.5 deg steps: the shafts fade to exactly 0.
TEST_F(GpuTest, SunZenithSweepIsSmooth) {
  const auto apply = [](Scene& s, double z) { s.sun.zenithDeg = z; };
  expectSmooth(sweep(wavy(), range(0, 90, 2.5), apply, false), "sun zenith, waves");
  expectSmooth(sweep(flat(), range(0, 90, 2.5), apply, true), "sun zenith, flat");
}

// The eye from 0.3 m (just below the wave crests, 0.175 m) to 8 m down in 0.25 m steps.
TEST_F(GpuTest, EyeDepthSweepIsSmooth) {
  const auto apply = [](Scene& s, double d) {
    const double dz = -d - s.camera.position[2];
    s.camera.position[2] += dz;
    s.camera.lookAt[2] += dz;
  };
  expectSmooth(sweep(wavy(), range(0.3, 8.0, 0.25), apply, false), "eye depth, waves");
  expectSmooth(sweep(flat(), range(0.3, 8.0, 0.25), apply, true), "eye depth, flat");
}

// The view from 70 deg down to 70 deg up in 2.5 deg steps, through the edge of Snell's window
// (41.4 deg up) and past the direction of the refracted sun's image.
TEST_F(GpuTest, ViewDirectionSweepIsSmooth) {
  expectSmooth(sweep(wavy(), range(-70, 70, 2.5), pitch, false), "view pitch, waves");
  expectSmooth(sweep(flat(), range(-70, 70, 2.5), pitch, true), "view pitch, flat");
}

}  // namespace
}  // namespace lightshafts::testing
