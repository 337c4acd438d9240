// Private to the JSON scene format (docs/scene-format.md): what its reader (scene_reader.cpp), its
// validation (scene_validation.cpp) and its writer (scene_writer.cpp) share. That is the names of
// the enumerations, the wording of SceneError messages and the few checks the reader applies
// before it narrows a value to the Scene's type (they share validateScene's messages).
//
// Every problem becomes one SceneError whose what() is a single line "<key.path>: <what is wrong>"
// ("scene: ..." when the problem is the document itself).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightshafts/scene.h"

namespace lightshafts {

// The enumerations' names in the format. In namespace lightshafts so that nlohmann finds them by
// argument-dependent lookup. The macro silently maps a name it does not know to the first value,
// and a value it does not know to the first name: go through readEnum (scene_reader.cpp),
// enumName and checkNamed below, which report those cases.
NLOHMANN_JSON_SERIALIZE_ENUM(PhaseModel, {{PhaseModel::Isotropic, "isotropic"},
                                          {PhaseModel::HenyeyGreenstein, "henyey_greenstein"}})
NLOHMANN_JSON_SERIALIZE_ENUM(Method, {{Method::Proposed, "proposed"},
                                      {Method::Reference, "reference"},
                                      {Method::Conventional, "conventional"}})
NLOHMANN_JSON_SERIALIZE_ENUM(Decomposition, {{Decomposition::Volumes, "volumes"},
                                             {Decomposition::Tetrahedra, "tetrahedra"}})
NLOHMANN_JSON_SERIALIZE_ENUM(Quadrature, {{Quadrature::ClosedForm, "closed_form"},
                                          {Quadrature::Gauss2, "gauss2"},
                                          {Quadrature::Gauss4, "gauss4"}})
NLOHMANN_JSON_SERIALIZE_ENUM(LevelOfDetail, {{LevelOfDetail::Auto, "auto"}, {LevelOfDetail::Off, "off"}})

namespace scene_json {

using Json = nlohmann::json;

// How much of a value or a parser message is quoted back in an error.
constexpr size_t kMaxQuoted = 60;

// Bounds that are not in Limits (docs/scene-format.md lists them all) and that the reader checks
// before narrowing.
constexpr uint32_t kMaxSegments = 64;
constexpr uint32_t kMaxSlabs = 256;
constexpr uint32_t kMaxShaftsRowStep = 8;  // render.shafts_row_step

// ---- messages (defined in scene_validation.cpp) -------------------------------------------------

// Replaces control characters and (where asked) non-ASCII bytes so a message stays one clean line.
std::string sanitize(std::string_view s, bool asciiOnly);
// Throws the SceneError "<path>: <what>" ("scene: <what>" for the empty path).
[[noreturn]] void fail(const std::string& path, const std::string& what);
// Shortest text that reads back as the same double ("95", "0.35", "1e-09", "nan", "inf").
std::string fmt(double v);
// "512 bytes", "1.50 KiB", "64.0 MiB", ...
std::string formatBytes(double bytes);
// A JSON string literal, ASCII only, cut to kMaxQuoted characters.
std::string quote(const std::string& s);
// Key paths: camera.width, surface.waves[2].wavelength; keys that are not plain identifiers are
// quoted: camera["fov y"].
std::string child(const std::string& path, const std::string& key);
std::string child(const std::string& path, size_t index);

// ---- checks shared by the reader (before narrowing) and validateScene (scene_validation.cpp) ----

// camera.width x camera.height against the image limits; wShown/hShown are the values as written.
void checkImageSize(double w, double h, const std::string& wShown, const std::string& hShown);
// surface.resolution against [2, maxResolution]; `shown` is the value as written.
void checkResolution(double n, const std::string& shown);
void checkWaveCount(size_t n);
void checkCountRange(const std::string& path, uint64_t v, uint64_t lo, uint64_t hi);

// ---- meshes (mesh_reader.cpp) ----------------------------------------------------------------------

// `file` against `baseDirectory` (empty: the current directory), absolute and normalised.
std::string resolveMeshPath(const std::string& file, const std::string& baseDirectory);
// The OBJ file's faces as triangles, each vertex x scale + translate; SceneError naming `path` (the
// object's "mesh" key) for an unreadable file, a parse error, a bad index, a non-finite vertex, no
// faces or more than limits().maxMeshTriangles.
std::vector<std::array<Vec3, 3>> readObjMesh(const std::string& file, double scale, const Vec3& translate,
                                              const std::string& path);

// ---- enumerations ---------------------------------------------------------------------------------

// Whether the mapping names e (it maps any other value to its first name, hence to its first value).
template <class E>
bool isNamed(E e) {
  return Json(e).template get<E>() == e;
}

// "<path>: invalid value N" for a value without a name (only a Scene built in code has one).
template <class E>
void checkNamed(const std::string& path, E e) {
  if (!isNamed(e)) fail(path, "invalid value " + std::to_string(static_cast<int>(e)));
}

template <class E>
std::string enumName(E e, const std::string& path) {
  checkNamed(path, e);
  return Json(e).template get<std::string>();
}

// The value called `name`; false where there is none (the mapping would give its first value).
template <class E>
bool enumValue(const std::string& name, E& e) {
  e = Json(name).template get<E>();
  return Json(e).template get_ref<const std::string&>() == name;
}

// Every name of E, quoted, as the messages list them: "a", "b" or "c". The enumerations count from 0
// without gaps (none sets a value), so their names are those of 0, 1, ... up to the first unnamed value.
template <class E>
std::string alternatives() {
  std::string list, last;
  for (int i = 0; isNamed(static_cast<E>(i)); ++i) {
    if (!last.empty()) list += (list.empty() ? "" : ", ") + last;
    last = quote(Json(static_cast<E>(i)).template get<std::string>());
  }
  return list.empty() ? last : list + " or " + last;
}

}  // namespace scene_json
}  // namespace lightshafts
