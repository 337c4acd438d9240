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

namespace reference {
namespace {

// Step in w of the central differences of the plane Jacobian.
constexpr double kJacobianStep = 1e-6;

// The report's sums, and those of the rays near a focus (summed over channels).
struct FluxSums {
  FluxReport rep;
  double nearExpected = 0.0, nearPlane = 0.0, nearUnreg = 0.0;
};

// One volume's rays through the plane z = zPlane.
class PlaneCrossing {
 public:
  PlaneCrossing(const Volume& v, const Optics& optics, double zPlane, double focusFactor)
      : v_(v), optics_(optics), zPlane_(zPlane), focusFactor_(focusFactor) {}

  // Adds the ray w's power through the plane, times `weight`, if it crosses it within [0, s_max].
  void sample(double w1, double w2, double weight, FluxSums& sums) const {
    double s;
    if (!crossing(w1, w2, s)) return;
    const FieldSample reg = fieldAt(v_, w1, w2, s, true);
    const FieldSample raw = fieldAt(v_, w1, w2, s, false);
    const double h = kJacobianStep;
    const Vec3 p1 = planePoint(w1 + h, w2) - planePoint(w1 - h, w2);
    const Vec3 p2 = planePoint(w1, w2 + h) - planePoint(w1, w2 - h);
    const double jac = std::abs(p1[0] * p2[1] - p1[1] * p2[0]) / (4.0 * h * h);
    const double geom = std::abs(reg.tHat[2]) * jac;
    const bool near = reg.d < focusFactor_ * reg.eps;
    FluxReport& rep = sums.rep;
    for (int c = 0; c < 3; ++c) {
      const double atten = weight * optics_.eSun[c] * std::exp(-optics_.c[c] * s * reg.tLength);
      const double plane = atten * reg.irradiance * geom;
      const double unreg = atten * raw.irradiance * geom;
      const double expected = atten * reg.flux / v_.invC0;
      rep.planePower[c] += plane;
      rep.unregularisedPower[c] += unreg;
      rep.expectedPower[c] += expected;
      if (near) {
        sums.nearExpected += expected;
        sums.nearPlane += plane;
        sums.nearUnreg += unreg;
      }
    }
  }

 private:
  // The ray w's parameter s where it meets the plane; false where it does not within [0, s_max].
  bool crossing(double w1, double w2, double& s) const {
    const Vec3 base = v_.s0 + w1 * v_.e1 + w2 * v_.e2;
    const Vec3 t = v_.direction(w1, w2);
    if (!(t[2] < 0.0)) return false;
    s = (zPlane_ - base[2]) / t[2];
    return s >= 0.0 && s <= v_.sMax;
  }

  // p(w): where the ray w meets the plane (any w, for the finite differences).
  Vec3 planePoint(double w1, double w2) const {
    const Vec3 base = v_.s0 + w1 * v_.e1 + w2 * v_.e2;
    const Vec3 t = v_.direction(w1, w2);
    return base + ((zPlane_ - base[2]) / t[2]) * t;
  }

  const Volume& v_;
  const Optics& optics_;
  double zPlane_, focusFactor_;
};

// Calls visit(w1, w2, weight) at the rule's nodes on each of the m^2 sub-triangles of the w simplex.
template <class Visit>
void forEachNode(uint32_t m, Visit&& visit) {
  // 7-point degree-5 rule on a triangle (Radon): barycentric points and weights (sum 1).
  struct Node {
    double b0, b1, b2, weight;
  };
  constexpr double a1 = 0.0597158717897698, b1 = 0.4701420641051151, wA = 0.1323941527885062;
  constexpr double a2 = 0.7974269853530873, b2 = 0.1012865073234563, wB = 0.1259391805448271;
  constexpr Node rule[7] = {{1.0 / 3, 1.0 / 3, 1.0 / 3, 0.225}, {a1, b1, b1, wA}, {b1, a1, b1, wA}, {b1, b1, a1, wA},
                            {a2, b2, b2, wB},                   {b2, a2, b2, wB}, {b2, b2, a2, wB}};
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
          visit(w1, w2, n.weight);
        }
      }
    }
  }
}

// The report's totals over channels: the regulariser's loss and the near-focus share.
FluxReport summarise(const FluxSums& sums) {
  FluxReport rep = sums.rep;
  const double plane = rep.planePower[0] + rep.planePower[1] + rep.planePower[2];
  const double unreg = rep.unregularisedPower[0] + rep.unregularisedPower[1] + rep.unregularisedPower[2];
  const double expected = rep.expectedPower[0] + rep.expectedPower[1] + rep.expectedPower[2];
  rep.regularisationLoss = unreg > 0.0 ? 1.0 - plane / unreg : 0.0;
  rep.nearFocusFraction = expected > 0.0 ? sums.nearExpected / expected : 0.0;
  rep.nearFocusPlanePower = sums.nearPlane;
  rep.nearFocusExpectedPower = sums.nearExpected;
  rep.nearFocusLoss = sums.nearUnreg > 0.0 ? 1.0 - sums.nearPlane / sums.nearUnreg : 0.0;
  return rep;
}

}  // namespace
}  // namespace reference

FluxReport fluxThroughPlane(const Scene& scene, double depth, const FluxOptions& options) {
  using namespace reference;
  const SurfaceModel surface(scene);
  const Optics optics = makeOptics(scene);
  const std::vector<Volume> volumes = buildVolumes(scene, surface, optics, scene.camera.position, {0.0, 0.0}, 1);

  const uint32_t m = std::max(1u, options.subdivisions);
  const double cellWeight = 1.0 / (2.0 * double(m) * double(m));  // area of a sub-triangle in w
  FluxSums sums;
  for (const Volume& v : volumes) {
    const PlaneCrossing plane(v, optics, -depth, options.focusFactor);
    forEachNode(m, [&](double w1, double w2, double weight) { plane.sample(w1, w2, weight * cellWeight, sums); });
  }
  return summarise(sums);
}

}  // namespace lightshafts
