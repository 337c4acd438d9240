// lightshafts: the JSON scene format (docs/scene-format.md): parsing, validation, serialisation and
// the built-in default scene.
//
// Every problem becomes one SceneError whose what() is a single line "<key.path>: <what is wrong>"
// ("scene: ..." when the problem is the document itself). No nlohmann exception escapes: the
// document is read through our own SAX handler (which also rejects duplicate keys, numbers that
// overflow a double and absurd nesting, with the key path), and every value is type-checked before
// it is read.
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightshafts/scene.h"

namespace lightshafts {

namespace {

using Json = nlohmann::json;

// Nothing valid nests deeper than 4 (root, surface, waves, wave); the cap only keeps hostile input
// from exhausting the stack in recursive code (ours or nlohmann's destructor/dump).
constexpr size_t kMaxDepth = 16;
// A scene file is a few kilobytes; refuse to read anything absurd into memory.
constexpr size_t kMaxFileBytes = 64u << 20;
// How much of a value or a parser message is quoted back in an error.
constexpr size_t kMaxQuoted = 60;
constexpr size_t kMaxReason = 200;

// Bounds that are not in Limits (docs/scene-format.md lists them all).
constexpr double kMaxCoordinate = 1e5;  // [m] camera points and surface centre: float32 on the GPU
constexpr double kMaxDistance = 1e5;    // [m] render.max_distance and surface.size
constexpr double kMinExtinction = 1e-9; // [1/m] a + b in every channel
constexpr uint32_t kMaxSegments = 64;
constexpr uint32_t kMaxSlabs = 256;
constexpr double kDefaultHgG = 0.9;

// Memory estimates used to refuse huge sizes before anything is allocated (they are deliberately
// generous upper bounds of what the renderer keeps per item, not exact figures):
//   surface: 48 B per vertex (position, normal, refraction vector, flux: 12 floats) plus 200 B per
//            triangle illumination volume (its decomposed screen geometry), i.e.
//            bytes(N) = 48 N^2 + 200 * 2 (N - 1)^2 for N vertices per side;
//   image:   32 B per pixel (an RGBA32F render target plus its host copy), bytes = 32 W H.
constexpr double kBytesPerVertex = 48.0;
constexpr double kBytesPerVolume = 200.0;
constexpr double kBytesPerPixel = 32.0;

double surfaceBytes(double n) { return kBytesPerVertex * n * n + kBytesPerVolume * 2.0 * (n - 1.0) * (n - 1.0); }

// ---------------------------------------------------------------------------------------------
// Formatting

// Replaces control characters and (where asked) non-ASCII bytes so a message stays one clean line.
std::string sanitize(std::string_view s, bool asciiOnly) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f || (asciiOnly && u >= 0x80)) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw SceneError(sanitize((path.empty() ? std::string("scene") : path) + ": " + what, false));
}

// Shortest text that reads back as the same double: plain notation for ordinary magnitudes ("95",
// "0.35", "100000"), exponent notation for tiny and huge ones ("1e-09", "1e+21"); "nan", "inf".
std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  const double a = std::abs(v);
  const auto format = (a == 0.0 || (a >= 1e-5 && a < 1e15)) ? std::chars_format::fixed : std::chars_format::scientific;
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, format);
  return std::string(buf, r.ptr);
}

std::string fmt(const std::array<double, 3>& v) { return "[" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + "]"; }
std::string fmt(const std::array<double, 2>& v) { return "[" + fmt(v[0]) + ", " + fmt(v[1]) + "]"; }

std::string formatBytes(double bytes) {
  static constexpr const char* kUnits[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  size_t u = 0;
  while (bytes >= 1024.0 && u + 1 < std::size(kUnits)) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[64];
  if (u == 0 || bytes >= 100.0) std::snprintf(buf, sizeof buf, "%.0f %s", bytes, kUnits[u]);
  else if (bytes >= 10.0) std::snprintf(buf, sizeof buf, "%.1f %s", bytes, kUnits[u]);
  else std::snprintf(buf, sizeof buf, "%.2f %s", bytes, kUnits[u]);
  return buf;
}

// A JSON string literal, ASCII only, cut to kMaxQuoted characters.
std::string quote(const std::string& s) {
  std::string q = Json(s).dump(-1, ' ', true, Json::error_handler_t::replace);
  if (q.size() > kMaxQuoted) q = q.substr(0, kMaxQuoted - 4) + "...\"";
  return q;
}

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
// Key paths: camera.width, surface.waves[2].wavelength; keys that are not plain identifiers are
// quoted: camera["fov y"].

bool isPlainKey(const std::string& key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string child(const std::string& path, const std::string& key) {
  if (!isPlainKey(key)) return path + "[" + quote(key) + "]";
  return path.empty() ? key : path + "." + key;
}

std::string child(const std::string& path, size_t index) { return path + "[" + std::to_string(index) + "]"; }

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

// ---------------------------------------------------------------------------------------------
// Checks shared by the parser (before narrowing) and validateScene.

void checkImageSize(double w, double h, const std::string& wShown, const std::string& hShown) {
  constexpr Limits kLim = limits();
  const bool wideW = w > kLim.maxImageSide, wideH = h > kLim.maxImageSide;
  if (!wideW && !wideH && w * h <= static_cast<double>(kLim.maxPixels)) return;
  const std::string path = wideW ? "camera.width" : wideH ? "camera.height" : "camera";
  fail(path, wShown + " x " + hShown + " pixels would need " + formatBytes(kBytesPerPixel * w * h) +
                 " of memory; the limit is " + std::to_string(kLim.maxImageSide) + " per side and " +
                 std::to_string(kLim.maxPixels) + " pixels");
}

void checkResolution(double n, const std::string& shown) {
  constexpr Limits kLim = limits();
  if (n < 2.0) fail("surface.resolution", "must be >= 2 vertices per side, got " + shown);
  if (n > kLim.maxResolution) {
    fail("surface.resolution", shown + " vertices per side would need " + formatBytes(surfaceBytes(n)) +
                                   " of GPU memory; the limit is " + std::to_string(kLim.maxResolution));
  }
}

void checkWaveCount(size_t n) {
  if (n > limits().maxWaves) {
    fail("surface.waves", std::to_string(n) + " waves given; the limit is " + std::to_string(limits().maxWaves));
  }
}

void checkCountRange(const std::string& path, uint64_t v, uint64_t lo, uint64_t hi) {
  if (v < lo || v > hi) {
    fail(path, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  }
}

// ---------------------------------------------------------------------------------------------
// Range checks on doubles (NaN fails every one of them).

std::string withUnit(const std::string& s, const char* unit) { return *unit ? s + " " + unit : s; }

void checkFinite(const std::string& path, double v) {
  if (!std::isfinite(v)) fail(path, "must be a finite number, got " + fmt(v));
}

void checkAtLeast(const std::string& path, double v, double lo, bool inclusive, const char* unit) {
  const bool ok = inclusive ? v >= lo : v > lo;
  if (!ok || !std::isfinite(v)) fail(path, withUnit(std::string("must be ") + (inclusive ? ">= " : "> ") + fmt(lo), unit) + ", got " + fmt(v));
}

void checkInterval(const std::string& path, double v, double lo, bool loIncl, double hi, bool hiIncl, const char* unit) {
  const bool ok = (loIncl ? v >= lo : v > lo) && (hiIncl ? v <= hi : v < hi);
  if (!ok) {
    fail(path, withUnit("must be in " + std::string(loIncl ? "[" : "(") + fmt(lo) + ", " + fmt(hi) + (hiIncl ? "]" : ")"), unit) +
                   ", got " + fmt(v));
  }
}

void checkRgb(const std::string& path, const Rgb& c, const char* unit) {
  for (const double v : c) {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(path, withUnit("must be >= 0", unit) + " in every channel, got " + fmt(c));
  }
}

template <size_t N>
void checkPoint(const std::string& path, const std::array<double, N>& p) {
  for (const double v : p) {
    if (!(std::abs(v) <= kMaxCoordinate)) {
      fail(path, "every coordinate must be in [-" + fmt(kMaxCoordinate) + ", " + fmt(kMaxCoordinate) + "] m, got " + fmt(p));
    }
  }
}

// Unit vector of v, scaled first so that tiny or huge (finite) vectors do not under/overflow.
// Returns false for the zero vector.
bool normalized(const Vec3& v, Vec3& out) {
  const double m = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  if (!(m > 0.0) || !std::isfinite(m)) return false;
  const Vec3 s{v[0] / m, v[1] / m, v[2] / m};
  const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  out = {s[0] / len, s[1] / len, s[2] / len};
  return true;
}

// ---------------------------------------------------------------------------------------------
// Names of the enumerations

const char* methodName(Method m) {
  switch (m) {
    case Method::Proposed: return "proposed";
    case Method::Reference: return "reference";
    case Method::Conventional: return "conventional";
  }
  return nullptr;
}

const char* decompositionName(Decomposition d) {
  switch (d) {
    case Decomposition::Volumes: return "volumes";
    case Decomposition::Tetrahedra: return "tetrahedra";
  }
  return nullptr;
}

const char* quadratureName(Quadrature q) {
  switch (q) {
    case Quadrature::ClosedForm: return "closed_form";
    case Quadrature::Gauss2: return "gauss2";
    case Quadrature::Gauss4: return "gauss4";
  }
  return nullptr;
}

const char* phaseName(PhaseModel p) {
  switch (p) {
    case PhaseModel::Isotropic: return "isotropic";
    case PhaseModel::HenyeyGreenstein: return "henyey_greenstein";
  }
  return nullptr;
}

// The view of a camera (or a keyframe at `path`): look_at differs from position, up is neither
// zero nor parallel to the view direction.
void checkView(const std::string& path, const Vec3& position, const Vec3& lookAt, const Vec3& up, const std::string& upPath) {
  const Vec3 view{lookAt[0] - position[0], lookAt[1] - position[1], lookAt[2] - position[2]};
  Vec3 f{}, u{};
  if (!normalized(view, f) || std::sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]) < 1e-9) {
    fail(child(path, "look_at"), "must differ from " + path + ".position (the view direction is look_at - position), got " + fmt(lookAt));
  }
  if (!normalized(up, u)) fail(upPath, "must not be the zero vector");
  const Vec3 side{f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
  if (std::sqrt(side[0] * side[0] + side[1] * side[1] + side[2] * side[2]) < 1e-6) {
    fail(upPath, "must not be parallel to the view direction of " + path + " (look_at - position = " + fmt(view) + "), got " + fmt(up));
  }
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
  if (!model) fail(child(path, "model"), "missing (expected \"isotropic\" or \"henyey_greenstein\")");
  const std::string& name = readString(*model, child(path, "model"));
  const Json* g = member(j, "g");
  if (name == "isotropic") {
    if (g) fail(child(path, "g"), "only allowed with \"model\": \"henyey_greenstein\"");
    w.phase = PhaseModel::Isotropic;
  } else if (name == "henyey_greenstein") {
    w.phase = PhaseModel::HenyeyGreenstein;
    w.g = g ? readNumber(*g, child(path, "g")) : kDefaultHgG;
  } else {
    fail(child(path, "model"), "unknown model " + quote(name) + " (expected \"isotropic\" or \"henyey_greenstein\")");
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

void parseRender(const Json& j, Render& r) {
  const std::string path = "render";
  expectObject(j, path);
  checkKeys(j, path, {"max_distance", "tolerance", "method", "decomposition", "quadrature", "split_foci", "shape_tolerance", "focus_tolerance", "segments", "slabs"});
  if (const Json* v = member(j, "max_distance")) r.maxDistance = readNumber(*v, child(path, "max_distance"));
  if (const Json* v = member(j, "tolerance")) r.tolerance = readNumber(*v, child(path, "tolerance"));
  if (const Json* v = member(j, "method")) {
    const std::string& name = readString(*v, child(path, "method"));
    if (name == "proposed") r.method = Method::Proposed;
    else if (name == "reference") r.method = Method::Reference;
    else if (name == "conventional") r.method = Method::Conventional;
    else fail(child(path, "method"), "unknown method " + quote(name) + " (expected \"proposed\", \"reference\" or \"conventional\")");
  }
  if (const Json* v = member(j, "decomposition")) {
    const std::string& name = readString(*v, child(path, "decomposition"));
    if (name == "volumes") r.decomposition = Decomposition::Volumes;
    else if (name == "tetrahedra") r.decomposition = Decomposition::Tetrahedra;
    else fail(child(path, "decomposition"), "unknown decomposition " + quote(name) + " (expected \"volumes\" or \"tetrahedra\")");
  }
  if (const Json* v = member(j, "quadrature")) {
    const std::string& name = readString(*v, child(path, "quadrature"));
    if (name == "closed_form") r.quadrature = Quadrature::ClosedForm;
    else if (name == "gauss2") r.quadrature = Quadrature::Gauss2;
    else if (name == "gauss4") r.quadrature = Quadrature::Gauss4;
    else fail(child(path, "quadrature"), "unknown quadrature " + quote(name) + " (expected \"closed_form\", \"gauss2\" or \"gauss4\")");
  }
  if (const Json* v = member(j, "split_foci")) r.splitFoci = readBool(*v, child(path, "split_foci"));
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
}

// ---------------------------------------------------------------------------------------------
// Canonical output: two-space indentation, one key per line, except that arrays of scalars
// (vectors, RGB triples) and the small objects inside sections (a wave, the phase) take one line.

void writeCanonical(const nlohmann::ordered_json& j, int indent, std::string& out) {
  using OJson = nlohmann::ordered_json;
  if (!j.is_object() && !j.is_array()) {
    out += j.dump(-1, ' ', true, OJson::error_handler_t::replace);
    return;
  }
  const char open = j.is_object() ? '{' : '[', close = j.is_object() ? '}' : ']';
  out += open;
  const bool scalars = std::none_of(j.begin(), j.end(), [](const OJson& e) { return e.is_object() || e.is_array(); });
  const bool flat = scalars && (j.is_array() || indent >= 4);  // the document and its sections: one key per line
  bool first = true;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!first) out += ',';
    if (flat) {
      if (!first) out += ' ';
    } else {
      out += '\n';
      out.append(static_cast<size_t>(indent + 2), ' ');
    }
    first = false;
    if (j.is_object()) {
      out += OJson(it.key()).dump(-1, ' ', true, OJson::error_handler_t::replace);
      out += ": ";
    }
    writeCanonical(it.value(), indent + 2, out);
  }
  if (!flat) {
    out += '\n';
    out.append(static_cast<size_t>(indent), ' ');
  }
  out += close;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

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

Scene parseScene(const std::string& jsonText) {
  try {
    const Json doc = parseDocument(jsonText);
    if (!doc.is_object()) fail("", "expected a JSON object at the top level, got " + describe(doc));
    checkKeys(doc, "", {"camera", "sun", "water", "surface", "sky", "render"});
    Scene scene;
    if (const Json* v = member(doc, "camera")) parseCamera(*v, scene.camera);
    if (const Json* v = member(doc, "sun")) parseSun(*v, scene.sun);
    if (const Json* v = member(doc, "water")) parseWater(*v, scene.water);
    if (const Json* v = member(doc, "surface")) parseSurface(*v, scene.surface);
    if (const Json* v = member(doc, "sky")) parseSky(*v, scene.sky);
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
  return parseScene(text);
}

void validateScene(const Scene& s) {
  // camera
  const Camera& c = s.camera;
  checkPoint("camera.position", c.position);
  checkPoint("camera.look_at", c.lookAt);
  for (const double v : c.up) checkFinite("camera.up", v);
  checkInterval("camera.fov_y_deg", c.fovYDeg, 0.0, false, 179.0, true, "degrees");
  if (c.width < 1) fail("camera.width", "expected a positive integer, got 0");
  if (c.height < 1) fail("camera.height", "expected a positive integer, got 0");
  checkImageSize(c.width, c.height, std::to_string(c.width), std::to_string(c.height));
  checkView("camera", c.position, c.lookAt, c.up, "camera.up");
  if (c.keyframes.size() > limits().maxKeyframes)
    fail("camera.keyframes", std::to_string(c.keyframes.size()) + " keyframes given; the limit is " +
                                 std::to_string(limits().maxKeyframes));
  for (size_t i = 0; i < c.keyframes.size(); ++i) {
    const std::string path = child("camera.keyframes", i);
    const CameraKeyframe& k = c.keyframes[i];
    checkAtLeast(child(path, "time"), k.time, 0.0, true, "s");
    if (i > 0 && !(k.time > c.keyframes[i - 1].time))
      fail(child(path, "time"), "keyframe times must increase strictly, got " + fmt(k.time) + " s after " +
                                    fmt(c.keyframes[i - 1].time) + " s");
    checkPoint(child(path, "position"), k.position);
    checkPoint(child(path, "look_at"), k.lookAt);
    checkInterval(child(path, "fov_y_deg"), k.fovYDeg, 0.0, false, 179.0, true, "degrees");
    checkView(path, k.position, k.lookAt, c.up, "camera.up");
  }

  // sun
  checkInterval("sun.zenith_deg", s.sun.zenithDeg, 0.0, true, 90.0, true, "degrees");
  checkFinite("sun.azimuth_deg", s.sun.azimuthDeg);
  checkRgb("sun.irradiance", s.sun.irradiance, "W/m^2");
  checkInterval("sun.angular_diameter_deg", s.sun.angularDiameterDeg, 0.0, true, 10.0, true, "degrees");

  // water
  const Water& w = s.water;
  checkInterval("water.ior", w.ior, 1.0, true, 3.0, true, "");
  checkRgb("water.absorption", w.absorption, "1/m");
  checkRgb("water.scattering", w.scattering, "1/m");
  static constexpr const char* kChannel[] = {"red", "green", "blue"};
  for (size_t i = 0; i < 3; ++i) {
    const double ext = w.absorption[i] + w.scattering[i];
    if (!(ext >= kMinExtinction)) {
      fail("water.absorption", "absorption + scattering (the extinction) must be >= 1e-9 1/m in every channel, got " +
                                   fmt(ext) + " in the " + kChannel[i] + " channel");
    }
  }
  if (!phaseName(w.phase)) fail("water.phase.model", "invalid value " + std::to_string(static_cast<int>(w.phase)));
  if (w.phase == PhaseModel::HenyeyGreenstein) checkInterval("water.phase.g", w.g, -1.0, false, 1.0, false, "");
  checkRgb("water.ambient", w.ambient, "W/(m^2 sr)");

  // surface
  const Surface& sf = s.surface;
  checkInterval("surface.size", sf.size, 0.0, false, kMaxDistance, true, "m");
  checkPoint("surface.center", sf.center);
  checkResolution(sf.resolution, std::to_string(sf.resolution));
  checkWaveCount(sf.waves.size());
  for (size_t i = 0; i < sf.waves.size(); ++i) {
    const std::string path = child("surface.waves", i);
    const Wave& wv = sf.waves[i];
    checkAtLeast(child(path, "amplitude"), wv.amplitude, 0.0, true, "m");
    checkAtLeast(child(path, "wavelength"), wv.wavelength, 0.0, false, "m");
    checkFinite(child(path, "direction_deg"), wv.directionDeg);
    checkFinite(child(path, "phase_deg"), wv.phaseDeg);
  }
  checkAtLeast("surface.time", sf.time, 0.0, true, "s");

  // sky
  checkRgb("sky.radiance", s.sky.radiance, "W/(m^2 sr)");

  // render
  const Render& r = s.render;
  checkInterval("render.max_distance", r.maxDistance, 0.0, false, kMaxDistance, true, "m");
  checkInterval("render.tolerance", r.tolerance, 1e-30, true, 0.1, true, "");
  if (!methodName(r.method)) fail("render.method", "invalid value " + std::to_string(static_cast<int>(r.method)));
  if (!decompositionName(r.decomposition))
    fail("render.decomposition", "invalid value " + std::to_string(static_cast<int>(r.decomposition)));
  if (!quadratureName(r.quadrature)) fail("render.quadrature", "invalid value " + std::to_string(static_cast<int>(r.quadrature)));
  checkInterval("render.shape_tolerance", r.shapeTolerance, 0.01, true, 100.0, true, "");
  checkInterval("render.focus_tolerance", r.focusTolerance, 0.01, true, 100.0, true, "");
  checkCountRange("render.segments", r.segments, 1, kMaxSegments);
  checkCountRange("render.slabs", r.slabs, 1, kMaxSlabs);
}

std::string sceneToJson(const Scene& s) {
  using OJson = nlohmann::ordered_json;
  const auto vec = [](const auto& v) {
    OJson a = OJson::array();
    for (const double x : v) a.push_back(x);
    return a;
  };
  const auto name = [](const char* n, const char* path, int value) {
    if (!n) fail(path, "invalid value " + std::to_string(value));
    return std::string(n);
  };

  OJson camera = OJson::object();
  camera["position"] = vec(s.camera.position);
  camera["look_at"] = vec(s.camera.lookAt);
  camera["up"] = vec(s.camera.up);
  camera["fov_y_deg"] = s.camera.fovYDeg;
  camera["width"] = s.camera.width;
  camera["height"] = s.camera.height;
  OJson keyframes = OJson::array();
  for (const CameraKeyframe& k : s.camera.keyframes) {
    OJson key = OJson::object();
    key["time"] = k.time;
    key["position"] = vec(k.position);
    key["look_at"] = vec(k.lookAt);
    key["fov_y_deg"] = k.fovYDeg;
    keyframes.push_back(key);
  }
  if (!keyframes.empty()) camera["keyframes"] = keyframes;  // a still scene's JSON stays as it was

  OJson sun = OJson::object();
  sun["zenith_deg"] = s.sun.zenithDeg;
  sun["azimuth_deg"] = s.sun.azimuthDeg;
  sun["irradiance"] = vec(s.sun.irradiance);
  sun["angular_diameter_deg"] = s.sun.angularDiameterDeg;

  OJson phase = OJson::object();
  phase["model"] = name(phaseName(s.water.phase), "water.phase.model", static_cast<int>(s.water.phase));
  if (s.water.phase == PhaseModel::HenyeyGreenstein) phase["g"] = s.water.g;
  OJson water = OJson::object();
  water["ior"] = s.water.ior;
  water["absorption"] = vec(s.water.absorption);
  water["scattering"] = vec(s.water.scattering);
  water["phase"] = phase;
  water["ambient"] = vec(s.water.ambient);

  OJson waves = OJson::array();
  for (const Wave& w : s.surface.waves) {
    OJson wave = OJson::object();
    wave["amplitude"] = w.amplitude;
    wave["wavelength"] = w.wavelength;
    wave["direction_deg"] = w.directionDeg;
    wave["phase_deg"] = w.phaseDeg;
    waves.push_back(wave);
  }
  OJson surface = OJson::object();
  surface["size"] = s.surface.size;
  surface["center"] = vec(s.surface.center);
  surface["resolution"] = s.surface.resolution;
  surface["waves"] = waves;
  surface["time"] = s.surface.time;

  OJson sky = OJson::object();
  sky["radiance"] = vec(s.sky.radiance);

  OJson render = OJson::object();
  render["max_distance"] = s.render.maxDistance;
  render["tolerance"] = s.render.tolerance;
  render["method"] = name(methodName(s.render.method), "render.method", static_cast<int>(s.render.method));
  render["decomposition"] = name(decompositionName(s.render.decomposition), "render.decomposition",
                                 static_cast<int>(s.render.decomposition));
  render["quadrature"] = name(quadratureName(s.render.quadrature), "render.quadrature", static_cast<int>(s.render.quadrature));
  render["split_foci"] = s.render.splitFoci;
  render["shape_tolerance"] = s.render.shapeTolerance;
  render["focus_tolerance"] = s.render.focusTolerance;
  render["segments"] = s.render.segments;
  render["slabs"] = s.render.slabs;

  OJson doc = OJson::object();
  doc["camera"] = camera;
  doc["sun"] = sun;
  doc["water"] = water;
  doc["surface"] = surface;
  doc["sky"] = sky;
  doc["render"] = render;

  std::string out;
  writeCanonical(doc, 0, out);
  out += '\n';
  return out;
}

}  // namespace lightshafts
