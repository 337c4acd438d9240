// Host occluders (renderer.h: OccluderDepth): the host's geometry rendered into a depth map along
// flat water's refracted sun (an orthographic light-space projection, frame.occluderWorldToClip).
// A point is in their shadow where its light-space depth exceeds the map's by frame.occluderBias.
// Include after objects.glsl (it adds to the same shadow list).
#ifndef LIGHTSHAFTS_OCCLUDERS_GLSL
#define LIGHTSHAFTS_OCCLUDERS_GLSL

layout(constant_id = kSpecHasOccluders) const bool kHasOccluders = false;
layout(set = 0, binding = kBindingOccluders) uniform sampler2D uOccluders;

layout(std430, set = 0, binding = kBindingOccluderTiles) readonly buffer OccluderTiles { float occluderTileMin[]; };

// Steps of a segment's walk: over the tiles (kOccluderTile texels a side), and over the texels of
// one tile the segment may pass behind an occluder in; beyond them the rest counts as lit. On waves
// a fragment's segment lies in one piece of one volume, whose light-space footprint is about one
// grid cell (tens of texels at the suggested size); on flat water the level of detail draws the
// patch as a few volumes and a segment may cross the whole map (2048 texels, 128 tiles).
// A segment crosses at most 2 x 128 tiles of a 2048-texel map and 2 x 16 texels of a tile: these
// budgets cover maps up to 8192 texels a side (docs/embedding.md).
const int kMaxOccluderTileSteps = 1024;
const int kMaxOccluderTexelSteps = 64;  // per tile

// x in map texels (xy) and light-space depth (z).
vec3 occluderCoords(vec3 x) {
  vec4 c = frame.occluderWorldToClip * vec4(x, 1.0);
  return vec3((c.xy * 0.5 + 0.5) * frame.occluderTexels, c.z);
}

bool occluded(vec3 x) {
  if (!kHasOccluders) return false;
  vec3 q = occluderCoords(x);
  if (!(q.x >= 0.0 && q.y >= 0.0 && q.x < frame.occluderTexels.x && q.y < frame.occluderTexels.y)) return false;
  return q.z > texelFetch(uOccluders, ivec2(q.xy), 0).r + frame.occluderBias;
}

// One 2D grid walk (Amanatides-Woo) of A.xy + t D.xy over cells of side `cell` texels, t in
// [t0, t1]: its state, and the step to the next cell.
struct GridWalk {
  ivec2 cell, stepDir;
  vec2 tMax, tDelta;
};

GridWalk startWalk(vec2 a, vec2 d, float t0, float cellSize, ivec2 cells) {
  GridWalk g;
  vec2 p = (a + t0 * d) / cellSize;
  g.cell = clamp(ivec2(floor(p)), ivec2(0), cells - 1);
  g.stepDir = ivec2(d.x > 0.0 ? 1 : -1, d.y > 0.0 ? 1 : -1);
  vec2 dc = d / cellSize;
  g.tDelta = vec2(dc.x != 0.0 ? 1.0 / abs(dc.x) : 3.0e38, dc.y != 0.0 ? 1.0 / abs(dc.y) : 3.0e38);
  vec2 next = vec2(d.x > 0.0 ? float(g.cell.x + 1) - p.x : p.x - float(g.cell.x), d.y > 0.0 ? float(g.cell.y + 1) - p.y : p.y - float(g.cell.y));
  g.tMax = vec2(t0) + next * g.tDelta;
  return g;
}

float walkEnd(GridWalk g, float t1) { return min(min(g.tMax.x, g.tMax.y), t1); }

// false once the walk leaves the grid.
bool walkStep(inout GridWalk g, ivec2 cells) {
  if (g.tMax.x < g.tMax.y) {
    g.cell.x += g.stepDir.x;
    g.tMax.x += g.tDelta.x;
  } else {
    g.cell.y += g.stepDir.y;
    g.tMax.y += g.tDelta.y;
  }
  return all(greaterThanEqual(g.cell, ivec2(0))) && all(lessThan(g.cell, cells));
}

// The occluders' shadow along the segment [la, lb] of e + l d, one interval at a time in increasing
// order (no arrays: lavapipe keeps them in per-lane memory): a walk over the map's tiles along the
// segment's projection; a tile whose least depth (occluder_tiles.comp) lies behind the segment's
// deepest point in it is skipped, the others are walked texel by texel. In a texel the light-space
// depth is affine along the segment and the stored depth constant, so the shadowed part is one
// interval (segment parameter l = mix(la, lb, t)).
struct OccluderWalk {
  vec3 A, D;       // the segment in map texels and depth, t in [0, 1]
  float la, lb, t1;
  GridWalk tile, texel;
  ivec2 tiles;
  float t;         // where the walk is
  float tileEnd;   // the current tile's end (t), when walking its texels
  bool inTile;
  int tileSteps, texelSteps;
};

OccluderWalk startOccluderWalk(vec3 e, vec3 d, float la, float lb) {
  OccluderWalk w;
  w.A = occluderCoords(e + la * d);
  w.D = occluderCoords(e + lb * d) - w.A;
  w.la = la;
  w.lb = lb;
  vec2 size = frame.occluderTexels;
  float t0 = 0.0, t1 = 1.0;  // clip the walk to the map: outside it nothing is occluded
  keepWhere(w.A.x, w.D.x, t0, t1);
  keepWhere(size.x - w.A.x, -w.D.x, t0, t1);
  keepWhere(w.A.y, w.D.y, t0, t1);
  keepWhere(size.y - w.A.y, -w.D.y, t0, t1);
  w.t = t0;
  w.t1 = t0 < t1 ? t1 : t0;  // empty: the walk ends at once
  w.tiles = ivec2(int(frame.occluderTilesX), (int(size.y) + int(kOccluderTile) - 1) / int(kOccluderTile));
  w.tile = startWalk(w.A.xy, w.D.xy, t0, float(kOccluderTile), w.tiles);
  w.inTile = false;
  w.tileEnd = t0;
  w.tileSteps = w.texelSteps = 0;
  return w;
}

// The next shadowed interval [lo, hi] (segment parameters), or false when there is none left.
bool nextOccluderShadow(inout OccluderWalk w, out float lo, out float hi) {
  lo = hi = w.lb;
  ivec2 texels = ivec2(frame.occluderTexels);
  while (w.t < w.t1 && w.tileSteps < kMaxOccluderTileSteps) {
    if (!w.inTile) {  // the next tile the segment may pass behind an occluder in
      ++w.tileSteps;
      float tNext = walkEnd(w.tile, w.t1);
      float deepest = w.A.z + (w.D.z > 0.0 ? tNext : w.t) * w.D.z;  // the segment's deepest point in it
      bool behind = deepest > occluderTileMin[w.tile.cell.y * w.tiles.x + w.tile.cell.x] + frame.occluderBias;
      bool inside = walkStep(w.tile, w.tiles);
      if (!behind) {
        w.t = inside ? tNext : w.t1;
        continue;
      }
      w.inTile = true;
      w.tileEnd = inside ? tNext : w.t1;
      w.texel = startWalk(w.A.xy, w.D.xy, w.t, 1.0, texels);
      w.texelSteps = 0;
    }
    ++w.texelSteps;
    float tNext = min(walkEnd(w.texel, w.tileEnd), w.tileEnd);
    float m = texelFetch(uOccluders, w.texel.cell, 0).r + frame.occluderBias;
    float a = w.t, b = tNext;
    keepWhere(w.A.z - m, w.D.z, a, b);  // A.z + t D.z - m >= 0: behind the stored depth
    bool inside = walkStep(w.texel, texels);
    w.t = tNext;
    if (!inside || !(w.t < w.tileEnd) || w.texelSteps >= kMaxOccluderTexelSteps) {
      w.t = w.tileEnd;
      w.inTile = false;
    }
    if (a < b) {
      lo = mix(w.la, w.lb, a);
      hi = mix(w.la, w.lb, b);
      return true;
    }
  }
  return false;
}

// Adds the occluders' shadow along [la, lb] to the shadow list (with objects present).
void addOccluderShadows(vec3 e, vec3 d, float la, float lb) {
  OccluderWalk w = startOccluderWalk(e, d, la, lb);
  float lo, hi;
  while (nextOccluderShadow(w, lo, hi)) shadowsAdd(lo, hi);
}

#endif  // LIGHTSHAFTS_OCCLUDERS_GLSL
