#include "common/cli.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace lightshafts::tools {

void addSceneOptions(CLI::App& app, RenderOptions& opt) {
  app.add_option("-s,--scene", opt.scenePath, "Scene file (JSON, docs/scene-format.md); default: the built-in scene");
  app.add_option("--width", opt.width, "Image width in pixels (overrides camera.width)")->check(CLI::PositiveNumber);
  app.add_option("--height", opt.height, "Image height in pixels (overrides camera.height)")->check(CLI::PositiveNumber);
  app.add_option("--resolution", opt.resolution, "Surface grid vertices per side (overrides surface.resolution)");
  app.add_option("--time", opt.time, "Surface time in seconds (overrides surface.time; waves move with omega^2 = g k)");
  app.add_option("--method", opt.method, "proposed | reference | conventional (overrides render.method)");
  app.add_option("--decomposition", opt.decomposition,
                 "Proposed method's volume decomposition: volumes (the paper's, default) | tetrahedra (2002)");
  app.add_option("--level-of-detail", opt.levelOfDetail,
                 "Proposed method, volumes: auto (fewer, larger volumes: flat water on cells of 10 extinction lengths, waves by "
                 "--lod-pixels; default) | off (every volume of the grid) (overrides render.level_of_detail)");
  app.add_option("--lod-pixels", opt.lodPixels,
                 "Level of detail of waves: grid blocks whose side projects to at most this many pixels become one coarser volume "
                 "(0: every cell; overrides render.lod_pixels)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--lod-attenuation", opt.lodAttenuation,
                 "Level of detail of waves: the pixel budget grows with the light's attenuation toward the eye, x e^(min(A c d, 4)) "
                 "for a block whose light runs d farther than the light at the eye's depth (0: none, the default; overrides "
                 "render.lod_attenuation)")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--shafts-row-step", opt.shaftsRowStep,
                 "Proposed method, volumes: draw the shafts at every Nth row (1-8) and interpolate between those rows, drawing again "
                 "where --shafts-row-tolerance says the interpolation fails; auto (the default): 4 on waves without floor or objects, "
                 "else 1 (overrides render.shafts_row_step)")
      ->check([](const std::string& v) -> std::string {
        if (v == "auto") return "";
        char* end = nullptr;
        const long k = std::strtol(v.c_str(), &end, 10);
        return !v.empty() && *end == '\0' && k >= 1 && k <= 8 ? "" : "expected auto or an integer in [1, 8], got " + v;
      });
  app.add_option("--shafts-row-tolerance", opt.shaftsRowTolerance,
                 "Row step: draw the pixels between drawn rows again at their own rows where the drawn rows' curvature says the "
                 "interpolation errs by more than this fraction of their light (0: none; default 0.02; overrides "
                 "render.shafts_row_tolerance)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--quadrature", opt.quadrature, "Proposed method's per-fragment integral: closed_form | gauss2 | gauss4");
  app.add_option("--segments", opt.segments, "Proposed method: minimum pieces per volume along its rays (>= 1; more are added where needed)");
  app.add_option("--shape-tolerance", opt.shapeTolerance, "Proposed method: split pieces where the rays spread by more than this x triangle size (render.shape_tolerance)");
  app.add_option("--focus-tolerance", opt.focusTolerance, "Proposed method: split pieces where the cross-section changes by more than this fraction (render.focus_tolerance)");
  app.add_option("--slabs", opt.slabs, "Conventional method: slabs per illumination volume");
  app.add_option("--threads", opt.threads, "Reference method: worker threads (0 = all cores)");
  app.add_option("--tolerance", opt.tolerance, "Reference method: relative tolerance of the per-pixel quadrature")
      ->check(CLI::Range(1e-9, 0.1));
  app.add_option("--device", opt.device, "Vulkan device: name substring or index (also LIGHTSHAFTS_DEVICE)");
  app.add_flag("--validation", opt.validation, "Enable the Khronos validation layer (also LIGHTSHAFTS_VALIDATION=1)");
  app.add_option("--repeat", opt.repeat, "GPU methods: render N frames and report the last, and the median frame time (CPU prepare + GPU) of frames 2..N (the first pays for shader JIT)")
      ->check(CLI::Range(1, 1000));
  app.add_flag("-q,--quiet", opt.quiet, "Print nothing but errors");
  app.add_flag("--count-crossings", opt.countCrossings,
               "Diagnostic (proposed method): write counts instead of light, R = sub-volumes each pixel's ray crosses\n"
               "(exact with --decomposition volumes), G = fragments shaded per pixel");
}

Method parseMethod(const std::string& s) {
  if (s == "proposed") return Method::Proposed;
  if (s == "reference") return Method::Reference;
  if (s == "conventional") return Method::Conventional;
  throw SceneError("--method: unknown method \"" + s + "\" (expected proposed, reference or conventional)");
}

Decomposition parseDecomposition(const std::string& s) {
  if (s == "volumes") return Decomposition::Volumes;
  if (s == "tetrahedra") return Decomposition::Tetrahedra;
  throw SceneError("--decomposition: unknown decomposition \"" + s + "\" (expected volumes or tetrahedra)");
}

LevelOfDetail parseLevelOfDetail(const std::string& s) {
  if (s == "auto") return LevelOfDetail::Auto;
  if (s == "off") return LevelOfDetail::Off;
  throw SceneError("--level-of-detail: unknown level of detail \"" + s + "\" (expected auto or off)");
}

Quadrature parseQuadrature(const std::string& s) {
  if (s == "closed_form") return Quadrature::ClosedForm;
  if (s == "gauss2") return Quadrature::Gauss2;
  if (s == "gauss4") return Quadrature::Gauss4;
  throw SceneError("--quadrature: unknown quadrature \"" + s + "\" (expected closed_form, gauss2 or gauss4)");
}

void applyOverrides(const RenderOptions& opt, Scene& s) {
  if (opt.width) s.camera.width = *opt.width;
  if (opt.height) s.camera.height = *opt.height;
  if (opt.resolution) s.surface.resolution = *opt.resolution;
  if (opt.time) s.surface.time = *opt.time;
  if (opt.segments) s.render.segments = *opt.segments;
  if (opt.slabs) s.render.slabs = *opt.slabs;
  if (opt.shapeTolerance) s.render.shapeTolerance = *opt.shapeTolerance;
  if (opt.lodPixels) s.render.lodPixels = *opt.lodPixels;
  if (opt.lodAttenuation) s.render.lodAttenuation = *opt.lodAttenuation;
  if (opt.shaftsRowStep)
    s.render.shaftsRowStep = *opt.shaftsRowStep == "auto" ? Render::kAutoRowStep : static_cast<uint32_t>(std::stoul(*opt.shaftsRowStep));
  if (opt.shaftsRowTolerance) s.render.shaftsRowTolerance = *opt.shaftsRowTolerance;
  if (opt.focusTolerance) s.render.focusTolerance = *opt.focusTolerance;
  if (!opt.method.empty()) s.render.method = parseMethod(opt.method);
  if (!opt.quadrature.empty()) s.render.quadrature = parseQuadrature(opt.quadrature);
  if (!opt.decomposition.empty()) s.render.decomposition = parseDecomposition(opt.decomposition);
  if (!opt.levelOfDetail.empty()) s.render.levelOfDetail = parseLevelOfDetail(opt.levelOfDetail);
  validateScene(s);
}

std::optional<Scene> resolveScene(const RenderOptions& opt, const char* tool) {
  try {
    Scene s = opt.scenePath.empty() ? defaultScene() : loadScene(opt.scenePath);
    applyOverrides(opt, s);
    return s;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return std::nullopt;
  }
}

int exitForParseError(const CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
  std::fprintf(stderr, "%s: %s (see --help)\n", app.get_name().empty() ? "lightshafts" : app.get_name().c_str(), e.what());
  return 2;
}

bool checkOutputPath(const std::string& path, const char* extension, const char* flag) {
  if (path.empty()) return true;
  namespace fs = std::filesystem;
  const fs::path p(path);
  const char* tool = program_invocation_short_name;
  if (p.extension() != extension) {
    std::fprintf(stderr, "%s: %s: output \"%s\" must end in %s\n", tool, flag, path.c_str(), extension);
    return false;
  }
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    std::fprintf(stderr, "%s: %s: directory \"%s\" %s\n", tool, flag, dir.string().c_str(),
                 fs::exists(dir, ec) ? "is not a directory" : "does not exist");
    return false;
  }
  // Writable: permissions (access) and, since root passes every permission check, a probe file
  // created and removed at once (a read-only or pseudo file system refuses it).
  const fs::path probe = dir / (".lightshafts-probe." + std::to_string(::getpid()));
  const int fd = ::access(dir.c_str(), W_OK | X_OK) == 0 ? ::open(probe.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0600) : -1;
  if (fd < 0) {
    std::fprintf(stderr, "%s: %s: directory \"%s\" is not writable (%s)\n", tool, flag, dir.string().c_str(), std::strerror(errno));
    return false;
  }
  ::close(fd);
  ::unlink(probe.c_str());
  return true;
}

}  // namespace lightshafts::tools
