// The conventional method, prepared on the CPU each frame (see conventional_pass.h).
//
// Geometry. Ray k of the grid (vertex S_k, refraction vector t_k) is cut at s_j = j s_max,k / K,
// j = 0..K, s_max,k = min(ln(1e6) / c_min, |S_k - e| + max_distance) (docs/conventions.md,
// "Truncation", per vertex so that neighbouring volumes cut their shared rays at the same points).
// A volume (a < b < c) between levels j and j+1 is the slab T_a T_b T_c B_a B_b B_c, split into the
// tetrahedra (T0 T1 T2 B2), (T0 T1 B1 B2), (T0 B0 B1 B2): the same diagonal rule as
// shaders/decompose.comp, so neighbouring slabs share their side faces exactly and the tetrahedra
// tile the union of the volumes without gaps or overlaps.
//
// Radiance. At every tetrahedron vertex x = x(w, s) the scattered intensity per unit length toward
// the eye is g(x) = beta(theta) E_perp(x) exp(-c |x - e|) (the light field of the volume, exact at
// the point: flux ratio D_eff, Fresnel flux, phase angle of the view ray through x, attenuation
// along the beam and to the eye). Projected tetrahedra (Shirley & Tuchman 1990): class 1, one vertex
// projects inside the triangle of the other three: 3 triangles around it; class 2, two opposite
// edges cross on screen: 4 triangles around the crossing. The thick vertex's ray enters the
// tetrahedron at F and leaves at B; its radiance is |B - F| (g(F) + g(B)) / 2, with g(F), g(B)
// interpolated linearly from the four vertices (the paper interpolates the per-vertex intensities);
// the silhouette vertices have thickness 0 and radiance 0; the rasteriser interpolates linearly in
// screen space. Errors of this scheme (docs/paper-table.md, tests/gpu/conventional_test.cpp): g is
// exponential along the rays and the phase function varies across a tetrahedron, but both are
// interpolated linearly; the thickness and the product thickness x g are not linear in screen
// space, but are interpolated linearly from the thick vertex to the silhouette.
//
// Limits. The view ray is cut at max_distance only at the thick vertex (its segment is clipped
// there and the result interpolated). Tetrahedra wholly outside one frustum plane, or unlit at all
// four vertices, are culled. Tetrahedra crossing the near plane (view depth kNearPlane) are clipped
// by it and by the frustum's side planes widened by 5% (so that no vertex projects far off screen,
// where interpolating to a zero-thickness silhouette would spread the thick vertex's radiance over
// the whole view), and the convex remainder is re-split into tetrahedra, each drawn as above; only
// the light within kNearPlane of the eye is lost. Those near the eye are still the least accurate.
// The CPU work is single-threaded, as in the paper.
#include "passes/conventional_pass.h"

#include <lightshafts_spv/conventional_frag.h>
#include <lightshafts_spv/conventional_vert.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "lightshafts/surface.h"
#include "math/vec3.h"
#include "reference/reference_model.h"

namespace lightshafts::passes {

static_assert(float(reference::kMinBeamDescent) == gpu::kMinBeamDescent, "the CPU and GPU truncation must agree");

namespace {

using math::cross;
using math::dot;
using math::length;
using math::normalize;
using math::operator+;
using math::operator-;
using math::operator*;

constexpr uint32_t kNone = ~0u;

struct TetVertex {
  Vec3 view;      // view-space position (r.(x-e), u.(x-e), f.(x-e))
  Vec3 coord;     // volume coordinates (w1, w2, s)
  Rgb g{};        // scattered intensity per unit length toward the eye [W m^-3 sr^-1]
  uint32_t index = kNone;  // thin (silhouette) vertex in the vertex buffer, radiance 0
  uint32_t ray = kNone;    // or: the ray-level point it is (its thin vertex is made on first use)
};

class Builder {
 public:
  Builder(const Scene& scene, uint32_t width, uint32_t height, std::vector<gpu::ConventionalVertexGpu>& verts,
          std::vector<uint32_t>& indices, std::vector<ConventionalBatch>& batches)
      : scene_(scene), model_(scene), optics_(reference::makeOptics(scene)), verts_(verts), indices_(indices),
        batches_(batches) {
    const Camera& cam = scene.camera;
    eye_ = cam.position;
    f_ = normalize(cam.lookAt - cam.position);
    r_ = normalize(cross(f_, cam.up));
    u_ = cross(r_, f_);
    tanY_ = std::tan(0.5 * cam.fovYDeg * kPi / 180.0);
    tanX_ = tanY_ * double(width) / double(height);
    slabs_ = std::max<uint32_t>(scene.render.slabs, 1);
    maxDistance_ = scene.render.maxDistance;
    near_ = double(gpu::kNearPlane);
    budget_ = optics_.cMin > 0.0 ? std::log(1.0 / scene.render.tolerance) / optics_.cMin : std::numeric_limits<double>::infinity();
  }

  ConventionalStats build() {
    const uint32_t n = model_.resolution();
    const uint32_t levels = slabs_ + 1;
    surface_.resize(size_t(n) * n);
    for (uint32_t k = 0; k < n * n; ++k) surface_[k] = model_.vertex(k);
    // Every ray at every level; a point gets its thin vertex (radiance 0) when a drawn
    // tetrahedron first uses it, so that culled geometry is never uploaded.
    verts_.clear();
    indices_.clear();
    batches_.assign(1, ConventionalBatch{});
    batchBase_ = 0;
    rayView_.resize(size_t(n) * n * levels);
    rayS_.resize(size_t(n) * n * levels);
    rayIndex_.assign(size_t(n) * n * levels, kNone);
    // The slabs end at the truncation (conventions.md) with one s_eye for the whole grid (the
    // largest): a per-vertex s_eye follows the wave slopes through t_z, so neighbouring rays would
    // get wiggling slab positions and skewed tetrahedra (at K = 16 the error tripled); in flat water
    // every vertex has the same s_eye anyway. The smooth per-vertex reach bound stays.
    double sEye = 0.0;
    for (uint32_t k = 0; k < n * n; ++k) sEye = std::max(sEye, reference::beamToEyeDepth(surface_[k], eye_));
    for (uint32_t k = 0; k < n * n; ++k) {
      const SurfaceVertex& sv = surface_[k];
      const double sMax = std::min(sEye + budget_, length(sv.position - eye_) + maxDistance_);
      for (uint32_t j = 0; j < levels; ++j) {
        const size_t id = size_t(k) * levels + j;
        const double s = j == slabs_ ? sMax : sMax * double(j) / double(slabs_);
        rayS_[id] = s;
        rayView_[id] = toView(sv.position + s * sv.refracted);
      }
    }
    ConventionalStats st;
    const double alpha = model_.sunRadiusInWater();
    for (uint32_t id = 0; id < model_.volumeCount(); ++id) {
      const auto idx = model_.volumeVertices(id);
      const SurfaceVertex& a = surface_[idx[0]];
      const SurfaceVertex& b = surface_[idx[1]];
      const SurfaceVertex& c = surface_[idx[2]];
      if (!(std::max({a.flux, b.flux, c.flux}) > 0.0)) continue;  // unlit: no light to draw
      reference::Volume& v = volume_;
      if (!reference::setVolumeGeometry(a, b, c, alpha, v)) continue;
      // The slab corners T_k (level j) and B_k (level j + 1), with their intensities.
      const Vec3 corner[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
      const uint32_t tetsBefore = st.tetrahedra;
      TetVertex top[3], bottom[3];
      for (uint32_t j = 0; j < slabs_; ++j) {
        for (int k = 0; k < 3; ++k) {
          if (j == 0) top[k] = rayVertex(idx[k], 0, corner[k]);
          else top[k] = bottom[k];
          bottom[k] = rayVertex(idx[k], j + 1, corner[k]);
        }
        const TetVertex tets[3][4] = {{top[0], top[1], top[2], bottom[2]},
                                      {top[0], top[1], bottom[1], bottom[2]},
                                      {top[0], bottom[0], bottom[1], bottom[2]}};
        for (const auto& t : tets) tetrahedron(t, st);
      }
      if (st.tetrahedra > tetsBefore) ++st.volumesKept;
    }
    batches_.back().indexCount = uint32_t(indices_.size()) - batches_.back().firstIndex;
    st.triangles = uint32_t(indices_.size() / 3);
    return st;
  }

 private:
  Vec3 toView(const Vec3& x) const {
    const Vec3 d = x - eye_;
    return {dot(r_, d), dot(u_, d), dot(f_, d)};
  }
  Vec3 toWorld(const Vec3& v) const { return eye_ + v[0] * r_ + v[1] * u_ + v[2] * f_; }

  // Clip position of the screen point q (view-plane coordinates x/z, y/z). Everything drawn is in
  // front of the near plane (clipped here), so w = 1 (normalised device coordinates) suffices; with
  // w = view depth and noperspective colours lavapipe wrote NaN pixels (not investigated further).
  gpu::ConventionalVertexGpu screenVertex(double qx, double qy, const Rgb& color) const {
    gpu::ConventionalVertexGpu out;
    out.clip = {float(qx / tanX_), float(-qy / tanY_), 0.0f, 1.0f};
    out.color = {float(color[0]), float(color[1]), float(color[2]), 0.0f};
    return out;
  }
  gpu::ConventionalVertexGpu thinVertex(const Vec3& view) const {
    if (!(view[2] >= near_)) return screenVertex(0, 0, {});  // never referenced
    return screenVertex(view[0] / view[2], view[1] / view[2], {});
  }

  // The scattered intensity per unit length toward the eye at volume coordinates (w1, w2, s).
  Rgb intensity(const Vec3& coord, const Vec3& view) const {
    const reference::FieldSample fs = reference::fieldAt(volume_, coord[0], coord[1], coord[2]);
    if (!(fs.irradiance > 0.0)) return {};
    const double dist = length(view);
    const double cosTheta = dist > 0.0 ? -dot(fs.tHat, (1.0 / dist) * (toWorld(view) - eye_)) : 1.0;
    const double p = optics_.phase(cosTheta);
    const double ls = std::max(coord[2], 0.0) * fs.tLength;
    Rgb g;
    for (int ch = 0; ch < 3; ++ch)
      g[ch] = optics_.eSun[ch] * optics_.b[ch] * p * fs.irradiance * std::exp(-optics_.c[ch] * (ls + dist));
    return g;
  }

  TetVertex rayVertex(uint32_t ray, uint32_t level, const Vec3& corner) const {
    const size_t id = size_t(ray) * (slabs_ + 1) + level;
    TetVertex t;
    t.view = rayView_[id];
    t.coord = {corner[0], corner[1], rayS_[id]};
    t.g = intensity(t.coord, t.view);
    t.ray = uint32_t(id);
    return t;
  }

  void tetrahedron(const TetVertex (&t)[4], ConventionalStats& st) {
    // All four vertices outside one frustum plane: invisible. No light at any vertex: nothing to add.
    int outMask = ~0, behind = 0;
    bool lit = false;
    for (const TetVertex& v : t) {
      const double x = v.view[0], y = v.view[1], z = v.view[2];
      outMask &= (x > tanX_ * z ? 1 : 0) | (x < -tanX_ * z ? 2 : 0) | (y > tanY_ * z ? 4 : 0) | (y < -tanY_ * z ? 8 : 0) |
                 (z < near_ ? 16 : 0);
      behind += z < near_;
      lit = lit || v.g[0] > 0.0 || v.g[1] > 0.0 || v.g[2] > 0.0;
    }
    if (outMask != 0 || !lit) return;
    // A new batch well before the index values reach 2^24 (one clipped tetrahedron adds < 100).
    if (verts_.size() - batchBase_ > (size_t(1) << 24) - 4096) {
      batches_.back().indexCount = uint32_t(indices_.size()) - batches_.back().firstIndex;
      batchBase_ = verts_.size();
      batches_.push_back({uint32_t(indices_.size()), 0, int32_t(batchBase_)});
    }
    if (behind == 0) {
      projected(t, st);
      return;
    }
    clipAndDraw(t, st);
  }

  // A tetrahedron that crosses the near plane: clipped by it and by the frustum's side planes
  // widened by kGuard (so that every vertex projects within the guard band and the silhouette
  // interpolation stays on screen), then the convex remainder is split into tetrahedra by a fan
  // from one vertex over its faces, each drawn as projected tetrahedra.
  void clipAndDraw(const TetVertex (&t)[4], ConventionalStats& st) {
    // The conventional method's own band (CPU, double): it clips only tetrahedra that cross the
    // near plane, and shares no clip with a GPU path, so it need not equal kTetClipGuard (the GPU
    // tetrahedra path's band, 1.25) or kTrimGuard; 5% keeps the silhouette interpolation on screen.
    constexpr double kGuard = 1.05;
    pool_.assign(t, t + 4);
    faces_ = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    const double gx = kGuard * tanX_, gy = kGuard * tanY_;
    const std::array<std::array<double, 4>, 5> planes = {{{0, 0, 1, -near_},  // a.v + d >= 0 is kept
                                                          {-1, 0, gx, 0},
                                                          {1, 0, gx, 0},
                                                          {0, -1, gy, 0},
                                                          {0, 1, gy, 0}}};
    for (const auto& pl : planes) {
      if (!clipPolyhedron(pl)) return;
    }
    // Fan from the first vertex of the first face over every face that does not contain it.
    const uint32_t apex = faces_.front().front();
    for (const auto& f : faces_) {
      if (std::find(f.begin(), f.end(), apex) != f.end()) continue;
      for (size_t i = 1; i + 1 < f.size(); ++i) {
        const TetVertex q[4] = {pool_[apex], pool_[f[0]], pool_[f[i]], pool_[f[i + 1]]};
        projected(q, st);
      }
    }
  }

  // Clips the polyhedron (pool_, faces_) to a.v + d >= 0; false if nothing is left.
  bool clipPolyhedron(const std::array<double, 4>& pl) {
    auto dist = [&](uint32_t i) {
      const Vec3& v = pool_[i].view;
      return pl[0] * v[0] + pl[1] * v[1] + pl[2] * v[2] + pl[3];
    };
    bool anyOut = false, anyIn = false;
    for (const auto& f : faces_)
      for (uint32_t i : f) (dist(i) < 0 ? anyOut : anyIn) = true;
    if (!anyOut) return true;
    if (!anyIn) return false;
    std::vector<std::pair<uint64_t, uint32_t>> cut;  // edge key -> new vertex
    auto cutVertex = [&](uint32_t a, uint32_t b) {
      const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      for (const auto& [k, v] : cut)
        if (k == key) return v;
      const double da = dist(a), db = dist(b);
      const double u = da / (da - db);
      TetVertex nv;
      nv.view = pool_[a].view + u * (pool_[b].view - pool_[a].view);
      nv.coord = pool_[a].coord + u * (pool_[b].coord - pool_[a].coord);
      nv.g = intensity(nv.coord, nv.view);
      nv.index = uint32_t(verts_.size());
      verts_.push_back(thinVertex(nv.view));
      pool_.push_back(nv);
      cut.emplace_back(key, uint32_t(pool_.size() - 1));
      return uint32_t(pool_.size() - 1);
    };
    std::vector<std::vector<uint32_t>> out;
    std::vector<uint32_t> capVerts;
    for (const auto& f : faces_) {
      std::vector<uint32_t> poly;
      for (size_t i = 0; i < f.size(); ++i) {
        const uint32_t a = f[i], b = f[(i + 1) % f.size()];
        const bool ina = dist(a) >= 0, inb = dist(b) >= 0;
        if (ina) poly.push_back(a);
        if (ina != inb) {
          const uint32_t c = cutVertex(a, b);
          poly.push_back(c);
          if (std::find(capVerts.begin(), capVerts.end(), c) == capVerts.end()) capVerts.push_back(c);
        }
      }
      if (poly.size() >= 3) out.push_back(std::move(poly));
    }
    if (capVerts.size() >= 3) {  // the new face in the plane: order its vertices by angle
      Vec3 centre{0, 0, 0};
      for (uint32_t i : capVerts) centre = centre + (1.0 / double(capVerts.size())) * pool_[i].view;
      const Vec3 n{pl[0], pl[1], pl[2]};
      const Vec3 ax = normalize(pool_[capVerts[0]].view - centre), ay = cross(n, ax);
      std::sort(capVerts.begin(), capVerts.end(), [&](uint32_t a, uint32_t b) {
        const Vec3 da = pool_[a].view - centre, db = pool_[b].view - centre;
        return std::atan2(dot(da, ay), dot(da, ax)) < std::atan2(dot(db, ay), dot(db, ax));
      });
      out.push_back(capVerts);
    }
    faces_ = std::move(out);
    return faces_.size() >= 4;
  }

  uint32_t vertexIndex(const TetVertex& v) {
    if (v.ray == kNone) return v.index - uint32_t(batchBase_);
    uint32_t& i = rayIndex_[v.ray];
    if (i == kNone || i < batchBase_) {  // not yet made, or made for an earlier batch
      i = uint32_t(verts_.size());
      verts_.push_back(thinVertex(v.view));
    }
    return i - uint32_t(batchBase_);
  }

  static double orient2(const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  }

  // A tetrahedron wholly in front of the near plane: Shirley-Tuchman split and the thick vertex.
  void projected(const TetVertex (&t)[4], ConventionalStats& st) {
    const Vec3 e1 = t[1].view - t[0].view, e2 = t[2].view - t[0].view, e3 = t[3].view - t[0].view;
    const double det = dot(e1, cross(e2, e3));
    const double scale = std::max({length(e1), length(e2), length(e3)});
    if (!(std::abs(det) > 1e-12 * scale * scale * scale)) return;  // flat: no volume
    Vec2 q[4];
    for (int i = 0; i < 4; ++i) q[i] = {t[i].view[0] / t[i].view[2], t[i].view[1] / t[i].view[2]};
    Vec2 apex{};
    int regions = 0;
    int fan[4][2];  // outer edges of the screen triangles around the apex
    for (int m = 0; m < 4 && regions == 0; ++m) {  // class 1: q_m inside the triangle of the others
      const int a = (m + 1) & 3, b = (m + 2) & 3, c = (m + 3) & 3;
      const double o = orient2(q[a], q[b], q[c]);
      const double o1 = orient2(q[a], q[b], q[m]), o2 = orient2(q[b], q[c], q[m]), o3 = orient2(q[c], q[a], q[m]);
      if ((o > 0 && o1 >= 0 && o2 >= 0 && o3 >= 0) || (o < 0 && o1 <= 0 && o2 <= 0 && o3 <= 0)) {
        apex = q[m];
        regions = 3;
        const int e[3][2] = {{a, b}, {b, c}, {c, a}};
        std::memcpy(fan, e, sizeof e);
      }
    }
    const int kPairs[3][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}};
    for (int k = 0; k < 3 && regions == 0; ++k) {  // class 2: edges (a, b) and (c, d) cross
      const int a = kPairs[k][0], b = kPairs[k][1], c = kPairs[k][2], d = kPairs[k][3];
      const double oc = orient2(q[a], q[b], q[c]), od = orient2(q[a], q[b], q[d]);
      const double oa = orient2(q[c], q[d], q[a]), ob = orient2(q[c], q[d], q[b]);
      if (oc * od < 0 && oa * ob < 0) {
        const double u = oa / (oa - ob);
        apex = {q[a][0] + u * (q[b][0] - q[a][0]), q[a][1] + u * (q[b][1] - q[a][1])};
        regions = 4;
        const int e[4][2] = {{a, c}, {c, b}, {b, d}, {d, a}};
        std::memcpy(fan, e, sizeof e);
      }
    }
    if (regions == 0) return;  // degenerate projection: no area on screen

    // The thick vertex's ray lambda (apex, 1): clip it against the four face planes.
    const Vec3 dir{apex[0], apex[1], 1.0};
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    for (int f = 0; f < 4; ++f) {
      const Vec3& A = t[kFace[f][0]].view;
      Vec3 nrm = cross(t[kFace[f][1]].view - A, t[kFace[f][2]].view - A);
      if (dot(nrm, t[f].view - A) > 0) nrm = -1.0 * nrm;  // outward
      const double h = dot(nrm, A), nd = dot(nrm, dir);
      if (nd > 0) hi = std::min(hi, h / nd);
      else if (nd < 0) lo = std::max(lo, h / nd);
      else if (h < 0) return;
    }
    const double dirLen = length(dir);
    hi = std::min(hi, maxDistance_ / dirLen);  // the view ray ends at max_distance
    if (!(hi > lo)) return;
    // Intensities at F and B, interpolated from the vertices (barycentric in the tetrahedron).
    auto interpolated = [&](double lambda) {
      const Vec3 x = lambda * dir - t[0].view;
      // Cramer's rule for x = b1 e1 + b2 e2 + b3 e3
      const double b1 = dot(x, cross(e2, e3)) / det, b2 = dot(e1, cross(x, e3)) / det, b3 = dot(e1, cross(e2, x)) / det;
      double w[4] = {1.0 - b1 - b2 - b3, b1, b2, b3}, sum = 0;
      for (double& wi : w) sum += (wi = std::max(wi, 0.0));
      Rgb g{};
      if (!(sum > 0.0)) return g;
      for (int i = 0; i < 4; ++i)
        for (int ch = 0; ch < 3; ++ch) g[ch] += w[i] / sum * t[i].g[ch];
      return g;
    };
    const Rgb gf = interpolated(lo), gb = interpolated(hi);
    const double thickness = (hi - lo) * dirLen;
    Rgb color;
    for (int ch = 0; ch < 3; ++ch) color[ch] = 0.5 * thickness * (gf[ch] + gb[ch]);
    if (!(color[0] > 0 || color[1] > 0 || color[2] > 0)) return;
    const uint32_t thick = uint32_t(verts_.size());
    verts_.push_back(screenVertex(apex[0], apex[1], color));
    for (int i = 0; i < regions; ++i) {
      indices_.push_back(thick - uint32_t(batchBase_));
      indices_.push_back(vertexIndex(t[fan[i][0]]));
      indices_.push_back(vertexIndex(t[fan[i][1]]));
    }
    ++st.tetrahedra;
  }

  const Scene& scene_;
  SurfaceModel model_;
  reference::Optics optics_;
  std::vector<gpu::ConventionalVertexGpu>& verts_;
  std::vector<uint32_t>& indices_;
  std::vector<ConventionalBatch>& batches_;
  size_t batchBase_ = 0;
  std::vector<SurfaceVertex> surface_;
  std::vector<TetVertex> pool_;                  // clipping scratch
  std::vector<std::vector<uint32_t>> faces_;
  std::vector<Vec3> rayView_;
  std::vector<double> rayS_;
  std::vector<uint32_t> rayIndex_;
  reference::Volume volume_{};
  Vec3 eye_, f_, r_, u_;
  double tanX_ = 1, tanY_ = 1, maxDistance_ = 0, near_ = 1e-3, budget_ = 0;
  uint32_t slabs_ = 1;
};

}  // namespace

void ConventionalPass::checkScene(const Scene& scene) {
  const uint64_t n = scene.surface.resolution, k = std::max<uint32_t>(scene.render.slabs, 1);
  const uint64_t points = n * n * (k + 1);
  if (points > kMaxRayPoints)
    throw SceneError("render.slabs: the conventional method cuts " + std::to_string(n * n) + " rays into " +
                     std::to_string(k) + " slabs, " + std::to_string(points) + " points, more than its limit of " +
                     std::to_string(kMaxRayPoints) + "; lower render.slabs or surface.resolution");
}

ConventionalPass::ConventionalPass(const PassContext& ctx, VkFormat colorFormat, uint32_t slots)
    : ctx_(ctx), bindings_(*ctx.dev, {}, slots), slots_(slots) {
  gpu::GraphicsPipelineDesc d;
  d.vertexSpirv = kConventionalVertSpv;
  d.fragmentSpirv = kConventionalFragSpv;
  d.colorFormat = colorFormat;
  d.vertexBindings = {{0, sizeof(gpu::ConventionalVertexGpu), VK_VERTEX_INPUT_RATE_VERTEX}};
  d.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, uint32_t(offsetof(gpu::ConventionalVertexGpu, clip))},
                        {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, uint32_t(offsetof(gpu::ConventionalVertexGpu, color))}};
  pipeline_ = gpu::createGraphicsPipeline(*ctx.dev, ctx.cache, bindings_.layout(), d);
}

void ConventionalPass::prepare(const Scene& scene, uint32_t slotIndex, uint32_t width, uint32_t height) {
  const auto t0 = std::chrono::steady_clock::now();
  checkScene(scene);
  Slot& slot = slots_.at(slotIndex);
  Builder builder(scene, width, height, vertexScratch_, indexScratch_, batchScratch_);
  slot.stats = builder.build();
  // Upload into the slot's host-visible buffers (the slot is not in flight: the host waited for it).
  const VkDeviceSize vBytes = vertexScratch_.size() * sizeof(gpu::ConventionalVertexGpu);
  const VkDeviceSize iBytes = std::max<size_t>(indexScratch_.size(), 1) * sizeof(uint32_t);
  if (!slot.vertices || slot.vertices.size() < vBytes) {
    slot.vertices.reset();
    slot.vertices = gpu::Buffer(*ctx_.dev, vBytes + vBytes / 4, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, gpu::MemoryKind::HostVisible,
                                "conventional vertices");
  }
  if (!slot.indices || slot.indices.size() < iBytes) {
    slot.indices.reset();
    slot.indices = gpu::Buffer(*ctx_.dev, iBytes + iBytes / 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, gpu::MemoryKind::HostVisible,
                               "conventional indices");
  }
  std::memcpy(slot.vertices.mapped(), vertexScratch_.data(), vBytes);
  if (!indexScratch_.empty()) std::memcpy(slot.indices.mapped(), indexScratch_.data(), indexScratch_.size() * sizeof(uint32_t));
  slot.batches = batchScratch_;
  slot.stats.cpuPrepareMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void ConventionalPass::record(VkCommandBuffer cmd, uint32_t slotIndex) const {
  const Slot& slot = slots_.at(slotIndex);
  if (std::none_of(slot.batches.begin(), slot.batches.end(), [](const ConventionalBatch& b) { return b.indexCount > 0; })) return;
  const auto& fn = *ctx_.dev->fn;
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
  const VkBuffer vb = slot.vertices.handle();
  const VkDeviceSize offset = 0;
  fn.vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
  fn.vkCmdBindIndexBuffer(cmd, slot.indices.handle(), 0, VK_INDEX_TYPE_UINT32);
  for (const ConventionalBatch& b : slot.batches)
    if (b.indexCount > 0) fn.vkCmdDrawIndexed(cmd, b.indexCount, 1, b.firstIndex, b.vertexOffset, 0);
}

}  // namespace lightshafts::passes
