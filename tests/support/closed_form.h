// lightshafts test support: an independent closed form of the flat-water model.
//
// This is the oracle the GPU tests check the renderer against, so it deliberately shares no maths
// with the engine: it reads only the data types of scene.h and image.h and re-derives the camera
// rays, the sun direction, Snell's law, Fresnel and the phase functions itself, in double
// precision, from docs/conventions.md ("Flat-water closed form").
#pragma once

#include <cstddef>  // image.h uses size_t without including it
#include <cstdint>

#include "lightshafts/image.h"
#include "lightshafts/scene.h"

namespace lightshafts::testing {

// The three terms of a pixel's radiance [W m^-2 sr^-1 per channel], and where its ray ran.
struct ClosedFormTerms {
  Rgb shafts{};   // in-scattered sunlight over the lit part of the ray
  Rgb ambient{};  // b A (1 - e^{-cL}) / c
  Rgb surface{};  // I_Q e^{-cL}; 0 unless the ray meets the surface within max_distance
  Rgb floor{};    // where the ray ends on scene.floor: (albedo/pi) E T cos(zenith) e^{-c (D/cos_t + L)} where
                  // lit through the patch, plus albedo b A / c e^{-cL}
  Rgb total() const;

  // Diagnostics (distances from the eye along the view ray, metres). `rayLength` is L, the
  // distance to the ray's end (surface, floor or max_distance). The shafts come from [litBegin, litEnd],
  // the part of [0, L] lit through the surface patch and within the attenuation cut-off; it is
  // empty (litBegin == litEnd == 0) when no point of the ray is lit or the sun is down.
  double rayLength = 0.0;
  double litBegin = 0.0;
  double litEnd = 0.0;
};

// Closed form for pixel (column i, row j) of a FLAT-water scene. Preconditions (throw
// std::invalid_argument): scene.surface.waves is empty, the eye is under water (position z < 0),
// the camera basis is well defined (look_at != position, up not parallel to the view direction),
// width and height > 0. Throws std::out_of_range if i >= width or j >= height.
ClosedFormTerms flatWaterPixel(const Scene& scene, uint32_t i, uint32_t j);

// The unit direction through the centre of pixel (i, j) of `cam` (docs/conventions.md, "Camera").
Vec3 viewDirection(const Camera& cam, uint32_t i, uint32_t j);

// Distance along pixel (i, j)'s ray (through its centre) per metre of view depth: |d| for the ray
// d = f + q_x r + q_y u scaled to a unit forward component. A host surface at view depth z ends the
// ray at z * this (docs/conventions.md, "Host geometry").
double rayLengthPerViewDepth(const Scene& scene, uint32_t i, uint32_t j);

// The whole image (camera width x height), total radiance per pixel, same preconditions.
ImageRgb flatWaterImage(const Scene& scene);

// phi(x) = (1 - e^-x) / x, phi(0) = 1, accurate to a few ulp everywhere (series near 0, expm1
// elsewhere). phi(x) ~ 1/x for large x. For x below about -709 the true value exceeds the double
// range and the result is +inf (never NaN); the closed form only ever calls phi with x >= 0,
// factoring out the smaller exponent instead.
double phi(double x);

}  // namespace lightshafts::testing
