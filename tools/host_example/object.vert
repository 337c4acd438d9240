#version 460
// Host example: the host's own opaque object (a box, or a wall facing the camera), drawn with its
// own pipeline and depth buffer before the shafts. 36 box vertices (or 6 wall vertices) are
// generated from gl_VertexIndex; the push constants carry the view-projection and the placement.
layout(push_constant) uniform Push {
  mat4 viewProj;
  vec4 centre;    // xyz centre [m]; w = 1 box, 0 wall (a quad spanned by axisU/axisV)
  vec4 axisU;     // box: half extents [m]; wall: half-extent vector [m]
  vec4 axisV;     // wall: half-extent vector [m]
  vec4 colour;    // rgb: the object's own (unlit) radiance
} pc;

layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec3 vWorld;  // object_lit.frag: the distance to the eye

const int kFaces[6][4] = int[6][4](int[4](1, 5, 7, 3), int[4](4, 0, 2, 6), int[4](2, 3, 7, 6),
                                   int[4](4, 5, 1, 0), int[4](5, 4, 6, 7), int[4](0, 1, 3, 2));
const int kTri[6] = int[6](0, 1, 2, 0, 2, 3);

void main() {
  vec3 p;
  if (pc.centre.w > 0.5) {
    int face = gl_VertexIndex / 6, corner = kFaces[face][kTri[gl_VertexIndex % 6]];
    vec3 s = vec3((corner & 1) != 0 ? 1.0 : -1.0, (corner & 2) != 0 ? 1.0 : -1.0, (corner & 4) != 0 ? 1.0 : -1.0);
    p = pc.centre.xyz + s * pc.axisU.xyz;
    vNormal = vec3(0.0);
    vNormal[face / 2] = (face % 2 == 0) ? 1.0 : -1.0;
  } else {
    const vec2 q[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
    vec2 c = q[gl_VertexIndex % 6];
    p = pc.centre.xyz + c.x * pc.axisU.xyz + c.y * pc.axisV.xyz;
    vNormal = normalize(cross(pc.axisU.xyz, pc.axisV.xyz));
  }
  vWorld = p;
  gl_Position = pc.viewProj * vec4(p, 1.0);
}
