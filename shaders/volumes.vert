#version 460
// Shafts pass for render.decomposition = "volumes", vertex stage: pulls the hull triangles written
// by hulls.comp; the piece (volume id, s-range) is constant over each triangle. What the fragments
// need of the piece and of the frame is read and prepared here, once per hull vertex, and handed
// down flat (shared/piece_inputs.glsl says why). The shafts pass draws the hulls twice, once per
// class of pieces (passes/shafts_pass.h): the other class's triangles go off screen whole (all three
// vertices share the piece's flags), so the clipper drops them.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
const uint kPhase = 1u;  // volume.glsl's lightAt is not used here
layout(constant_id = kSpecRarePieces) const bool kRarePieces = true;
#include "volume.glsl"
#define LIGHTSHAFTS_PIECE_OUTPUTS
#include "piece_inputs.glsl"

layout(std430, set = 0, binding = kBindingVertices) readonly buffer VertexBuf { HullVertexGpu verts[]; };

void main() {
  HullVertexGpu v = verts[gl_VertexIndex];
  bool rare = (v.flags & (kFlagEyeEntry | kFlagEyeNear | kFlagFolded)) != 0u;
  gl_Position = rare == kRarePieces ? vec4(v.ndc, 0.5, 1.0) : vec4(2.0, 2.0, 0.5, 1.0);
  loadVolume(v.volume);
  vec3 eye = frame.eye;
  // setUpPiece's per-piece terms: the s-length over which the shape stays affine within
  // shape_tolerance, and the cross-section D(s) along the mean beam.
  float spread = max(max(distance(gT0, gT1), distance(gT1, gT2)), distance(gT0, gT2));
  float edge = (length(gE1) + length(gE2) + distance(gE1, gE2)) / 3.0;
  float shapeStep = spread > 0.0 ? frame.shapeTolerance * edge / spread : 1e30;
  vec3 tb = normalize(gT0 + gT1 + gT2), d1 = gT1 - gT0, d2 = gT2 - gT0;
  vec3 dpoly = vec3(dot(cross(gE1, gE2), tb), dot(cross(gE1, d2) + cross(d1, gE2), tb), dot(cross(d1, d2), tb));
  loadMedium();
  pA0 = vec4(gS0 - eye, v.sRange.x);
  pA1 = vec4(gS0 + gE1 - eye, v.sRange.y);
  pA2 = vec4(gS0 + gE2 - eye, gInvC0);
  pT0 = vec4(gT0, gEpsScale);
  pT1 = vec4(gT1, shapeStep);
  pT2 = vec4(gT2, frame.focusTolerance);
  pE1 = vec4(gE1, gHgG);
  pE2 = vec4(gE2, frame.maxDistance);
  pF = vec4(gF, frame.invViewport.y * float(frame.shaftsRowStep));  // the row step's rows are k frame rows apart
  pDpoly = vec4(dpoly, frame.invViewport.x);
  pForward = vec4(frame.forward, frame.tanHalfFovX);
  pRight = vec4(frame.right, frame.tanHalfFovY);
  pUp = vec4(frame.up, frame.floorDepth);
  pSunScatter = vec4(gSunScatter, frame.eye.z);
  pExtinction = gExtinction;
  pFlags = uvec2(v.flags, frame.opaqueZero);
}
