#version 460
// Host example: the object's own radiance, a little brighter on faces turned up toward the light.
layout(push_constant) uniform Push {
  mat4 viewProj;
  vec4 centre;
  vec4 axisU;
  vec4 axisV;
  vec4 colour;
} pc;
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec3 vWorld;  // unused here (object_lit.frag's)
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(pc.colour.rgb * (0.6 + 0.4 * max(vNormal.z, 0.0)), 1.0); }
