// The host's depth buffer (renderer.h: DepthTarget), read by the fragment passes that must stop
// the view ray at the scene's opaque geometry. Include after common.glsl.
#ifndef LIGHTSHAFTS_DEPTH_GLSL
#define LIGHTSHAFTS_DEPTH_GLSL

layout(constant_id = kSpecHasDepth) const bool kHasDepth = false;
layout(set = 0, binding = kBindingDepth) uniform sampler2D uHostDepth;

// View depth z (along the camera's forward axis, metres) of the host's geometry at this pixel, or
// a huge value where the host drew nothing (depth at its clear value) or no depth is bound.
// Host depth d = a + b / z (a = frame.depthA, b = frame.depthB), frame.hostDepth = 1 standard
// (clear value 1), 2 reversed (clear value 0).
float hostViewDepth(vec2 fragCoord) {
  if (!kHasDepth) return 3.0e38;
  float d = texelFetch(uHostDepth, ivec2(fragCoord), 0).r;
  bool reversed = frame.hostDepth == 2u;
  if (reversed ? !(d > 0.0) : !(d < 1.0)) return 3.0e38;
  float z = frame.depthB / (d - frame.depthA);
  return z > 0.0 ? z : 3.0e38;
}

#endif
