#include "render/shot.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "common/image_io.h"
#include "common/render_job.h"

namespace lightshafts::tools {

namespace {

namespace fs = std::filesystem;

// A non-negative decimal integer, all of `s`; nullopt otherwise (or beyond kMaxFrameNumber).
std::optional<int64_t> parseNumber(const std::string& s) {
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  const int64_t v = std::stoll(s);
  if (v > kMaxFrameNumber) return std::nullopt;
  return v;
}

std::string clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

bool allExist(const std::vector<std::string>& paths) {
  std::error_code ec;
  return std::all_of(paths.begin(), paths.end(), [&](const std::string& p) { return fs::exists(p, ec); });
}

}  // namespace

std::vector<int64_t> parseFrameRange(const std::string& text) {
  const auto bad = [&](const std::string& why) -> std::vector<int64_t> {
    throw SceneError("--frames: \"" + text + "\": " + why + " (expected A-B[:STEP] or A, e.g. 1-48 or 0-95:2)");
  };
  std::string range = text, stepText;
  if (const size_t colon = text.find(':'); colon != std::string::npos) {
    range = text.substr(0, colon);
    stepText = text.substr(colon + 1);
    if (stepText.empty()) return bad("the step after ':' is missing");
  }
  std::optional<int64_t> first, last;
  if (const size_t dash = range.find('-'); dash != std::string::npos) {
    first = parseNumber(range.substr(0, dash));
    last = parseNumber(range.substr(dash + 1));
  } else {
    first = last = parseNumber(range);
  }
  if (!first || !last) return bad("frame numbers must be integers in [0, " + std::to_string(kMaxFrameNumber) + "]");
  if (*last < *first) return bad("the last frame is before the first");
  int64_t step = 1;
  if (!stepText.empty()) {
    const std::optional<int64_t> st = parseNumber(stepText);
    if (!st || *st < 1) return bad("the step must be a positive integer");
    step = *st;
  }
  std::vector<int64_t> frames;
  for (int64_t f = *first; f <= *last; f += step) frames.push_back(f);
  return frames;
}

Chunk parseChunk(const std::string& text) {
  const size_t slash = text.find('/');
  const std::optional<int64_t> i = slash == std::string::npos ? std::nullopt : parseNumber(text.substr(0, slash));
  const std::optional<int64_t> n = slash == std::string::npos ? std::nullopt : parseNumber(text.substr(slash + 1));
  if (!i || !n) throw SceneError("--chunk: \"" + text + "\": expected I/N with integers 0 <= I < N, e.g. 0/4 (a Slurm array task: $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)");
  if (*n < 1 || *n > 1'000'000) throw SceneError("--chunk: \"" + text + "\": N must be in [1, 1000000]");
  if (*i >= *n) throw SceneError("--chunk: \"" + text + "\": index " + std::to_string(*i) + " out of range, chunks are numbered 0 to " + std::to_string(*n - 1));
  return Chunk{uint32_t(*i), uint32_t(*n)};
}

std::vector<int64_t> chunkOf(const std::vector<int64_t>& frames, Chunk c) {
  const size_t n = frames.size();
  const size_t a = n * c.index / c.count, b = n * (c.index + 1) / c.count;
  return {frames.begin() + ptrdiff_t(a), frames.begin() + ptrdiff_t(b)};
}

bool hasFramePlaceholder(const std::string& pattern) {
  return fs::path(pattern).filename().string().find('#') != std::string::npos;
}

std::string expandFramePattern(const std::string& pattern, int64_t frame) {
  std::string out;
  const std::string number = std::to_string(frame);
  for (size_t i = 0; i < pattern.size();) {
    if (pattern[i] != '#') {
      out += pattern[i++];
      continue;
    }
    size_t run = 0;
    while (i < pattern.size() && pattern[i] == '#') ++run, ++i;
    if (number.size() < run) out.append(run - number.size(), '0');
    out += number;
  }
  return out;
}

int renderShot(const Scene& base, const RenderOptions& opt, const ShotOptions& shot) {
  const char* tool = "lightshafts-render";
  // 1. Everything that can be wrong with the input, before anything is made or written.
  struct Job {
    int64_t frame;
    double shotTime;
    Scene scene;
    std::vector<std::string> outputs;  // exr first if any
    std::string exr, png;
  };
  std::vector<Job> jobs;
  try {
    if (shot.exrPattern.empty() && shot.pngPattern.empty())
      throw SceneError("--frames: give --out PATTERN.exr and/or --png PATTERN.png, with # for the frame number (e.g. shot/frame_####.exr)");
    for (const auto& [pattern, flag] : {std::pair{shot.exrPattern, "--out"}, std::pair{shot.pngPattern, "--png"}}) {
      if (!pattern.empty() && !hasFramePlaceholder(pattern))
        throw SceneError(std::string(flag) + ": \"" + pattern +
                         "\" has no # in its file name: with --frames each frame needs its own file, e.g. shot/frame_####.exr");
    }
    if (!(shot.fps > 0.0) || !std::isfinite(shot.fps) || shot.fps > 1000.0)
      throw SceneError("--fps: must be in (0, 1000] frames per second");
    std::set<std::string> dirsChecked;
    for (const int64_t frame : shot.frames) {
      Job j{frame, double(frame) / shot.fps, {}, {}, {}, {}};
      j.scene = sceneAtShotTime(base, j.shotTime);
      if (!shot.exrPattern.empty()) j.exr = expandFramePattern(shot.exrPattern, frame), j.outputs.push_back(j.exr);
      if (!shot.pngPattern.empty()) j.png = expandFramePattern(shot.pngPattern, frame), j.outputs.push_back(j.png);
      for (const std::string& o : j.outputs) {
        const std::string dir = fs::path(o).parent_path().string();
        if (!dirsChecked.insert(dir).second) continue;
        const char* flag = o == j.exr ? "--out" : "--png";
        if (!checkOutputPath(o, o == j.exr ? ".exr" : ".png", flag)) return 2;
      }
      jobs.push_back(std::move(j));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 2;
  }
  const std::string what = shot.rangeText + (shot.chunkText.empty() ? "" : ", chunk " + shot.chunkText);
  if (jobs.empty()) {
    if (!opt.quiet) std::fprintf(stderr, "%s: frames %s: this chunk has no frames, nothing to do\n", tool, what.c_str());
    return 0;
  }

  // 2. The frames, through one renderer.
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  const bool tty = !opt.quiet && ::isatty(2);
  RenderSession session(opt);
  const auto t0 = Clock::now();
  double startup = 0, rendering = 0, writing = 0, firstFrame = 0;
  int rendered = 0, skipped = 0;
  double exposure = shot.exposure;
  const bool exposureFromFirst = exposure <= 0.0 && !shot.pngPattern.empty();
  for (size_t k = 0; k < jobs.size(); ++k) {
    Job& j = jobs[k];
    if (shot.skipExisting && allExist(j.outputs)) {
      ++skipped;
      if (!opt.quiet) std::fprintf(stderr, "%sframe %lld: exists, skipped\n", tty ? "\r\033[K" : "", (long long)j.frame);
      continue;
    }
    const auto f0 = Clock::now();
    RenderResult r;
    try {
      r = session.render(j.scene);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s%s: frame %lld: %s\n", tty ? "\n" : "", tool, (long long)j.frame, e.what());
      return 1;
    }
    const auto f1 = Clock::now();
    try {
      if (exposureFromFirst && exposure <= 0.0) {
        // The shot's exposure: this frame's if it is the range's first, else that frame rendered
        // once (not written) by this chunk.
        exposure = j.frame == shot.exposureFrame
                       ? autoExposure(r.image)
                       : autoExposure(session.render(sceneAtShotTime(base, double(shot.exposureFrame) / shot.fps)).image);
        if (!opt.quiet && !tty)
          std::fprintf(stderr, "PNG exposure %.6g (automatic, from frame %lld)\n", exposure, (long long)shot.exposureFrame);
      }
      if (!j.exr.empty()) {
        ExrMetadata meta;
        addRenderMetadata(j.scene, r, session.deviceName(), meta);
        meta.ints.emplace_back("lightshafts:frame", int(j.frame));
        meta.floats.emplace_back("lightshafts:fps", float(shot.fps));
        meta.floats.emplace_back("lightshafts:shot_time", float(j.shotTime));
        meta.floats.emplace_back("lightshafts:surface_time", float(j.scene.surface.time));
        writeExr(j.exr, r.image, sceneToJson(j.scene), meta);
      }
      if (!j.png.empty()) writePng(j.png, r.image, exposure);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s%s: frame %lld: %s\n", tty ? "\n" : "", tool, (long long)j.frame, e.what());
      return 1;
    }
    const auto f2 = Clock::now();
    // The first frame's render includes the start-up (context, device, pipelines): split it off.
    const double frameSeconds = rendered == 0 ? r.framesMs * 1e-3 : seconds(f0, f1);
    if (rendered == 0) startup = seconds(f0, f1) - frameSeconds;
    rendering += frameSeconds;
    writing += seconds(f1, f2);
    ++rendered;
    // ETA from the frames after the first (the first pays for the driver's shader JIT on a cold cache).
    if (rendered == 1) firstFrame = frameSeconds + seconds(f1, f2);
    const size_t left = jobs.size() - k - 1;
    const double perFrame = rendered > 1 ? (rendering + writing - firstFrame) / (rendered - 1) : firstFrame;
    const double eta = perFrame * double(left);
    if (tty)
      std::fprintf(stderr, "\r\033[Kframe %lld  %zu/%zu  %.2f s  elapsed %s  ETA %s", (long long)j.frame, k + 1, jobs.size(),
                   frameSeconds, clock(seconds(t0, f2)).c_str(), clock(eta).c_str());
    else if (!opt.quiet)
      std::fprintf(stderr, "frame %lld (%zu/%zu): %.2f s, wrote %s; ETA %s\n", (long long)j.frame, k + 1, jobs.size(),
                   frameSeconds, j.outputs.back().c_str(), clock(eta).c_str());
  }
  if (tty) std::fprintf(stderr, "\n");
  if (!opt.quiet) {
    std::fprintf(stderr,
                 "frames %s: %d rendered, %d skipped, wall %.2f s: start-up %.2f s (instance, device, pipelines, shaders), "
                 "%d frame%s %.2f s (%.3f s each), writing %.2f s\n",
                 what.c_str(), rendered, skipped, seconds(t0, Clock::now()), startup, rendered, rendered == 1 ? "" : "s",
                 rendering, rendered ? rendering / rendered : 0.0, writing);
  }
  return 0;
}

}  // namespace lightshafts::tools
