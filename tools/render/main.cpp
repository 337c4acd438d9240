// lightshafts-render: the offline render tool.
//
//   lightshafts-render                                  built-in default scene -> lightshafts.png
//   lightshafts-render --scene s.json --out s.exr --png s.png --width 320 --height 240
//
// Exit codes: 0 success, 2 bad input (flags, scene file, output path), 1 a failure while rendering.
// Nothing is written unless the render succeeded (outputs are written atomically).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <unistd.h>

#include "common/cli.h"
#include "common/image_io.h"
#include "common/render_job.h"
#include "lightshafts/scene.h"

using namespace lightshafts;

int main(int argc, char** argv) {
  CLI::App app{
      "lightshafts-render: renders underwater shafts of light (Vulkan; lavapipe or a GPU).\n"
      "With no arguments renders the built-in default scene to lightshafts.png.\n"
      "Scene format: docs/scene-format.md. Exit codes: 0 ok, 2 bad input, 1 render failure."};
  app.set_version_flag("--version", "lightshafts-render 0.1.0");
  tools::RenderOptions opt;
  std::string exrPath, pngPath;
  double exposure = 0.0;
  bool printScene = false;
  tools::addSceneOptions(app, opt);
  app.add_option("-o,--out", exrPath, "Write linear radiance as a float EXR (channels R, G, B)");
  app.add_option("--png", pngPath, "Write a tone-mapped sRGB PNG (default lightshafts.png when no output is given)");
  app.add_option("--exposure", exposure, "PNG exposure multiplier on radiance (0 = automatic: 99.5th percentile)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--print-scene", printScene, "Print the effective scene as JSON and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return tools::exitForParseError(app, e);
  }

  std::optional<Scene> scene = tools::resolveScene(opt);
  if (!scene) return 2;
  if (printScene) {
    std::cout << sceneToJson(*scene) << "\n";
    return 0;
  }
  if (exrPath.empty() && pngPath.empty()) pngPath = "lightshafts.png";
  if (!tools::checkOutputPath(exrPath, ".exr", "--out") || !tools::checkOutputPath(pngPath, ".png", "--png")) return 2;

  try {
    const auto t0 = std::chrono::steady_clock::now();
    tools::RenderResult result = tools::renderScene(*scene, opt);
    const auto t1 = std::chrono::steady_clock::now();
    if (!exrPath.empty()) tools::writeExr(exrPath, result.image, sceneToJson(*scene));
    if (!pngPath.empty()) tools::writePng(pngPath, result.image, exposure);
    const auto t2 = std::chrono::steady_clock::now();
    if (!opt.quiet) {
      std::fprintf(stderr, "%s\n", result.summary.c_str());
      if (!exrPath.empty()) std::fprintf(stderr, "wrote %s\n", exrPath.c_str());
      if (!pngPath.empty()) std::fprintf(stderr, "wrote %s\n", pngPath.c_str());
      const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
      if (result.frames > 0)
        std::fprintf(stderr, "wall %.0f ms: start-up %.0f ms (instance, device, pipelines, shaders), %d frame%s %.0f ms, writing %.0f ms\n",
                     ms(t0, t2), result.startupMs, result.frames, result.frames == 1 ? "" : "s", result.framesMs, ms(t1, t2));
      else
        std::fprintf(stderr, "wall %.0f ms: render %.0f ms, writing %.0f ms\n", ms(t0, t2), ms(t0, t1), ms(t1, t2));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightshafts-render: %s\n", e.what());
    return 1;
  }
  return 0;
}
