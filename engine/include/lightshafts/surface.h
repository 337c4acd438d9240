// lightshafts: the CPU surface generator (heights, normals, refraction, Fresnel, flux).
//
// This is the single CPU definition of the water surface. The GPU surface pass
// (shaders/surface.comp) implements the same formulas; tests/gpu/surface_agreement_test.cpp checks
// that the two agree. The CPU reference integrator builds on this and on nothing else of the GPU
// path.
#pragma once

#include <cstdint>

#include "lightshafts/scene.h"

namespace lightshafts {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;  // [m/s^2] for deep-water dispersion omega^2 = g k

// Unit vector pointing *to* the sun: (sin t cos p, sin t sin p, cos t).
Vec3 sunDirection(const Sun& sun);

struct Refraction {
  bool transmitted = false;  // false: facet faces away from the sun (cos_i <= 0)
  Vec3 direction{0, 0, -1};  // unit refracted direction (travel direction, downward)
  double cosIncidence = 0;   // cos theta_i against the normal, >= 0
  double cosRefraction = 1;  // cos theta_t
  double transmittance = 0;  // unpolarised Fresnel T = 1 - (Rs + Rp) / 2
};

// Air -> water refraction of sunlight arriving along -toSun at a surface with upward unit normal n.
Refraction refractSunlight(const Vec3& normal, const Vec3& toSun, double ior);

// Unpolarised Fresnel transmittance from medium n1 into n2 (cosines against the normal, both >= 0).
double fresnelTransmittance(double cosI, double cosT, double n1, double n2);

struct SurfaceVertex {
  Vec3 position;        // S = (x, y, h(x, y))
  Vec3 normal;          // analytic normal of the height field, unit, n_z > 0
  Vec3 refracted;       // unit refraction vector t
  double transmittance; // Fresnel T
  double cosIncidence;  // max(0, cos theta_i)
  double flux;          // f / E_sun = T * max(0, cos theta_i)  (per unit surface area)
};

// The grid: resolution N vertices per side over the square patch; vertex (i, j) at
// x = cx - size/2 + i * size/(N-1), y = cy - size/2 + j * size/(N-1). Cell (i, j) holds two
// triangles (volumes): k=0 (a, b, d) and k=1 (a, c, d) with a = j N + i, b = a + 1, c = a + N,
// d = a + N + 1 (indices ascending in each triangle). Volume id = 2 (j (N-1) + i) + k.
class SurfaceModel {
 public:
  explicit SurfaceModel(const Scene& scene);

  double height(double x, double y) const;
  Vec2 gradient(double x, double y) const;  // (dh/dx, dh/dy)
  Vec3 normal(double x, double y) const;
  double maxHeight() const { return amplitudeSum_; }  // sum of amplitudes

  uint32_t resolution() const { return n_; }
  uint32_t vertexCount() const { return n_ * n_; }
  uint32_t volumeCount() const { return 2 * (n_ - 1) * (n_ - 1); }
  Vec2 gridPoint(uint32_t i, uint32_t j) const;
  SurfaceVertex vertex(uint32_t i, uint32_t j) const;
  SurfaceVertex vertex(uint32_t index) const { return vertex(index % n_, index / n_); }
  std::array<uint32_t, 3> volumeVertices(uint32_t volume) const;

  const Vec3& toSun() const { return toSun_; }
  // Angular radius of the sun's disc after refraction [rad]: (diameter / 2) / ior.
  double sunRadiusInWater() const { return sunRadiusWater_; }

 private:
  struct WaveTerm {
    double amplitude, k, cosA, sinA, phase;  // phase includes omega * time
  };
  std::vector<WaveTerm> waves_;
  double amplitudeSum_ = 0;
  uint32_t n_;
  double size_, cx_, cy_, ior_;
  Vec3 toSun_;
  double sunRadiusWater_;
};

}  // namespace lightshafts
