// The CPU reference integrator (lightshafts/reference.h).
//
// Algorithm and why it is exact to the stated tolerance:
//
// 1. Volumes. Every lit surface triangle k gives the volume V_k = {x(w, s)}, w in the simplex,
//    0 <= s <= s_max (conventions.md). V_k is cut into `chunks` equal pieces along s; a chunk
//    [s_a, s_b] is itself exactly {x(w, s) : s in [s_a, s_b]}, bounded by the two cross-section
//    triangles Delta(s_a), Delta(s_b) (flat) and the three ruled side patches
//    X(u, s) = (1-u) P_i(s) + u P_j(s). The chunk lies in the box of its six corners P_k(s_a),
//    P_k(s_b) (each point is a convex combination of them), in any linear frame.
// 2. Culling. The boxes are taken in the frame (x - k_x z, y - k_y z, z) sheared so that the
//    flat-water refracted sun is vertical: the volumes, 60 m or more long and a cell wide, then
//    stand nearly upright and a chunk's box is at most about twice its cross-section (the chunk
//    length is chosen for that). A BVH over the chunk boxes gives, per view ray, a superset of the
//    chunks it meets. The shear is linear, so the ray keeps its parameter l.
// 3. Exact intervals. For each candidate chunk, the ray's crossings of the two caps (ray-triangle)
//    and the three side patches (ray-bilinear patch: a quadratic in s) are the points where the
//    integrand can jump. In chunks where D can vanish (the three C(s).t_k do not share a sign), the
//    map (w, s) -> x may fold and the lit set is then also bounded by fold surfaces, where two
//    preimages are born or die: there the cubic of step 4 has a double root, i.e. its
//    discriminant (a quartic in l) vanishes, and the quartic's roots in (0, L) are cuts too. The
//    cuts split [0, L] into pieces on which the number of preimages is constant; a piece is
//    integrated when its midpoint is inside (in fold-capable chunks, every piece between the
//    first and last cut is integrated regardless, as a safety margin).
// 4. The integrand at a point p of the ray sums over ALL preimages of p in the chunk: a point
//    is on the plane of Delta(s) iff g(s) = C(s) . (p - P0(s)) = 0, a cubic in s whose
//    coefficients are affine in l (precomputed per ray and chunk). All its roots in [s_a, s_b] are
//    found exactly (monotone pieces between the critical points, safeguarded Newton); a root is a
//    preimage when its barycentric w lies in the simplex. Each preimage adds
//    b p(cos theta) E_sun f(w) exp(-c (s |t(w)| + l)) / D_eff(w, s), cos theta = -t_hat . v.
// 5. Quadrature. Each piece starts as one Gauss-Kronrod G7-K15 panel (four panels in chunks where
//    D can vanish). Then, globally over all panels of the pixel, the panel with the largest error
//    (|K15 - G7| per channel, weighted by 1 / the channel's shaft total) is bisected until the sum
//    of the weighted errors is below the tolerance: every channel's estimated relative error is
//    then below it. Fold crossings (integrable 1/sqrt peaks, bounded by D_eff) sit at piece ends,
//    where the interior Kronrod nodes and the bisection handle them; focal planes (log-like peaks
//    where D vanishes for all w at once) lie inside pieces and are resolved by the bisection.
//    Reported: the max over channels of sum |K15 - G7| / total.
//
// Determinism: the BVH is built serially from the scene; every pixel is computed by the same code
// from the same data in the same order, by whichever thread takes its row; nothing is shared.
//
// Checked against a brute force that scans every volume for preimages at 4e4 points per ray
// (tests/unit/reference_test.cpp, WavyPixelMatchesBruteForce), including folded volumes.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bvh.h"
#include "math/triangle.h"
#include "lightshafts/reference.h"
#include "reference_model.h"

namespace lightshafts {

namespace reference {
namespace {

constexpr uint32_t kMaxChunksPerVolume = 256;
constexpr uint32_t kFocalPanels = 4;                 // initial panels of a piece where D may vanish
constexpr uint64_t kMaxEvaluationsPerPixel = 8'000'000;  // budget of the global refinement
constexpr uint32_t kMaxBisections = 60;              // per panel

// Gauss-Kronrod 7-15 (QUADPACK qk15): Kronrod nodes, Kronrod weights, Gauss weights of the odd nodes.
constexpr double kXgk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                            0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                            0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                            0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                            0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                            0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                            0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct Model {
  Scene scene;
  std::unique_ptr<SurfaceModel> surface;
  Optics optics;
  Vec3 eye{}, forward{}, right{}, up{};
  double tanY = 0, aspect = 1;
  Vec2 shear{0, 0};
  double maxSlope = 0;  // Lipschitz bound of h: sum of amplitude * k
  std::vector<Volume> volumes;
  struct Chunk {
    uint32_t volume, index;
  };
  std::vector<Chunk> chunks;
  Bvh bvh;
  double setupSeconds = 0;
};

Vec3 shearPoint(const Vec2& k, const Vec3& p) { return {p[0] - k[0] * p[2], p[1] - k[1] * p[2], p[2]}; }

float floatDown(double x) {
  float f = float(x);
  return double(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float floatUp(double x) {
  float f = float(x);
  return double(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

std::unique_ptr<Model> buildModel(const Scene& scene) {
  const auto start = std::chrono::steady_clock::now();
  auto m = std::make_unique<Model>();
  m->scene = scene;
  // A mesh's bounding box from its triangles (hitMesh culls with it; a Scene built in code may leave
  // SceneObject::min/max as they were).
  for (SceneObject& o : m->scene.objects) {
    if (o.shape != SceneObject::Shape::Mesh || o.triangles.empty()) continue;
    o.min = o.max = o.triangles[0][0];
    for (const auto& tri : o.triangles)
      for (const Vec3& p : tri)
        for (int a = 0; a < 3; ++a) {
          o.min[a] = std::min(o.min[a], p[a]);
          o.max[a] = std::max(o.max[a], p[a]);
        }
  }
  m->surface = std::make_unique<SurfaceModel>(scene);
  m->optics = makeOptics(scene);
  const Camera& cam = scene.camera;
  if (cam.width == 0 || cam.height == 0) throw std::invalid_argument("renderReference: empty image");
  m->eye = cam.position;
  m->forward = normalize(cam.lookAt - cam.position);
  m->right = normalize(cross(m->forward, cam.up));
  m->up = cross(m->right, m->forward);
  if (!std::isfinite(m->forward[0] + m->right[0] + m->right[1] + m->right[2]))
    throw std::invalid_argument("renderReference: degenerate camera");
  m->tanY = std::tan(0.5 * cam.fovYDeg * kPi / 180.0);
  m->aspect = double(cam.width) / double(cam.height);
  for (const Wave& w : scene.surface.waves) m->maxSlope += w.amplitude * 2.0 * kPi / w.wavelength;

  const Refraction flat = refractSunlight({0, 0, 1}, m->surface->toSun(), scene.water.ior);
  m->shear = {flat.direction[0] / flat.direction[2], flat.direction[1] / flat.direction[2]};
  m->volumes = buildVolumes(scene, *m->surface, m->optics, m->eye, m->shear, kMaxChunksPerVolume);

  size_t total = 0;
  for (const Volume& v : m->volumes) total += v.chunks;
  if (total > std::numeric_limits<uint32_t>::max()) throw std::runtime_error("renderReference: too many chunks");
  m->chunks.reserve(total);
  std::vector<BvhBox> boxes;
  boxes.reserve(total);
  for (uint32_t vi = 0; vi < m->volumes.size(); ++vi) {
    const Volume& v = m->volumes[vi];
    const Vec3 corners0[3] = {v.s0, v.s0 + v.e1, v.s0 + v.e2};
    const Vec3 dirs[3] = {v.t0, v.t0 + v.d1, v.t0 + v.d2};
    for (uint32_t j = 0; j < v.chunks; ++j) {
      const double sa = v.chunkBegin(j), sb = v.chunkEnd(j);
      double lo[3], hi[3];
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::numeric_limits<double>::infinity();
        hi[a] = -lo[a];
      }
      for (int k = 0; k < 3; ++k) {
        for (double s : {sa, sb}) {
          const Vec3 p = shearPoint(m->shear, corners0[k] + s * dirs[k]);
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], p[a]);
            hi[a] = std::max(hi[a], p[a]);
          }
        }
      }
      BvhBox box;
      for (int a = 0; a < 3; ++a) {
        const double pad = 1e-6 * (1.0 + std::abs(lo[a]) + std::abs(hi[a]));
        box.lo[a] = floatDown(lo[a] - pad);
        box.hi[a] = floatUp(hi[a] + pad);
      }
      boxes.push_back(box);
      m->chunks.push_back({vi, j});
    }
  }
  m->bvh.build(std::move(boxes));
  m->setupSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

// Unpolarised Fresnel water -> air and the surface term's I_Q (conventions.md).
Rgb surfaceRadiance(const Model& m, const Vec3& v, const Vec3& n) {
  const Scene& sc = m.scene;
  const double nw = sc.water.ior;
  const double cosI = std::clamp(dot(v, n), 0.0, 1.0);
  const double sinI = std::sqrt(std::max(0.0, 1.0 - cosI * cosI));
  double tWa = 0.0;
  if (nw * sinI <= 1.0) {
    const double cosT = std::sqrt(std::max(0.0, 1.0 - nw * nw * sinI * sinI));
    tWa = fresnelTransmittance(cosI, cosT, nw, 1.0);
  }
  Rgb iq{};
  for (int k = 0; k < 3; ++k) {
    const double deep = m.optics.b[k] > 0.0 ? m.optics.b[k] * sc.water.ambient[k] / m.optics.c[k] : 0.0;
    iq[k] = tWa * nw * nw * sc.sky.radiance[k] + (1.0 - tWa) * deep;
  }
  return iq;
}

// phi(x) = (1 - e^-x) / x, phi(0) = 1.
double phi(double x) {
  if (std::abs(x) < 1e-5) return 1.0 + x * (-0.5 + x * (1.0 / 6.0 + x * (-1.0 / 24.0)));
  return -std::expm1(-x) / x;
}

struct RayEnd {
  double length = 0;
  bool surface = false;
  bool receiver = false;  // the ray ends on a receiver: the floor (object < 0) or scene.objects[object]
  int object = -1;
  Vec3 normal{0, 0, 1};  // the receiver's outward normal
  Rgb albedo{};
  bool underWater = true;
};

// The nearest t > tMin where o + t d meets mesh `obj` (two-sided: the normal faces the ray).
bool hitMesh(const SceneObject& obj, const Vec3& o, const Vec3& d, double tMin, double& t, Vec3& n) {
  double lo = 0.0, hi = 1e300;
  for (int k = 0; k < 3; ++k) {  // its bounding box first
    if (d[k] == 0.0) {
      if (o[k] < obj.min[k] || o[k] > obj.max[k]) return false;
      continue;
    }
    const double t0 = (obj.min[k] - o[k]) / d[k], t1 = (obj.max[k] - o[k]) / d[k];
    lo = std::max(lo, std::min(t0, t1));
    hi = std::min(hi, std::max(t0, t1));
  }
  if (!(lo <= hi) || !(hi > tMin)) return false;
  const std::array<Vec3, 3>* nearest = nullptr;
  t = 1e300;
  for (const auto& tri : obj.triangles) {
    double tt;
    if (math::hitTriangle(tri, o, d, tMin, tt) && tt < t) {
      t = tt;
      nearest = &tri;
    }
  }
  if (!nearest) return false;
  n = math::facingNormal(*nearest, d);
  return true;
}

// The nearest t > 0 where o + t d (d unit) meets object `obj`, and the outward normal there.
bool hitObject(const SceneObject& obj, const Vec3& o, const Vec3& d, double& t, Vec3& n) {
  if (obj.shape == SceneObject::Shape::Mesh) return hitMesh(obj, o, d, 0.0, t, n);
  if (obj.shape == SceneObject::Shape::Sphere) {
    const Vec3 p = o - obj.center;
    const double b = dot(p, d), c = dot(p, p) - obj.radius * obj.radius, disc = b * b - c;
    if (disc < 0.0 || c <= 0.0) return false;
    t = -b - std::sqrt(disc);
    if (!(t > 0.0)) return false;
    n = normalize(p + t * d);
    return true;
  }
  double lo = 0.0, hi = 1e300;
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < obj.min[k] || o[k] > obj.max[k]) return false;
      continue;
    }
    const double t0 = (obj.min[k] - o[k]) / d[k], t1 = (obj.max[k] - o[k]) / d[k];
    if (std::min(t0, t1) > lo) {
      lo = std::min(t0, t1);
      axis = k;
    }
    hi = std::min(hi, std::max(t0, t1));
  }
  if (!(lo <= hi) || axis < 0 || !(lo > 0.0)) return false;
  t = lo;
  n = {0, 0, 0};
  n[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
  return true;
}

// Whether the light arriving at x along tHat passed through an object (other than `skip`; a mesh
// receiver may shadow itself beyond a small offset from x).
bool shadowedAt(const Scene& sc, const Vec3& x, const Vec3& tHat, int skip) {
  const Vec3 back = -1.0 * tHat;
  for (size_t i = 0; i < sc.objects.size(); ++i) {
    const SceneObject& o = sc.objects[i];
    double t;
    Vec3 n;
    if (o.shape == SceneObject::Shape::Mesh) {
      const double tMin = int(i) == skip ? 1e-7 * (1.0 + math::length(o.max - o.min)) : 0.0;
      if (hitMesh(o, x, back, tMin, t, n)) return true;
      continue;
    }
    if (int(i) != skip && hitObject(o, x, back, t, n)) return true;
  }
  return false;
}

// The floor z = -depth and the objects end the ray where they come first.
void endAtReceivers(const Scene& sc, const Vec3& e, const Vec3& v, RayEnd& end) {
  if (sc.floor && v[2] < 0.0) {
    const double l = std::max(-(sc.floor->depth + e[2]) / v[2], 0.0);
    if (l < end.length) {
      end.length = l;
      end.surface = false;
      end.receiver = true;
      end.normal = {0, 0, 1};
      end.albedo = sc.floor->albedo;
    }
  }
  for (size_t i = 0; i < sc.objects.size(); ++i) {
    double t;
    Vec3 n;
    if (hitObject(sc.objects[i], e, v, t, n) && t < end.length) {
      end.length = t;
      end.surface = false;
      end.receiver = true;
      end.object = int(i);
      end.normal = n;
      end.albedo = sc.objects[i].albedo;
    }
  }
}

// First intersection of e + l v with z = h(x, y) within max_distance: bracketed to |z| <= sum of
// amplitudes, marched with steps that the Lipschitz bound of z(l) - h(l) proves safe, then bisected.
RayEnd traceSurface(const Model& m, const Vec3& e, const Vec3& v) {
  const double maxDist = m.scene.render.maxDistance;
  const SurfaceModel& s = *m.surface;
  auto gap = [&](double l) { return e[2] + l * v[2] - s.height(e[0] + l * v[0], e[1] + l * v[1]); };
  RayEnd r;
  if (!(gap(0.0) < 0.0)) {
    r.underWater = false;
    return r;
  }
  const double H = s.maxHeight();
  r.length = maxDist;
  if (H == 0.0) {
    if (v[2] > 0.0) {
      const double l = -e[2] / v[2];
      if (l <= maxDist) {
        r.length = l;
        r.surface = true;
      }
    }
    return r;
  }
  double lo = 0.0, hi = maxDist;
  if (v[2] > 0.0) {
    lo = std::max(lo, (-H - e[2]) / v[2]);
    hi = std::min(hi, (H - e[2]) / v[2]);
  } else if (v[2] < 0.0) {
    lo = std::max(lo, (H - e[2]) / v[2]);
    hi = std::min(hi, (-H - e[2]) / v[2]);
  } else if (e[2] < -H) {
    return r;
  }
  if (!(lo <= hi)) return r;
  const double lip = std::abs(v[2]) + m.maxSlope * std::hypot(v[0], v[1]);
  const double minStep = 1e-6 * (1.0 + maxDist);
  double l = lo, g = gap(l);
  for (int it = 0; it < 10'000'000 && g < 0.0; ++it) {
    if (l >= hi) return r;
    double ln = std::min(hi, l + std::max(-g / lip, minStep));
    const double gn = gap(ln);
    if (gn >= 0.0) {
      double a = l, b = ln;
      for (int k = 0; k < 200 && b - a > 1e-14 * (1.0 + b); ++k) {
        const double mid = 0.5 * (a + b);
        (gap(mid) < 0.0 ? a : b) = mid;
      }
      r.length = b;
      r.surface = true;
      return r;
    }
    l = ln;
    g = gn;
  }
  if (g >= 0.0) {  // lo itself is on the surface
    r.length = l;
    r.surface = true;
  }
  return r;
}

// One ray's data for one chunk.
struct Piece {
  const Volume* volume;
  double sa, sb;
  double alpha[4], beta[4];  // g(s; l) = sum_i (alpha_i + beta_i l) s^i
};

// Where the integrand can jump along the ray within (0, len): the crossings of one chunk's boundary
// and, in chunks that may fold, of its fold surfaces (at most 2 caps + 3 patches x 2 + 4 fold roots).
struct Cuts {
  explicit Cuts(double rayLength) : len(rayLength) {}
  void add(double x) {
    if (x > 0.0 && x < len && n < 24) l[n++] = x;
  }
  double len;
  double l[24];
  int n = 0;
};

struct Panel {
  double a, b;
  double val[3], err[3];
  double priority;
  uint32_t piece;
  uint32_t depth;
};

class PixelIntegrator {
 public:
  explicit PixelIntegrator(const Model& m) : m_(m) {}

  RadianceTerms run(uint32_t i, uint32_t j, double relTol);
  uint64_t evaluations = 0;
  uint64_t intervals = 0;

 private:
  Vec3 viewDirection(uint32_t i, uint32_t j) const;
  void addAmbientAndSurface(const RayEnd& end, RadianceTerms& out) const;
  void addReceiverSunlight(const RayEnd& end, RadianceTerms& out) const;
  void collectPanels(double shaftLen);
  void addChunk(uint32_t chunk, double len);
  Piece chunkPiece(const Volume& v, uint32_t index) const;
  void boundaryCrossings(const Piece& pc, Cuts& cuts) const;
  void sidePatchCrossings(const Piece& pc, const Vec3& Si, const Vec3& Ti, const Vec3& Sj, const Vec3& Tj, Cuts& cuts) const;
  void addPieces(const Piece& pc, bool focal, Cuts& cuts);
  int preimages(const Piece& pc, double l, double s[3], double w1[3], double w2[3]) const;
  void integrand(const Piece& pc, double l, double out[3]);
  void panel(uint32_t piece, double a, double b, uint32_t depth, Panel& out);
  double firstPass();
  void refine(double errSum, double relTol);
  void addShafts(RadianceTerms& out) const;
  // Max-heap order of panel indices by priority (ties: the lower index first), for heap_.
  auto heapOrder() const {
    return [this](uint32_t x, uint32_t y) {
      const double px = panels_[x].priority, py = panels_[y].priority;
      return px < py || (px == py && x > y);
    };
  }

  const Model& m_;
  Vec3 e_{}, v_{}, b1_{}, b2_{};
  std::vector<uint32_t> candidates_;
  std::vector<Piece> pieces_;
  std::vector<Panel> panels_;
  std::vector<uint32_t> heap_;
  double weight_[3] = {0, 0, 0};
};

Vec3 PixelIntegrator::viewDirection(uint32_t i, uint32_t j) const {
  const Camera& cam = m_.scene.camera;
  const double sx = (2.0 * (i + 0.5) / cam.width - 1.0) * m_.tanY * m_.aspect;
  const double sy = (1.0 - 2.0 * (j + 0.5) / cam.height) * m_.tanY;
  return normalize(m_.forward + sx * m_.right + sy * m_.up);
}

int PixelIntegrator::preimages(const Piece& pc, double l, double s[3], double w1[3], double w2[3]) const {
  double roots[3];
  const int n = cubicRootsIn(pc.alpha[0] + pc.beta[0] * l, pc.alpha[1] + pc.beta[1] * l,
                             pc.alpha[2] + pc.beta[2] * l, pc.alpha[3], pc.sa, pc.sb, roots);
  if (n == 0) return 0;
  const Volume& v = *pc.volume;
  const Vec3 p = e_ + l * v_;
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const double sk = roots[k];
    const Vec3 e1 = v.e1 + sk * v.d1, e2 = v.e2 + sk * v.d2;
    const Vec3 c = cross(e1, e2);
    const double cc = dot(c, c);
    if (!(cc > 0.0)) continue;  // the cross-section is degenerate (an exact focus): measure zero
    const Vec3 r = p - (v.s0 + sk * v.t0);
    const double a = dot(cross(r, e2), c) / cc;
    const double b = dot(cross(e1, r), c) / cc;
    if (a < 0.0 || b < 0.0 || a + b > 1.0) continue;
    s[count] = sk;
    w1[count] = a;
    w2[count] = b;
    ++count;
  }
  return count;
}

void PixelIntegrator::integrand(const Piece& pc, double l, double out[3]) {
  out[0] = out[1] = out[2] = 0.0;
  ++evaluations;
  double s[3], w1[3], w2[3];
  const int n = preimages(pc, l, s, w1, w2);
  const Optics& o = m_.optics;
  for (int k = 0; k < n; ++k) {
    const FieldSample f = fieldAt(*pc.volume, w1[k], w2[k], s[k]);
    if (!(f.irradiance > 0.0)) continue;
    if (!m_.scene.objects.empty() && shadowedAt(m_.scene, e_ + l * v_, f.tHat, -1)) continue;  // visibility V(x)
    const double value = o.phase(-dot(f.tHat, v_)) * f.irradiance;
    const double path = s[k] * f.tLength + l;
    for (int ch = 0; ch < 3; ++ch) out[ch] += value * std::exp(-o.c[ch] * path);
  }
}

void PixelIntegrator::panel(uint32_t piece, double a, double b, uint32_t depth, Panel& out) {
  const Piece& pc = pieces_[piece];
  const double centre = 0.5 * (a + b), half = 0.5 * (b - a);
  double fc[3];
  integrand(pc, centre, fc);
  double k15[3], g7[3];
  for (int ch = 0; ch < 3; ++ch) {
    k15[ch] = fc[ch] * kWgk[7];
    g7[ch] = fc[ch] * kWg[3];
  }
  for (int k = 0; k < 7; ++k) {
    const double dx = half * kXgk[k];
    double f1[3], f2[3];
    integrand(pc, centre - dx, f1);
    integrand(pc, centre + dx, f2);
    for (int ch = 0; ch < 3; ++ch) {
      const double sum = f1[ch] + f2[ch];
      k15[ch] += kWgk[k] * sum;
      if (k % 2 == 1) g7[ch] += kWg[k / 2] * sum;
    }
  }
  out.a = a;
  out.b = b;
  out.piece = piece;
  out.depth = depth;
  out.priority = 0.0;
  for (int ch = 0; ch < 3; ++ch) {
    out.val[ch] = k15[ch] * half;
    out.err[ch] = std::abs(k15[ch] - g7[ch]) * half;
    out.priority = std::max(out.priority, out.err[ch] * weight_[ch]);
  }
}

// Ray-triangle (Moller-Trumbore); returns l or -1.
double rayTriangle(const Vec3& e, const Vec3& v, const Vec3& p0, const Vec3& e1, const Vec3& e2) {
  const Vec3 pv = cross(v, e2);
  const double det = dot(e1, pv);
  if (det == 0.0 || !std::isfinite(det)) return -1.0;
  const double inv = 1.0 / det;
  const Vec3 tv = e - p0;
  const double u = dot(tv, pv) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  const Vec3 qv = cross(tv, e1);
  const double w = dot(v, qv) * inv;
  if (w < 0.0 || u + w > 1.0) return -1.0;
  return dot(e2, qv) * inv;
}

// The chunk's data for the current ray: the cubic g(s; l) whose roots in s are the preimages.
Piece PixelIntegrator::chunkPiece(const Volume& v, uint32_t index) const {
  Piece pc;
  pc.volume = &v;
  pc.sa = v.chunkBegin(index);
  pc.sb = v.chunkEnd(index);
  const Vec3 q0 = e_ - v.s0;
  pc.alpha[0] = dot(v.c0, q0);
  pc.beta[0] = dot(v.c0, v_);
  pc.alpha[1] = dot(v.c1, q0) - dot(v.c0, v.t0);
  pc.beta[1] = dot(v.c1, v_);
  pc.alpha[2] = dot(v.c2, q0) - dot(v.c1, v.t0);
  pc.beta[2] = dot(v.c2, v_);
  pc.alpha[3] = -dot(v.c2, v.t0);
  pc.beta[3] = 0.0;
  return pc;
}

// The ray's crossings of the chunk's boundary: its two caps and its three side patches.
void PixelIntegrator::boundaryCrossings(const Piece& pc, Cuts& cuts) const {
  const Volume& v = *pc.volume;
  for (double s : {pc.sa, pc.sb}) {
    cuts.add(rayTriangle(e_, v_, v.s0 + s * v.t0, v.e1 + s * v.d1, v.e2 + s * v.d2));
  }
  const Vec3 S[3] = {v.s0, v.s0 + v.e1, v.s0 + v.e2};
  const Vec3 T[3] = {v.t0, v.t0 + v.d1, v.t0 + v.d2};
  static constexpr int kEdges[3][2] = {{0, 1}, {1, 2}, {0, 2}};
  for (const auto& ed : kEdges) sidePatchCrossings(pc, S[ed[0]], T[ed[0]], S[ed[1]], T[ed[1]], cuts);
}

// The ray's crossings of the ruled patch X(u, s) = (1-u) P_i(s) + u P_j(s), P_k(s) = S_k + s T_k,
// for s in the chunk and u in [0, 1]: in the ray frame (b1, b2) the patch point meets the ray where
// both frame coordinates vanish, a quadratic in s.
void PixelIntegrator::sidePatchCrossings(const Piece& pc, const Vec3& Si, const Vec3& Ti, const Vec3& Sj, const Vec3& Tj,
                                         Cuts& cuts) const {
  const Vec3 A = Si - e_, B = Ti, C = Sj - Si, D = Tj - Ti;
  const double a1 = dot(A, b1_), a2 = dot(A, b2_), bb1 = dot(B, b1_), bb2 = dot(B, b2_);
  const double c1 = dot(C, b1_), c2 = dot(C, b2_), d1 = dot(D, b1_), d2 = dot(D, b2_);
  // (a2 + b2 s)(c1 + d1 s) - (c2 + d2 s)(a1 + b1 s) = 0
  double roots[2];
  const int nr = quadraticRoots(a2 * c1 - c2 * a1, a2 * d1 + bb2 * c1 - c2 * bb1 - d2 * a1, bb2 * d1 - d2 * bb1, roots);
  for (int k = 0; k < nr; ++k) {
    const double s = roots[k];
    if (!(s >= pc.sa && s <= pc.sb)) continue;
    const double den1 = c1 + d1 * s, den2 = c2 + d2 * s;
    double u;
    if (std::abs(den1) >= std::abs(den2)) {
      if (den1 == 0.0) continue;
      u = -(a1 + bb1 * s) / den1;
    } else {
      u = -(a2 + bb2 * s) / den2;
    }
    if (!(u >= 0.0 && u <= 1.0)) continue;
    const Vec3 x = Si + s * Ti + u * (C + s * D);
    cuts.add(dot(x - e_, v_));
  }
}

// Fold crossings: where two preimages are born or die, g(s; l) has a double root in s, so the
// cubic's discriminant vanishes. With a = alpha_3 and b, c, d affine in l, the discriminant
// 18abcd - 4b^3 d + b^2 c^2 - 4ac^3 - 27a^2 d^2 is a quartic in l. Its roots are cuts (a root
// whose double root lies outside the chunk or the simplex is a harmless extra cut), so that
// on every piece the number of preimages is constant and the fold's peak sits at a piece end.
void foldCrossings(const Piece& pc, Cuts& cuts) {
  using Lin = std::array<double, 2>;
  using Poly = std::array<double, 5>;
  const double a = pc.alpha[3];
  const Lin b{pc.alpha[2], pc.beta[2]}, c{pc.alpha[1], pc.beta[1]}, d{pc.alpha[0], pc.beta[0]};
  auto mul = [](const Poly& p, const Lin& q) {
    Poly r{};
    for (int k = 0; k < 4; ++k) {
      r[k] += p[k] * q[0];
      r[k + 1] += p[k] * q[1];
    }
    return r;
  };
  const Poly one{1, 0, 0, 0, 0};
  const Poly bb = mul(mul(one, b), b), cc = mul(mul(one, c), c);
  const Poly t1 = mul(mul(mul(one, b), c), d);       // b c d
  const Poly t2 = mul(mul(bb, b), d);                 // b^3 d
  const Poly t3 = mul(mul(bb, c), c);                 // b^2 c^2
  const Poly t4 = mul(cc, c);                         // c^3
  const Poly t5 = mul(mul(one, d), d);                // d^2
  double disc[5];
  for (int k = 0; k < 5; ++k) disc[k] = 18.0 * a * t1[k] - 4.0 * t2[k] + t3[k] - 4.0 * a * t4[k] - 27.0 * a * a * t5[k];
  double roots[4];
  const int nr = polynomialRootsIn(disc, 4, 0.0, cuts.len, roots);
  for (int k = 0; k < nr; ++k) cuts.add(roots[k]);
}

// Cuts the ray at `cuts` and queues the initial panels of the pieces inside the chunk.
void PixelIntegrator::addPieces(const Piece& pc, bool focal, Cuts& cuts) {
  std::sort(cuts.l, cuts.l + cuts.n);
  double sd[3], w1[3], w2[3];
  auto inside = [&](double l) { return preimages(pc, l, sd, w1, w2) > 0; };
  const uint32_t pieceIndex = uint32_t(pieces_.size());
  bool used = false;
  double lo = 0.0;
  for (int k = 0; k <= cuts.n; ++k) {
    const double hi = k < cuts.n ? cuts.l[k] : cuts.len;
    if (hi > lo) {
      const bool interior = focal && k > 0 && k < cuts.n;
      if (interior || inside(0.5 * (lo + hi))) {
        if (!used) {
          pieces_.push_back(pc);
          used = true;
        }
        ++intervals;
        const uint32_t parts = focal ? kFocalPanels : 1;
        for (uint32_t p = 0; p < parts; ++p) {
          const double a = p == 0 ? lo : lo + (hi - lo) * double(p) / parts;
          const double b = p + 1 == parts ? hi : lo + (hi - lo) * double(p + 1) / parts;
          Panel pn;
          pn.a = a;
          pn.b = b;
          pn.piece = pieceIndex;
          pn.depth = 0;
          panels_.push_back(pn);
        }
      }
    }
    lo = hi;
  }
}

void PixelIntegrator::addChunk(uint32_t chunk, double len) {
  const Model::Chunk& ch = m_.chunks[chunk];
  const Volume& v = m_.volumes[ch.volume];
  const Piece pc = chunkPiece(v, ch.index);
  Cuts cuts(len);
  boundaryCrossings(pc, cuts);
  const bool focal = ch.index >= v.firstFocalChunk && ch.index <= v.lastFocalChunk;
  if (focal) foldCrossings(pc, cuts);
  addPieces(pc, focal, cuts);
}

// The terms that need no quadrature: the ambient in-scatter along the ray and the surface seen at
// its end (both with the analytic surface).
void PixelIntegrator::addAmbientAndSurface(const RayEnd& end, RadianceTerms& out) const {
  const double len = end.length;
  out.rayLength = len;
  const Optics& o = m_.optics;
  const Scene& sc = m_.scene;
  for (int k = 0; k < 3; ++k) out.ambient[k] = o.b[k] * sc.water.ambient[k] * len * phi(o.c[k] * len);
  if (end.surface) {
    const Vec3 q = e_ + len * v_;
    const Rgb iq = surfaceRadiance(m_, v_, m_.surface->normal(q[0], q[1]));
    for (int k = 0; k < 3; ++k) out.surface[k] = iq[k] * std::exp(-o.c[k] * len);
  }
  if (end.receiver) {  // Lambertian under the deep water's ambient radiance b A / c from every direction
    for (int k = 0; k < 3; ++k)
      out.receivers[k] += o.b[k] > 0.0 ? end.albedo[k] * o.b[k] * sc.water.ambient[k] / o.c[k] * std::exp(-o.c[k] * len) : 0.0;
  }
}

// The refracted sunlight on the floor point y = e + len v: every beam through y (every preimage of y
// in every volume chunk the ray meets: several where volumes overlap past a caustic focus) adds
// (albedo / pi) E_perp(y) max(0, -t_hat.z), attenuated along the beam and back to the eye.
void PixelIntegrator::addReceiverSunlight(const RayEnd& end, RadianceTerms& out) const {
  const Optics& o = m_.optics;
  const double len = end.length;
  const Rgb& albedo = end.albedo;
  const Vec3 y = e_ + len * v_;
  for (const uint32_t c : candidates_) {
    const Model::Chunk& ch = m_.chunks[c];
    const Piece pc = chunkPiece(m_.volumes[ch.volume], ch.index);
    double s[3], w1[3], w2[3];
    const int n = preimages(pc, len, s, w1, w2);
    for (int k = 0; k < n; ++k) {
      const FieldSample f = fieldAt(*pc.volume, w1[k], w2[k], s[k]);
      if (!(f.irradiance > 0.0)) continue;
      const double facing = std::max(0.0, -dot(end.normal, f.tHat));
      if (!(facing > 0.0) || shadowedAt(m_.scene, y, f.tHat, end.object)) continue;
      const double value = f.irradiance * facing / kPi;
      const double path = s[k] * f.tLength + len;
      for (int q = 0; q < 3; ++q) out.receivers[q] += albedo[q] * o.eSun[q] * value * std::exp(-o.c[q] * path);
    }
  }
}

// The initial panels of every chunk whose box the ray meets within shaftLen.
void PixelIntegrator::collectPanels(double shaftLen) {
  // Ray frame for the side patches.
  const Vec3 axis = std::abs(v_[0]) < 0.6 ? Vec3{1, 0, 0} : (std::abs(v_[1]) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  b1_ = normalize(cross(v_, axis));
  b2_ = cross(v_, b1_);

  candidates_.clear();
  const Vec3 so = shearPoint(m_.shear, e_), sd = shearPoint(m_.shear, v_);
  double origin[3], inv[3];
  for (int a = 0; a < 3; ++a) {
    origin[a] = so[a];
    inv[a] = 1.0 / sd[a];
  }
  m_.bvh.query(origin, inv, shaftLen, candidates_);

  pieces_.clear();
  panels_.clear();
  for (uint32_t c : candidates_) addChunk(c, shaftLen);
}

// First pass: one G7-K15 per panel, unweighted; then the channel weights (1 / the channel's total)
// and the heap of the panels by weighted error. Returns the sum of the weighted errors.
double PixelIntegrator::firstPass() {
  weight_[0] = weight_[1] = weight_[2] = 0.0;
  double total[3] = {0, 0, 0};
  for (Panel& p : panels_) {
    panel(p.piece, p.a, p.b, 0, p);
    for (int ch = 0; ch < 3; ++ch) total[ch] += p.val[ch];
  }
  for (int ch = 0; ch < 3; ++ch) weight_[ch] = total[ch] > 0.0 ? 1.0 / total[ch] : 0.0;
  double errSum = 0.0;
  heap_.clear();
  for (uint32_t k = 0; k < panels_.size(); ++k) {
    Panel& p = panels_[k];
    p.priority = 0.0;
    for (int ch = 0; ch < 3; ++ch) p.priority = std::max(p.priority, p.err[ch] * weight_[ch]);
    errSum += p.priority;
    if (p.priority > 0.0) heap_.push_back(k);
  }
  std::make_heap(heap_.begin(), heap_.end(), heapOrder());
  return errSum;
}

// Global adaptive refinement: bisects the panel of largest weighted error until the sum of the
// weighted errors is below relTol or the pixel's evaluation budget is spent.
void PixelIntegrator::refine(double errSum, double relTol) {
  const auto less = heapOrder();
  const uint64_t budgetEnd = evaluations + kMaxEvaluationsPerPixel;
  while (!heap_.empty() && evaluations < budgetEnd) {
    if (errSum <= relTol) {
      errSum = 0.0;  // re-sum exactly: the running sum drifts
      for (const uint32_t k : heap_) errSum += panels_[k].priority;
      if (errSum <= relTol) break;
    }
    std::pop_heap(heap_.begin(), heap_.end(), less);
    const uint32_t k = heap_.back();
    heap_.pop_back();
    const Panel old = panels_[k];
    errSum -= old.priority;
    const double mid = 0.5 * (old.a + old.b);
    if (old.depth >= kMaxBisections || !(mid > old.a && mid < old.b)) continue;  // frozen, error kept
    Panel left, right;
    panel(old.piece, old.a, mid, old.depth + 1, left);
    panel(old.piece, mid, old.b, old.depth + 1, right);
    panels_[k] = left;
    panels_.push_back(right);
    errSum += left.priority + right.priority;
    if (left.priority > 0.0) {
      heap_.push_back(k);
      std::push_heap(heap_.begin(), heap_.end(), less);
    }
    if (right.priority > 0.0) {
      heap_.push_back(uint32_t(panels_.size() - 1));
      std::push_heap(heap_.begin(), heap_.end(), less);
    }
  }
}

// The shaft term and its estimated relative error from the panels' values and errors.
void PixelIntegrator::addShafts(RadianceTerms& out) const {
  const Optics& o = m_.optics;
  double total[3] = {0, 0, 0}, err[3] = {0, 0, 0};
  for (const Panel& p : panels_) {
    for (int ch = 0; ch < 3; ++ch) {
      total[ch] += p.val[ch];
      err[ch] += p.err[ch];
    }
  }
  for (int ch = 0; ch < 3; ++ch) {
    const double scale = o.b[ch] * o.eSun[ch];
    out.shafts[ch] = scale * total[ch];
    if (total[ch] > 0.0 && scale > 0.0) out.errorEstimate = std::max(out.errorEstimate, err[ch] / total[ch]);
  }
}

RadianceTerms PixelIntegrator::run(uint32_t i, uint32_t j, double relTol) {
  RadianceTerms out;
  e_ = m_.eye;
  v_ = viewDirection(i, j);
  RayEnd end = traceSurface(m_, e_, v_);
  if (!end.underWater) return out;
  endAtReceivers(m_.scene, e_, v_, end);
  addAmbientAndSurface(end, out);
  // The shafts live in the illumination volumes, which begin at the surface *mesh* (the triangle
  // S_k at s = 0), exactly as on the GPU: their integral is cut only by max_distance, and where
  // the analytic surface dips below the mesh the light between the two still counts
  // (docs/conventions.md). The ambient and surface terms above use the analytic surface. The floor
  // ends the shafts too.
  const double shaftLen = end.receiver ? end.length : m_.scene.render.maxDistance;
  if (!(end.length > 0.0) || m_.bvh.empty()) return out;
  collectPanels(shaftLen);
  if (end.receiver) addReceiverSunlight(end, out);
  if (panels_.empty()) return out;
  refine(firstPass(), relTol);
  addShafts(out);
  return out;
}

}  // namespace
}  // namespace reference

ReferenceResult renderReference(const Scene& scene, const ReferenceOptions& options) {
  using namespace reference;
  const auto start = std::chrono::steady_clock::now();
  const std::unique_ptr<Model> model = buildModel(scene);
  const uint32_t w = scene.camera.width, h = scene.camera.height;
  ReferenceResult result;
  result.image = ImageRgb(w, h);
  unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, h);

  std::atomic<uint32_t> nextRow{0}, rowsDone{0};
  std::vector<double> rowError(h, 0.0);
  std::mutex statsMutex;
  uint64_t intervals = 0, evaluations = 0;
  std::exception_ptr failure;
  auto worker = [&]() {
    try {
      PixelIntegrator integrator(*model);
      for (uint32_t j; (j = nextRow.fetch_add(1)) < h;) {
        double maxErr = 0.0;
        for (uint32_t i = 0; i < w; ++i) {
          const RadianceTerms t = integrator.run(i, j, options.relativeTolerance);
          float* px = result.image.at(i, j);
          for (int k = 0; k < 3; ++k) px[k] = float(t.shafts[k] + t.ambient[k] + t.surface[k] + t.receivers[k]);
          maxErr = std::max(maxErr, t.errorEstimate);
        }
        rowError[j] = maxErr;
        rowsDone.fetch_add(1);
      }
      std::lock_guard lock(statsMutex);
      intervals += integrator.intervals;
      evaluations += integrator.evaluations;
    } catch (...) {
      std::lock_guard lock(statsMutex);
      if (!failure) failure = std::current_exception();
      nextRow.store(h);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  double reported = -1.0;
  while (rowsDone.load() < h) {
    {
      std::lock_guard lock(statsMutex);
      if (failure) break;
    }
    const double f = double(rowsDone.load()) / double(h);
    if (options.progress && f > reported) {
      options.progress(f);
      reported = f;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (options.progress && reported < 1.0) options.progress(1.0);

  result.stats.errorEstimate = *std::max_element(rowError.begin(), rowError.end());
  result.stats.volumeIntervals = intervals;
  result.stats.evaluations = evaluations;
  result.stats.volumes = model->volumes.size();
  result.stats.chunks = model->chunks.size();
  result.stats.setupSeconds = model->setupSeconds;
  result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

RadianceTerms referencePixel(const Scene& scene, uint32_t i, uint32_t j, double relTol) {
  using namespace reference;
  if (i >= scene.camera.width || j >= scene.camera.height) throw std::out_of_range("referencePixel: pixel outside the image");
  const std::unique_ptr<Model> model = buildModel(scene);
  PixelIntegrator integrator(*model);
  return integrator.run(i, j, relTol);
}

}  // namespace lightshafts
