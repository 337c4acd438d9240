// lightshafts: the CPU reference integrator.
//
// A multi-threaded, deterministic integrator of the exact illumination-volume light field of
// docs/conventions.md ("The light field of one illumination volume", "Radiance along a view ray"),
// with no near plane: every view ray is integrated from the eye (l = 0) to its end (the analytic
// surface or max_distance). It builds on SurfaceModel (surface.h) and the Scene types only, never
// on the GPU path, so that it can judge the GPU renderer.
//
// Method (engine/src/reference/reference.cpp has the details and the justification):
//  - Every lit surface triangle's volume {x(w, s)} is cut into a few chunks along s; the chunks'
//    boxes, taken in a frame sheared along the flat-water refracted sun so that the volumes stand
//    nearly upright, go into a BVH.
//  - Per pixel, for every chunk whose box the ray meets, the ray's exact crossings of the chunk's
//    boundary (the two cross-section caps and the three ruled side patches, a quadratic each) and,
//    where the volume can fold, of its fold surfaces (roots of a quartic) cut the ray into pieces; the pieces inside are integrated with Gauss-Kronrod G7-K15, globally
//    adaptive over all pieces of the pixel until the estimated relative error of the shaft term
//    is below the tolerance in every channel.
//  - The integrand at a point p sums over ALL preimages (w, s) of p in the volume (past a caustic
//    the map (w, s) -> x folds): the roots in s of the cubic det(P1(s)-P0(s), P2(s)-P0(s),
//    p-P0(s)) = 0 whose barycentric w lies in the simplex.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include "lightshafts/image.h"
#include "lightshafts/scene.h"

namespace lightshafts {

struct ReferenceOptions {
  double relativeTolerance = 1e-4;  // per-pixel target of the adaptive quadrature (shaft term)
  unsigned threads = 0;             // 0 = std::thread::hardware_concurrency()
  // Called from the calling thread only, with fractions that never decrease, ending with 1.0.
  // May be empty.
  std::function<void(double fraction)> progress;
};

struct ReferenceStats {
  // Max over pixels of the estimated relative error of the shaft term (max over channels of
  // sum of |K15 - G7| over all quadrature segments / shaft term). Conservative: |K15 - G7| is the
  // error of the 7-point rule, the 15-point value is the one used.
  double errorEstimate = 0.0;
  double seconds = 0.0;          // wall-clock time of renderReference
  uint64_t volumeIntervals = 0;  // ray-volume(-chunk) intervals integrated, over all pixels
  uint64_t evaluations = 0;      // integrand evaluations, over all pixels
  uint64_t volumes = 0;          // lit volumes (flux > 0 at some vertex)
  uint64_t chunks = 0;           // BVH primitives (volumes cut along s)
  double setupSeconds = 0.0;     // of `seconds`: building the volumes and the BVH
};

struct ReferenceResult {
  ImageRgb image;  // camera width x height, row 0 at the top, linear radiance RGB
  ReferenceStats stats;
};

// Renders the whole image. Bit-identical for any thread count (each pixel is computed
// independently; nothing is accumulated across pixels).
ReferenceResult renderReference(const Scene& scene, const ReferenceOptions& options = {});

// The same model for one pixel (column i, row j), split into its terms.
struct RadianceTerms {
  Rgb shafts{};   // in-scattered sunlight
  Rgb ambient{};  // b A (1 - e^{-cL}) / c
  Rgb surface{};  // I_Q e^{-cL}, 0 unless the ray reaches the surface within max_distance
  Rgb receivers{};  // a receiver's (the floor's, an object's) radiance e^{-cL} where the ray ends on it: sunlight + ambient
  double rayLength = 0.0;      // L
  double errorEstimate = 0.0;  // estimated relative error of `shafts`
};
RadianceTerms referencePixel(const Scene& scene, uint32_t i, uint32_t j, double relTol = 1e-6);

// Power through the horizontal plane z = -depth, summed over all volumes, for the flux
// conservation test. For every volume the plane is parametrised by the barycentric coordinate w
// of the ray that crosses it, p(w) = x(w, s*(w)) with s*(w) the ray's crossing. The plane power is
// the integral over w of E_perp(p) |t_hat . z| |det dp/dw| with E_perp from the integrator's own
// light-field code (f / D_eff, attenuation) and the plane Jacobian |det dp/dw| by central finite
// differences of the position map: the two agree with the transmitted power only if D (the
// cross-section factor) is right. Only rays with 0 <= s* <= s_max count.
struct FluxOptions {
  uint32_t subdivisions = 12;  // the w simplex of every volume is cut into subdivisions^2 triangles
                               // with a 7-point degree-5 rule on each
  double focusFactor = 10.0;   // a ray counts as "near a focus" where D < focusFactor * eps
};
struct FluxReport {
  Rgb planePower{};         // [W] with the regularised D_eff, as the integrator uses it
  Rgb expectedPower{};      // [W] sum over volumes of the integral of E_sun f exp(-c l_s) dA0
  double regularisationLoss = 0.0;  // 1 - planePower / unregularisedPower (sum over channels)
  Rgb unregularisedPower{};  // [W] the same with D_eff = D (no sun's-disc blur)
  double nearFocusFraction = 0.0;  // fraction of expectedPower (sum over channels) carried by rays
                                   // with D < focusFactor * eps at the plane
  double nearFocusLoss = 0.0;      // the regulariser's loss relative to that near-focus power
  double nearFocusPlanePower = 0.0;     // [W] planePower of those rays (sum over channels)
  double nearFocusExpectedPower = 0.0;  // [W] expectedPower of those rays (sum over channels)
};
FluxReport fluxThroughPlane(const Scene& scene, double depth, const FluxOptions& options = {});

}  // namespace lightshafts
