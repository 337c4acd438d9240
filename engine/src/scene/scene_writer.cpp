// lightshafts: the JSON scene format's writer (scene.h: sceneToJson): every key, in the order of
// docs/scene-format.md, in one canonical layout, so that equal scenes give equal text.
#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "scene_json.h"

namespace lightshafts {
namespace scene_json {
namespace {

using OJson = nlohmann::ordered_json;

// Canonical output: two-space indentation, one key per line, except that arrays of scalars
// (vectors, RGB triples) and the small objects inside sections (a wave, the phase) take one line.

void writeCanonical(const OJson& j, int indent, std::string& out) {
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

// The JSON array of a vector or an RGB triple.
template <class Numbers>
OJson numbers(const Numbers& v) {
  OJson a = OJson::array();
  for (const double x : v) a.push_back(x);
  return a;
}

OJson cameraJson(const Camera& c) {
  OJson camera = OJson::object();
  camera["position"] = numbers(c.position);
  camera["look_at"] = numbers(c.lookAt);
  camera["up"] = numbers(c.up);
  camera["fov_y_deg"] = c.fovYDeg;
  camera["width"] = c.width;
  camera["height"] = c.height;
  OJson keyframes = OJson::array();
  for (const CameraKeyframe& k : c.keyframes) {
    OJson key = OJson::object();
    key["time"] = k.time;
    key["position"] = numbers(k.position);
    key["look_at"] = numbers(k.lookAt);
    key["fov_y_deg"] = k.fovYDeg;
    keyframes.push_back(key);
  }
  if (!keyframes.empty()) camera["keyframes"] = keyframes;  // a still scene's JSON stays as it was
  return camera;
}

OJson sunJson(const Sun& s) {
  OJson sun = OJson::object();
  sun["zenith_deg"] = s.zenithDeg;
  sun["azimuth_deg"] = s.azimuthDeg;
  sun["irradiance"] = numbers(s.irradiance);
  sun["angular_diameter_deg"] = s.angularDiameterDeg;
  return sun;
}

OJson waterJson(const Water& w) {
  OJson phase = OJson::object();
  phase["model"] = enumName(w.phase, "water.phase.model");
  if (w.phase == PhaseModel::HenyeyGreenstein) phase["g"] = w.g;  // g means nothing for the other models
  OJson water = OJson::object();
  water["ior"] = w.ior;
  water["absorption"] = numbers(w.absorption);
  water["scattering"] = numbers(w.scattering);
  water["phase"] = phase;
  water["ambient"] = numbers(w.ambient);
  return water;
}

OJson surfaceJson(const Surface& s) {
  OJson waves = OJson::array();
  for (const Wave& w : s.waves) {
    OJson wave = OJson::object();
    wave["amplitude"] = w.amplitude;
    wave["wavelength"] = w.wavelength;
    wave["direction_deg"] = w.directionDeg;
    wave["phase_deg"] = w.phaseDeg;
    waves.push_back(wave);
  }
  OJson surface = OJson::object();
  surface["size"] = s.size;
  surface["center"] = numbers(s.center);
  surface["resolution"] = s.resolution;
  surface["waves"] = waves;
  surface["time"] = s.time;
  return surface;
}

OJson renderJson(const Render& r) {
  OJson render = OJson::object();
  render["max_distance"] = r.maxDistance;
  render["tolerance"] = r.tolerance;
  render["method"] = enumName(r.method, "render.method");
  render["decomposition"] = enumName(r.decomposition, "render.decomposition");
  render["quadrature"] = enumName(r.quadrature, "render.quadrature");
  render["level_of_detail"] = enumName(r.levelOfDetail, "render.level_of_detail");
  render["lod_pixels"] = r.lodPixels;
  render["lod_attenuation"] = r.lodAttenuation;
  render["split_foci"] = r.splitFoci;
  render["fold_preimages"] = r.foldPreimages;
  render["shape_tolerance"] = r.shapeTolerance;
  render["focus_tolerance"] = r.focusTolerance;
  render["segments"] = r.segments;
  render["slabs"] = r.slabs;
  if (r.shaftsRowStep == Render::kAutoRowStep) render["shafts_row_step"] = "auto";
  else render["shafts_row_step"] = r.shaftsRowStep;
  render["shafts_row_tolerance"] = r.shaftsRowTolerance;
  return render;
}

}  // namespace
}  // namespace scene_json

std::string sceneToJson(const Scene& s) {
  using namespace scene_json;
  OJson doc = OJson::object();
  doc["camera"] = cameraJson(s.camera);
  doc["sun"] = sunJson(s.sun);
  doc["water"] = waterJson(s.water);
  doc["surface"] = surfaceJson(s.surface);
  OJson sky = OJson::object();
  sky["radiance"] = numbers(s.sky.radiance);
  doc["sky"] = sky;
  if (s.floor) {
    OJson floor = OJson::object();
    floor["depth"] = s.floor->depth;
    floor["albedo"] = numbers(s.floor->albedo);
    doc["floor"] = floor;
  }
  if (!s.objects.empty()) {
    OJson objects = OJson::array();
    for (const SceneObject& o : s.objects) {
      OJson obj = OJson::object();
      OJson shape = OJson::object();
      if (o.shape == SceneObject::Shape::Box) {
        shape["min"] = numbers(o.min);
        shape["max"] = numbers(o.max);
        obj["box"] = shape;
      } else if (o.shape == SceneObject::Shape::Sphere) {
        shape["center"] = numbers(o.center);
        shape["radius"] = o.radius;
        obj["sphere"] = shape;
      } else {
        // The resolved path: the written scene reads back from any folder.
        if (o.meshFile.empty())
          scene_json::fail(scene_json::child("objects", size_t(&o - s.objects.data())) + ".mesh",
                           "a mesh built in code has no file to write; give it meshFile");
        shape["file"] = o.meshFile;
        shape["scale"] = o.meshScale;
        shape["translate"] = numbers(o.meshTranslate);
        obj["mesh"] = shape;
      }
      obj["albedo"] = numbers(o.albedo);
      objects.push_back(obj);
    }
    doc["objects"] = objects;
  }
  doc["render"] = renderJson(s.render);

  std::string out;
  writeCanonical(doc, 0, out);
  out += '\n';
  return out;
}

}  // namespace lightshafts
