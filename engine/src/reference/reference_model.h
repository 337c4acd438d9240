// Private to the CPU reference: the per-volume data, the light field E_perp of one illumination
// volume (docs/conventions.md) and the small numerical kernels shared by the integrator and the
// flux check.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "lightshafts/scene.h"
#include "lightshafts/surface.h"
#include "math/vec3.h"

namespace lightshafts::reference {

// The cap of the caustic regulariser's eps, redefined from shaders/shared/interface.h (a GLSL/C++
// header that needs glm).
constexpr double kFocusEpsMax = 1.0 / 64.0;
// Truncation (docs/conventions.md): the beam from S along t is kept to s_eye + ln(1/tolerance) / c_min,
// where s_eye is its distance down to the eye's depth (0 when the eye is not below S). The
// descent is floored at kMinBeamDescent (refraction keeps |t_z| >= 0.66 on flat water).
constexpr double kMinBeamDescent = 0.05;
inline double beamToEyeDepth(const SurfaceVertex& v, const Vec3& eye) {
  return std::max(0.0, (v.position[2] - eye[2]) / std::max(-v.refracted[2], kMinBeamDescent));
}

// ---- small vector helpers (math/vec3.h) -------------------------------------------------------
using math::operator+;
using math::operator-;
using math::operator*;
using math::cross;
using math::dot;
using math::length;
using math::normalize;

// ---- one illumination volume --------------------------------------------------------------------
// x(w, s) = S0 + w1 E1(s) + w2 E2(s) + s t0, E_k(s) = (S_k - S0) + s (t_k - t0),
// C(s) = E1(s) x E2(s) = c0 + s c1 + s^2 c2.
struct Volume {
  Vec3 s0, e1, e2;  // S0, S1 - S0, S2 - S0
  Vec3 t0, d1, d2;  // t0, t1 - t0, t2 - t0 (unit refraction vectors t_k)
  Vec3 c0, c1, c2;  // C(s) coefficients
  double f0, f1, f2;  // flux / E_sun at the vertices: T max(0, cos i)
  double invC0;       // 1 / |C0|
  double epsScale;    // pi alpha_w^2 / A0: eps(s) = min(epsScale s^2, kFocusEpsMax)
  double sMax;        // truncation (conventions.md)
  uint32_t chunks;    // the volume is cut into this many equal pieces along s
  uint32_t firstFocalChunk, lastFocalChunk;  // chunks where D may vanish (inclusive; first > last: none)

  Vec3 direction(double w1, double w2) const { return t0 + w1 * d1 + w2 * d2; }
  Vec3 crossSection(double s) const { return c0 + s * (c1 + s * c2); }
  double flux(double w1, double w2) const { return f0 * (1.0 - w1 - w2) + f1 * w1 + f2 * w2; }
  // Chunk boundaries, always formed the same way so that neighbouring chunks share them exactly.
  double chunkBegin(uint32_t j) const { return j == 0 ? 0.0 : sMax * double(j) / double(chunks); }
  double chunkEnd(uint32_t j) const { return j + 1 >= chunks ? sMax : sMax * double(j + 1) / double(chunks); }
};

// The geometry and flux of the volume swept by a surface triangle (a, b, c) along its refraction
// vectors, alpha = the sun's angular radius in water. False when the triangle is degenerate (no area).
// sMax and the chunking are left to the caller.
bool setVolumeGeometry(const SurfaceVertex& a, const SurfaceVertex& b, const SurfaceVertex& c, double alpha, Volume& v);

// The light field at the point x(w, s) of a volume, per unit E_sun and without attenuation:
// E_perp / (E_sun exp(-c l_s)) = f(w) / D_eff(w, s).
struct FieldSample {
  double flux = 0;      // f(w) / E_sun
  Vec3 tHat{0, 0, -1};  // unit beam direction t(w)/|t(w)|
  double tLength = 1;   // |t(w)|, l_s = s |t(w)|
  double d = 0;         // D = |C(s) . t_hat| / |C0|
  double dEff = 0;      // (D^4 + eps^4)^(1/4)
  double eps = 0;
  double irradiance = 0;  // flux / D_eff (or flux / D when not regularised)
};

inline FieldSample fieldAt(const Volume& v, double w1, double w2, double s, bool regularise = true) {
  FieldSample r;
  r.flux = v.flux(w1, w2);
  const Vec3 t = v.direction(w1, w2);
  r.tLength = length(t);
  r.tHat = (1.0 / r.tLength) * t;
  r.d = std::abs(dot(v.crossSection(s), r.tHat)) * v.invC0;
  r.eps = std::min(v.epsScale * s * s, kFocusEpsMax);
  if (regularise) {
    // (D^4 + eps^4)^(1/4), scaled so that nothing under- or overflows.
    const double m = std::max(r.d, r.eps);
    if (m > 0.0) {
      const double a = r.d / m, b = r.eps / m;
      r.dEff = m * std::sqrt(std::sqrt(a * a * a * a + b * b * b * b));
    }
  } else {
    r.dEff = r.d;
  }
  r.irradiance = r.flux > 0.0 && r.dEff > 0.0 ? r.flux / r.dEff : 0.0;
  return r;
}

// ---- scene-level data ---------------------------------------------------------------------------
struct Optics {
  Rgb c{}, b{}, eSun{};
  double cMin = 0;
  bool isotropic = true;
  double g = 0;
  double phase(double cosTheta) const {
    if (isotropic) return 1.0 / (4.0 * kPi);
    const double den = 1.0 + g * g - 2.0 * g * cosTheta;
    return (1.0 - g * g) / (4.0 * kPi * den * std::sqrt(den));
  }
};

Optics makeOptics(const Scene& scene);

// Builds every lit volume (some vertex flux > 0) with its truncation s_max for the given eye.
// Chunking along s uses the shear `shear` (k_x, k_y): the frame (x - k_x z, y - k_y z, z) in which
// the flat-water refracted sun is vertical.
std::vector<Volume> buildVolumes(const Scene& scene, const SurfaceModel& surface, const Optics& optics,
                                 const Vec3& eye, const Vec2& shear, uint32_t maxChunks);

// Real roots of a0 + a1 s + a2 s^2 + a3 s^3 in [lo, hi], ascending, at most 3. The interval is cut at
// the critical points so that every piece is monotone; each sign change is solved by safeguarded
// Newton to full precision. Exact for any degree (a3 -> 0 is harmless).
int cubicRootsIn(double a0, double a1, double a2, double a3, double lo, double hi, double roots[3]);

// Real roots in [lo, hi] of sum coeffs[k] x^k, k <= degree <= 7 (bisection on monotone pieces
// between the derivative's roots; robust, not fast), ascending.
int polynomialRootsIn(const double* coeffs, int degree, double lo, double hi, double* roots);

// Real roots of a0 + a1 s + a2 s^2 (any of them may vanish), at most 2, unsorted.
int quadraticRoots(double a0, double a1, double a2, double roots[2]);

}  // namespace lightshafts::reference
