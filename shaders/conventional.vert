#version 460
// Conventional method (Iwasaki et al. 2002), vertex stage: the CPU-built screen triangles of the
// projected tetrahedra arrive as clip positions and per-vertex radiance (ConventionalVertexGpu).
layout(location = 0) in vec4 inClip;
layout(location = 1) in vec4 inColor;
layout(location = 0) noperspective out vec3 vColor;

void main() {
  gl_Position = inClip;
  vColor = inColor.rgb;
}
