// lightshafts: the one header of structs, bindings and constants shared by GLSL and C++.
// Included by every shader and by engine/src (C++ sees it through namespace lightshafts::gpu).
// Layouts: std430 storage buffers. Structs use vec4/uvec4/scalars, and vec3 only where a scalar
// fills the rest of its 16 bytes, so that C++ (glm) and GLSL agree without padding rules;
// static_asserts (sizes, and FrameUniforms' offsets) sit at the end.
#ifndef LIGHTSHAFTS_INTERFACE_H
#define LIGHTSHAFTS_INTERFACE_H

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
namespace lightshafts::gpu {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
using uint = uint32_t;
#define LIGHTSHAFTS_CONST constexpr
#else
#define LIGHTSHAFTS_CONST const
#endif

// ---- model constants (docs/conventions.md) ---------------------------------------------------
// Near plane of the decomposition [m]: volumes are clipped at this view depth. A ray loses at most
// this much path inside a volume that straddles the plane without containing the eye.
LIGHTSHAFTS_CONST float kNearPlane = 1.0e-3;
// The sun's-disc regulariser of caustic foci: the perpendicular cross-section ratio D = |J| |n.t|
// is replaced by (D^4 + eps^4)^(1/4), eps = min(pi (s alpha_w)^2 / A0, kFocusEpsMax). The cap keeps
// the regulariser from removing flux far from foci when the sun's blur exceeds a grid cell (a
// per-volume model cannot spread light into its neighbours); it bounds the peak concentration.
LIGHTSHAFTS_CONST float kFocusEpsMax = 1.0 / 64.0;
// Truncation (docs/conventions.md): a beam is kept to s_eye + ln(1/render.tolerance) / c_min, s_eye its
// distance down to the eye's depth along t (descent |t_z| floored at kMinBeamDescent); the budget
// ln(1/tolerance) travels in FrameUniforms::truncationBudget (ln(1e6) = 13.8 by default).
LIGHTSHAFTS_CONST float kMinBeamDescent = 0.05;
LIGHTSHAFTS_CONST uint kMaxWaves = 64;
// Submerged objects (scene.objects; Limits::maxObjects), and their shapes in FrameUniforms.
LIGHTSHAFTS_CONST uint kMaxObjects = 16;
LIGHTSHAFTS_CONST float kObjectBox = 0.0;
LIGHTSHAFTS_CONST float kObjectSphere = 1.0;
LIGHTSHAFTS_CONST float kObjectMesh = 2.0;
// A fragment's segment keeps at most this many disjoint shadow intervals (objects.glsl: a mesh's
// triangles each add one; beyond it the nearest two merge, darkening the lit gap between them).
LIGHTSHAFTS_CONST int kMaxShadowParts = 24;
LIGHTSHAFTS_CONST uint kNoObject = 0xffffffffu;  // a receiver that is the floor
// The sub-volume vertex buffer holds one batch of triangles (its size stays within the device's
// maxStorageBufferRange and the renderer's memory budget); a frame emits and draws up to this many
// batches in turn.
LIGHTSHAFTS_CONST uint kMaxBatches = 64;
// Volume hulls (hulls.comp) are clipped to the screen widened by this factor (a margin against
// rounding at the border; the rasteriser clips the rest), and hulls smaller than kMinHullPixels of
// a pixel are dropped (they hold a pixel centre only by rare coincidence, and carry no light).
LIGHTSHAFTS_CONST float kHullGuard = 1.02;
LIGHTSHAFTS_CONST float kMinHullPixels = 1.0e-6;
// volumes.frag: tolerance of the face parameters at a piece's edges (inclusive, so that a ray
// through an edge is seen by both faces rather than by neither; the nearest entry and exit are
// kept, so the duplicate changes nothing).
LIGHTSHAFTS_CONST float kEdgeTolerance = 1.0e-5;
// The eye and a piece (hulls.comp): inside by more than kEyeInsideMargin of the piece's
// coordinates, or on its boundary (within kEyeNearMargin): then each fragment decides by the point
// kEyeProbe of the piece's size along its ray (volumes.frag), so that the piece the rays enter
// through a face that holds the eye is entered at the eye, and the one they leave is not crossed.
LIGHTSHAFTS_CONST float kEyeInsideMargin = 1.0e-6;
LIGHTSHAFTS_CONST float kEyeNearMargin = 1.0e-3;
LIGHTSHAFTS_CONST float kEyeProbe = 1.0e-4;
// volumes.frag: a face hit up to this far behind the eye [m of view depth] is one at the eye
// (rounding of a face through the eye).
LIGHTSHAFTS_CONST float kEyeFaceTolerance = 1.0e-5;
// volumes.frag: most sub-segments a fragment integrates over (render.shape/focus_tolerance)
LIGHTSHAFTS_CONST uint kMaxSubSegments = 16;

// ---- decomposition guard bands and tolerances (volume_view.glsl, decompose.comp, volumes.frag) --
// Frustum culling keeps a volume unless all its corners lie beyond one side of the frustum widened
// by kCullGuard (1%: corners exactly on a side, up to rounding, keep their volume).
LIGHTSHAFTS_CONST float kCullGuard = 1.01;
// trimToView narrows a volume's s-range to where its cross-section meets the frustum widened by
// kTrimGuard (5% against rounding: the trim may cut nothing that reaches a pixel centre).
LIGHTSHAFTS_CONST float kTrimGuard = 1.05;
// The tetrahedra path (decompose.comp) clips region faces by the near plane and the sides widened
// by kTetClipGuard, and takes its fast path when every vertex lies inside that same band: one
// constant for both, or the fast path would skip a clip the slow path makes. 25%: a wider band
// (4x) let far-reaching projected tetrahedra add up to 2.4x the light on flat water with 50 m cells.
LIGHTSHAFTS_CONST float kTetClipGuard = 1.25;
// decompose.comp: polygon vertices closer than this fraction of the region's size coincide;
// tetrahedra with |det| below kTetDegenerate x size^3 have no volume (and no light); the eye within
// kTetFaceTolerance x size of a face is on it (its cap entry is the eye); regions smaller than
// kMinRegionPixels of a pixel are dropped.
LIGHTSHAFTS_CONST float kPolygonMergeTolerance = 1.0e-6;
LIGHTSHAFTS_CONST float kTetDegenerate = 1.0e-9;
LIGHTSHAFTS_CONST float kTetFaceTolerance = 1.0e-6;
LIGHTSHAFTS_CONST float kMinRegionPixels = 1.0e-3;
// splitLevels (volume_view.glsl): the cross-section polynomial is linear where its quadratic
// coefficient is below kLinearTolerance x the others; foci within kFocusMargin of the range's ends
// are not split at (the piece beside them would be empty).
LIGHTSHAFTS_CONST float kLinearTolerance = 1.0e-12;
LIGHTSHAFTS_CONST float kFocusMargin = 1.0e-3;
// volumes.frag: a Newton step for the volume coordinates on a ray is kept when they lie in the
// piece within kCoordsTolerance of its size (near a focus a step may leave it).
LIGHTSHAFTS_CONST float kCoordsTolerance = 1.0e-2;
// volume.glsl: floor of the sun's-disc regulariser eps (the caustic's flux ratio stays finite at s = 0).
LIGHTSHAFTS_CONST float kFocusEpsMin = 1.0e-8;
// volume_range.glsl: a volume's rays end this fraction (and this many metres) beyond the s where
// all of them are below the floor, so that the floor ends the view rays inside the piece.
LIGHTSHAFTS_CONST float kFloorTrimGuard = 1.0e-2;
// volumes.frag: Newton steps for the volume coordinates of the floor point a ray ends on (the floor
// shows the irradiance there directly; the segment's nodes take two).
LIGHTSHAFTS_CONST int kFloorNewtonSteps = 6;
// composite.frag: the surface search's upper end is pushed this far [m] past the highest crest.
LIGHTSHAFTS_CONST float kSurfaceSearchSlack = 1.0e-4;

// ---- workgroup sizes ----------------------------------------------------------------------------
// Macros, not constants: a constant in local_size_x makes SPIR-V use LocalSizeId, which needs the
// maintenance4 feature that a host device may not have enabled.
#define LIGHTSHAFTS_SURFACE_GROUP_SIZE 64
#define LIGHTSHAFTS_DECOMPOSE_GROUP_SIZE 64
#define LIGHTSHAFTS_SCAN_GROUP_SIZE 1024
#define LIGHTSHAFTS_OCCLUDER_TILES_GROUP_SIZE 64
#define LIGHTSHAFTS_ROW_REFINE_GROUP_SIZE 8
LIGHTSHAFTS_CONST uint kSurfaceGroupSize = LIGHTSHAFTS_SURFACE_GROUP_SIZE;
LIGHTSHAFTS_CONST uint kDecomposeGroupSize = LIGHTSHAFTS_DECOMPOSE_GROUP_SIZE;
LIGHTSHAFTS_CONST uint kScanGroupSize = LIGHTSHAFTS_SCAN_GROUP_SIZE;
LIGHTSHAFTS_CONST uint kOccluderTilesGroupSize = LIGHTSHAFTS_OCCLUDER_TILES_GROUP_SIZE;
LIGHTSHAFTS_CONST uint kRowRefineGroupSize = LIGHTSHAFTS_ROW_REFINE_GROUP_SIZE;  // row_refine.comp: 8 x 8 pixels
// The row step's refinement (render.shafts_row_tolerance): the frame's pixels in square tiles of
// this side, a tile marked where one of its pixels is drawn again (row_refine.comp), so that the
// refining draw (volumes.vert) drops every hull triangle whose bounding box meets no marked tile.
LIGHTSHAFTS_CONST uint kRowTile = 8;
// Host occluders: the map's texels are summarised per square tile of this side (the least depth in
// it, occluder_tiles.comp), so a segment's walk skips the tiles it passes in front of.
LIGHTSHAFTS_CONST uint kOccluderTile = 16;

// ---- bindings (set 0) -----------------------------------------------------------------------------
LIGHTSHAFTS_CONST uint kBindingFrame = 0;     // FrameUniforms (a read-only storage buffer; common.glsl says why)
LIGHTSHAFTS_CONST uint kBindingSurface = 1;   // SurfaceVertexGpu[N*N]
LIGHTSHAFTS_CONST uint kBindingCounts = 2;    // uint[volumes + 1]: per-volume triangle counts, then offsets
LIGHTSHAFTS_CONST uint kBindingVertices = 3;  // ShaftVertexGpu[capacity * 3]
LIGHTSHAFTS_CONST uint kBindingCounters = 4;  // CountersGpu (indirect draw arguments first)
LIGHTSHAFTS_CONST uint kBindingDepth = 5;     // sampler2D of the host's depth (optional)
LIGHTSHAFTS_CONST uint kBindingLodVolumes = 6;  // LodVolumeGpu[volumeCount] (per slot; read when lodIndexed)
LIGHTSHAFTS_CONST uint kBindingLodBlocks = 7;   // LodBlockGpu[lodBlocks] (per slot)
LIGHTSHAFTS_CONST uint kBindingLodScale = 8;    // float[lodBlocks]: each coarse block's flux scale (lod_flux.comp)
LIGHTSHAFTS_CONST uint kBindingObjectTriangles = 9;  // vec4[3 * triangles]: the meshes' triangles (xyz; scene coordinates)
LIGHTSHAFTS_CONST uint kBindingOccluders = 10;  // sampler2D of the host's occluder depth in light space (optional)
LIGHTSHAFTS_CONST uint kBindingOccluderTiles = 11;  // float[tiles]: each kOccluderTile^2 tile's least depth (per slot)
// sampler2D of the shafts drawn at every render.shafts_row_step-th row (per slot; the composite
// interpolates them between the rows; the placeholder when every row is drawn).
LIGHTSHAFTS_CONST uint kBindingShaftRows = 12;
// The row step's refinement (per slot): an r32f image of the frame's size, 1 where the pixel's
// shafts are drawn again at its own row (the drawn rows' curvature says the interpolation there
// errs by more than render.shafts_row_tolerance), 0 where the composite interpolates (a storage
// image in row_refine.comp, sampled by the composite; the refining draw tests the same marks as
// stencil, kBindingRowStencil); and the marked tiles
// (kRowTile): uint[tilesX * tilesY] marks, then their summed-area table uint[(tilesX + 1) * (tilesY + 1)].
LIGHTSHAFTS_CONST uint kBindingRowFlags = 13;
LIGHTSHAFTS_CONST uint kBindingRowTiles = 14;
// The same marks as bytes (uint[ceil(width / 4) * height], four pixels a word), copied into the
// refining draw's stencil attachment: lavapipe skips a block of fragments that an early stencil
// test rejects, where a discard (or any branch) in the shader still runs the shader.
LIGHTSHAFTS_CONST uint kBindingRowStencil = 15;

// LodVolumeGpu.block of a volume that is one triangle of a grid cell (its flux needs no scale).
LIGHTSHAFTS_CONST uint kLodFineVolume = 0xffffffffu;

// ShaftVertexGpu.flags
LIGHTSHAFTS_CONST uint kFlagEyeEntry = 1u;  // the segment starts at the eye (the eye is inside the volume)
LIGHTSHAFTS_CONST uint kFlagEyeNear = 2u;   // HullVertexGpu: the eye lies on the piece's boundary (within a margin)
// HullVertexGpu: the piece folds (det dx/dC changes sign across its cross-section: it lies between
// one corner ray's focus and another's), so a point in it can have several preimages; the
// fragment sums the light over all of them (volumes.frag, foldedLight).
LIGHTSHAFTS_CONST uint kFlagFolded = 4u;
// Sub-intervals of the s-range a folded piece's fragment samples (two Gauss-Legendre nodes each).
LIGHTSHAFTS_CONST uint kFoldedSubSegments = 8;

// Specialization constant ids.
LIGHTSHAFTS_CONST uint kSpecEmit = 0;        // decompose: false = count pass, true = emit pass
LIGHTSHAFTS_CONST uint kSpecQuadrature = 1;  // shafts.frag: 0 closed form, 2 / 4 Gauss-Legendre points
LIGHTSHAFTS_CONST uint kSpecPhase = 2;       // 0 isotropic, 1 Henyey-Greenstein
LIGHTSHAFTS_CONST uint kSpecHasSky = 3;      // composite: surface term present
LIGHTSHAFTS_CONST uint kSpecHasAmbient = 4;  // composite: ambient term present
LIGHTSHAFTS_CONST uint kSpecHasDepth = 5;    // host depth buffer bound
LIGHTSHAFTS_CONST uint kSpecTrivial = 6;     // shafts / volumes.frag: kShading* (bench limit and count modes)
LIGHTSHAFTS_CONST uint kSpecHasObjects = 7;  // volumes.frag: scene.objects present (their shadows split the segments)
LIGHTSHAFTS_CONST uint kSpecHasReceivers = 8;  // volumes.frag: a floor or objects present (view rays may end on them)
LIGHTSHAFTS_CONST uint kSpecHasOccluders = 9;  // volumes.frag: a host occluder depth bound (FrameInputs::occluders)
LIGHTSHAFTS_CONST uint kSpecRarePieces = 10;   // volumes.vert/.frag: this draw is of the rare pieces (the eye in or on them, folded)
LIGHTSHAFTS_CONST uint kSpecWaveCount = 11;    // composite.frag: the scene's wave count when at most kMaxHeldWaves, else 0
LIGHTSHAFTS_CONST uint kSpecShaftRows = 12;    // composite.frag: the shafts were drawn at every shaftsRowStep-th row: add them, interpolated
LIGHTSHAFTS_CONST uint kSpecRowRefine = 13;    // volumes.vert/.frag: the refining draw (marked pixels only); composite.frag: marked pixels are not interpolated
LIGHTSHAFTS_CONST uint kSpecRowRefineStage = 14;  // row_refine.comp: 0 marks pixels and tiles, 1 sums the tiles
// The composite pass holds up to this many waves in registers (their wave vectors computed once per
// pixel) for its surface search: a storage-buffer read in the fragment stage is a per-lane loop on
// lavapipe, and the search evaluates the height field up to 120 times per pixel.
LIGHTSHAFTS_CONST uint kMaxHeldWaves = 16;

// Shading modes of the shafts fragment stages (specialization constant kSpecTrivial).
LIGHTSHAFTS_CONST uint kShadingFull = 0u;
LIGHTSHAFTS_CONST uint kShadingTrivial = 1u;  // constant colour: the raster cost without the light field
LIGHTSHAFTS_CONST uint kShadingCount = 2u;    // R = sub-volumes the ray crosses (exactly), G = fragments shaded

// The frame parameters (binding kBindingFrame, std430). Named fields only: each vec3 is followed by
// the scalar that fills its 16-byte slot (std430 aligns a vec3 to 16 bytes; glm::vec3 is 12 bytes),
// so C++ and GLSL agree; the offsetof static_asserts at the end hold that.
struct FrameUniforms {
  vec3 eye;            float tanHalfFovX;       // eye position [m]; tan(fov_y / 2) * aspect
  vec3 right;          float tanHalfFovY;       // camera right (unit); tan(fov_y / 2)
  vec3 up;             float maxDistance;       // camera up (unit); render.max_distance [m]
  vec3 forward;        float nearPlane;         // view direction (unit); kNearPlane [m]
  vec3 toSun;          float sunRadiusInWater;  // unit vector to the sun; its angular radius in water [rad]
  vec3 sunIrradiance;  float ior;               // E_sun [W/m^2] (rgb); water index of refraction
  vec3 extinction;     float minExtinction;     // c = a + b [1/m] (rgb); its smallest channel
  vec3 scattering;     float hgG;               // b [1/m] (rgb); Henyey-Greenstein g (0: isotropic)
  vec3 ambient;        float truncationBudget;  // ambient radiance A (rgb); ln(1 / render.tolerance)
  vec3 sky;            float maxWaveHeight;     // sky radiance (rgb); sum of |A_k| [m]
  vec2 viewport;       vec2 invViewport;        // width, height [pixels]; their reciprocals
  float surfaceSize;   float surfaceCenterX;    float surfaceCenterY; float gridStep;  // [m]
  uint gridN;          uint waveCount;          uint volumeCount;     uint batchCapacity;  // N = vertices per side; triangles per batch
  uint minPieces;      uint splitFoci;          uint hostDepth;       uint opaqueZero;  // render.segments; 0/1; 0 none, 1 standard, 2 reversed; always 0 (a loop bound the compiler cannot see through)
  float shapeTolerance; float focusTolerance;   float depthA;         float depthB;  // render.*_tolerance; host depth d -> view depth z = depthB / (d - depthA)
  // Level of detail of waves (engine/src/lod/surface_lod.h): 1 = volume v's corners are
  // LodVolumeGpu[v] (volumeCount of them), 0 = the grid's two triangles per cell; coarse blocks.
  uint lodIndexed;     uint lodBlocks;          uint foldPreimages;   uint shaftsRowStep;  // (above); render.fold_preimages 0/1; the row step the shafts are drawn at (1: every row)
  vec3 floorAlbedo;    float floorDepth;        // the floor z = -floorDepth (0: none) and its albedo (rgb)
  uint objectCount;    float rowTolerance;      uint rowTilesX;       uint rowTilesY;  // scene.objects (<= kMaxObjects); render.shafts_row_tolerance (0: no refinement); the frame in kRowTile tiles
  // Object i: objectShape[i] = (min, kObjectBox), (centre, kObjectSphere) or (bounding box min,
  // kObjectMesh); objectSize[i] = (max, 0), (radius, 0, 0, 0) or (bounding box max, first triangle);
  // objectAlbedo[i] = (albedo, 0) or, for a mesh, (albedo, triangle count). The mesh's two numbers
  // are floats holding integers (exact below 2^24; limits().maxMeshTriangles is 2^16).
  vec4 objectShape[kMaxObjects];
  vec4 objectSize[kMaxObjects];
  vec4 objectAlbedo[kMaxObjects];
  // One wave each (docs/conventions.md: height A cos(k (x cos d + y sin d) - phase)): (A [m],
  // wave number k [rad/m], direction d [rad], phase incl. omega t, reduced to [-pi, pi] [rad]).
  // A vec4, not a struct of four floats: lavapipe loads a struct member by member, and the
  // composite's surface search (96 steps x the waves) took 40 % longer; common.glsl's wave(i)
  // names the lanes.
  vec4 waves[kMaxWaves];
  // Host occluders (renderer.h: OccluderDepth): scene coordinates -> light-space clip (x, y in
  // [-1, 1], depth in [0, 1]); the map's size in texels; the depth bias a point must exceed the
  // stored depth by to be in shadow. Read only where kSpecHasOccluders is set.
  mat4 occluderWorldToClip;
  vec2 occluderTexels; float occluderBias; uint occluderTilesX;  // the map's width in tiles (kOccluderTile)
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

// Level of detail (engine/src/lod/surface_lod.h): one drawn volume, its three grid vertices and
// the coarse block it belongs to (kLodFineVolume: a cell's own triangle).
struct LodVolumeGpu {
  uint v0;
  uint v1;
  uint v2;
  uint block;
};

// A coarse block of 2^L x 2^L cells from cell (i0, j0), and its volumes
// [firstVolume, firstVolume + volumeCount) (2 to 8 triangles, contiguous).
struct LodBlockGpu {
  uint origin;  // i0 | j0 << 16 (surface.resolution <= 4096)
  uint cells;   // 2^L
  uint firstVolume;
  uint volumeCount;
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
static_assert(sizeof(FrameUniforms) == 16 * 18 + 48 * kMaxObjects + 16 * kMaxWaves + 80);
// std430 offsets of FrameUniforms (a vec3 starts a 16-byte slot; the scalar after it fills it).
static_assert(offsetof(FrameUniforms, tanHalfFovX) == 12 && offsetof(FrameUniforms, right) == 16);
static_assert(offsetof(FrameUniforms, maxDistance) == 44 && offsetof(FrameUniforms, nearPlane) == 60);
static_assert(offsetof(FrameUniforms, sunRadiusInWater) == 76 && offsetof(FrameUniforms, ior) == 92);
static_assert(offsetof(FrameUniforms, minExtinction) == 108 && offsetof(FrameUniforms, hgG) == 124);
static_assert(offsetof(FrameUniforms, truncationBudget) == 140 && offsetof(FrameUniforms, maxWaveHeight) == 156);
static_assert(offsetof(FrameUniforms, viewport) == 160 && offsetof(FrameUniforms, invViewport) == 168);
static_assert(offsetof(FrameUniforms, surfaceSize) == 176 && offsetof(FrameUniforms, gridN) == 192);
static_assert(offsetof(FrameUniforms, minPieces) == 208 && offsetof(FrameUniforms, shapeTolerance) == 224);
static_assert(offsetof(FrameUniforms, depthB) == 236 && offsetof(FrameUniforms, lodIndexed) == 240);
static_assert(offsetof(FrameUniforms, floorDepth) == 268 && offsetof(FrameUniforms, objectCount) == 272);
static_assert(offsetof(FrameUniforms, objectShape) == 288 && offsetof(FrameUniforms, waves) == 288 + 48 * kMaxObjects);
static_assert(offsetof(FrameUniforms, occluderWorldToClip) == 288 + 48 * kMaxObjects + 16 * kMaxWaves);
static_assert(sizeof(SurfaceVertexGpu) == 48);
static_assert(sizeof(ShaftVertexGpu) == 48);
static_assert(sizeof(HullVertexGpu) == 32);
static_assert(sizeof(CountersGpu) == 16 + 16 * kMaxBatches);
static_assert(sizeof(BatchPush) == 8);
static_assert(sizeof(LodVolumeGpu) == 16 && sizeof(LodBlockGpu) == 16);
}  // namespace lightshafts::gpu
#endif

#endif  // LIGHTSHAFTS_INTERFACE_H
