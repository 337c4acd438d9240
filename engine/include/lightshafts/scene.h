// lightshafts: scene description shared by every method (GPU proposed method, CPU reference, ...).
//
// Conventions (docs/conventions.md): right-handed world, z up, metres. The mean water surface is
// z = 0 and water lies below the height field z = h(x, y). Radiance is W m^-2 sr^-1 per channel;
// the three RGB channels are independent wavelengths.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lightshafts {

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;
using Rgb = std::array<double, 3>;

// A camera keyframe of an animated shot (docs/scene-format.md, "camera.keyframes"): at shot time
// `time` [s] (frame / fps) the camera is at `position`, looks at `lookAt`, with `fovYDeg`.
struct CameraKeyframe {
  double time = 0.0;
  Vec3 position{0.0, 0.0, -4.0};
  Vec3 lookAt{6.0, 0.0, -1.0};
  double fovYDeg = 60.0;
};

struct Camera {
  Vec3 position{0.0, 0.0, -4.0};  // [m], must be under water for the shafts to be seen
  Vec3 lookAt{6.0, 0.0, -1.0};    // [m]
  Vec3 up{0.0, 0.0, 1.0};         // need not be orthogonal to the view direction
  double fovYDeg = 60.0;          // full vertical field of view, (0, 179]
  uint32_t width = 640;           // [pixels]
  uint32_t height = 480;          // [pixels]
  // Optional: keyframes of a moving camera, times strictly increasing. Empty: the camera above is
  // fixed. The renderer itself reads only position/lookAt/fovYDeg: sceneAtShotTime() evaluates them.
  std::vector<CameraKeyframe> keyframes;
};

struct Sun {
  double zenithDeg = 30.0;   // [0, 90]; 90 = on the horizon (no light enters flat water; wave facets facing the sun still refract it)
  double azimuthDeg = 0.0;   // from +x toward +y
  Rgb irradiance{1000.0, 1000.0, 1000.0};  // [W/m^2] on a plane facing the sun, above water
  double angularDiameterDeg = 0.53;        // [deg], >= 0; blurs caustic foci
};

enum class PhaseModel { Isotropic, HenyeyGreenstein };

struct Water {
  double ior = 1.333;
  Rgb absorption{0.34, 0.0565, 0.00922};  // a [1/m] (Pope & Fry 1997 at 650/550/450 nm)
  Rgb scattering{0.0017, 0.0035, 0.0079}; // b [1/m]
  PhaseModel phase = PhaseModel::HenyeyGreenstein;
  double g = 0.9;                          // HG asymmetry, (-1, 1)
  Rgb ambient{0.0, 0.0, 0.0};              // radiance A; in-scatter source is b * A
  Rgb extinction() const { return {absorption[0] + scattering[0], absorption[1] + scattering[1], absorption[2] + scattering[2]}; }  // c = a + b
};

struct Wave {
  double amplitude = 0.0;   // [m], >= 0
  double wavelength = 1.0;  // [m], > 0
  double directionDeg = 0.0;
  double phaseDeg = 0.0;
};

struct Surface {
  double size = 16.0;       // [m] side of the square patch
  Vec2 center{0.0, 0.0};    // [m]
  uint32_t resolution = 128;  // vertices per side, >= 2
  std::vector<Wave> waves;  // empty = flat water
  double time = 0.0;        // [s]; each wave's phase advances by omega*t, omega^2 = g k (deep water)
};

struct Sky {
  Rgb radiance{0.0, 0.0, 0.0};  // above-water sky radiance, seen through Snell's window
};

// The sea floor (docs/scene-format.md, "floor"; docs/conventions.md, "Receivers"): the plane
// z = -depth, Lambertian. View rays end on it; its radiance is the refracted sunlight arriving
// through the illumination volumes (the caustics) plus the deep water's ambient light.
struct Floor {
  double depth = 12.0;               // [m] > 0, below the lowest possible surface point
  Rgb albedo{0.6, 0.55, 0.45};       // in [0, 1] per channel
};

// A submerged opaque solid (docs/scene-format.md, "objects"): Lambertian, wholly below the lowest
// possible surface point. View rays end on it; it casts shadows into the shafts, on the floor and on
// the other objects, and receives the refracted sunlight (caustics) like the floor.
struct SceneObject {
  enum class Shape { Box, Sphere, Mesh };
  Shape shape = Shape::Box;
  Vec3 min{0, 0, 0}, max{1, 1, 1};  // box: axis-aligned corners [m]; mesh: its bounding box as read (the renderer and the reference compute their own from the triangles)
  Vec3 center{0, 0, 0};             // sphere [m]
  double radius = 1.0;              // sphere [m] > 0
  // Mesh: triangles in scene coordinates [m] (scale and translate applied), drawn two-sided; the
  // scene reader fills them from the Wavefront OBJ file (the path resolved against the scene file's
  // folder, stored resolved so that a written scene reads back from anywhere). Code may fill
  // `triangles` itself and leave `meshFile` empty (sceneToJson then refuses the scene).
  std::string meshFile;
  double meshScale = 1.0;
  Vec3 meshTranslate{0, 0, 0};
  std::vector<std::array<Vec3, 3>> triangles;
  Rgb albedo{0.5, 0.5, 0.5};        // in [0, 1] per channel
};

enum class Method { Proposed, Reference, Conventional };

// How the proposed method cuts the illumination volumes for the graphics pass (docs/architecture.md):
// Volumes, the paper's: each volume (each piece between caustic foci) drawn once as its screen
// hull, its ray's exact entry and exit found per fragment; Tetrahedra, the 2002 subdivision kept
// for comparison: pieces along the rays, three tetrahedra each, split on screen.
enum class Decomposition { Volumes, Tetrahedra };

// How each fragment integrates its segment (a speed/accuracy knob of the proposed method).
enum class Quadrature { ClosedForm, Gauss2, Gauss4 };

// Level of detail of the proposed method's volumes (docs/architecture.md, "Level of detail"):
// Auto draws fewer, larger volumes where they give the same light field: on flat water (no wave
// with a non-zero amplitude) the coarsest grid whose cells are at most 10 extinction lengths wide
// (two volumes for the whole patch in clear water), whatever surface.resolution says; Off draws
// every volume of the surface grid (the tessellation tests).
enum class LevelOfDetail { Auto, Off };

struct Render {
  double maxDistance = 60.0;  // [m] where view rays end if they meet nothing
  // Relative error budget of the truncation (docs/conventions.md, "Truncation"): a beam is cut where
  // its light has fallen to this fraction of the light at the eye's depth, exp(-c_min (s - s_eye)).
  // The default 1e-6 is the old fixed cut of clear water; murky water keeps the light near the eye.
  double tolerance = 1e-6;
  Method method = Method::Proposed;
  Decomposition decomposition = Decomposition::Volumes;
  Quadrature quadrature = Quadrature::ClosedForm;
  LevelOfDetail levelOfDetail = LevelOfDetail::Auto;
  // Level of detail of waves (render.level_of_detail = auto, the volumes decomposition): a block
  // of the surface grid becomes one coarser volume where its side, seen from the nearest point of
  // the light below it, projects to at most this many pixels (a restricted quadtree, fanned at
  // T-vertices, flux-conserving; docs/architecture.md). 0 draws every cell of the grid.
  double lodPixels = 16.0;
  // The budget's growth with the light's attenuation toward the eye (0: none): the light below a
  // block reaches the eye at most e^{-c d} as bright as the light at the eye's depth (c: the least
  // extinction coefficient; d: the distance from the eye to the block's surface less the eye's
  // depth over |t_z|, 0 for an eye above the water), and the block may project to
  // lodPixels x e^{min(lodAttenuation c d, 4)} pixels. 1 halves the default frame for 0.4 %
  // against full detail, but merges the thin shafts of the image's dim half (docs/accuracy.md):
  // the default keeps them.
  double lodAttenuation = 0.0;
  bool splitFoci = true;      // split volumes where their cross-section inverts (caustic foci)
  // Volumes: a piece that folds (between one corner ray's focus and another's) sums its light over
  // every preimage of each point of the ray, integrated over s; false: one segment, one preimage.
  bool foldPreimages = true;
  // Tetrahedra: split a volume along its rays where the rays' spread over a piece exceeds this x
  // triangle size, or where its cross-section changes by more than this fraction; Volumes: the same
  // criteria set the sub-segments each fragment integrates over.
  double shapeTolerance = 0.5;
  double focusTolerance = 0.25;
  uint32_t segments = 1;      // minimum pieces per volume along the rays (more are added automatically), >= 1
  uint32_t slabs = 8;         // conventional method: slabs per volume
  // Proposed method, volumes: the shafts are drawn at every shaftsRowStep-th row of the image only
  // and interpolated linearly between those rows (1: every row, the default). The in-scatter's
  // thin shafts run roughly down the image where the sun is above or below it: 2 draws about half
  // the fragments for 0.2 % relative RMSE on the default frame (docs/accuracy.md). Needs a scene
  // without floor and objects; a frame with a host depth, occluders or irradiance output is drawn
  // at every row (FrameStats::shaftsRowStep says what was drawn); the reference ignores it. The
  // figures above are the interpolation alone (shaftsRowTolerance 0). kAutoRowStep ("auto" in a
  // scene file, the default): kAutoRowStepWaves on waves without floor and objects, with the
  // refinement below keeping every measured scene within 1 % of every row; 1 otherwise (flat
  // water is exact and cheap at every row; a floor's or objects' edges are not smooth).
  static constexpr uint32_t kAutoRowStep = 0;
  static constexpr uint32_t kAutoRowStepWaves = 4;
  uint32_t shaftsRowStep = kAutoRowStep;
  // At a row step, the pixels between drawn rows where the drawn rows' second difference down the
  // column says the linear interpolation errs by more than this fraction of their light are drawn
  // again at their own row (a second, refining draw of the shafts over those pixels only); 0: none.
  double shaftsRowTolerance = 0.02;
};

struct Scene {
  Camera camera;
  Sun sun;
  Water water;
  Surface surface;
  Sky sky;
  Render render;
  std::optional<Floor> floor;  // absent: no floor (infinitely deep water)
  std::vector<SceneObject> objects;  // at most limits().maxObjects
};

// The built-in default scene: wavy surface, sun at 30 deg, eye a few metres down looking toward
// the sun's side. Used when no scene file is given.
Scene defaultScene();

// Parses a JSON scene; keys absent from the document keep the defaults above, so a file only
// needs what differs. Throws SceneError naming the key ("camera.width: ...") on any problem:
// malformed JSON, wrong types, out-of-range values, NaN/Inf, unknown keys, sizes that would need
// more memory than the limits in limits() allow.
// Mesh files are read relative to `baseDirectory` (empty: the current directory); loadScene uses the
// scene file's folder.
Scene parseScene(const std::string& jsonText, const std::string& baseDirectory = {});
Scene loadScene(const std::string& path);  // also: missing/unreadable file -> SceneError
// Validates a Scene built in code (the same checks parseScene applies).
void validateScene(const Scene& scene);
std::string sceneToJson(const Scene& scene);  // canonical JSON of every key

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The scene of an animated shot at shot time t = frame / fps [s] (docs/scene-format.md, "Shots"):
// the waves at surface.time + t; the camera interpolated between its keyframes (a C1 cubic Hermite
// spline through them, Catmull-Rom tangents over the keyframe times, held before the first and after
// the last); `keyframes` emptied, so the result is a still scene that renders that frame by itself.
// Throws SceneError if t is negative or not finite, or the interpolated camera is invalid (names
// camera.keyframes and the time).
Scene sceneAtShotTime(const Scene& scene, double shotSeconds);

// Hard limits that keep a render within memory; checked before anything is allocated.
struct Limits {
  uint32_t maxResolution = 4096;  // surface vertices per side
  uint32_t maxImageSide = 16384;  // pixels
  uint64_t maxPixels = 64ull << 20;
  uint32_t maxWaves = 64;
  uint32_t maxKeyframes = 4096;
  uint32_t maxObjects = 16;  // the GPU's FrameUniforms carry them all
  uint32_t maxMeshTriangles = 1u << 16;  // all meshes' triangles together (one storage buffer)
  uint64_t maxMeshFileBytes = 64ull << 20;
};
constexpr Limits limits() { return {}; }

}  // namespace lightshafts
