// Level of detail of a wavy surface grid (render.level_of_detail = auto, render.lod_pixels): a
// restricted quadtree over the grid's cells, chosen on the CPU for the view, whose leaves become
// the illumination volumes the frame draws (docs/architecture.md, "Level of detail").
//
// - A block of 2^L x 2^L cells becomes one coarse cell where its side, seen from the nearest point
//   of the block's column of light (the footprint swept down along flat water's refraction vector,
//   widened by the waves' height), projects to at most `maxCellPixels` pixels, times
//   e^{min(attenuation d, kMaxLodGrowth)} (render.lod_attenuation), d the excess path of the
//   block's light: it reaches the eye at most e^{-c d} as bright as the light at the eye's own
//   depth (d = the distance from the eye to the block's surface, less the eye's depth over |t_z|;
//   0 for an eye above the water).
// - Restricted: leaves that share an edge differ by at most one level.
// - Crack-free: a coarse leaf whose neighbour across an edge is finer is fanned around its centre
//   vertex, with that edge's midpoint (the neighbour's corner) as a vertex; a leaf without finer
//   neighbours is two triangles, like a cell of the grid. Every vertex is a grid vertex.
// - Flux-conserving: the GPU scales each coarse block's flux so that the power entering it equals
//   the power entering its cells at full detail (shaders/lod_flux.comp).
#pragma once

#include <cstdint>
#include <vector>

#include "interface.h"
#include "lightshafts/scene.h"

namespace lightshafts::lod {

// The largest growth of the pixel budget with the attenuation: e^4, about 55x.
constexpr double kMaxLodGrowth = 4.0;

struct GridLodInput {
  uint32_t n = 2;               // vertices per side
  double size = 1.0;            // the patch's side [m]
  double centerX = 0.0, centerY = 0.0;
  double maxWaveHeight = 0.0;   // sum of |A_k| [m]
  Vec3 eye{0, 0, -1};
  Vec3 refraction{0, 0, -1};    // flat water's refraction vector (unit, downward)
  double pixelsPerRadian = 1.0; // image height / (2 tan(fov_y / 2))
  double maxCellPixels = 0.0;   // render.lod_pixels: 0 keeps every cell
  double attenuation = 0.0;     // [1/m] render.lod_attenuation x the least extinction coefficient
};

struct GridLod {
  std::vector<gpu::LodBlockGpu> blocks;    // the coarse blocks (level >= 1)
  std::vector<gpu::LodVolumeGpu> volumes;  // the triangles drawn, block by block in row-major order
  uint32_t maxLevel = 0;
  bool empty() const { return volumes.empty(); }  // nothing coarsened: draw the grid as it is
};

// The leaves and their triangles for this view; empty when every leaf is a single cell.
GridLod buildGridLod(const GridLodInput& in);

// The level (log2 of the side in cells) of every cell's leaf, row-major over (n-1)^2 cells, as
// buildGridLod chose them (for tests: restriction and coverage).
std::vector<uint8_t> gridLodLevels(const GridLodInput& in);

}  // namespace lightshafts::lod
