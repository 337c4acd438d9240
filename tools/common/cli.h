// Command-line pieces shared by the tools: scene selection and overrides, error reporting.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "lightshafts/scene.h"

namespace lightshafts::tools {

struct RenderOptions {
  std::string scenePath;          // empty: the built-in default scene
  std::optional<uint32_t> width, height, resolution, segments;
  std::optional<double> time;
  std::string method;             // proposed | reference | conventional (overrides render.method)
  std::string quadrature;         // closed_form | gauss2 | gauss4
  std::string decomposition;      // volumes | tetrahedra
  std::string levelOfDetail;      // auto | off
  std::optional<uint32_t> slabs;
  std::optional<double> shapeTolerance, focusTolerance;
  std::optional<double> lodPixels;  // render.lod_pixels
  std::optional<double> lodAttenuation;  // render.lod_attenuation
  std::optional<std::string> shaftsRowStep;  // render.shafts_row_step: "auto" or 1..8
  std::optional<double> shaftsRowTolerance;  // render.shafts_row_tolerance
  unsigned threads = 0;           // reference: worker threads (0 = all cores)
  double tolerance = 1e-4;        // reference: relative tolerance per pixel
  std::string device;             // Vulkan device name substring or index
  bool validation = false;
  bool quiet = false;
  bool countCrossings = false;    // diagnostic image: R = sub-volumes crossed, G = fragments shaded per pixel
  uint32_t repeat = 1;           // GPU: render this many frames, report the last (warm) one
};

void addSceneOptions(CLI::App& app, RenderOptions& opt);
// Applies the command line's overrides (--width, --resolution, --method, ...) to a scene and
// validates it; throws SceneError naming the flag or key.
void applyOverrides(const RenderOptions& opt, Scene& s);
// Loads the scene (or the default), applies the overrides and validates. On failure prints one
// line "<tool>: <key>: <reason>" to stderr and returns nullopt (the caller exits with 2).
std::optional<Scene> resolveScene(const RenderOptions& opt, const char* tool = "lightshafts-render");
// --help/--version exit 0; everything else prints one line and returns 2.
int exitForParseError(const CLI::App& app, const CLI::ParseError& e);
// Empty path: ok. Otherwise the extension must match and the directory must exist.
bool checkOutputPath(const std::string& path, const char* extension, const char* flag);

Method parseMethod(const std::string& s);          // throws SceneError naming --method
Quadrature parseQuadrature(const std::string& s);  // throws SceneError naming --quadrature
Decomposition parseDecomposition(const std::string& s);  // throws SceneError naming --decomposition
LevelOfDetail parseLevelOfDetail(const std::string& s);  // throws SceneError naming --level-of-detail

}  // namespace lightshafts::tools
