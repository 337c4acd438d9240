// lightshafts: the JSON scene format's reader (docs/scene-format.md; scene.h: parseScene,
// loadScene) and the built-in default scene.
//
// Every problem becomes one SceneError whose what() is a single line "<key.path>: <what is wrong>"
// ("scene: ..." when the problem is the document itself). No nlohmann exception escapes: the
// document is read through our own SAX handler (which also rejects duplicate keys, numbers that
// overflow a double and absurd nesting, with the key path), and every value is type-checked before
// it is read; validateScene (scene_validation.cpp) then checks the ranges.
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene_json.h"

namespace lightshafts {
namespace scene_json {
namespace {

// Nothing valid nests deeper than 4 (root, surface, waves, wave); the cap only keeps hostile input
// from exhausting the stack in recursive code (ours or nlohmann's destructor/dump).
constexpr size_t kMaxDepth = 16;
// A scene file is a few kilobytes; refuse to read anything absurd into memory.
constexpr size_t kMaxFileBytes = 64u << 20;
// How much of a parser message is quoted back in an error.
constexpr size_t kMaxReason = 200;
constexpr double kDefaultHgG = 0.9;

// What a JSON value is, for "got ..." (never recursive: containers are only named).
std::string describe(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case Json::value_t::number_integer: return std::to_string(j.get<int64_t>());
    case Json::value_t::number_unsigned: return std::to_string(j.get<uint64_t>());
    case Json::value_t::number_float: return fmt(j.get<double>());
    case Json::value_t::string: return quote(j.get_ref<const std::string&>());
    case Json::value_t::array:
      return j.empty() ? "an empty array" : j.size() == 1 ? "an array of 1 element" : "an array of " + std::to_string(j.size()) + " elements";
    case Json::value_t::object: return j.empty() ? "an empty object" : "an object";
    default: return "a binary value";
  }
}

// ---------------------------------------------------------------------------------------------
// Reading the document: nlohmann's DOM built by our own SAX handler, which knows the key path at
// every event. (nlohmann's callback parser is not used: it rescans the parent container at every
// object end, quadratic on hostile input.)

class DomBuilder : public nlohmann::json_sax<Json> {
 public:
  explicit DomBuilder(const std::string& text) : text_(text) {}

  Json& root() { return root_; }

  bool null() override { return add(Json(nullptr)); }
  bool boolean(bool v) override { return add(Json(v)); }
  bool number_integer(number_integer_t v) override { return add(Json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return add(Json(v)); }
  bool number_float(number_float_t v, const string_t& s) override {
    if (!std::isfinite(v)) fail(path(), "expected a finite number, got " + sanitize(s, true));
    return add(Json(v));
  }
  bool string(string_t& v) override { return add(Json(std::move(v))); }
  bool binary(binary_t&) override { fail(path(), "binary values are not JSON"); }

  bool start_object(std::size_t) override { return open(Json::object(), false); }
  bool start_array(std::size_t) override { return open(Json::array(), true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }

  bool key(string_t& k) override {
    Frame& f = frames_.back();
    if (f.container->contains(k)) fail(child(path(frames_.size() - 1), k), "duplicate key");
    f.key = std::move(k);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& lastToken, const nlohmann::detail::exception& ex) override {
    if (ex.id == 406) {  // a number literal too large for a double, e.g. 1e400
      fail(path(), "expected a finite number, got " + sanitize(lastToken.substr(0, kMaxQuoted), true) + " (too large for a double)");
    }
    // position counts the characters read, the offending one included.
    const size_t at = std::min(position == 0 ? size_t{0} : position - 1, text_.size());
    size_t line = 1, lineStart = 0;
    for (size_t i = 0; i < at; ++i) {
      if (text_[i] == '\n') {
        ++line;
        lineStart = i + 1;
      }
    }
    const size_t column = at - lineStart + 1;
    // nlohmann: "[json.exception.parse_error.101] parse error at line 1, column 2: <reason>"
    std::string reason = ex.what();
    if (const size_t p = reason.find("parse error"); p != std::string::npos) {
      if (const size_t colon = reason.find(": ", p); colon != std::string::npos) reason = reason.substr(colon + 2);
    }
    if (reason.size() > kMaxReason) reason = reason.substr(0, kMaxReason) + "...";
    fail("", "invalid JSON at line " + std::to_string(line) + ", column " + std::to_string(column) + ": " +
                 sanitize(reason, true));
  }

 private:
  struct Frame {
    Json* container;
    std::string key;   // objects: the key whose value is being read
    size_t index = 0;  // arrays: elements completed so far (= index of the one being read)
  };

  // The key path of the value being read, from the outermost `depth` frames.
  std::string path(size_t depth) const {
    std::string p;
    for (size_t i = 0; i < depth; ++i) {
      const Frame& f = frames_[i];
      p = f.container->is_array() ? child(p, f.index) : child(p, f.key);
    }
    return p;
  }
  std::string path() const { return path(frames_.size()); }

  // Stores a complete value where it belongs; returns where it went.
  Json* place(Json&& v) {
    if (frames_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.container->is_array()) {
      f.container->push_back(std::move(v));
      return &f.container->back();
    }
    Json& slot = (*f.container)[f.key];
    slot = std::move(v);
    return &slot;
  }

  void completed() {
    if (!frames_.empty() && frames_.back().container->is_array()) ++frames_.back().index;
  }

  bool add(Json&& v) {
    place(std::move(v));
    completed();
    return true;
  }

  bool open(Json&& v, bool isArray) {
    if (frames_.size() >= kMaxDepth) {
      fail(path(), std::string("nested deeper than ") + std::to_string(kMaxDepth) + " levels (" +
                       (isArray ? "an array" : "an object") + " here is never valid)");
    }
    // Pointers into the tree stay valid: a container is only appended to while it is the
    // innermost open one, and a child is only open while its parent is not appended to.
    Json* p = place(std::move(v));
    frames_.push_back({p, {}, 0});
    return true;
  }

  bool close() {
    frames_.pop_back();
    completed();
    return true;
  }

  const std::string& text_;
  Json root_;
  std::vector<Frame> frames_;
};

Json parseDocument(const std::string& text) {
  if (std::all_of(text.begin(), text.end(), [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; })) {
    fail("", "the document is empty (expected a JSON object, e.g. {\"camera\": {\"fov_y_deg\": 45}})");
  }
  // nlohmann takes a NUL byte for the end of the input and would ignore whatever follows it.
  if (const size_t nul = text.find('\0'); nul != std::string::npos) {
    const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
    const size_t lastNewline = text.rfind('\n', nul);
    const size_t column = lastNewline == std::string::npos ? nul + 1 : nul - lastNewline;
    fail("", "invalid JSON at line " + std::to_string(line) + ", column " + std::to_string(column) + ": NUL byte");
  }
  DomBuilder builder(text);
  if (!Json::sax_parse(text, &builder)) fail("", "invalid JSON");  // parse_error() throws first
  return std::move(builder.root());
}

// ---------------------------------------------------------------------------------------------
// Typed access (type and syntax only; ranges are checked by validateScene, except the integer
// bounds that must hold before a value can be narrowed, which share the validation messages).

const Json* member(const Json& obj, const char* key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

void expectObject(const Json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object, got " + describe(j));
}

void checkKeys(const Json& obj, const std::string& path, std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : obj.items()) {
    const bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; });
    if (known) continue;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    fail(child(path, key), "unknown key (expected one of: " + list + ")");
  }
}

double readNumber(const Json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "expected a number, got " + describe(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "expected a finite number, got " + describe(j));
  return v;
}

template <size_t N>
std::array<double, N> readVector(const Json& j, const std::string& path) {
  const std::string expected = "expected an array of " + std::to_string(N) + " numbers";
  if (!j.is_array()) fail(path, expected + ", got " + describe(j));
  if (j.size() != N) fail(path, expected + ", got " + describe(j));
  std::array<double, N> v{};
  for (size_t i = 0; i < N; ++i) v[i] = readNumber(j[i], child(path, i));
  return v;
}

// RGB: one number for all three channels, or an array of exactly three.
Rgb readRgb(const Json& j, const std::string& path) {
  if (j.is_number()) {
    const double v = readNumber(j, path);
    return {v, v, v};
  }
  if (!j.is_array() || j.size() != 3) {
    fail(path, "expected a number or an array of 3 numbers (R, G, B), got " + describe(j));
  }
  return readVector<3>(j, path);
}

bool readBool(const Json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected true or false, got " + describe(j));
  return j.get<bool>();
}

const std::string& readString(const Json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + describe(j));
  return j.get_ref<const std::string&>();
}

// A non-negative integer: a JSON number with no fractional part (640 and 640.0 are the same).
// Values beyond uint64 saturate; they exceed every limit anyway. `shown` is the value as written.
struct Count {
  uint64_t value;
  double approx;  // for memory estimates
  std::string shown;
};

Count readCount(const Json& j, const std::string& path, uint64_t min) {
  const auto bad = [&] {
    fail(path, (min == 1 ? std::string("expected a positive integer") : "expected an integer >= " + std::to_string(min)) +
                   ", got " + describe(j));
  };
  Count c{0, 0.0, describe(j)};
  if (j.is_number_unsigned()) {
    c.value = j.get<uint64_t>();
    c.approx = static_cast<double>(c.value);
  } else if (j.is_number_integer()) {
    const int64_t i = j.get<int64_t>();
    if (i < 0) bad();
    c.value = static_cast<uint64_t>(i);
    c.approx = static_cast<double>(i);
  } else if (j.is_number_float()) {
    const double d = j.get<double>();
    if (!std::isfinite(d) || d < 0.0 || d != std::floor(d)) bad();
    c.value = d >= 18446744073709551616.0 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(d);
    c.approx = d;
  } else {
    bad();
  }
  if (c.value < min) bad();
  return c;
}

// An enumeration by name; a name the format does not know is "unknown <what> "x" (expected "a" or "b")".
template <class E>
E readEnum(const Json& j, const std::string& path, const char* what) {
  const std::string& name = readString(j, path);
  E e;
  if (!enumValue(name, e)) fail(path, "unknown " + std::string(what) + " " + quote(name) + " (expected " + alternatives<E>() + ")");
  return e;
}

// ---------------------------------------------------------------------------------------------
// Sections

CameraKeyframe parseKeyframe(const Json& j, const std::string& path, double defaultFov) {
  expectObject(j, path);
  checkKeys(j, path, {"time", "position", "look_at", "fov_y_deg"});
  for (const char* required : {"time", "position", "look_at"}) {
    if (!member(j, required)) fail(child(path, required), "missing (every keyframe needs time, position and look_at)");
  }
  CameraKeyframe k;
  k.time = readNumber(*member(j, "time"), child(path, "time"));
  k.position = readVector<3>(*member(j, "position"), child(path, "position"));
  k.lookAt = readVector<3>(*member(j, "look_at"), child(path, "look_at"));
  k.fovYDeg = defaultFov;
  if (const Json* v = member(j, "fov_y_deg")) k.fovYDeg = readNumber(*v, child(path, "fov_y_deg"));
  return k;
}

void parseCamera(const Json& j, Camera& c) {
  const std::string path = "camera";
  expectObject(j, path);
  checkKeys(j, path, {"position", "look_at", "up", "fov_y_deg", "width", "height", "keyframes"});
  if (const Json* v = member(j, "position")) c.position = readVector<3>(*v, child(path, "position"));
  if (const Json* v = member(j, "look_at")) c.lookAt = readVector<3>(*v, child(path, "look_at"));
  if (const Json* v = member(j, "up")) c.up = readVector<3>(*v, child(path, "up"));
  if (const Json* v = member(j, "fov_y_deg")) c.fovYDeg = readNumber(*v, child(path, "fov_y_deg"));
  Count w{c.width, static_cast<double>(c.width), std::to_string(c.width)};
  Count h{c.height, static_cast<double>(c.height), std::to_string(c.height)};
  if (const Json* v = member(j, "width")) w = readCount(*v, child(path, "width"), 1);
  if (const Json* v = member(j, "height")) h = readCount(*v, child(path, "height"), 1);
  checkImageSize(w.approx, h.approx, w.shown, h.shown);  // both now <= maxImageSide
  c.width = static_cast<uint32_t>(w.value);
  c.height = static_cast<uint32_t>(h.value);
  if (const Json* v = member(j, "keyframes")) {  // last: a keyframe without fov_y_deg takes camera.fov_y_deg
    const std::string kfPath = child(path, "keyframes");
    if (!v->is_array()) fail(kfPath, "expected an array of keyframes, got " + describe(*v));
    if (v->size() > limits().maxKeyframes)
      fail(kfPath, std::to_string(v->size()) + " keyframes given; the limit is " + std::to_string(limits().maxKeyframes));
    std::vector<CameraKeyframe> keys;
    keys.reserve(v->size());
    for (size_t i = 0; i < v->size(); ++i) keys.push_back(parseKeyframe((*v)[i], child(kfPath, i), c.fovYDeg));
    c.keyframes = std::move(keys);
  }
}

void parseSun(const Json& j, Sun& s) {
  const std::string path = "sun";
  expectObject(j, path);
  checkKeys(j, path, {"zenith_deg", "azimuth_deg", "irradiance", "angular_diameter_deg"});
  if (const Json* v = member(j, "zenith_deg")) s.zenithDeg = readNumber(*v, child(path, "zenith_deg"));
  if (const Json* v = member(j, "azimuth_deg")) s.azimuthDeg = readNumber(*v, child(path, "azimuth_deg"));
  if (const Json* v = member(j, "irradiance")) s.irradiance = readRgb(*v, child(path, "irradiance"));
  if (const Json* v = member(j, "angular_diameter_deg")) {
    s.angularDiameterDeg = readNumber(*v, child(path, "angular_diameter_deg"));
  }
}

void parsePhase(const Json& j, Water& w) {
  const std::string path = "water.phase";
  expectObject(j, path);
  checkKeys(j, path, {"model", "g"});
  const Json* model = member(j, "model");
  if (!model) fail(child(path, "model"), "missing (expected " + alternatives<PhaseModel>() + ")");
  w.phase = readEnum<PhaseModel>(*model, child(path, "model"), "model");
  const Json* g = member(j, "g");
  if (w.phase == PhaseModel::HenyeyGreenstein) {
    w.g = g ? readNumber(*g, child(path, "g")) : kDefaultHgG;
  } else if (g) {
    fail(child(path, "g"), "only allowed with \"model\": " + Json(PhaseModel::HenyeyGreenstein).dump());
  }
}

void parseWater(const Json& j, Water& w) {
  const std::string path = "water";
  expectObject(j, path);
  checkKeys(j, path, {"ior", "absorption", "scattering", "phase", "ambient"});
  if (const Json* v = member(j, "ior")) w.ior = readNumber(*v, child(path, "ior"));
  if (const Json* v = member(j, "absorption")) w.absorption = readRgb(*v, child(path, "absorption"));
  if (const Json* v = member(j, "scattering")) w.scattering = readRgb(*v, child(path, "scattering"));
  if (const Json* v = member(j, "phase")) parsePhase(*v, w);
  if (const Json* v = member(j, "ambient")) w.ambient = readRgb(*v, child(path, "ambient"));
}

Wave parseWave(const Json& j, const std::string& path) {
  expectObject(j, path);
  checkKeys(j, path, {"amplitude", "wavelength", "direction_deg", "phase_deg"});
  Wave w;
  for (const char* required : {"amplitude", "wavelength"}) {
    if (!member(j, required)) fail(child(path, required), "missing (every wave needs amplitude and wavelength)");
  }
  w.amplitude = readNumber(*member(j, "amplitude"), child(path, "amplitude"));
  w.wavelength = readNumber(*member(j, "wavelength"), child(path, "wavelength"));
  w.directionDeg = 0.0;
  w.phaseDeg = 0.0;
  if (const Json* v = member(j, "direction_deg")) w.directionDeg = readNumber(*v, child(path, "direction_deg"));
  if (const Json* v = member(j, "phase_deg")) w.phaseDeg = readNumber(*v, child(path, "phase_deg"));
  return w;
}

void parseSurface(const Json& j, Surface& s) {
  const std::string path = "surface";
  expectObject(j, path);
  checkKeys(j, path, {"size", "center", "resolution", "waves", "time"});
  if (const Json* v = member(j, "size")) s.size = readNumber(*v, child(path, "size"));
  if (const Json* v = member(j, "center")) s.center = readVector<2>(*v, child(path, "center"));
  if (const Json* v = member(j, "resolution")) {
    const Count n = readCount(*v, child(path, "resolution"), 2);
    checkResolution(n.approx, n.shown);
    s.resolution = static_cast<uint32_t>(n.value);
  }
  if (const Json* v = member(j, "waves")) {
    const std::string wavesPath = child(path, "waves");
    if (!v->is_array()) fail(wavesPath, "expected an array of waves, got " + describe(*v));
    checkWaveCount(v->size());
    std::vector<Wave> waves;
    waves.reserve(v->size());
    for (size_t i = 0; i < v->size(); ++i) waves.push_back(parseWave((*v)[i], child(wavesPath, i)));
    s.waves = std::move(waves);
  }
  if (const Json* v = member(j, "time")) s.time = readNumber(*v, child(path, "time"));
}

void parseSky(const Json& j, Sky& s) {
  const std::string path = "sky";
  expectObject(j, path);
  checkKeys(j, path, {"radiance"});
  if (const Json* v = member(j, "radiance")) s.radiance = readRgb(*v, child(path, "radiance"));
}

void parseFloor(const Json& j, Floor& f) {
  const std::string path = "floor";
  expectObject(j, path);
  checkKeys(j, path, {"depth", "albedo"});
  if (const Json* v = member(j, "depth")) f.depth = readNumber(*v, child(path, "depth"));
  if (const Json* v = member(j, "albedo")) f.albedo = readRgb(*v, child(path, "albedo"));
}

void parseMesh(const Json& j, const std::string& path, const std::string& baseDirectory, SceneObject& o) {
  expectObject(j, path);
  checkKeys(j, path, {"file", "scale", "translate"});
  o.shape = SceneObject::Shape::Mesh;
  const Json* file = member(j, "file");
  if (!file) fail(path, "needs \"file\" (a Wavefront OBJ file, relative to the scene file's folder)");
  const std::string& name = readString(*file, child(path, "file"));
  if (name.empty()) fail(child(path, "file"), "must name a Wavefront OBJ file");
  if (const Json* v = member(j, "scale")) o.meshScale = readNumber(*v, child(path, "scale"));
  if (const Json* v = member(j, "translate")) o.meshTranslate = readVector<3>(*v, child(path, "translate"));
  if (!(std::isfinite(o.meshScale) && o.meshScale > 0.0)) fail(child(path, "scale"), "must be > 0, got " + fmt(o.meshScale));
  o.meshFile = resolveMeshPath(name, baseDirectory);
  o.triangles = readObjMesh(o.meshFile, o.meshScale, o.meshTranslate, path);
  o.min = o.max = o.triangles[0][0];
  for (const auto& t : o.triangles)
    for (const Vec3& p : t)
      for (int a = 0; a < 3; ++a) {
        o.min[a] = std::min(o.min[a], p[a]);
        o.max[a] = std::max(o.max[a], p[a]);
      }
}

SceneObject parseObject(const Json& j, const std::string& path, const std::string& baseDirectory) {
  expectObject(j, path);
  checkKeys(j, path, {"box", "sphere", "mesh", "albedo"});
  SceneObject o;
  const Json* box = member(j, "box");
  const Json* sphere = member(j, "sphere");
  const Json* mesh = member(j, "mesh");
  if (int(!!box) + int(!!sphere) + int(!!mesh) != 1) fail(path, "expected exactly one of \"box\", \"sphere\" or \"mesh\"");
  if (box) {
    const std::string bp = child(path, "box");
    expectObject(*box, bp);
    checkKeys(*box, bp, {"min", "max"});
    o.shape = SceneObject::Shape::Box;
    const Json* mn = member(*box, "min");
    const Json* mx = member(*box, "max");
    if (!mn || !mx) fail(bp, "needs \"min\" and \"max\"");
    o.min = readVector<3>(*mn, child(bp, "min"));
    o.max = readVector<3>(*mx, child(bp, "max"));
  } else if (sphere) {
    const std::string sp = child(path, "sphere");
    expectObject(*sphere, sp);
    checkKeys(*sphere, sp, {"center", "radius"});
    o.shape = SceneObject::Shape::Sphere;
    const Json* c = member(*sphere, "center");
    const Json* r = member(*sphere, "radius");
    if (!c || !r) fail(sp, "needs \"center\" and \"radius\"");
    o.center = readVector<3>(*c, child(sp, "center"));
    o.radius = readNumber(*r, child(sp, "radius"));
  } else {
    parseMesh(*mesh, child(path, "mesh"), baseDirectory, o);
  }
  if (const Json* v = member(j, "albedo")) o.albedo = readRgb(*v, child(path, "albedo"));
  return o;
}

void parseObjects(const Json& j, const std::string& baseDirectory, std::vector<SceneObject>& objects) {
  if (!j.is_array()) fail("objects", "expected an array of objects, got " + describe(j));
  if (j.size() > limits().maxObjects)
    fail("objects", "at most " + std::to_string(limits().maxObjects) + " objects, got " + std::to_string(j.size()));
  objects.clear();
  size_t triangles = 0;
  for (size_t i = 0; i < j.size(); ++i) {
    objects.push_back(parseObject(j[i], child("objects", i), baseDirectory));
    triangles += objects.back().triangles.size();
    if (triangles > limits().maxMeshTriangles)
      fail(child("objects", i), "the meshes have more than " + std::to_string(limits().maxMeshTriangles) + " triangles together");
  }
}

void parseRender(const Json& j, Render& r) {
  const std::string path = "render";
  expectObject(j, path);
  checkKeys(j, path, {"max_distance", "tolerance", "method", "decomposition", "quadrature", "level_of_detail", "lod_pixels", "lod_attenuation", "split_foci", "fold_preimages", "shape_tolerance", "focus_tolerance", "segments", "slabs", "shafts_row_step", "shafts_row_tolerance"});
  if (const Json* v = member(j, "max_distance")) r.maxDistance = readNumber(*v, child(path, "max_distance"));
  if (const Json* v = member(j, "tolerance")) r.tolerance = readNumber(*v, child(path, "tolerance"));
  if (const Json* v = member(j, "method")) r.method = readEnum<Method>(*v, child(path, "method"), "method");
  if (const Json* v = member(j, "decomposition")) {
    r.decomposition = readEnum<Decomposition>(*v, child(path, "decomposition"), "decomposition");
  }
  if (const Json* v = member(j, "quadrature")) r.quadrature = readEnum<Quadrature>(*v, child(path, "quadrature"), "quadrature");
  if (const Json* v = member(j, "level_of_detail")) {
    r.levelOfDetail = readEnum<LevelOfDetail>(*v, child(path, "level_of_detail"), "level of detail");
  }
  if (const Json* v = member(j, "lod_pixels")) r.lodPixels = readNumber(*v, child(path, "lod_pixels"));
  if (const Json* v = member(j, "lod_attenuation")) r.lodAttenuation = readNumber(*v, child(path, "lod_attenuation"));
  if (const Json* v = member(j, "split_foci")) r.splitFoci = readBool(*v, child(path, "split_foci"));
  if (const Json* v = member(j, "fold_preimages")) r.foldPreimages = readBool(*v, child(path, "fold_preimages"));
  if (const Json* v = member(j, "shape_tolerance")) r.shapeTolerance = readNumber(*v, child(path, "shape_tolerance"));
  if (const Json* v = member(j, "focus_tolerance")) r.focusTolerance = readNumber(*v, child(path, "focus_tolerance"));
  if (const Json* v = member(j, "segments")) {
    const Count n = readCount(*v, child(path, "segments"), 1);
    checkCountRange(child(path, "segments"), n.value, 1, kMaxSegments);
    r.segments = static_cast<uint32_t>(n.value);
  }
  if (const Json* v = member(j, "slabs")) {
    const Count n = readCount(*v, child(path, "slabs"), 1);
    checkCountRange(child(path, "slabs"), n.value, 1, kMaxSlabs);
    r.slabs = static_cast<uint32_t>(n.value);
  }
  if (const Json* v = member(j, "shafts_row_step")) {
    if (v->is_string()) {
      if (v->get<std::string>() != "auto")
        fail(child(path, "shafts_row_step"), "expected \"auto\" or an integer in [1, " + std::to_string(kMaxShaftsRowStep) + "], got " + describe(*v));
      r.shaftsRowStep = Render::kAutoRowStep;
    } else {
      const Count n = readCount(*v, child(path, "shafts_row_step"), 1);
      checkCountRange(child(path, "shafts_row_step"), n.value, 1, kMaxShaftsRowStep);
      r.shaftsRowStep = static_cast<uint32_t>(n.value);
    }
  }
  if (const Json* v = member(j, "shafts_row_tolerance")) r.shaftsRowTolerance = readNumber(*v, child(path, "shafts_row_tolerance"));
}

}  // namespace
}  // namespace scene_json

Scene defaultScene() {
  Scene s;
  s.camera.position = {0.0, 0.0, -8.0};
  s.camera.lookAt = {10.0, 0.0, -3.0};
  s.camera.up = {0.0, 0.0, 1.0};
  s.camera.fovYDeg = 60.0;
  s.camera.width = 640;
  s.camera.height = 480;

  s.sun.zenithDeg = 30.0;
  s.sun.azimuthDeg = 0.0;
  s.sun.irradiance = {1000.0, 1000.0, 1000.0};
  s.sun.angularDiameterDeg = 0.53;

  s.water.ior = 1.333;
  s.water.absorption = {0.35, 0.06, 0.03};
  s.water.scattering = {0.12, 0.16, 0.20};
  s.water.phase = PhaseModel::HenyeyGreenstein;
  s.water.g = 0.75;
  s.water.ambient = {0.1, 0.3, 0.5};

  s.surface.size = 40.0;
  s.surface.center = {10.0, 0.0};
  s.surface.resolution = 128;
  s.surface.waves = {
      // Short, steep-ish swell: foci a few metres down, so the shafts are sharp.
      {0.06, 3.0, 10.0, 0.0},
      {0.04, 2.1, -35.0, 40.0},
      {0.025, 1.4, 70.0, 110.0},
      {0.05, 5.0, 25.0, 200.0},
  };
  s.surface.time = 0.0;

  s.sky.radiance = {6.0, 10.0, 14.0};

  s.render.maxDistance = 60.0;
  s.render.method = Method::Proposed;
  s.render.decomposition = Decomposition::Volumes;
  s.render.quadrature = Quadrature::ClosedForm;
  s.render.splitFoci = true;
  s.render.segments = 1;
  s.render.slabs = 8;
  return s;
}

Scene parseScene(const std::string& jsonText, const std::string& baseDirectory) {
  using namespace scene_json;
  try {
    const Json doc = parseDocument(jsonText);
    if (!doc.is_object()) fail("", "expected a JSON object at the top level, got " + describe(doc));
    checkKeys(doc, "", {"camera", "sun", "water", "surface", "sky", "floor", "objects", "render"});
    Scene scene;
    if (const Json* v = member(doc, "camera")) parseCamera(*v, scene.camera);
    if (const Json* v = member(doc, "sun")) parseSun(*v, scene.sun);
    if (const Json* v = member(doc, "water")) parseWater(*v, scene.water);
    if (const Json* v = member(doc, "surface")) parseSurface(*v, scene.surface);
    if (const Json* v = member(doc, "sky")) parseSky(*v, scene.sky);
    if (const Json* v = member(doc, "floor")) parseFloor(*v, scene.floor.emplace());
    if (const Json* v = member(doc, "objects")) parseObjects(*v, baseDirectory, scene.objects);
    if (const Json* v = member(doc, "render")) parseRender(*v, scene.render);
    validateScene(scene);
    return scene;
  } catch (const SceneError&) {
    throw;
  } catch (const nlohmann::json::exception& e) {  // not expected: every access is type-checked
    fail("", std::string("cannot read the document: ") + e.what());
  } catch (const std::bad_alloc&) {
    fail("", "out of memory while reading the document");
  }
}

Scene loadScene(const std::string& path) {
  using namespace scene_json;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail("", "cannot read file \"" + path + "\": " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const size_t n = std::fread(buf, 1, sizeof buf, f);
    text.append(buf, n);
    if (text.size() > kMaxFileBytes) {
      std::fclose(f);
      fail("", "cannot read file \"" + path + "\": larger than " + formatBytes(kMaxFileBytes) +
                   " (a scene file is a few kilobytes)");
    }
    if (n < sizeof buf) break;
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) fail("", "cannot read file \"" + path + "\": " + std::strerror(err));
  return parseScene(text, std::filesystem::path(path).parent_path().string());
}

}  // namespace lightshafts
