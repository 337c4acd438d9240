// The extreme scenes of issue 4 (docs/accuracy.md, "Extremes"), shared by the GPU test
// (tests/gpu/extremes_test.cpp) and the CPU reference test (tests/unit/extremes_reference_test.cpp),
// so both methods are pushed through exactly the same cases.
//
// Every flat-water case has the independent closed form (closed_form.h) as its oracle. Each case
// names the naive formula it is built to catch: an implementation using that formula fails the
// case's bounds (a NaN/Inf, a black image where light is expected, or a pixel error far above the
// bounds the tests assert).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lightshafts/scene.h"

namespace lightshafts::testing {

struct ExtremeCase {
  std::string name;
  std::string naive;  // the naive formula / shortcut the case catches
  // Builds the scene at the given image size (odd sizes keep a pixel centre on the optical axis).
  std::function<Scene(uint32_t width, uint32_t height)> scene;
  bool expectBlack = false;  // no light at all: every pixel must be exactly 0
  double threshold = 0.01;   // pixels compared: those above this fraction of the maximum
};

// The flat-water extreme cases (closed form applies).
const std::vector<ExtremeCase>& flatExtremeCases();

// A flat-water scene of the extremes suite: 400 m patch centred at the origin (so everything
// within max_distance of an eye near the origin is lit), grid 9 (cells of 50 m: the eye sits inside,
// on the faces and on the edges of volumes), sun at `zenithDeg`, azimuth 0 (light travels toward -x),
// clear water, HG g = 0.9, no ambient or sky.
Scene flatExtremeScene(uint32_t width, uint32_t height, double zenithDeg);

// The unit refracted sun direction (travel direction, t_z < 0) for flat water, computed here in
// double from Snell's law so that cameras can be aimed exactly along it.
Vec3 flatRefractedSun(double zenithDeg, double azimuthDeg, double ior);

// Wavy scene with short steep waves (caustic foci a metre or two down, inverted cross-sections
// below them) and facets facing away from a low sun when `sunZenithDeg` is large.
Scene steepWaveScene(uint32_t width, uint32_t height, uint32_t resolution, double sunZenithDeg);

}  // namespace lightshafts::testing
