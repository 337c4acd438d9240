// Host occluders (renderer.h: OccluderDepth, FrameInputs::occluders): a host's own box, handed over
// only as a light-space depth map rendered with Renderer::occluderProjection() and a view depth,
// must shadow the shafts and the scene's floor as the scene's own box does. The map and the view
// depth are built here on the CPU from the box (the projection's affine map inverted per texel; the
// view depth from the independent closed form's ray lengths), and the rendered image is compared
// with the closed form of the scene that has the box (tests/support/closed_form.cpp) wherever the
// view ray does not end on the box (there the host shades its own surface).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "closed_form.h"
#include "gpu_fixture.h"
#include "image_stats.h"
#include "lightshafts/reference.h"

namespace lightshafts::testing {
namespace {

struct OccluderCase {
  const char* name;
  Vec3 eye, lookAt;
};

const OccluderCase kCases[] = {
    {"AcrossTheShadow", {0, -6, -8}, {5, 0, -9}},
    {"DownAtTheFloor", {1, 0, -6}, {4, 0.5, -12}},
};

constexpr double kBoxMin[3] = {4, -1, -7}, kBoxMax[3] = {6, 1, -5};

Scene occluderScene(const OccluderCase& c) {
  Scene s = flatFloorScene(c.eye, c.lookAt, false);
  s.render.maxDistance = 25;  // every ray ends on the floor first; the map covers 50 m
  return s;
}

// The box's light-space depth map: texel centre (x, y) in clip space, the line p(z) = A^-1 ((x, y, z) - b)
// through it met with the box by slabs; 1 (the clear value) where it misses.
HostOccluders boxOccluderMap(const OccluderProjection& proj, uint32_t size) {
  double A[3][3], b[3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) A[r][c] = proj.worldToClip[size_t(c * 4 + r)];
    b[r] = proj.worldToClip[size_t(12 + r)];
  }
  const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  double inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (A[r1][c1] * A[r2][c2] - A[r1][c2] * A[r2][c1]) / det;
    }
  HostOccluders o;
  o.width = o.height = size;
  o.worldToClip = proj.worldToClip;
  o.values.assign(size_t(size) * size, 1.0f);
  for (uint32_t j = 0; j < size; ++j)
    for (uint32_t i = 0; i < size; ++i) {
      const double q[3] = {2.0 * (i + 0.5) / size - 1.0 - b[0], 2.0 * (j + 0.5) / size - 1.0 - b[1], -b[2]};
      double p0[3], dz[3];
      for (int k = 0; k < 3; ++k) {
        p0[k] = inv[k][0] * q[0] + inv[k][1] * q[1] + inv[k][2] * q[2];
        dz[k] = inv[k][2];
      }
      double lo = 0.0, hi = 1.0;
      for (int k = 0; k < 3 && lo <= hi; ++k) {
        const double t0 = (kBoxMin[k] - p0[k]) / dz[k], t1 = (kBoxMax[k] - p0[k]) / dz[k];
        lo = std::max(lo, std::min(t0, t1));
        hi = std::min(hi, std::max(t0, t1));
      }
      if (lo <= hi) o.values[size_t(j) * size + i] = float(lo);
    }
  return o;
}

Scene withTheBox(Scene s) {
  SceneObject box;
  box.min = {kBoxMin[0], kBoxMin[1], kBoxMin[2]};
  box.max = {kBoxMax[0], kBoxMax[1], kBoxMax[2]};
  s.objects = {box};
  return s;
}

// `open` rendered with the box handed over as a host's occluder map (2048 texels a side) and view
// depth; which pixels' rays end on the box (the view depth from the flat-water closed form's ray
// lengths: the box lies below every wave, so waves do not change where the rays meet it).
struct HostBoxFrame {
  ImageRgb image, withoutOccluders;
  std::vector<bool> onBox;
};

HostBoxFrame renderWithHostBox(const Scene& open) {
  Scene flat = open;
  flat.surface.waves.clear();
  const Scene flatBox = withTheBox(flat);
  const uint32_t w = open.camera.width, h = open.camera.height;
  HostBoxFrame out;
  HeadlessContext& ctx = sharedContext();
  auto renderer = Renderer::create(ctx.deviceInfo());
  EXPECT_TRUE(renderer) << renderer.error().message;
  EXPECT_TRUE(renderer.value()->setScene(open));
  auto proj = renderer.value()->occluderProjection();
  EXPECT_TRUE(proj) << proj.error().message;
  EXPECT_GE(proj.value().suggestedSize, 256u);
  const HostOccluders map = boxOccluderMap(proj.value(), 2048);
  HostDepth depth;
  depth.zNear = 0.1f;
  depth.zFar = 0.0f;
  depth.values.assign(size_t(w) * h, 1.0f);
  out.onBox.assign(size_t(w) * h, false);
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      const double lb = flatWaterPixel(flatBox, i, j).rayLength, l0 = flatWaterPixel(flat, i, j).rayLength;
      if (lb < l0 - 1e-9) {
        out.onBox[size_t(j) * w + i] = true;
        depth.values[size_t(j) * w + i] = float(1.0 - 0.1 / (lb / rayLengthPerViewDepth(flat, i, j)));
      }
    }
  out.image = ctx.render(*renderer.value(), w, h, &depth, &map).image;
  out.withoutOccluders = ctx.render(*renderer.value(), w, h, &depth).image;
  return out;
}

// `got` against `expected` where the ray does not end on the box; and whether the occluder darkened it.
ErrorStats compareOffTheBox(const HostBoxFrame& f, const ImageRgb& expected, const char* label) {
  const uint32_t w = f.image.width, h = f.image.height;
  ImageRgb g(w, h), e(w, h);
  double sumWith = 0, sumWithout = 0;
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      if (f.onBox[size_t(j) * w + i]) continue;
      for (int ch = 0; ch < 3; ++ch) {
        g.at(i, j)[ch] = f.image.at(i, j)[ch];
        e.at(i, j)[ch] = expected.at(i, j)[ch];
        sumWith += f.image.at(i, j)[ch];
        sumWithout += f.withoutOccluders.at(i, j)[ch];
      }
    }
  const ErrorStats st = compareImages(g, e, 0.01);
  std::printf("[ host occluders ] %s: %s\n", label, st.describe().c_str());
  EXPECT_LT(sumWith, 0.99 * sumWithout) << "the host's box casts no shadow";
  return st;
}

class HostOccluders_ : public GpuTest, public ::testing::WithParamInterface<OccluderCase> {};

// Flat water: the map's shadow is the box's along the one refracted direction, quantised to its
// texels (2.4 cm here): measured median 3e-7, p99 0.12 % / 0.33 %; the few floor pixels within a
// texel of the shadow's edge flip between lit and shadowed (max 52, 75: the floor in shadow is dark).
TEST_P(HostOccluders_, ShadowLikeTheScenesOwnBox) {
  const OccluderCase& c = GetParam();
  const Scene open = occluderScene(c);
  const HostBoxFrame f = renderWithHostBox(open);
  const ErrorStats st = compareOffTheBox(f, flatWaterImage(withTheBox(open)), c.name);
  ASSERT_GT(st.pixels, size_t(open.camera.width) * open.camera.height / 2) << st.describe();
  EXPECT_LE(st.median, 2e-3) << st.describe();
  EXPECT_LE(st.p99, 2e-2) << st.describe();
}

// Waves: the map's shadow along flat water's refracted direction against the CPU reference's along
// every beam's own direction, with the scene's box (the reference draws the box's surface too:
// those pixels are left out). Measured: median 0.10 %, p99 4.5 %, relative RMSE 5.5 %, means
// 1.0006: the shadow on the floor 5 m below the box moves with the beams' tilt, which the one
// direction of the map does not follow, and floor pixels at its edge flip (docs/accuracy.md,
// "Host occluders").
TEST_F(GpuTest, HostOccludersOnWavesMatchTheReference) {
  Scene open = smallDefaultScene(96, 64, 32);
  open.camera.position = {0, -6, -8};
  open.camera.lookAt = {5, 0, -9};
  open.floor = Floor{12.0, {0.6, 0.55, 0.45}};
  open.render.maxDistance = 30;
  const HostBoxFrame f = renderWithHostBox(open);
  ReferenceOptions ro;
  ro.relativeTolerance = 1e-3;
  const ErrorStats st = compareOffTheBox(f, renderReference(withTheBox(open), ro).image, "waves, against the reference");
  EXPECT_LE(st.median, 5e-3) << st.describe();
  EXPECT_LE(st.relRmse, 0.08) << st.describe();
  EXPECT_NEAR(st.meanA / st.meanB, 1.0, 0.01) << st.describe();
}

INSTANTIATE_TEST_SUITE_P(Views, HostOccluders_, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<OccluderCase>& i) { return std::string(i.param.name); });

// The irradiance output (FrameInputs::irradiance): a host's floor, the plane z = -10 m handed over
// as view depth, with the host's box above it as an occluder map. On flat water the irradiance
// there is E_sun T cos(theta_i) / cos(theta_t) e^{-c 10 / cos(theta_t)} wherever the point's beam
// misses the box, 0 where it meets it; derived here (Snell, unpolarised Fresnel, a slab test along
// the refracted direction) without the renderer's code. Off the plane the output stays 0.
TEST_F(GpuTest, IrradianceOutputIsTheBeamsIrradianceAtTheHostsDepth) {
  Scene s = occluderScene(kCases[1]);
  s.floor.reset();
  const uint32_t w = s.camera.width, h = s.camera.height;
  constexpr double kPlane = -10.0, kZNear = 0.1;
  const Vec3 e = s.camera.position;
  auto crossV = [](const Vec3& a, const Vec3& b) { return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; };
  auto unit = [](Vec3 a) {
    const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return Vec3{a[0] / n, a[1] / n, a[2] / n};
  };
  // The refracted sun and the irradiance under flat water.
  const double ci = std::cos(s.sun.zenithDeg * M_PI / 180.0), si = std::sin(s.sun.zenithDeg * M_PI / 180.0);
  const double st = si / s.water.ior, ct = std::sqrt(1.0 - st * st);
  const double rs = (ci - s.water.ior * ct) / (ci + s.water.ior * ct), rp = (s.water.ior * ci - ct) / (s.water.ior * ci + ct);
  const double T = 1.0 - 0.5 * (rs * rs + rp * rp);
  const double az = s.sun.azimuthDeg * M_PI / 180.0;
  const Vec3 t{-st * std::cos(az), -st * std::sin(az), -ct};  // travel direction (the sun lies toward +azimuth)
  HostDepth depth;
  depth.zNear = float(kZNear);
  depth.values.assign(size_t(w) * h, 1.0f);
  ImageRgb expected(w, h);
  std::vector<bool> onPlane(size_t(w) * h, false), nearEdge(size_t(w) * h, false);
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      // The pixel's ray with a unit forward component: its parameter is the view depth.
      const Vec3 v = viewDirection(s.camera, i, j);
      const double k = rayLengthPerViewDepth(s, i, j);
      const Vec3 d{v[0] * k, v[1] * k, v[2] * k};
      if (!(d[2] < 0.0)) continue;
      const double z = (kPlane - e[2]) / d[2];  // view depth of the plane
      if (z * rayLengthPerViewDepth(s, i, j) > s.render.maxDistance) continue;
      onPlane[size_t(j) * w + i] = true;
      depth.values[size_t(j) * w + i] = float(1.0 - kZNear / z);
      const Vec3 y{e[0] + z * d[0], e[1] + z * d[1], e[2] + z * d[2]};
      // Its beam meets the box where y - mu t, mu >= 0, enters it; near the shadow's edge (within two
      // texels, 5 cm, across the beam) the map's texels decide, and the pixel is left out.
      auto inShadow = [&](const Vec3& p) {
        double lo = 0.0, hi = 1e300;
        for (int k = 0; k < 3; ++k) {
          const double t0 = (kBoxMin[k] - p[k]) / -t[k], t1 = (kBoxMax[k] - p[k]) / -t[k];
          lo = std::max(lo, std::min(t0, t1));
          hi = std::min(hi, std::max(t0, t1));
        }
        return lo <= hi;
      };
      const bool shadow = inShadow(y);
      const Vec3 a = unit(crossV(t, Vec3{0, 0, 1})), b = crossV(t, a);
      for (const double sa : {-0.05, 0.05})
        for (const Vec3& dir : {a, b})
          if (inShadow(Vec3{y[0] + sa * dir[0], y[1] + sa * dir[1], y[2] + sa * dir[2]}) != shadow) nearEdge[size_t(j) * w + i] = true;
      for (int ch = 0; ch < 3; ++ch) {
        const double c = s.water.absorption[ch] + s.water.scattering[ch];
        expected.at(i, j)[ch] = float(shadow ? 0.0 : s.sun.irradiance[ch] * T * ci / ct * std::exp(-c * (-kPlane) / ct));
      }
    }
  HeadlessContext& ctx = sharedContext();
  auto renderer = Renderer::create(ctx.deviceInfo());
  ASSERT_TRUE(renderer);
  ASSERT_TRUE(renderer.value()->setScene(s));
  const HostOccluders map = boxOccluderMap(renderer.value()->occluderProjection().value(), 2048);
  ImageRgb irr;
  ctx.render(*renderer.value(), w, h, &depth, &map, &irr);
  size_t lit = 0, shadowed = 0, wrong = 0;
  double worst = 0;
  for (uint32_t j = 0; j < h; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      const size_t k = size_t(j) * w + i;
      for (int ch = 0; ch < 3; ++ch) {
        const double g = irr.at(i, j)[ch], x = expected.at(i, j)[ch];
        if (!onPlane[k]) {
          EXPECT_EQ(g, 0.0) << "(" << i << ", " << j << ") off the host's plane";
          continue;
        }
        if (nearEdge[k]) continue;
        if (x > 0) {
          ++lit;
          worst = std::max(worst, std::abs(g / x - 1.0));
        } else {
          ++shadowed;
          if (g != 0.0) ++wrong;
        }
      }
    }
  std::printf("[ irradiance ] %zu lit channel values, worst relative error %.3g; %zu in shadow, %zu not 0\n", lit, worst, shadowed, wrong);
  EXPECT_GT(lit, size_t(w) * h / 2);
  EXPECT_GT(shadowed, 30u);
  EXPECT_LE(worst, 1e-4);
  EXPECT_EQ(wrong, 0u);
}

// Bad occluder inputs are refused by record() with the cause named, and nothing is drawn.
TEST_F(GpuTest, HostOccludersAreChecked) {
  const Scene s = occluderScene(kCases[0]);
  HeadlessContext& ctx = sharedContext();
  auto renderer = Renderer::create(ctx.deviceInfo());
  ASSERT_TRUE(renderer);
  EXPECT_FALSE(renderer.value()->occluderProjection());  // before setScene
  ASSERT_TRUE(renderer.value()->setScene(s));
  HostOccluders map = boxOccluderMap(renderer.value()->occluderProjection().value(), 64);
  map.worldToClip[3] = 0.5f;  // not orthographic
  try {
    ctx.render(*renderer.value(), 32, 24, nullptr, &map);
    ADD_FAILURE() << "a perspective occluder projection rendered";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("frame.occluders.worldToClip is not orthographic"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lightshafts::testing
