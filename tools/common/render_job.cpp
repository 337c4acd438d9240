#include "common/render_job.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "common/image_io.h"
#include "lightshafts/context.h"
#include "lightshafts/reference.h"

namespace lightshafts::tools {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string formatStats(const char* method, const std::string& device, const FrameStats& s, double wallMs,
                        bool conventional) {
  char buf[640];
  if (conventional) {
    std::snprintf(buf, sizeof buf,
                  "%s on %s: CPU prepare %.2f ms + GPU frame %.2f ms (raster %.2f, composite %.2f), "
                  "wall %.2f ms; volumes %u, kept %u, tetrahedra %u, screen triangles %u",
                  method, device.c_str(), s.cpuPrepareMs, s.gpu.frame, s.gpu.raster, s.gpu.composite, wallMs, s.volumes,
                  s.volumesKept, s.tetrahedra, s.trianglesNeeded);
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "%s on %s: GPU frame %.2f ms (surface %.2f, decomposition %.2f, raster %.2f, composite %.2f), "
                "wall %.2f ms; volumes %u, kept %u, sub-volume triangles %u",
                method, device.c_str(), s.gpu.frame, s.gpu.surface, s.gpu.decomposition, s.gpu.raster, s.gpu.composite,
                wallMs, s.volumes, s.volumesKept, s.trianglesNeeded);
  return buf;
}

}  // namespace

struct RenderSession::Impl {
  RenderOptions opt;
  std::unique_ptr<HeadlessContext> ctx;
  std::unique_ptr<Renderer> renderer;
  std::string device;

  // The proposed and the conventional method: both through the public Renderer API (the renderer
  // picks the method from scene.render.method).
  RenderResult renderGpu(const Scene& scene);
};

RenderResult RenderSession::Impl::renderGpu(const Scene& scene) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto msSince = [](Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); };
  if (!ctx) {
    ContextOptions co;
    co.validation = opt.validation;
    co.device = opt.device;
    ctx = HeadlessContext::create(co);
    device = ctx->deviceName();
    DeviceInfo info = ctx->deviceInfo();
    if (!opt.quiet) info.diagnostics = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
    auto created = Renderer::create(info);
    if (!created) throw std::runtime_error(created.error().message);
    renderer = std::move(created.value());
    if (opt.countCrossings) {
      Status c = renderer->setCrossingCount(true);
      if (!c) throw std::runtime_error(c.error().message);
    }
  }
  Status s = renderer->setScene(scene);
  if (!s) throw std::runtime_error(s.error().message);
  const double startupMs = msSince(t0);
  const auto t1 = Clock::now();
  HeadlessContext::Frame f = ctx->render(*renderer, scene.camera.width, scene.camera.height);
  int frames = f.attempts;  // > 1 only if the first frame overflowed its planned capacity
  // Per-frame time as the paper counts it: CPU preparation (conventional) + GPU frame; the
  // median over frames 2..N (the first pays for shader JIT and buffer growth).
  std::vector<double> frameMs, cpuMs, gpuMs;
  for (uint32_t i = 1; i < opt.repeat; ++i) {
    f = ctx->render(*renderer, scene.camera.width, scene.camera.height);
    frames += f.attempts;
    frameMs.push_back(f.stats.cpuPrepareMs + f.stats.gpu.frame);
    cpuMs.push_back(f.stats.cpuPrepareMs);
    gpuMs.push_back(f.stats.gpu.frame);
  }
  if (ctx->validationErrors() > 0)
    throw std::runtime_error(std::to_string(ctx->validationErrors()) + " Vulkan validation messages; last: " +
                             ctx->lastValidationMessage());
  RenderResult r;
  r.framesMs = msSince(t1);
  r.startupMs = startupMs;
  r.frames = frames;
  r.image = std::move(f.image);
  r.stats = f.stats;
  r.wallMs = f.wallMs;
  const bool conventional = scene.render.method == Method::Conventional;
  r.summary = formatStats(conventional ? "conventional" : "proposed", device, f.stats, f.wallMs, conventional);
  if (!frameMs.empty()) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "; median over %zu frames after the first: frame %.2f ms (CPU prepare %.2f, GPU %.2f)",
                  frameMs.size(), median(frameMs), median(cpuMs), median(gpuMs));
    r.summary += buf;
  }
  return r;
}

RenderSession::RenderSession(const RenderOptions& opt) : impl_(std::make_unique<Impl>()) { impl_->opt = opt; }
RenderSession::~RenderSession() = default;
const std::string& RenderSession::deviceName() const { return impl_->device; }

RenderResult RenderSession::render(const Scene& scene) {
  const RenderOptions& opt = impl_->opt;
  RenderResult r;
  switch (scene.render.method) {
    case Method::Proposed:
    case Method::Conventional:
      r = impl_->renderGpu(scene);
      break;
    case Method::Reference: {
      ReferenceOptions ro;
      ro.threads = opt.threads;
      ro.relativeTolerance = opt.tolerance;
      const bool tty = !opt.quiet && ::isatty(2);
      if (tty) ro.progress = [](double f) { std::fprintf(stderr, "\rreference: %5.1f%%", 100.0 * f); };
      ReferenceResult ref = renderReference(scene, ro);
      if (tty) std::fprintf(stderr, "\n");
      r.image = std::move(ref.image);
      r.wallMs = ref.stats.seconds * 1e3;
      r.framesMs = r.wallMs;
      char buf[256];
      std::snprintf(buf, sizeof buf, "reference on the CPU: %.2f s, estimated max relative error %.2e",
                    ref.stats.seconds, ref.stats.errorEstimate);
      r.summary = buf;
      break;
    }
  }
  for (float v : r.image.rgb)
    if (!std::isfinite(v)) throw std::runtime_error("the render produced a non-finite pixel value");
  return r;
}

RenderResult renderScene(const Scene& scene, const RenderOptions& opt) { return RenderSession(opt).render(scene); }

void addRenderMetadata(const Scene& scene, const RenderResult& r, const std::string& device, ExrMetadata& meta) {
  const Method m = scene.render.method;
  const char* method = m == Method::Reference ? "reference" : m == Method::Conventional ? "conventional" : "proposed";
  meta.strings.emplace_back("lightshafts:method", method);
  if (m == Method::Proposed)
    meta.strings.emplace_back("lightshafts:decomposition",
                              scene.render.decomposition == Decomposition::Volumes ? "volumes" : "tetrahedra");
  meta.strings.emplace_back("lightshafts:version", LIGHTSHAFTS_VERSION);
  meta.strings.emplace_back("Software", std::string("lightshafts ") + LIGHTSHAFTS_VERSION);
  if (!device.empty() && m != Method::Reference) meta.strings.emplace_back("lightshafts:device", device);
  meta.strings.emplace_back("lightshafts:summary", r.summary);
  if (m == Method::Reference) {
    meta.floats.emplace_back("lightshafts:cpu_ms", float(r.wallMs));
    return;
  }
  const PassTimes& g = r.stats.gpu;
  meta.floats.emplace_back("lightshafts:gpu_frame_ms", float(g.frame));
  meta.floats.emplace_back("lightshafts:gpu_surface_ms", float(g.surface));
  meta.floats.emplace_back("lightshafts:gpu_decomposition_ms", float(g.decomposition));
  meta.floats.emplace_back("lightshafts:gpu_raster_ms", float(g.raster));
  meta.floats.emplace_back("lightshafts:gpu_composite_ms", float(g.composite));
  if (m == Method::Conventional) meta.floats.emplace_back("lightshafts:cpu_prepare_ms", float(r.stats.cpuPrepareMs));
}

}  // namespace lightshafts::tools
