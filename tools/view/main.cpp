// lightshafts-view: the interactive viewer (GLFW window, Vulkan swapchain).
//
//   lightshafts-view                                   the built-in default scene in a window
//   lightshafts-view --scene s.json --resolution 64 --scale 0.5
//   lightshafts-view --screenshot out.png --frames 3   scripted: N frames, write the last, exit
//
// Exit codes: 0 success, 1 a failure while rendering (a Vulkan error, a validation message with
// validation on, a failed write), 2 bad input (flags, scene file, output path), 3 no window can be
// opened (no display; xvfb-run -a runs the viewer without a screen).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

#include "common/cli.h"
#include "lightshafts/scene.h"
#include "viewer.h"

using namespace lightshafts;

int main(int argc, char** argv) {
  const std::string description =
      std::string(
          "lightshafts-view: an interactive window on underwater shafts of light (Vulkan + GLFW).\n"
          "The renderer draws into a float target through its embedding API; the viewer tone-maps it\n"
          "like lightshafts-render's PNG output. Per-pass GPU times are shown in the title.\n"
          "Exit codes: 0 ok, 1 render failure (or a validation message with validation on),\n"
          "2 bad input, 3 no window can be opened (no display: try xvfb-run -a).\n\n") +
      view::keyHelp();
  CLI::App app{description, "lightshafts-view"};
  app.set_version_flag("--version", "lightshafts-view 0.1.0");
  tools::RenderOptions ro;
  view::ViewerOptions vo;
  app.add_option("-s,--scene", ro.scenePath, "Scene file (JSON, docs/scene-format.md); default: the built-in scene");
  app.add_option("--width", ro.width, "Window width in pixels (overrides camera.width)")->check(CLI::Range(16u, 16384u));
  app.add_option("--height", ro.height, "Window height in pixels (overrides camera.height)")->check(CLI::Range(16u, 16384u));
  app.add_option("--resolution", ro.resolution, "Surface grid vertices per side (overrides surface.resolution)");
  app.add_option("--time", ro.time, "Start time of the waves in seconds (overrides surface.time)");
  app.add_option("--quadrature", ro.quadrature, "Per-fragment integral: closed_form | gauss2 | gauss4");
  app.add_option("--scale", vo.scale, "Render size as a fraction of the window size (nearest-neighbour upscale)")
      ->check(CLI::Range(0.05, 1.0));
  app.add_option("--moving-lod-pixels", vo.movingLodPixels,
                 "While anything moves (camera, sun, water, waves): the level of detail's budget in pixels (render.lod_pixels; "
                 "at least the scene's; default 96)")
      ->check(CLI::Range(0.0, 1e4));
  app.add_option("--moving-lod-attenuation", vo.movingLodAttenuation,
                 "While anything moves: the level of detail's growth with the light's attenuation (render.lod_attenuation; at least "
                 "the scene's; default 2)")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--moving-resolution", vo.movingResolution,
                 "While anything moves: at most this many surface grid vertices per side (0 = the scene's; default 64)")
      ->check(CLI::Range(0u, 4096u));
  app.add_option("--moving-scale", vo.movingScale,
                 "While anything moves: render at this fraction of the render size (nearest-neighbour upscale; 1 = the same; "
                 "default 0.5)")
      ->check(CLI::Range(0.05, 1.0));
  app.add_option("--exposure", vo.exposure, "Exposure multiplier on radiance (0 = automatic: the 99.5th percentile, as the PNG output)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--paused", vo.paused, "Start with the waves paused (Space toggles)");
  app.add_option("--screenshot", vo.screenshot, "After --frames frames (default 1) write the window's last image as PNG and exit");
  app.add_option("--frames", vo.frames, "Draw N frames and exit (waves advance --time-step per frame)")->check(CLI::Range(1u, 100000u));
  app.add_option("--time-step", vo.timeStep, "Wave time per frame in scripted runs [s]")->check(CLI::Range(0.0, 10.0));
  app.add_option("--device", vo.device, "Vulkan device: name substring or index (also LIGHTSHAFTS_DEVICE)");
  app.add_flag("--validation", vo.validation, "Enable the Khronos validation layer (also LIGHTSHAFTS_VALIDATION=1; =sync adds synchronization validation)");
  app.add_flag("-q,--quiet", vo.quiet, "Print nothing but errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return tools::exitForParseError(app, e);
  }

  std::optional<Scene> scene = tools::resolveScene(ro, "lightshafts-view");
  if (!scene) return 2;
  scene->render.method = Method::Proposed;  // the viewer shows the GPU renderer
  if (!tools::checkOutputPath(vo.screenshot, ".png", "--screenshot")) return 2;
  if (!vo.screenshot.empty() && vo.frames == 0) vo.frames = 1;
  vo.scene = *scene;

  try {
    view::runViewer(vo);
  } catch (const view::NoDisplayError& e) {
    std::fprintf(stderr, "lightshafts-view: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightshafts-view: %s\n", e.what());
    return 1;
  }
  return 0;
}
