#version 460
// The row step's refinement (render.shafts_row_tolerance; docs/architecture.md, "The row step").
// The shafts were drawn at every k-th row (kBindingShaftRows). Between two drawn rows i0 and i1 the
// composite interpolates linearly; its error there is about an eighth of the light's second
// difference down the column, which the drawn rows themselves give: at i0 (rows i0 - 1, i0, i1)
// and at i1 (rows i0, i1, i1 + 1). Where the larger of the two (times w (w - 1) / 2 for the rows
// that extrapolate beyond the first or the last drawn row), over this column and its two
// neighbours (a thin shaft that leans moves between columns), exceeds the tolerance times the
// light of the two drawn rows, the pixel is marked: the refining draw shades it at its own row
// and the composite does not interpolate it. The light is the sum of the three channels.
//
// Stage 0 (one invocation per four pixels of a row): the pixels' marks, as the image and as stencil
// bytes, and their kRowTile tiles' (cleared before).
// Stage 1 (one workgroup): the summed-area table of the tiles' marks, for volumes.vert to ask
// whether a triangle's bounding box meets a marked tile.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x = LIGHTSHAFTS_ROW_REFINE_GROUP_SIZE, local_size_y = LIGHTSHAFTS_ROW_REFINE_GROUP_SIZE) in;
layout(constant_id = kSpecRowRefineStage) const uint kStage = 0u;
layout(set = 0, binding = kBindingShaftRows) uniform sampler2D shaftRows;
layout(set = 0, binding = kBindingRowFlags, r32f) uniform writeonly image2D rowFlags;
layout(std430, set = 0, binding = kBindingRowTiles) buffer RowTiles { uint tiles[]; };
layout(std430, set = 0, binding = kBindingRowStencil) writeonly buffer RowStencil { uint stencil[]; };

float lightAt(int x, int row) { return dot(texelFetch(shaftRows, ivec2(x, row), 0).rgb, vec3(1.0)); }

// The light's second difference at the interval's ends in column x: at i0 (rows i0 - 1, i0, i1)
// and at i1 (rows i0, i1, i1 + 1). Rows beyond the image are the nearest one, so at the first and
// the last interval one of the two is the first difference |light(i1) - light(i0)| instead: there
// the curvature is known from one side only, and the rows beyond extrapolate, so the estimate is
// deliberately the larger (taking the interior difference alone there raised choppy water's error
// at 160 x 120, k = 4, from 0.80 to 1.22 %: its caustics near the sun run into the top rows).
// renderer.cpp's rowStepFor refines only with 3 drawn rows or more.
float curvature(int x, int i0, int rows) {
  float a = lightAt(x, max(i0 - 1, 0)), b = lightAt(x, i0), c = lightAt(x, min(i0 + 1, rows - 1)), d = lightAt(x, min(i0 + 2, rows - 1));
  return max(abs(a - 2.0 * b + c), abs(b - 2.0 * c + d));
}

void main() {
  const uint tilesX = frame.rowTilesX, tilesY = frame.rowTilesY;
  if (kStage == 1u) {
    // The table T[(j) (tilesX + 1) + i] = marked tiles in [0, i) x [0, j): rows first, then columns.
    const uint t = gl_LocalInvocationIndex, threads = gl_WorkGroupSize.x * gl_WorkGroupSize.y, w = tilesX + 1u;
    const uint sat = tilesX * tilesY;
    for (uint i = t; i <= tilesX; i += threads) tiles[sat + i] = 0u;
    for (uint j = t; j < tilesY; j += threads) {
      uint run = 0u;
      tiles[sat + (j + 1u) * w] = 0u;
      for (uint i = 0u; i < tilesX; ++i) {
        run += tiles[j * tilesX + i];
        tiles[sat + (j + 1u) * w + i + 1u] = run;
      }
    }
    memoryBarrierBuffer();
    barrier();
    for (uint i = t; i < tilesX; i += threads)
      for (uint j = 2u; j <= tilesY; ++j) tiles[sat + j * w + i + 1u] += tiles[sat + (j - 1u) * w + i + 1u];
    return;
  }
  // Four pixels of a row per invocation: their marks are one word of the stencil bytes.
  const ivec2 size = ivec2(frame.viewport);
  const int y = int(gl_GlobalInvocationID.y), words = (size.x + 3) / 4, word = int(gl_GlobalInvocationID.x);
  if (word >= words || y >= size.y) return;
  // The composite's interval (composite.frag, interpolatedShafts).
  const float k = float(frame.shaftsRowStep);
  const int rows = textureSize(shaftRows, 0).y;
  const float fy = (float(y) + 0.5) / k - 0.5;
  const int i0 = clamp(int(floor(fy)), 0, max(rows - 2, 0));
  // For a quadratic the linear interpolation at w (0 and 1 at the drawn rows) errs by
  // w (1 - w) / 2 times the second difference: at most 1/8 between the rows (taken for all of them),
  // more for the rows above the first and below the last drawn row, which extrapolate.
  const float w = fy - float(i0), scale = w >= 0.0 && w <= 1.0 ? 0.125 : 0.5 * abs(w * (w - 1.0));
  uint bytes = 0u;
  for (int b = 0; b < 4; ++b) {
    const int x = 4 * word + b;
    if (x >= size.x) break;
    float e = curvature(x, i0, rows);
    if (x > 0) e = max(e, curvature(x - 1, i0, rows));
    if (x + 1 < size.x) e = max(e, curvature(x + 1, i0, rows));
    e *= scale;
    const float light = max(lightAt(x, i0), lightAt(x, min(i0 + 1, rows - 1)));
    const bool marked = e > frame.rowTolerance * light;
    imageStore(rowFlags, ivec2(x, y), vec4(marked ? 1.0 : 0.0));
    if (marked) {
      bytes |= 1u << (8 * b);
      tiles[uint(y / int(kRowTile)) * tilesX + uint(x / int(kRowTile))] = 1u;
    }
  }
  stencil[uint(y * words + word)] = bytes;
}
