#include "bench/config.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "bench/presets_data.h"

namespace lightshafts::bench {

const std::vector<Knob>& knobs() {
  static const std::vector<Knob> k = {
      {"grid", "integer >= 2", "surface grid vertices per side (surface.resolution; 2 (N-1)^2 triangles)"},
      {"size", "WxH, e.g. 640x480", "image size in pixels (camera.width x camera.height)"},
      {"method", "proposed | conventional", "rendering method (render.method)"},
      {"decomposition", "volumes | tetrahedra", "proposed: one hull per volume piece (the paper's) or the 2002 tetrahedra"},
      {"lod", "auto | off", "proposed, volumes: fewer, larger volumes where they give the same light (flat water: cells of 10 extinction lengths), or the whole grid (render.level_of_detail)"},
      {"lod_pixels", "number >= 0", "proposed, volumes, lod auto, waves: coarsen grid blocks that project to at most this many pixels (0: every cell; render.lod_pixels)"},
      {"lod_attenuation", "number in [0, 10]", "proposed, volumes, lod auto, waves: the pixel budget grows by e^(min(A c d, 4)) for blocks whose light runs d farther than the light at the eye's depth (render.lod_attenuation)"},
      {"shafts_row_step", "auto | integer in [1, 8]", "proposed, volumes, no floor or objects: the shafts drawn at every Nth row, interpolated between them (render.shafts_row_step)"},
      {"shafts_row_tolerance", "number in [0, 1]", "row step: pixels between drawn rows drawn again where the interpolation errs by more than this fraction (0: none; render.shafts_row_tolerance)"},
      {"floor", "off | depth [m]", "the sea floor (scene key floor; the scene's albedo, else 0.6, 0.55, 0.45): view rays end on it, its caustics are drawn"},
      {"objects", "on | off", "the scene's submerged objects (scene key objects), or none: what their shadows and shading cost"},
      {"quadrature", "closed_form | gauss2 | gauss4", "per-fragment integral of the proposed method"},
      {"shape_tolerance", "number > 0", "proposed: split where the rays spread by this x triangle size"},
      {"focus_tolerance", "number > 0", "proposed: split where the cross-section changes by this fraction"},
      {"segments", "integer >= 1", "proposed: minimum pieces per volume along its rays"},
      {"tolerance", "number in [1e-30, 0.1]", "truncation budget: beams end at this fraction of the light at the eye's depth (render.tolerance)"},
      {"split_foci", "on | off", "proposed: split volumes at caustic foci"},
      {"fold_preimages", "on | off", "volumes: folded pieces sum every preimage (off: one segment)"},
      {"slabs", "integer >= 1", "conventional: slabs per illumination volume"},
      {"target", "rgba32f | rgba16f", "float precision of the accumulation (colour) target"},
      {"shader", "full | trivial | count",
       "shafts fragment shader: the method's, constant colour (the shading-cost floor), or the crossing count (the "
       "intersections without the light integral)"},
      {"vertex_budget", "MiB >= 1", "memory of the sub-volume vertex buffer (one batch; capped by maxStorageBufferRange)"},
      {"time", "seconds", "surface time (waves move with omega^2 = g k)"},
      {"zenith", "degrees in [0, 90]", "sun zenith angle (sun.zenith_deg)"},
      {"phase", "isotropic | henyey_greenstein", "water.phase.model (the scene's g for henyey_greenstein; pipelines are specialised on it)"},
      {"ambient", "on | off", "off: no ambient light and no sky (water.ambient = sky.radiance = 0: the composite pass is specialised away)"},
  };
  return k;
}

std::string Config::name() const {
  std::string n = preset;
  for (const auto& [k, v] : settings) n += "/" + k + ":" + v;
  return n;
}

std::string Config::label() const {
  std::string n;
  for (const auto& [k, v] : settings) n += (n.empty() ? "" : " ") + k + "=" + v;
  return n.empty() ? "defaults" : n;
}

namespace {

const Knob* findKnob(const std::string& key) {
  for (const Knob& k : knobs())
    if (key == k.key) return &k;
  return nullptr;
}

std::string knownKeys() {
  std::string s;
  for (const Knob& k : knobs()) s += (s.empty() ? "" : ", ") + std::string(k.key);
  return s;
}

[[noreturn]] void bad(const std::string& key, const std::string& value, const std::string& why) {
  const Knob* k = findKnob(key);
  throw std::invalid_argument(key + ": bad value \"" + value + "\" (" + why + "; expected " + (k ? k->values : "?") + ")");
}

double number(const std::string& key, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(d)) bad(key, v, "not a finite number");
  return d;
}

uint32_t integer(const std::string& key, const std::string& v, uint32_t lo) {
  const double d = number(key, v);
  if (d != std::floor(d) || d < lo || d > 4294967295.0) bad(key, v, "not an integer >= " + std::to_string(lo));
  return uint32_t(d);
}

bool onOff(const std::string& key, const std::string& v) {
  if (v == "on" || v == "true") return true;
  if (v != "off" && v != "false") bad(key, v, "not on/off");
  return false;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

}  // namespace

std::pair<std::string, std::vector<std::string>> parseSweep(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("\"" + text + "\" is not key=v1,v2,... (keys: " + knownKeys() + ")");
  const std::string key = text.substr(0, eq);
  if (!findKnob(key)) throw std::invalid_argument("unknown key \"" + key + "\" (keys: " + knownKeys() + ")");
  std::vector<std::string> values = split(text.substr(eq + 1), ',');
  for (const std::string& v : values)
    if (v.empty()) throw std::invalid_argument(key + ": empty value in \"" + text + "\"");
  // Check each value parses (and is in range) now, before anything runs.
  Scene probe = defaultScene();
  RenderSettings rs;
  for (const std::string& v : values) apply({key, v}, probe, rs);
  return {key, values};
}

std::vector<Setting> parseSettings(const std::string& text) {
  std::vector<Setting> out;
  if (text.empty() || text == "defaults") return out;
  for (const std::string& part : split(text, ',')) {
    auto [key, values] = parseSweep(part);
    for (const Setting& s : out)
      if (s.first == key) throw std::invalid_argument(key + ": given twice in \"" + text + "\"");
    out.push_back({key, values.front()});
  }
  return out;
}

void apply(const Setting& s, Scene& scene, RenderSettings& rs) {
  const auto& [k, v] = s;
  if (k == "grid") {
    scene.surface.resolution = integer(k, v, 2);
  } else if (k == "size") {
    const size_t x = v.find('x');
    if (x == std::string::npos) bad(k, v, "no 'x'");
    scene.camera.width = integer(k, v.substr(0, x), 1);
    scene.camera.height = integer(k, v.substr(x + 1), 1);
  } else if (k == "method") {
    if (v == "proposed") scene.render.method = Method::Proposed;
    else if (v == "conventional") scene.render.method = Method::Conventional;
    else bad(k, v, "the bench times the GPU methods only");
  } else if (k == "decomposition") {
    if (v == "volumes") scene.render.decomposition = Decomposition::Volumes;
    else if (v == "tetrahedra") scene.render.decomposition = Decomposition::Tetrahedra;
    else bad(k, v, "unknown decomposition");
  } else if (k == "lod") {
    if (v == "auto") scene.render.levelOfDetail = LevelOfDetail::Auto;
    else if (v == "off") scene.render.levelOfDetail = LevelOfDetail::Off;
    else bad(k, v, "unknown level of detail");
  } else if (k == "floor") {
    if (v == "off") scene.floor.reset();
    else scene.floor = Floor{number(k, v), scene.floor ? scene.floor->albedo : Floor{}.albedo};
  } else if (k == "objects") {
    if (v == "off") scene.objects.clear();
    else if (v != "on") bad(k, v, "not on/off");
  } else if (k == "lod_pixels") {
    scene.render.lodPixels = number(k, v);
  } else if (k == "lod_attenuation") {
    scene.render.lodAttenuation = number(k, v);
  } else if (k == "shafts_row_step") {
    scene.render.shaftsRowStep = v == "auto" ? Render::kAutoRowStep : integer(k, v, 1);
  } else if (k == "shafts_row_tolerance") {
    scene.render.shaftsRowTolerance = number(k, v);
  } else if (k == "quadrature") {
    if (v == "closed_form") scene.render.quadrature = Quadrature::ClosedForm;
    else if (v == "gauss2") scene.render.quadrature = Quadrature::Gauss2;
    else if (v == "gauss4") scene.render.quadrature = Quadrature::Gauss4;
    else bad(k, v, "unknown quadrature");
  } else if (k == "shape_tolerance") {
    scene.render.shapeTolerance = number(k, v);
  } else if (k == "focus_tolerance") {
    scene.render.focusTolerance = number(k, v);
  } else if (k == "segments") {
    scene.render.segments = integer(k, v, 1);
  } else if (k == "tolerance") {
    scene.render.tolerance = number(k, v);
  } else if (k == "split_foci") {
    scene.render.splitFoci = onOff(k, v);
  } else if (k == "fold_preimages") {
    scene.render.foldPreimages = onOff(k, v);
  } else if (k == "slabs") {
    scene.render.slabs = integer(k, v, 1);
  } else if (k == "target") {
    if (v == "rgba32f") rs.halfTarget = false;
    else if (v == "rgba16f") rs.halfTarget = true;
    else bad(k, v, "unknown format");
  } else if (k == "shader") {
    if (v == "full") rs.trivial = rs.count = false;
    else if (v == "trivial") rs.trivial = true, rs.count = false;
    else if (v == "count") rs.trivial = false, rs.count = true;
    else bad(k, v, "unknown shader");
  } else if (k == "vertex_budget") {
    rs.vertexBudgetBytes = uint64_t(integer(k, v, 1)) << 20;
  } else if (k == "time") {
    scene.surface.time = number(k, v);
  } else if (k == "zenith") {
    scene.sun.zenithDeg = number(k, v);
  } else if (k == "phase") {
    if (v == "isotropic") scene.water.phase = PhaseModel::Isotropic;
    else if (v == "henyey_greenstein") scene.water.phase = PhaseModel::HenyeyGreenstein;
    else bad(k, v, "unknown phase model");
  } else if (k == "ambient") {
    if (v == "off") scene.water.ambient = scene.sky.radiance = Rgb{0, 0, 0};
    else if (v != "on") bad(k, v, "expected on or off");
  } else {
    throw std::invalid_argument("unknown key \"" + k + "\" (keys: " + knownKeys() + ")");
  }
  try {
    validateScene(scene);
  } catch (const SceneError& e) {
    throw std::invalid_argument(k + "=" + v + ": " + e.what());
  }
}

std::vector<std::vector<Setting>> product(const std::vector<std::pair<std::string, std::vector<std::string>>>& sweeps) {
  std::vector<std::vector<Setting>> out{{}};
  for (const auto& [key, values] : sweeps) {
    std::vector<std::vector<Setting>> next;
    for (const auto& prefix : out)
      for (const std::string& v : values) {
        auto c = prefix;
        c.push_back({key, v});
        next.push_back(std::move(c));
      }
    out = std::move(next);
  }
  return out;
}

std::vector<std::string> presetNames() {
  std::vector<std::string> n{"default"};
  for (const auto& p : kPresetFiles) n.push_back(p.name);
  return n;
}

Scene presetScene(const std::string& name) {
  if (name == "default") return defaultScene();
  for (const auto& p : kPresetFiles)
    if (name == p.name) return parseScene(p.json, kPresetDirectory);
  std::string names;
  for (const std::string& n : presetNames()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset \"" + name + "\" (presets: " + names + ")");
}

}  // namespace lightshafts::bench
