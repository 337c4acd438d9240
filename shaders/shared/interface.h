// lightshafts: the one header of structs, bindings and constants shared by GLSL and C++.
// Included by every shader and by engine/src (C++ sees it through namespace lightshafts::gpu).
// Layouts: std140 for the uniform block, std430 for storage buffers; only vec4/uvec4/scalars are
// used so that C++ (glm) and GLSL agree without padding rules. static_asserts sit at the end.
#ifndef LIGHTSHAFTS_INTERFACE_H
#define LIGHTSHAFTS_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace lightshafts::gpu {
using vec2 = glm::vec2;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using uint = uint32_t;
#define LS_CONST constexpr
#else
#define LS_CONST const
#endif

// ---- model constants (docs/conventions.md) ---------------------------------------------------
// Near plane of the decomposition [m]: volumes are clipped at this view depth. A ray loses at most
// this much path inside a volume that straddles the plane without containing the eye.
LS_CONST float kNearPlane = 1.0e-3;
// The sun's-disc regulariser of caustic foci: the perpendicular cross-section ratio D = |J| |n.t|
// is replaced by (D^4 + eps^4)^(1/4), eps = min(pi (s alpha_w)^2 / A0, kFocusEpsMax). The cap keeps
// the regulariser from removing flux far from foci when the sun's blur exceeds a grid cell (a
// per-volume model cannot spread light into its neighbours); it bounds the peak concentration.
LS_CONST float kFocusEpsMax = 1.0 / 64.0;
// Truncation (docs/conventions.md): a beam is kept to s_eye + ln(1/render.tolerance) / c_min, s_eye its
// distance down to the eye's depth along t (descent |t_z| floored at kMinBeamDescent); the budget
// ln(1/tolerance) travels in FrameUniforms::ambient.w (ln(1e6) = 13.8 by default).
LS_CONST float kMinBeamDescent = 0.05;
LS_CONST uint kMaxWaves = 64;
// The sub-volume vertex buffer holds one batch of triangles (its size stays within the device's
// maxStorageBufferRange and the renderer's memory budget); a frame emits and draws up to this many
// batches in turn.
LS_CONST uint kMaxBatches = 64;
// Volume hulls (hulls.comp) are clipped to the screen widened by this factor (a margin against
// rounding at the border; the rasteriser clips the rest), and hulls smaller than kMinHullPixels of
// a pixel are dropped (they hold a pixel centre only by rare coincidence, and carry no light).
LS_CONST float kHullGuard = 1.02;
LS_CONST float kMinHullPixels = 1.0e-6;
// volumes.frag: tolerance of the face parameters at a piece's edges (inclusive, so that a ray
// through an edge is seen by both faces rather than by neither; the nearest entry and exit are
// kept, so the duplicate changes nothing).
LS_CONST float kEdgeTolerance = 1.0e-5;
// The eye and a piece (hulls.comp): inside by more than kEyeInsideMargin of the piece's
// coordinates, or on its boundary (within kEyeNearMargin): then each fragment decides by the point
// kEyeProbe of the piece's size along its ray (volumes.frag), so that the piece the rays enter
// through a face that holds the eye is entered at the eye, and the one they leave is not crossed.
LS_CONST float kEyeInsideMargin = 1.0e-6;
LS_CONST float kEyeNearMargin = 1.0e-3;
LS_CONST float kEyeProbe = 1.0e-4;
// volumes.frag: a face hit up to this far behind the eye [m of view depth] is one at the eye
// (rounding of a face through the eye).
LS_CONST float kEyeFaceTolerance = 1.0e-5;
// volumes.frag: most sub-segments a fragment integrates over (render.shape/focus_tolerance)
LS_CONST uint kMaxSubSegments = 16;

// ---- workgroup sizes ----------------------------------------------------------------------------
// Macros, not constants: a constant in local_size_x makes SPIR-V use LocalSizeId, which needs the
// maintenance4 feature that a host device may not have enabled.
#define LS_SURFACE_GROUP_SIZE 64
#define LS_DECOMPOSE_GROUP_SIZE 64
#define LS_SCAN_GROUP_SIZE 1024
LS_CONST uint kSurfaceGroupSize = LS_SURFACE_GROUP_SIZE;
LS_CONST uint kDecomposeGroupSize = LS_DECOMPOSE_GROUP_SIZE;
LS_CONST uint kScanGroupSize = LS_SCAN_GROUP_SIZE;

// ---- bindings (set 0) -----------------------------------------------------------------------------
LS_CONST uint kBindingFrame = 0;     // FrameUniforms (a read-only storage buffer; common.glsl says why)
LS_CONST uint kBindingSurface = 1;   // SurfaceVertexGpu[N*N]
LS_CONST uint kBindingCounts = 2;    // uint[volumes + 1]: per-volume triangle counts, then offsets
LS_CONST uint kBindingVertices = 3;  // ShaftVertexGpu[capacity * 3]
LS_CONST uint kBindingCounters = 4;  // CountersGpu (indirect draw arguments first)
LS_CONST uint kBindingDepth = 5;     // sampler2D of the host's depth (optional)

// ShaftVertexGpu.flags
LS_CONST uint kFlagEyeEntry = 1u;  // the segment starts at the eye (the eye is inside the volume)
LS_CONST uint kFlagEyeNear = 2u;   // HullVertexGpu: the eye lies on the piece's boundary (within a margin)

// Specialization constant ids.
LS_CONST uint kSpecEmit = 0;        // decompose: false = count pass, true = emit pass
LS_CONST uint kSpecQuadrature = 1;  // shafts.frag: 0 closed form, 2 / 4 Gauss-Legendre points
LS_CONST uint kSpecPhase = 2;       // 0 isotropic, 1 Henyey-Greenstein
LS_CONST uint kSpecHasSky = 3;      // composite: surface term present
LS_CONST uint kSpecHasAmbient = 4;  // composite: ambient term present
LS_CONST uint kSpecHasDepth = 5;    // host depth buffer bound
LS_CONST uint kSpecTrivial = 6;     // shafts / volumes.frag: kShading* (bench limit and count modes)

// Shading modes of the shafts fragment stages (specialization constant kSpecTrivial).
LS_CONST uint kShadingFull = 0u;
LS_CONST uint kShadingTrivial = 1u;  // constant colour: the raster cost without the light field
LS_CONST uint kShadingCount = 2u;    // R = sub-volumes the ray crosses (exactly), G = fragments shaded

struct FrameUniforms {
  vec4 eye;          // xyz eye [m]; w = tan(fov_y / 2) * aspect (tanX)
  vec4 right;        // xyz r; w = tan(fov_y / 2) (tanY)
  vec4 up;           // xyz u; w = max render distance [m]
  vec4 forward;      // xyz f; w = near plane [m]
  vec4 toSun;        // xyz unit vector to the sun; w = sun angular radius in water [rad]
  vec4 sunIrradiance;// rgb E_sun [W/m^2]; w = water ior
  vec4 extinction;   // rgb c [1/m]; w = min over channels
  vec4 scattering;   // rgb b [1/m]; w = HG g
  vec4 ambient;      // rgb A (radiance); w = ln(1 / render.tolerance), the truncation budget
  vec4 sky;          // rgb sky radiance; w = unused
  vec4 viewport;     // width, height, 1/width, 1/height [pixels]
  vec4 surface;      // size [m], center x, center y, grid step [m]
  uvec4 counts;      // N (vertices per side), wave count, volume count, triangles per batch
  uvec4 options;     // minimum pieces per volume, split foci (0/1), host depth (0 none, 1 standard, 2 reversed), 0 (opaque loop bound)
  vec4 tuning;       // shape tolerance, focus tolerance (render.* of the scene); host depth d = z + w / view depth
  vec4 waves[kMaxWaves];  // amplitude [m], k [rad/m], direction [rad], phase incl. omega t [rad]
};

struct SurfaceVertexGpu {
  vec4 position;    // xyz S; w = flux f/E_sun = T max(0, cos i)
  vec4 refracted;   // xyz unit refraction vector t; w = Fresnel T
  vec4 normal;      // xyz unit normal; w = max(0, cos i)
};

struct ShaftVertexGpu {
  vec4 entry;  // (C mu, mu): C = (w1, w2, s) at the entry point, mu = 1 / lambda (ray parameter)
  vec4 exit;   // same at the exit point; noperspective interpolation of both is exact
  vec2 ndc;    // clip-space xy (w = 1)
  uint volume; // illumination volume id
  uint flags;  // kFlag*
};

// One vertex of a volume piece's screen hull (render.decomposition = "volumes", hulls.comp): the
// fragment stage reads the piece's corners from the surface buffer by volume id and intersects its
// ray with the piece's exact faces (volumes.frag), so nothing but the piece is carried.
struct HullVertexGpu {
  vec2 ndc;     // clip-space xy (w = 1)
  vec2 sRange;  // the piece's [s0, s1] along the refraction vectors [m]
  uint volume;  // illumination volume id
  uint flags;   // kFlagEyeEntry: the eye lies inside the piece (decided once per piece)
  uint pad0;
  uint pad1;
};

struct CountersGpu {
  uint trianglesNeeded;  // total (> batches x batch capacity: overflow)
  uint volumesKept;      // volumes that emitted at least one triangle
  uint pad0;
  uint pad1;
  uvec4 draws[kMaxBatches];  // VkDrawIndirectCommand per batch, written by the scan pass
};

// Push constants of the emit pass: the window of global triangle slots this batch writes (slot s
// goes to vertices[(s - windowBegin) * 3 ...]).
struct BatchPush {
  uint windowBegin;
  uint windowEnd;
};

// Conventional method (Iwasaki et al. 2002, engine/src/passes/conventional_pass.cpp): one vertex of
// a projected tetrahedron's screen triangle, built on the CPU each frame and read through vertex
// input (location 0: clip, location 1: colour).
struct ConventionalVertexGpu {
  vec4 clip;   // clip-space position (x, y, 0, 1): the CPU clipped at the near plane already
  vec4 color;  // rgb: in-scattered radiance at this vertex (0 on the silhouette); w = unused
};

#ifdef __cplusplus
static_assert(sizeof(ConventionalVertexGpu) == 32);
static_assert(sizeof(FrameUniforms) == 16 * 15 + 16 * kMaxWaves);
static_assert(sizeof(SurfaceVertexGpu) == 48);
static_assert(sizeof(ShaftVertexGpu) == 48);
static_assert(sizeof(HullVertexGpu) == 32);
static_assert(sizeof(CountersGpu) == 16 + 16 * kMaxBatches);
static_assert(sizeof(BatchPush) == 8);
}  // namespace lightshafts::gpu
#endif

#endif  // LIGHTSHAFTS_INTERFACE_H
