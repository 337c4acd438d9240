// lightshafts-bench: the GPU timing harness. Renders scenes repeatedly through the same public
// Renderer API the other tools use (over the headless context) and reports per-pass GPU times
// (timestamp queries), CPU wall time, the counters that explain the time (volumes kept, sub-volume
// triangles, fragments shaded), and optionally the error against the CPU reference.
//
//   lightshafts-bench --sweep grid=32,64,128 --sweep size=320x240,640x480 --json out.json
//   lightshafts-bench --preset calm,choppy --sweep shape_tolerance=0.25,0.5,1,4 --accuracy --json p.json
//   tools/plot.py pareto p.json p.png
//   lightshafts-bench --compare quadrature=closed_form quadrature=gauss4
//
// Exit codes: 0 ok, 2 bad input (flags, sweeps, scene), 1 a failure while rendering or writing.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/config.h"
#include "bench/json_output.h"
#include "bench/report.h"
#include "common/cli.h"
#include "common/image_io.h"
#include "common/metrics.h"
#include "lightshafts/context.h"
#include "lightshafts/reference.h"

using namespace lightshafts;
using namespace lightshafts::bench;
using BenchResult = lightshafts::bench::Result;

namespace {

struct Options {
  tools::RenderOptions render;
  std::vector<std::string> presets;
  std::vector<std::string> sweeps;
  std::vector<std::string> compare;
  int warmup = 1, reps = 5;
  std::string json, referenceCache;
  bool accuracy = false, list = false, crossings = false;
  std::optional<uint32_t> referenceGrid;
  double threshold = 0.01;
};

struct Job {
  Config config;
  Scene scene;
  RenderSettings settings;
};

// Headless contexts by accumulation format (a context fixes its target format).
class Contexts {
 public:
  explicit Contexts(const Options& o) : opt_(o) {}
  HeadlessContext& get(bool half) {
    auto& c = ctx_[half];
    if (!c) {
      ContextOptions co;
      co.validation = opt_.render.validation;
      co.device = opt_.render.device;
      co.colorFormat = half ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT;
      c = HeadlessContext::create(co);
    }
    return *c;
  }
  void checkValidation() {
    for (auto& [half, c] : ctx_)
      if (c && c->validationErrors() > 0)
        throw std::runtime_error(std::to_string(c->validationErrors()) + " Vulkan validation messages; last: " +
                                 c->lastValidationMessage());
  }

 private:
  const Options& opt_;
  std::map<bool, std::unique_ptr<HeadlessContext>> ctx_;
};

// One configuration's renderer, ready to time frames.
struct Bench {
  Job job;
  HeadlessContext* ctx = nullptr;
  std::unique_ptr<Renderer> renderer;
  BenchResult result;
  ImageRgb lastImage;

  Bench(Job j, Contexts& contexts) : job(std::move(j)) {
    ctx = &contexts.get(job.settings.halfTarget);
    DeviceInfo info = ctx->deviceInfo();
    info.vertexBufferBytes = job.settings.vertexBudgetBytes;
    auto r = Renderer::create(info);
    if (!r) throw std::runtime_error(r.error().message);
    renderer = std::move(r.value());
    if (Status s = renderer->setScene(job.scene); !s) throw std::runtime_error(s.error().message);
    if (Status s = renderer->setTrivialShading(job.settings.trivial); !s) throw std::runtime_error(s.error().message);
    if (job.settings.count)
      if (Status s = renderer->setCrossingCount(true); !s) throw std::runtime_error(s.error().message);
    result.config = job.config;
    result.scene = job.scene;
    result.settings = job.settings;
  }
  void frame(bool timed) {
    HeadlessContext::Frame f = ctx->render(*renderer, job.scene.camera.width, job.scene.camera.height);
    if (!timed) return;
    Sample s;
    s.gpu = f.stats.gpu;
    s.wallMs = f.wallMs;
    s.recordMs = f.stats.cpuRecordMs;
    result.samples.push_back(s);
    Counters& c = result.counters;
    c.volumes = f.stats.volumes;
    c.volumesKept = f.stats.volumesKept;
    c.triangles = f.stats.trianglesNeeded;
    c.statistics = f.stats.pipelineStatisticsValid;
    c.fragments = f.stats.fragmentsShaded;
    c.primitives = f.stats.primitivesRasterised;
    c.vertices = f.stats.verticesShaded;
    c.batches = f.stats.batches;
    lastImage = std::move(f.image);
  }
  // Untimed frames in the renderer's crossing-count mode: G summed over the image is the fragments
  // this configuration shades (one per covered pixel; pipeline statistics count lavapipe's whole
  // SIMD blocks), R with the "volumes" decomposition the sub-volumes each ray crosses (counted
  // exactly by its ray/piece intersection, whatever this configuration's decomposition).
  void countCrossings() {
    if (job.scene.render.method != Method::Proposed) return;
    auto check = [](Status st) {
      if (!st) throw std::runtime_error(st.error().message);
    };
    auto sums = [&](const Scene& s) {
      check(renderer->setScene(s));
      check(renderer->setCrossingCount(true));
      HeadlessContext::Frame f = ctx->render(*renderer, s.camera.width, s.camera.height);
      std::pair<double, double> rg{0, 0};
      for (size_t i = 0; i < f.image.rgb.size(); i += 3) rg.first += f.image.rgb[i], rg.second += f.image.rgb[i + 1];
      return rg;
    };
    const auto own = sums(job.scene);
    result.counters.coveredFragments = own.second;
    Scene s = job.scene;
    s.render.decomposition = Decomposition::Volumes;
    s.render.levelOfDetail = LevelOfDetail::Off;  // the tetrahedra draw the whole grid: count its volumes
    result.counters.crossings = job.scene.render.decomposition == Decomposition::Volumes ? own.first : sums(s).first;
    result.counters.pixels = double(s.camera.width) * s.camera.height;
    check(renderer->setTrivialShading(job.settings.trivial));
    if (job.settings.count) check(renderer->setCrossingCount(true));
    check(renderer->setScene(job.scene));
  }
};

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The converged reference for a configuration's scene: the CPU reference at the reference grid,
// with the GPU methods' knobs irrelevant (only render.max_distance matters to it).
class References {
 public:
  References(const Options& o) : opt_(o) {}
  const ImageRgb& get(const Scene& scene, uint32_t grid) {
    Scene ref = scene;
    ref.surface.resolution = grid;
    const double maxDistance = scene.render.maxDistance;
    ref.render = Render{};
    ref.render.maxDistance = maxDistance;
    ref.render.method = Method::Reference;
    ref.render.shaftsRowStep = 1;  // ignored by the reference: fixed, so that the cache's names do not follow its default
    const std::string key = sceneToJson(ref);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    char name[64];
    std::snprintf(name, sizeof name, "ref-%016llx.exr", static_cast<unsigned long long>(fnv1a(key)));
    const std::filesystem::path file = opt_.referenceCache.empty() ? std::filesystem::path() : std::filesystem::path(opt_.referenceCache) / name;
    if (!file.empty() && std::filesystem::exists(file)) {
      std::fprintf(stderr, "reference: %s (cached)\n", file.c_str());
      return cache_[key] = tools::readImage(file.string());
    }
    ReferenceOptions ro;
    ro.threads = opt_.render.threads;
    ro.relativeTolerance = opt_.render.tolerance;
    const bool tty = !opt_.render.quiet && ::isatty(2);
    if (tty) ro.progress = [](double f) { std::fprintf(stderr, "\rreference: %5.1f%%", 100.0 * f); };
    if (!opt_.render.quiet)
      std::fprintf(stderr, "reference: %ux%u, grid %u on the CPU%s\n", ref.camera.width, ref.camera.height, grid, tty ? "" : " ...");
    ReferenceResult rr = renderReference(ref, ro);
    if (tty) std::fprintf(stderr, "\n");
    if (!opt_.render.quiet) std::fprintf(stderr, "reference: %.1f s, estimated max relative error %.1e\n", rr.stats.seconds, rr.stats.errorEstimate);
    note_ = "CPU reference (adaptive G7-K15, relative tolerance " + std::to_string(opt_.render.tolerance) + ") at grid " +
            std::to_string(grid);
    if (!file.empty()) tools::writeExr(file.string(), rr.image, key);
    return cache_[key] = std::move(rr.image);
  }
  const std::string& note() const { return note_; }

 private:
  const Options& opt_;
  std::map<std::string, ImageRgb> cache_;
  std::string note_;
};

void measureError(BenchResult& r, const ImageRgb& image, const ImageRgb& ref, double threshold) {
  const tools::ImageMetrics m = tools::compareImages(image, ref, threshold);
  r.relativeRmse = m.relativeRmse;
  r.meanRatio = m.meanB > 0 ? m.meanA / m.meanB : 0.0;
}

// Per preset, the grid of its reference: the finest grid measured, or --reference-grid.
std::map<std::string, uint32_t> referenceGrids(const Options& o, const std::vector<Job>& jobs) {
  std::map<std::string, uint32_t> grids;
  for (const Job& j : jobs) grids[j.config.preset] = std::max(grids[j.config.preset], o.referenceGrid.value_or(j.scene.surface.resolution));
  return grids;
}

void writeJson(const Options& o, char* argv0, Contexts& contexts, const References& refs, const std::vector<BenchResult>& results,
               const nlohmann::json& extras) {
  if (o.json.empty()) return;
  const nlohmann::json settings = {{"presets", o.presets}, {"sweeps", o.sweeps}, {"compare", o.compare}, {"accuracy", o.accuracy},
                                   {"crossings", o.crossings}};
  const RunInfo info{contexts.get(false).deviceName(), contexts.get(false).driverInfo(), o.warmup, o.reps, refs.note(), settings};
  writeBenchmarkJson(o.json, argv0, results, info, extras);
  if (!o.render.quiet) std::fprintf(stderr, "wrote %s\n", o.json.c_str());
}

// Prints the B/A ratios of every quantity (of the medians, and the spread of the per-pair ratios)
// and returns them for the JSON.
nlohmann::json printRatios(const BenchResult& a, const BenchResult& b, int reps) {
  std::printf("\nratio B/A (B = %s, A = %s), %d interleaved pairs:\n", b.config.label().c_str(), a.config.label().c_str(), reps);
  nlohmann::json ratios = nlohmann::json::array();
  for (size_t q = 0; q < quantityNames().size(); ++q) {
    std::vector<double> pair;
    for (int i = 0; i < reps; ++i) {
      const double x = quantity(a.samples[i], q), y = quantity(b.samples[i], q);
      if (x > 0) pair.push_back(y / x);
    }
    const double ma = a.stat(q).median, mb = b.stat(q).median;
    if (!(ma > 0)) continue;
    const Stat ps = statOf(pair);
    std::printf("  %-13s %.3f  (per-pair ratios: median %.3f, min %.3f, max %.3f)\n", quantityNames()[q].c_str(), mb / ma, ps.median,
                ps.min, ps.max);
    ratios.push_back({{"quantity", quantityNames()[q]}, {"ratio_of_medians", mb / ma}, {"pair_median", ps.median}, {"pair_min", ps.min},
                      {"pair_max", ps.max}});
  }
  return ratios;
}

// --compare: interleaved A/B. Warm both, then A B A B ... so that drifts of a shared machine hit both.
int runCompare(const Options& o, const std::vector<Job>& jobs, char* argv0) {
  Contexts contexts(o);
  References refs(o);
  std::map<std::string, uint32_t> refGrid = referenceGrids(o, jobs);
  const bool tty = !o.render.quiet;
  Bench a(jobs[0], contexts), b(jobs[1], contexts);
  for (int i = 0; i < o.warmup; ++i) a.frame(false), b.frame(false);
  for (int i = 0; i < o.reps; ++i) {
    a.frame(true);
    b.frame(true);
    if (tty) std::fprintf(stderr, "\rcompare: pair %d/%d: %.1f ms vs %.1f ms", i + 1, o.reps, a.result.samples.back().gpu.frame,
                          b.result.samples.back().gpu.frame);
  }
  if (tty) std::fprintf(stderr, "\n");
  if (o.crossings) a.countCrossings(), b.countCrossings();
  contexts.checkValidation();
  if (o.accuracy) {
    measureError(a.result, a.lastImage, refs.get(a.job.scene, refGrid[a.job.config.preset]), o.threshold);
    measureError(b.result, b.lastImage, refs.get(b.job.scene, refGrid[b.job.config.preset]), o.threshold);
  }
  const std::vector<BenchResult> results = {a.result, b.result};
  printTable(results, o.accuracy);
  const nlohmann::json ratios = printRatios(a.result, b.result, o.reps);
  writeJson(o, argv0, contexts, refs, results, {{"compare", {{"a", a.result.config.name()}, {"b", b.result.config.name()}, {"ratios", ratios}}}});
  return 0;
}

// The sweeps: one configuration after the other, then the Pareto front, the fits and the outputs.
int runSweep(const Options& o, const std::vector<Job>& jobs, char* argv0) {
  Contexts contexts(o);
  References refs(o);
  std::map<std::string, uint32_t> refGrid = referenceGrids(o, jobs);
  const bool tty = !o.render.quiet;
  std::vector<BenchResult> results;
  std::map<std::string, ImageRgb> firstImage;  // per preset: its first configuration's image (--accuracy)
  for (size_t n = 0; n < jobs.size(); ++n) {
    Bench b(jobs[n], contexts);
    for (int i = 0; i < o.warmup; ++i) b.frame(false);
    for (int i = 0; i < o.reps; ++i) {
      b.frame(true);
      if (tty)
        std::fprintf(stderr, "\r[%zu/%zu] %-50s frame %d/%d: %.1f ms   ", n + 1, jobs.size(), b.job.config.name().c_str(), i + 1, o.reps,
                     b.result.samples.back().gpu.frame);
    }
    if (tty) std::fprintf(stderr, "\n");
    contexts.checkValidation();
    if (o.accuracy) {
      measureError(b.result, b.lastImage, refs.get(b.job.scene, refGrid[b.job.config.preset]), o.threshold);
      const auto first = firstImage.try_emplace(b.job.config.preset, b.lastImage).first;
      b.result.rmseVsFirst = tools::compareImages(b.lastImage, first->second, o.threshold).relativeRmse;
    }
    if (o.crossings) b.countCrossings();
    contexts.checkValidation();
    results.push_back(std::move(b.result));
  }
  if (o.accuracy) markPareto(results);
  const std::vector<Fit> fits = fitScaling(results);
  printTable(results, o.accuracy);
  printFits(fits);
  writeJson(o, argv0, contexts, refs, results, {{"fits", fitsToJson(fits)}});
  return 0;
}

// Bad input found before anything runs: one line naming it, exit 2.
struct BadInput : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

std::string knobList() {
  std::string keys;
  for (const Knob& k : knobs())
    keys += "  " + std::string(k.key) + std::string(std::max<int>(1, 16 - int(std::string(k.key).size())), ' ') + k.values + ": " +
            k.meaning + "\n";
  return keys;
}

std::string presetList() {
  std::string presets;
  for (const std::string& p : presetNames()) presets += (presets.empty() ? "" : ", ") + p;
  return presets;
}

std::string helpText() {
  return "lightshafts-bench: times frames of the GPU methods through the public Renderer API.\n"
         "Each configuration renders --warmup untimed frames, then --reps timed ones; reported are the\n"
         "min/median/max of per-pass GPU times (timestamp queries), the CPU wall time around submit+wait,\n"
         "the CPU time in Renderer::record, and counters (volumes kept, sub-volume triangles, fragments\n"
         "shaded by the shafts pass from pipeline statistics). tools/plot.py draws the --json file.\n"
         "Sweepable keys (--sweep key=v1,v2,...; several sweeps form their cartesian product):\n" +
         knobList() + "Presets: " + presetList() +
         " (docs/scenes/*.json are embedded).\n"
         "Exit codes: 0 ok, 2 bad input, 1 failure while rendering or writing.";
}

void addOptions(CLI::App& app, Options& o) {
  app.set_version_flag("--version", "lightshafts-bench 0.1.0");
  tools::addSceneOptions(app, o.render);
  app.remove_option(app.get_option("--repeat"));
  app.add_option("-p,--preset", o.presets, "Built-in scene(s), comma-separated (default: default); --scene replaces them")->delimiter(',');
  app.add_option("--sweep", o.sweeps, "key=v1,v2,... (repeatable; see the keys above)");
  app.add_option("--warmup", o.warmup, "Untimed frames per configuration (default 1)")->check(CLI::Range(0, 100));
  app.add_option("--reps", o.reps, "Timed frames per configuration (default 5)")->check(CLI::Range(1, 1000));
  app.add_option("--json", o.json,
                 "Write the results as Google Benchmark JSON, through libbenchmark (its compare.py works on them;\n"
                 "tools/plot.py draws them)");
  app.add_flag("--crossings", o.crossings,
               "Count exactly the sub-volumes each ray crosses (one extra frame per configuration) and report\n"
               "fragments per pixel, crossings per pixel, fragments / crossings and triangles per kept volume");
  app.add_flag("--accuracy", o.accuracy, "Render the CPU reference once per scene and report each configuration's relative RMSE");
  app.add_option("--reference-grid", o.referenceGrid, "--accuracy: surface grid of the reference (default: the finest grid in the run)")
      ->check(CLI::Range(2u, 4096u));
  app.add_option("--reference-cache", o.referenceCache, "--accuracy: directory where reference EXRs are kept between runs");
  app.add_option("--threshold", o.threshold, "--accuracy: mask of lightshafts-compare (fraction of the reference's max luminance)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--compare", o.compare, "A B: two configurations (key=v,key=v or 'defaults') run interleaved; prints B/A ratios")
      ->expected(2);
  app.add_flag("--list", o.list, "List presets and sweepable keys and exit");
}

using BaseScenes = std::vector<std::pair<std::string, Scene>>;

// Base scenes: --scene, or the presets; the scene flags (--width, --resolution, ...) apply to each.
// nullopt: --scene could not be read (resolveScene said why).
std::optional<BaseScenes> baseScenes(Options& o) {
  BaseScenes bases;
  if (!o.render.scenePath.empty()) {
    if (!o.presets.empty()) throw BadInput("--scene and --preset cannot be combined");
    auto s = tools::resolveScene(o.render, "lightshafts-bench");
    if (!s) return std::nullopt;
    bases.push_back({std::filesystem::path(o.render.scenePath).stem().string(), *s});
  } else {
    if (o.presets.empty()) o.presets = {"default"};
    for (const std::string& p : o.presets) {
      Scene s;
      try {
        s = presetScene(p);
      } catch (const std::exception& e) {
        throw BadInput(std::string("--preset: ") + e.what());
      }
      try {
        tools::applyOverrides(o.render, s);
      } catch (const std::exception& e) {
        throw BadInput(e.what());
      }
      bases.push_back({p, s});
    }
  }
  for (const auto& [name, s] : bases)
    if (s.render.method == Method::Reference) throw BadInput("--method reference: the bench times the GPU methods (use --accuracy for the reference)");
  return bases;
}

// The settings of each configuration: --compare's two, or the product of the sweeps.
std::vector<std::vector<Setting>> combinations(const Options& o, size_t scenes) {
  if (!o.compare.empty()) {
    if (scenes != 1) throw BadInput("--compare takes one scene (one --preset or --scene)");
    return {parseSettings(o.compare[0]), parseSettings(o.compare[1])};
  }
  std::vector<std::pair<std::string, std::vector<std::string>>> sweeps;
  for (const std::string& text : o.sweeps) {
    auto sw = parseSweep(text);
    for (const auto& prev : sweeps)
      if (prev.first == sw.first) throw BadInput("--sweep " + sw.first + ": swept twice");
    sweeps.push_back(std::move(sw));
  }
  return product(sweeps);
}

// Configurations, all validated before anything runs.
std::vector<Job> makeJobs(const Options& o, const BaseScenes& bases) {
  std::vector<Job> jobs;
  try {
    const std::vector<std::vector<Setting>> combos = combinations(o, bases.size());
    for (const auto& [name, base] : bases)
      for (const auto& combo : combos) {
        Job j{{name, combo}, base, {}};
        for (const Setting& s : combo) apply(s, j.scene, j.settings);
        jobs.push_back(std::move(j));
      }
  } catch (const BadInput&) {
    throw;
  } catch (const std::exception& e) {
    throw BadInput(std::string(o.compare.empty() ? "--sweep " : "--compare ") + e.what());
  }
  if (jobs.size() > 2000) throw BadInput("the sweeps make " + std::to_string(jobs.size()) + " configurations (at most 2000)");
  if (o.accuracy)
    for (const Job& j : jobs)
      if (uint64_t(j.scene.camera.width) * j.scene.camera.height > (uint64_t(1) << 22))
        throw BadInput("--accuracy: the CPU reference at " + std::to_string(j.scene.camera.width) + "x" +
                       std::to_string(j.scene.camera.height) + " would take hours; use sizes up to 4 Mpixel");
  return jobs;
}

// Everything a run needs, checked; nullopt where a message was printed (exit 2).
std::optional<std::vector<Job>> checkedJobs(Options& o) {
  if (!tools::checkOutputPath(o.json, ".json", "--json")) return std::nullopt;
  try {
    if (!o.referenceCache.empty() && !std::filesystem::is_directory(o.referenceCache))
      throw BadInput("--reference-cache: \"" + o.referenceCache + "\" is not a directory");
    if (!o.compare.empty() && !o.sweeps.empty()) throw BadInput("--compare and --sweep cannot be combined");
    const std::optional<BaseScenes> bases = baseScenes(o);
    if (!bases) return std::nullopt;
    return makeJobs(o, *bases);
  } catch (const BadInput& e) {
    std::fprintf(stderr, "lightshafts-bench: %s\n", e.what());
    return std::nullopt;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{helpText(), "lightshafts-bench"};
  Options o;
  addOptions(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return tools::exitForParseError(app, e);
  }
  if (o.list) {
    std::printf("presets: %s\nkeys:\n%s", presetList().c_str(), knobList().c_str());
    return 0;
  }
  const std::optional<std::vector<Job>> jobs = checkedJobs(o);
  if (!jobs) return 2;
  try {
    return o.compare.empty() ? runSweep(o, *jobs, argv[0]) : runCompare(o, *jobs, argv[0]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightshafts-bench: %s\n", e.what());
    return 1;
  }
}
