// lightshafts-render: the offline render tool.
//
//   lightshafts-render                                  built-in default scene -> lightshafts.png
//   lightshafts-render --scene s.json --out s.exr --png s.png --width 320 --height 240
//   lightshafts-render --scene shot.json --frames 1-48 --fps 24 --out shot/frame_####.exr [--chunk I/N]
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
#include "render/shot.h"
#include "lightshafts/scene.h"

using namespace lightshafts;

int main(int argc, char** argv) {
  CLI::App app{
      "lightshafts-render: renders underwater shafts of light (Vulkan; lavapipe or a GPU).\n"
      "With no arguments renders the built-in default scene to lightshafts.png.\n"
      "Shots: --frames A-B[:STEP] renders frames A..B, the waves at surface.time + frame / fps and the\n"
      "camera along camera.keyframes, through one renderer; --out/--png are then patterns whose #\n"
      "runs become the zero-padded frame number. --chunk I/N renders the I-th of N contiguous parts\n"
      "(one per farm task; docs/farm.md).\n"
      "Scene format: docs/scene-format.md. Exit codes: 0 ok, 2 bad input, 1 render failure."};
  app.set_version_flag("--version", "lightshafts-render " LIGHTSHAFTS_VERSION);
  tools::RenderOptions opt;
  std::string exrPath, pngPath;
  double exposure = 0.0;
  bool printScene = false;
  tools::addSceneOptions(app, opt);
  app.add_option("-o,--out", exrPath, "Write linear radiance as a float EXR (channels R, G, B)");
  app.add_option("--png", pngPath, "Write a tone-mapped sRGB PNG (default lightshafts.png when no output is given)");
  app.add_option("--exposure", exposure, "PNG exposure multiplier on radiance (0 = automatic: 99.5th percentile; of a shot's first frame for the whole shot)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--print-scene", printScene, "Print the effective scene as JSON and exit");
  tools::ShotOptions shot;
  std::string framesText, chunkText;
  app.add_option("--frames", framesText, "Render an animated shot: frames A-B[:STEP] (or one frame A), e.g. 1-48 or 0-95:2");
  app.add_option("--fps", shot.fps, "Shot: frames per second; frame F is at shot time F / fps (default 24)");
  app.add_option("--chunk", chunkText, "Shot: render only the I-th of N contiguous parts of the range, I/N with 0 <= I < N");
  app.add_flag("--skip-existing", shot.skipExisting, "Shot: skip frames whose outputs all exist (resume a killed run)");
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
  tools::removeTemporaryOutputOnSignal();
  if (!framesText.empty() || !chunkText.empty()) {
    try {
      if (framesText.empty()) throw SceneError("--chunk: needs --frames (the range to split)");
      shot.frames = tools::parseFrameRange(framesText);
      shot.exposureFrame = shot.frames.front();
      shot.rangeText = framesText;
      if (!chunkText.empty()) shot.frames = tools::chunkOf(shot.frames, tools::parseChunk(chunkText));
      shot.chunkText = chunkText;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "lightshafts-render: %s\n", e.what());
      return 2;
    }
    shot.exrPattern = exrPath;
    shot.pngPattern = pngPath;
    shot.exposure = exposure;
    return tools::renderShot(*scene, opt, shot);
  }
  if (shot.skipExisting) {
    std::fprintf(stderr, "lightshafts-render: --skip-existing: needs --frames\n");
    return 2;
  }
  if (!scene->camera.keyframes.empty()) {  // a still of an animated scene: its frame 0 (shot time 0)
    try {
      scene = sceneAtShotTime(*scene, 0.0);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "lightshafts-render: %s\n", e.what());
      return 2;
    }
  }
  if (exrPath.empty() && pngPath.empty()) pngPath = "lightshafts.png";
  if (!tools::checkOutputPath(exrPath, ".exr", "--out") || !tools::checkOutputPath(pngPath, ".png", "--png")) return 2;

  try {
    const auto t0 = std::chrono::steady_clock::now();
    tools::RenderSession session(opt);
    tools::RenderResult result = session.render(*scene);
    const auto t1 = std::chrono::steady_clock::now();
    tools::ExrMetadata meta;
    tools::addRenderMetadata(*scene, result, session.deviceName(), meta);
    if (!exrPath.empty()) tools::writeExr(exrPath, result.image, sceneToJson(*scene), meta);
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
