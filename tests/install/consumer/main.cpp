// A consumer of the installed lightshafts package: renders a tiny default-scene image through the
// headless context and checks that it is finite and not black. Exit 0 on success, 1 otherwise.
#include <lightshafts/context.h>
#include <lightshafts/renderer.h>
#include <lightshafts/scene.h>

#include <cmath>
#include <cstdio>
#include <exception>

// The package must not force VK_NO_PROTOTYPES on a host that calls Vulkan prototypes itself.
#ifdef VK_NO_PROTOTYPES
#error "lightshafts::engine must not export VK_NO_PROTOTYPES"
#endif

int main() {
  try {
    auto ctx = lightshafts::HeadlessContext::create();  // LIGHTSHAFTS_VALIDATION=1 enables the layer
    auto renderer = lightshafts::Renderer::create(ctx->deviceInfo());
    if (!renderer) {
      std::fprintf(stderr, "consumer: Renderer::create: %s\n", renderer.error().message.c_str());
      return 1;
    }
    lightshafts::Scene scene = lightshafts::defaultScene();
    scene.camera.width = 32;
    scene.camera.height = 24;
    scene.surface.resolution = 8;
    if (auto s = renderer.value()->setScene(scene); !s) {
      std::fprintf(stderr, "consumer: setScene: %s\n", s.error().message.c_str());
      return 1;
    }
    const auto frame = ctx->render(*renderer.value(), scene.camera.width, scene.camera.height);
    double sum = 0;
    for (float v : frame.image.rgb) {
      if (!std::isfinite(v) || v < 0) {
        std::fprintf(stderr, "consumer: pixel value %g is not finite and non-negative\n", double(v));
        return 1;
      }
      sum += v;
    }
    const double mean = sum / double(frame.image.rgb.size());
    if (!(mean > 0)) {
      std::fprintf(stderr, "consumer: the image is black\n");
      return 1;
    }
    if (ctx->validationErrors() > 0) {
      std::fprintf(stderr, "consumer: %u validation messages; last: %s\n", ctx->validationErrors(),
                   ctx->lastValidationMessage().c_str());
      return 1;
    }
    std::printf("consumer: %ux%u on %s, mean radiance %.4g, validation %s\n", frame.image.width, frame.image.height,
                ctx->deviceName().c_str(), mean, ctx->validationEnabled() ? "on" : "off");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
