#include "lod/surface_lod.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace lightshafts::lod {

namespace {

// The grid's leaves as a level per cell (row-major over cells x cells).
class LevelMap {
 public:
  explicit LevelMap(const GridLodInput& in) : in_(in), cells_(in.n - 1), level_(size_t(cells_) * cells_, 0) {
    step_ = in.size / double(cells_);
    const Vec3& t = in.refraction;
    tz_ = std::max(std::abs(t[2]), 1e-3);
    // The eye seen along t on the plane z = 0, and how far the waves' heights move a column.
    eye0x_ = in.eye[0] - in.eye[2] / t[2] * t[0];
    eye0y_ = in.eye[1] - in.eye[2] / t[2] * t[1];
    margin_ = in.maxWaveHeight * std::hypot(t[0], t[1]) / tz_;
  }

  uint32_t cells() const { return cells_; }
  uint8_t at(uint32_t i, uint32_t j) const { return level_[size_t(j) * cells_ + i]; }
  const std::vector<uint8_t>& levels() const { return level_; }

  void choose() {
    uint32_t root = 1;
    while (root < cells_) root *= 2;
    split(0, 0, root);
  }

  // Restriction: split every leaf with a neighbour more than one level finer, until none is left.
  void balance() {
    for (bool changed = true; changed;) {
      changed = false;
      for (uint32_t j = 0; j < cells_; ++j)
        for (uint32_t i = 0; i < cells_; ++i) {
          const uint8_t L = at(i, j);
          const uint32_t s = 1u << L;
          if (L < 2 || i % s != 0 || j % s != 0) continue;  // not a leaf's origin, or cannot be too coarse
          if (finestNeighbour(i, j, s) + 1 < L) {
            fill(i, j, s, uint8_t(L - 1));
            changed = true;
          }
        }
    }
  }

 private:
  // The horizontal offset (dx, dy >= 0) from the point (px, py) to block [i0, i0+s) x [j0, j0+s)'s
  // footprint on z = 0, widened by `margin` on every side.
  void footprintOffset(uint32_t i0, uint32_t j0, uint32_t s, double margin, double px, double py, double& dx, double& dy) const {
    const double x0 = in_.centerX - 0.5 * in_.size + i0 * step_ - margin, x1 = x0 + s * step_ + 2 * margin;
    const double y0 = in_.centerY - 0.5 * in_.size + j0 * step_ - margin, y1 = y0 + s * step_ + 2 * margin;
    dx = std::max({x0 - px, 0.0, px - x1});
    dy = std::max({y0 - py, 0.0, py - y1});
  }

  // A lower bound on the distance from the eye to the light below block [i0, i0+s) x [j0, j0+s):
  // its footprint swept down along t (|e - (p + s t)| >= |e0 - p| |t_z| for horizontal e0 - p).
  double distance(uint32_t i0, uint32_t j0, uint32_t s) const {
    double dx, dy;
    footprintOffset(i0, j0, s, margin_, eye0x_, eye0y_, dx, dy);
    double d = std::hypot(dx, dy) * tz_;
    if (in_.eye[2] > in_.maxWaveHeight) d = std::max(d, in_.eye[2] - in_.maxWaveHeight);  // the eye above the water
    return d;
  }

  // The light's excess path d: the light of the block's column reaches the eye at most e^{-c d} as
  // bright as the light at the eye's own depth. A point y on a beam from the surface point p has run
  // s = |y - p| in the water, and |y - e| >= |p - e| - s, so its light, e^{-c (s + |y - e|)}
  // relative to e^{-c s_e} at the eye's depth (s_e = depth / |t_z|, flat water's beam), is at most
  // e^{-c (|p - e| - s_e)}: d = min over the block's surface points (within the waves' height) of
  // |p - e|, less s_e. The light just below the surface is brightest: an eye above the troughs may
  // see it through as little water as it likes (d = 0).
  double excessPath(uint32_t i0, uint32_t j0, uint32_t s) const {
    if (in_.eye[2] > -in_.maxWaveHeight) return 0.0;
    double dx, dy;
    footprintOffset(i0, j0, s, 0.0, in_.eye[0], in_.eye[1], dx, dy);
    const double dz = -in_.maxWaveHeight - in_.eye[2];
    return std::max(std::sqrt(dx * dx + dy * dy + dz * dz) - (-in_.eye[2]) / tz_, 0.0);
  }

  void split(uint32_t i0, uint32_t j0, uint32_t s) {
    if (i0 >= cells_ || j0 >= cells_) return;
    const bool inside = i0 + s <= cells_ && j0 + s <= cells_;
    const double d = inside ? distance(i0, j0, s) : 0.0;
    const double excess = inside && in_.attenuation > 0.0 ? excessPath(i0, j0, s) : 0.0;
    const double budget = in_.maxCellPixels * std::exp(std::min(in_.attenuation * excess, kMaxLodGrowth));
    if (s == 1 || (inside && s * step_ * in_.pixelsPerRadian <= budget * d)) {
      fill(i0, j0, s, uint8_t(std::countr_zero(s)));
      return;
    }
    const uint32_t h = s / 2;
    split(i0, j0, h);
    split(i0 + h, j0, h);
    split(i0, j0 + h, h);
    split(i0 + h, j0 + h, h);
  }

  void fill(uint32_t i0, uint32_t j0, uint32_t s, uint8_t L) {
    for (uint32_t j = j0; j < j0 + s; ++j) std::fill_n(level_.begin() + size_t(j) * cells_ + i0, s, L);
  }

  // The finest level among the cells that share an edge with the block.
  uint8_t finestNeighbour(uint32_t i0, uint32_t j0, uint32_t s) const {
    uint8_t m = 255;
    for (uint32_t k = 0; k < s; ++k) {
      if (j0 > 0) m = std::min(m, at(i0 + k, j0 - 1));
      if (j0 + s < cells_) m = std::min(m, at(i0 + k, j0 + s));
      if (i0 > 0) m = std::min(m, at(i0 - 1, j0 + k));
      if (i0 + s < cells_) m = std::min(m, at(i0 + s, j0 + k));
    }
    return m;
  }

  const GridLodInput& in_;
  uint32_t cells_;
  std::vector<uint8_t> level_;
  double step_, tz_, eye0x_, eye0y_, margin_;
};

// The triangles of leaf (i0, j0, s) at level L (see surface_lod.h), appended to `out`.
void triangulate(const LevelMap& map, uint32_t n, uint32_t i0, uint32_t j0, uint32_t s, uint32_t block,
                 std::vector<gpu::LodVolumeGpu>& out) {
  const uint32_t cells = map.cells(), L = uint32_t(std::countr_zero(s)), h = s / 2;
  auto v = [n](uint32_t i, uint32_t j) { return j * n + i; };
  const uint32_t a = v(i0, j0), b = v(i0 + s, j0), c = v(i0 + s, j0 + s), d = v(i0, j0 + s);
  // Edges a-b (bottom), b-c (right), c-d (top), d-a (left): a midpoint where the neighbour is finer.
  const bool mid[4] = {L > 0 && j0 > 0 && map.at(i0 + h, j0 - 1) < L, L > 0 && i0 + s < cells && map.at(i0 + s, j0 + h) < L,
                       L > 0 && j0 + s < cells && map.at(i0 + h, j0 + s) < L, L > 0 && i0 > 0 && map.at(i0 - 1, j0 + h) < L};
  if (!(mid[0] || mid[1] || mid[2] || mid[3])) {  // two triangles, the grid's diagonal a-c
    out.push_back({a, b, c, block});
    out.push_back({a, d, c, block});
    return;
  }
  const uint32_t centre = v(i0 + h, j0 + h);
  const uint32_t corner[5] = {a, b, c, d, a};
  const uint32_t middle[4] = {v(i0 + h, j0), v(i0 + s, j0 + h), v(i0 + h, j0 + s), v(i0, j0 + h)};
  for (int e = 0; e < 4; ++e) {
    if (mid[e]) {
      out.push_back({centre, corner[e], middle[e], block});
      out.push_back({centre, middle[e], corner[e + 1], block});
    } else {
      out.push_back({centre, corner[e], corner[e + 1], block});
    }
  }
}

}  // namespace

std::vector<uint8_t> gridLodLevels(const GridLodInput& in) {
  LevelMap map(in);
  map.choose();
  map.balance();
  return map.levels();
}

GridLod buildGridLod(const GridLodInput& in) {
  GridLod out;
  if (in.n < 3 || !(in.maxCellPixels > 0.0)) return out;
  LevelMap map(in);
  map.choose();
  map.balance();
  const uint32_t cells = map.cells();
  for (uint32_t j = 0; j < cells; ++j)
    for (uint32_t i = 0; i < cells; ++i) out.maxLevel = std::max<uint32_t>(out.maxLevel, map.at(i, j));
  if (out.maxLevel == 0) return out;
  out.volumes.reserve(size_t(cells) * cells / 2);
  for (uint32_t j = 0; j < cells; ++j)
    for (uint32_t i = 0; i < cells; ++i) {
      const uint32_t s = 1u << map.at(i, j);
      if (i % s != 0 || j % s != 0) continue;  // inside a leaf that starts elsewhere
      const uint32_t block = s > 1 ? uint32_t(out.blocks.size()) : gpu::kLodFineVolume;
      const uint32_t first = uint32_t(out.volumes.size());
      triangulate(map, in.n, i, j, s, block, out.volumes);
      if (s > 1) out.blocks.push_back({i | (j << 16), s, first, uint32_t(out.volumes.size()) - first});
    }
  return out;
}

}  // namespace lightshafts::lod
