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
// The row step's refining draw (row_refine.comp): only the triangles whose bounding box meets a
// tile with a marked pixel; the others go off screen whole (each of their three vertices finds the
// same box), before any of the piece is read.
layout(constant_id = kSpecRowRefine) const bool kRowRefine = false;
#include "volume.glsl"
#define LIGHTSHAFTS_PIECE_OUTPUTS
#include "piece_inputs.glsl"

layout(std430, set = 0, binding = kBindingVertices) readonly buffer VertexBuf { HullVertexGpu verts[]; };
layout(std430, set = 0, binding = kBindingRowTiles) readonly buffer RowTiles { uint rowTiles[]; };

// Does the triangle of this vertex cover a pixel of a marked tile? Its box in pixels, one pixel
// wider, in tiles; the summed-area table counts the marked tiles in it.
bool meetsMarkedTile() {
  uint first = uint(gl_VertexIndex) - uint(gl_VertexIndex) % 3u;
  vec2 a = verts[first].ndc, b = verts[first + 1u].ndc, c = verts[first + 2u].ndc;
  vec2 lo = (min(min(a, b), c) * 0.5 + 0.5) * frame.viewport - 1.0, hi = (max(max(a, b), c) * 0.5 + 0.5) * frame.viewport + 1.0;
  if (any(greaterThan(lo, frame.viewport)) || any(lessThan(hi, vec2(0.0)))) return false;
  ivec2 tiles = ivec2(frame.rowTilesX, frame.rowTilesY);
  ivec2 t0 = clamp(ivec2(floor(lo / float(kRowTile))), ivec2(0), tiles - 1), t1 = clamp(ivec2(floor(hi / float(kRowTile))), ivec2(0), tiles - 1) + 1;
  uint base = frame.rowTilesX * frame.rowTilesY, w = frame.rowTilesX + 1u;
  uint marked = rowTiles[base + uint(t1.y) * w + uint(t1.x)] - rowTiles[base + uint(t0.y) * w + uint(t1.x)] -
                rowTiles[base + uint(t1.y) * w + uint(t0.x)] + rowTiles[base + uint(t0.y) * w + uint(t0.x)];
  return marked > 0u;
}

void main() {
  HullVertexGpu v = verts[gl_VertexIndex];
  bool rare = (v.flags & (kFlagEyeEntry | kFlagEyeNear | kFlagFolded)) != 0u;
  gl_Position = rare == kRarePieces ? vec4(v.ndc, 0.5, 1.0) : vec4(2.0, 2.0, 0.5, 1.0);
  if (kRowRefine && rare == kRarePieces && !meetsMarkedTile()) {
    gl_Position = vec4(2.0, 2.0, 0.5, 1.0);
    return;
  }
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
  // The row step's rows are k frame rows apart; the refining draw's are the frame's own.
  pF = vec4(gF, frame.invViewport.y * (kRowRefine ? 1.0 : float(frame.shaftsRowStep)));
  pDpoly = vec4(dpoly, frame.invViewport.x);
  pForward = vec4(frame.forward, frame.tanHalfFovX);
  pRight = vec4(frame.right, frame.tanHalfFovY);
  pUp = vec4(frame.up, frame.floorDepth);
  pSunScatter = vec4(gSunScatter, frame.eye.z);
  pExtinction = gExtinction;
  pFlags = uvec2(v.flags, frame.opaqueZero);
}
