#version 450
// The viewer's tone map: the same curve as the tools' PNG output (tools/common/image_io.cpp,
// tonemap()): x = radiance * exposure, extended Reinhard x (1 + x / W^2) / (1 + x) with W = 4,
// clamped to 1, then the sRGB curve (by the swapchain's _SRGB format, or here for a UNORM one).
layout(set = 0, binding = 0) uniform sampler2D radiance;  // RGBA32F, the renderer's colour target

layout(push_constant) uniform Push {
  vec2 scale;        // render size / swapchain size (nearest-neighbour upscale)
  float exposure;
  uint encodeSrgb;   // 1: the swapchain format is UNORM, apply the sRGB curve here
} pc;

layout(location = 0) out vec4 outColor;

const float kWhite = 4.0;

float srgb(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }

float map(float v) {
  float x = v * pc.exposure;
  if (isnan(x) || x < 0.0) x = 0.0;  // std::max(0.0, NaN) is 0 in the CPU version too
  if (isinf(x)) x = kWhite;
  return min(x * (1.0 + x / (kWhite * kWhite)) / (1.0 + x), 1.0);
}

void main() {
  const ivec2 size = textureSize(radiance, 0);
  const ivec2 p = min(ivec2(gl_FragCoord.xy * pc.scale), size - 1);
  const vec3 l = texelFetch(radiance, p, 0).rgb;
  vec3 m = vec3(map(l.r), map(l.g), map(l.b));
  if (pc.encodeSrgb != 0u) m = vec3(srgb(m.r), srgb(m.g), srgb(m.b));
  outColor = vec4(m, 1.0);
}
