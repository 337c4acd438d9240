#version 460
// Conventional method, fragment stage: the radiance interpolated linearly in screen space over the
// triangle (Gouraud), added to the target. Nothing else is computed per fragment.
layout(location = 0) noperspective in vec3 vColor;
layout(location = 0) out vec4 outColor;

void main() { outColor = vec4(vColor, 0.0); }
