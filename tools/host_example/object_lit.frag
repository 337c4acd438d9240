#version 460
// Host example: the host's own lighting of its box by the refracted sunlight, from the renderer's
// irradiance output (renderer.h: FrameInputs::irradiance): (albedo / pi) E max(0, -n.t) e^{-c L},
// E the beams' irradiance at this pixel's depth, t the refracted sun (OccluderProjection::direction),
// L the distance to the eye. Drawn after the shafts over the box's own pixels (depth test LEQUAL),
// added to them.
layout(push_constant) uniform Push {
  mat4 viewProj;
  vec4 centre;
  vec4 axisU;
  vec4 axisV;   // xyz: the refracted sun direction t
  vec4 colour;  // rgb: albedo / pi
} pc;
// The water's extinction (rgb) and the eye, fixed for the scene.
layout(constant_id = 0) const float kExtinctionR = 0.0;
layout(constant_id = 1) const float kExtinctionG = 0.0;
layout(constant_id = 2) const float kExtinctionB = 0.0;
layout(constant_id = 3) const float kEyeX = 0.0;
layout(constant_id = 4) const float kEyeY = 0.0;
layout(constant_id = 5) const float kEyeZ = 0.0;
layout(set = 0, binding = 0) uniform sampler2D uIrradiance;
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec3 vWorld;
layout(location = 0) out vec4 outColor;
void main() {
  vec3 E = texelFetch(uIrradiance, ivec2(gl_FragCoord.xy), 0).rgb;
  float facing = max(0.0, -dot(vNormal, pc.axisV.xyz));
  float L = length(vWorld - vec3(kEyeX, kEyeY, kEyeZ));
  outColor = vec4(pc.colour.rgb * E * facing * exp(-vec3(kExtinctionR, kExtinctionG, kExtinctionB) * L), 0.0);
}
