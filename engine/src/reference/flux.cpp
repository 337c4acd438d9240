// Flux through a horizontal plane (lightshafts/reference.h, fluxThroughPlane).
//
// The beam power through any cross-section of a volume is f A0 exp(-c l_s) by construction, so
// restating that identity would test nothing. Instead the plane z = -depth is parametrised by the
// barycentric coordinate w of the ray x(w, .) that crosses it, p(w) = x(w, s*(w)), and
//   P_plane = sum over volumes of  integral over the simplex of  E_perp(p(w)) |t_hat_z| |det dp/dw| dw
// with E_perp = E_sun f / D_eff exp(-c l_s) from the integrator's own light-field code (fieldAt)
// and the plane Jacobian |det dp/dw| from central finite differences of the position map. The
// area formula makes this the power through the plane summed over all preimages (points past a
// fold count once per preimage, as the integrator sums them). It equals
//   P_expected = sum of integral of E_sun f(w) exp(-c s* |t(w)|) |C0| dw
// exactly when D = |C(s) . t_hat| / |C0| is the true perpendicular area ratio of the beam; the
// difference with D_eff is the regulariser's loss.
#include <cmath>

#include "lightshafts/reference.h"
#include "reference_model.h"

namespace lightshafts {

FluxReport fluxThroughPlane(const Scene& scene, double depth, const FluxOptions& options) {
  using namespace reference;
  const SurfaceModel surface(scene);
  const Optics optics = makeOptics(scene);
  const std::vector<Volume> volumes = buildVolumes(scene, surface, optics, scene.camera.position, {0.0, 0.0}, 1);

  // 7-point degree-5 rule on a triangle (Radon): barycentric points and weights (sum 1).
  struct Node {
    double b0, b1, b2, weight;
  };
  constexpr double a1 = 0.0597158717897698, b1 = 0.4701420641051151, wA = 0.1323941527885062;
  constexpr double a2 = 0.7974269853530873, b2 = 0.1012865073234563, wB = 0.1259391805448271;
  const Node rule[7] = {{1.0 / 3, 1.0 / 3, 1.0 / 3, 0.225}, {a1, b1, b1, wA}, {b1, a1, b1, wA}, {b1, b1, a1, wA},
                        {a2, b2, b2, wB},                   {b2, a2, b2, wB}, {b2, b2, a2, wB}};

  const uint32_t m = std::max(1u, options.subdivisions);
  const double cellWeight = 1.0 / (2.0 * double(m) * double(m));  // area of a sub-triangle in w
  const double h = 1e-6;
  const double zPlane = -depth;

  FluxReport rep;
  double nearExpected = 0.0, nearPlane = 0.0, nearUnreg = 0.0;
  for (const Volume& v : volumes) {
    auto crossing = [&](double w1, double w2, double& s) {
      const Vec3 base = v.s0 + w1 * v.e1 + w2 * v.e2;
      const Vec3 t = v.direction(w1, w2);
      if (!(t[2] < 0.0)) return false;
      s = (zPlane - base[2]) / t[2];
      return s >= 0.0 && s <= v.sMax;
    };
    auto planePoint = [&](double w1, double w2) {
      const Vec3 base = v.s0 + w1 * v.e1 + w2 * v.e2;
      const Vec3 t = v.direction(w1, w2);
      return base + ((zPlane - base[2]) / t[2]) * t;
    };
    auto sample = [&](double w1, double w2, double weight) {
      double s;
      if (!crossing(w1, w2, s)) return;
      const FieldSample reg = fieldAt(v, w1, w2, s, true);
      const FieldSample raw = fieldAt(v, w1, w2, s, false);
      const Vec3 p1 = planePoint(w1 + h, w2) - planePoint(w1 - h, w2);
      const Vec3 p2 = planePoint(w1, w2 + h) - planePoint(w1, w2 - h);
      const double jac = std::abs(p1[0] * p2[1] - p1[1] * p2[0]) / (4.0 * h * h);
      const double geom = std::abs(reg.tHat[2]) * jac;
      const bool near = reg.d < options.focusFactor * reg.eps;
      for (int c = 0; c < 3; ++c) {
        const double atten = weight * optics.eSun[c] * std::exp(-optics.c[c] * s * reg.tLength);
        const double plane = atten * reg.irradiance * geom;
        const double unreg = atten * raw.irradiance * geom;
        const double expected = atten * reg.flux / v.invC0;
        rep.planePower[c] += plane;
        rep.unregularisedPower[c] += unreg;
        rep.expectedPower[c] += expected;
        if (near) {
          nearExpected += expected;
          nearPlane += plane;
          nearUnreg += unreg;
        }
      }
    };
    for (uint32_t i = 0; i < m; ++i) {
      for (uint32_t j = 0; i + j < m; ++j) {
        // Upward sub-triangle (i, j), (i+1, j), (i, j+1) and, where it fits, the downward one.
        for (int up = 0; up < 2; ++up) {
          if (up == 1 && i + j + 1 >= m) continue;
          double q[3][2];
          if (up == 0) {
            q[0][0] = i, q[0][1] = j, q[1][0] = i + 1, q[1][1] = j, q[2][0] = i, q[2][1] = j + 1;
          } else {
            q[0][0] = i + 1, q[0][1] = j, q[1][0] = i + 1, q[1][1] = j + 1, q[2][0] = i, q[2][1] = j + 1;
          }
          for (const Node& n : rule) {
            const double w1 = (n.b0 * q[0][0] + n.b1 * q[1][0] + n.b2 * q[2][0]) / m;
            const double w2 = (n.b0 * q[0][1] + n.b1 * q[1][1] + n.b2 * q[2][1]) / m;
            sample(w1, w2, n.weight * cellWeight);
          }
        }
      }
    }
  }
  const double plane = rep.planePower[0] + rep.planePower[1] + rep.planePower[2];
  const double unreg = rep.unregularisedPower[0] + rep.unregularisedPower[1] + rep.unregularisedPower[2];
  const double expected = rep.expectedPower[0] + rep.expectedPower[1] + rep.expectedPower[2];
  rep.regularisationLoss = unreg > 0.0 ? 1.0 - plane / unreg : 0.0;
  rep.nearFocusFraction = expected > 0.0 ? nearExpected / expected : 0.0;
  rep.nearFocusPlanePower = nearPlane;
  rep.nearFocusExpectedPower = nearExpected;
  rep.nearFocusLoss = nearUnreg > 0.0 ? 1.0 - nearPlane / nearUnreg : 0.0;
  return rep;
}

}  // namespace lightshafts
