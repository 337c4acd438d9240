#include "bench/report.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace lightshafts::bench {

Stat statOf(std::vector<double> v) {
  Stat s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  const size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(n);
  return s;
}

const std::vector<std::string>& quantityNames() {
  static const std::vector<std::string> n = {"surface", "decomposition", "raster", "composite", "frame", "wall", "record"};
  return n;
}

double quantity(const Sample& s, size_t i) {
  switch (i) {
    case 0: return s.gpu.surface;
    case 1: return s.gpu.decomposition;
    case 2: return s.gpu.raster;
    case 3: return s.gpu.composite;
    case 4: return s.gpu.frame;
    case 5: return s.wallMs;
    default: return s.recordMs;
  }
}

Stat Result::stat(size_t q) const {
  std::vector<double> v;
  for (const Sample& s : samples) v.push_back(quantity(s, q));
  return statOf(v);
}

void markPareto(std::vector<Result>& results) {
  for (Result& r : results) {
    r.pareto = false;
    if (!r.relativeRmse) continue;
    const double t = r.stat(4).median, e = *r.relativeRmse;
    bool dominated = false;
    for (const Result& o : results) {
      if (&o == &r || o.config.preset != r.config.preset || !o.relativeRmse || o.settings.trivial || o.settings.count) continue;
      const double ot = o.stat(4).median, oe = *o.relativeRmse;
      if (ot <= t && oe <= e && (ot < t || oe < e)) dominated = true;
    }
    r.pareto = !dominated && !r.settings.trivial && !r.settings.count;
  }
}

namespace {

std::string othersOf(const Config& c, const std::string& key) {
  std::string s;
  for (const auto& [k, v] : c.settings)
    if (k != key) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s.empty() ? "defaults" : s;
}

double slope(const std::vector<std::pair<double, double>>& pts) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = double(pts.size());
  for (auto [x, y] : pts) {
    const double lx = std::log(x), ly = std::log(y);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  const double d = n * sxx - sx * sx;
  return d > 0 ? (n * sxy - sx * sy) / d : 0.0;
}

}  // namespace

std::vector<Fit> fitScaling(const std::vector<Result>& results) {
  std::vector<Fit> fits;
  for (const std::string key : {"grid", "size"}) {
    std::map<std::pair<std::string, std::string>, std::vector<const Result*>> groups;
    for (const Result& r : results) {
      bool has = false;
      for (const auto& s : r.config.settings) has = has || s.first == key;
      if (has && !r.settings.trivial && !r.settings.count) groups[{r.config.preset, othersOf(r.config, key)}].push_back(&r);
    }
    for (const auto& [g, members] : groups) {
      if (members.size() < 2) continue;
      for (size_t q : {size_t(4), size_t(0), size_t(1), size_t(2)}) {
        Fit f;
        f.preset = g.first;
        f.fixed = g.second;
        f.key = key;
        f.quantity = quantityNames()[q];
        f.xMeaning = key == std::string("grid") ? "N (vertices per side)" : "pixels";
        for (const Result* r : members) {
          const double x = key == std::string("grid") ? double(r->scene.surface.resolution)
                                                      : double(r->scene.camera.width) * r->scene.camera.height;
          const double y = r->stat(q).median;
          if (y > 0) f.points.push_back({x, y});
        }
        std::sort(f.points.begin(), f.points.end());
        if (f.points.size() < 2 || f.points.front().first == f.points.back().first) continue;
        f.exponent = slope(f.points);
        fits.push_back(std::move(f));
      }
    }
  }
  return fits;
}

void printTable(const std::vector<Result>& results, bool accuracy) {
  std::printf("\n%-34s %22s %9s %9s %9s %9s %6s %9s %9s %7s %9s %3s %11s", "configuration", "GPU frame ms med [min-max]", "surface",
              "decomp", "raster", "compos.", "sum/fr", "wall", "record", "kept", "triangles", "bat", "fragments");
  if (accuracy) std::printf(" %9s %7s %s", "rel.RMSE", "mean/ref", "pareto");
  std::printf("\n");
  for (const Result& r : results) {
    const Stat f = r.stat(4);
    const double sum = r.stat(0).median + r.stat(1).median + r.stat(2).median + r.stat(3).median;
    char range[64];
    std::snprintf(range, sizeof range, "%.1f [%.1f-%.1f]", f.median, f.min, f.max);
    std::string name = r.config.preset + " " + r.config.label();
    if (name.size() > 34) name = name.substr(0, 31) + "...";
    std::printf("%-34s %22s %9.2f %9.2f %9.2f %9.2f %6.3f %9.1f %9.2f %7u %9u %3u %11s", name.c_str(), range, r.stat(0).median,
                r.stat(1).median, r.stat(2).median, r.stat(3).median, f.median > 0 ? sum / f.median : 0.0, r.stat(5).median,
                r.stat(6).median, r.counters.volumesKept, r.counters.triangles, r.counters.batches,
                r.counters.statistics ? std::to_string(r.counters.fragments).c_str() : "n/a");
    if (accuracy) {
      if (r.relativeRmse) std::printf(" %9.4f %7.4f %s", *r.relativeRmse, r.meanRatio.value_or(0.0), r.pareto ? "*" : "");
      else std::printf(" %9s", "-");
    }
    std::printf("\n");
  }
  std::printf("(medians over the timed frames; sum/fr = (surface+decomp+raster+composite) / frame; wall = CPU time\n"
              " around submit+wait; record = CPU time in Renderer::record)\n");
  bool anyCrossings = false;
  for (const Result& r : results) anyCrossings = anyCrossings || r.counters.pixels > 0;
  if (!anyCrossings) return;
  std::printf("\n%-34s %12s %12s %12s %14s %14s\n", "configuration", "crossed/px", "fragments/px", "frag/crossed",
              "lanes/crossed", "tris/kept vol");
  for (const Result& r : results) {
    if (!(r.counters.pixels > 0)) continue;
    std::string name = r.config.preset + " " + r.config.label();
    if (name.size() > 34) name = name.substr(0, 31) + "...";
    const double cpp = r.counters.crossings / r.counters.pixels, fpp = r.counters.coveredFragments / r.counters.pixels;
    const double lanes = r.counters.statistics ? double(r.counters.fragments) / r.counters.pixels : 0.0;
    std::printf("%-34s %12.1f %12.1f %12.3f %14.3f %14.2f\n", name.c_str(), cpp, fpp, cpp > 0 ? fpp / cpp : 0.0,
                cpp > 0 ? lanes / cpp : 0.0, r.counters.volumesKept ? double(r.counters.triangles) / r.counters.volumesKept : 0.0);
  }
  std::printf("(crossed/px: sub-volumes (volumes, or their pieces between caustic foci) a pixel's ray crosses, counted\n"
              " exactly by the volumes decomposition's ray/piece intersection; fragments/px: fragments shaded, one per\n"
              " covered pixel; lanes/crossed: fragment-shader invocations of pipeline statistics per crossing (lavapipe\n"
              " counts whole SIMD blocks of partly covered pixels), the cost that lavapipe pays)\n");
}

void printFits(const std::vector<Fit>& fits) {
  if (fits.empty()) return;
  std::printf("\nscaling (least squares on log-log of medians):\n");
  for (const Fit& f : fits)
    std::printf("  %-8s %-13s ~ %s^%.2f   (%zu points, %s)\n", f.preset.c_str(), f.quantity.c_str(),
                f.key == "grid" ? "N" : "pixels", f.exponent, f.points.size(), f.fixed.c_str());
}

// ---- plots ------------------------------------------------------------------------------------

namespace {

const char* findFont() {
  for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"})
    if (std::filesystem::exists(f)) return f;
  return nullptr;
}

const float kColours[6][3] = {{0.12f, 0.47f, 0.71f}, {1.0f, 0.5f, 0.05f}, {0.17f, 0.63f, 0.17f},
                              {0.84f, 0.15f, 0.16f}, {0.58f, 0.4f, 0.74f}, {0.55f, 0.34f, 0.29f}};

struct LogAxes {
  int w = 900, h = 600, left = 90, right = 200, top = 40, bottom = 70;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // log10 ranges
  int px(double x) const { return left + int((std::log10(x) - x0) / (x1 - x0) * (w - left - right)); }
  int py(double y) const { return h - bottom - int((std::log10(y) - y0) / (y1 - y0) * (h - top - bottom)); }
};

void range(double lo, double hi, double& a, double& b) {
  a = std::floor(std::log10(lo) * 4) / 4;
  b = std::ceil(std::log10(hi) * 4) / 4;
  if (b - a < 0.5) a -= 0.25, b += 0.25;
}

std::string tick(double v) {
  char buf[32];
  if (v >= 1 && v < 1e5) std::snprintf(buf, sizeof buf, "%g", v);
  else std::snprintf(buf, sizeof buf, "1e%d", int(std::lround(std::log10(v))));
  return buf;
}

class Plot {
 public:
  Plot(LogAxes ax) : ax_(ax), buf_(OIIO::ImageSpec(ax.w, ax.h, 3, OIIO::TypeDesc::UINT8)), font_(findFont()) {
    const float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(buf_, white);
  }
  void text(int x, int y, const std::string& s, int size = 16, const float* c = nullptr) {
    static const float black[3] = {0, 0, 0};
    if (!font_) return;
    OIIO::ImageBufAlgo::render_text(buf_, x, y, s, size, font_, OIIO::cspan<float>(c ? c : black, 3));
  }
  void line(int x0, int y0, int x1, int y1, const float* c) {
    OIIO::ImageBufAlgo::render_line(buf_, x0, y0, x1, y1, OIIO::cspan<float>(c, 3), true);
  }
  void dot(int x, int y, const float* c, int r = 4) {
    OIIO::ImageBufAlgo::render_box(buf_, x - r, y - r, x + r, y + r, OIIO::cspan<float>(c, 3), true);
  }
  void frame(const std::string& xlabel, const std::string& ylabel, const std::string& title) {
    const float grey[3] = {0.85f, 0.85f, 0.85f}, black[3] = {0, 0, 0};
    for (int d = int(std::ceil(ax_.x0)); d <= int(std::floor(ax_.x1)); ++d) {
      const int x = ax_.px(std::pow(10.0, d));
      line(x, ax_.top, x, ax_.h - ax_.bottom, grey);
      text(x - 12, ax_.h - ax_.bottom + 20, tick(std::pow(10.0, d)), 14);
      for (int m = 2; m < 10; ++m) {
        const double v = m * std::pow(10.0, d);
        if (std::log10(v) < ax_.x1) {
          const int xm = ax_.px(v);
          line(xm, ax_.h - ax_.bottom, xm, ax_.h - ax_.bottom - 5, black);
        }
      }
    }
    for (int d = int(std::ceil(ax_.y0)); d <= int(std::floor(ax_.y1)); ++d) {
      const int y = ax_.py(std::pow(10.0, d));
      line(ax_.left, y, ax_.w - ax_.right, y, grey);
      text(ax_.left - 60, y + 5, tick(std::pow(10.0, d)), 14);
    }
    line(ax_.left, ax_.top, ax_.left, ax_.h - ax_.bottom, black);
    line(ax_.left, ax_.h - ax_.bottom, ax_.w - ax_.right, ax_.h - ax_.bottom, black);
    line(ax_.w - ax_.right, ax_.top, ax_.w - ax_.right, ax_.h - ax_.bottom, black);
    line(ax_.left, ax_.top, ax_.w - ax_.right, ax_.top, black);
    text(ax_.left + 10, ax_.h - 20, xlabel, 16);
    text(10, 25, ylabel + "   " + title, 16);
  }
  void write(const std::string& path) {
    const std::string tmp = path + ".tmp.png";
    if (!buf_.write(tmp)) throw std::runtime_error("cannot write " + path + ": " + buf_.geterror());
    std::filesystem::rename(tmp, path);
  }
  const LogAxes& axes() const { return ax_; }
  bool hasFont() const { return font_ != nullptr; }

 private:
  LogAxes ax_;
  OIIO::ImageBuf buf_;
  const char* font_;
};

}  // namespace

void plotPareto(const std::string& path, const std::vector<Result>& results) {
  double tmin = 1e300, tmax = 0, emin = 1e300, emax = 0;
  std::vector<std::string> presets;
  for (const Result& r : results) {
    if (!r.relativeRmse || r.settings.trivial || r.settings.count) continue;
    const double t = r.stat(4).median, e = std::max(*r.relativeRmse, 1e-6);
    tmin = std::min(tmin, t), tmax = std::max(tmax, t), emin = std::min(emin, e), emax = std::max(emax, e);
    if (std::find(presets.begin(), presets.end(), r.config.preset) == presets.end()) presets.push_back(r.config.preset);
  }
  if (presets.empty()) throw std::runtime_error("--plot with --accuracy needs at least one measured error");
  LogAxes ax;
  range(tmin, tmax, ax.x0, ax.x1);
  range(emin, emax, ax.y0, ax.y1);
  Plot p(ax);
  p.frame("GPU frame time [ms] (median)", "relative RMSE vs reference", "(filled: Pareto front)");
  for (size_t i = 0; i < presets.size(); ++i) {
    const float* c = kColours[i % 6];
    std::vector<std::pair<double, double>> front;
    for (const Result& r : results) {
      if (r.config.preset != presets[i] || !r.relativeRmse || r.settings.trivial || r.settings.count) continue;
      const double t = r.stat(4).median, e = std::max(*r.relativeRmse, 1e-6);
      const int x = ax.px(t), y = ax.py(e);
      if (r.pareto) {
        p.dot(x, y, c, 5);
        front.push_back({t, e});
      } else {
        const float light[3] = {0.5f + 0.5f * c[0], 0.5f + 0.5f * c[1], 0.5f + 0.5f * c[2]};
        p.dot(x, y, light, 3);
      }
    }
    std::sort(front.begin(), front.end());
    for (size_t k = 1; k < front.size(); ++k)
      p.line(ax.px(front[k - 1].first), ax.py(front[k - 1].second), ax.px(front[k].first), ax.py(front[k].second), c);
    p.dot(ax.w - ax.right + 20, ax.top + 20 + 24 * int(i), c, 5);
    p.text(ax.w - ax.right + 32, ax.top + 26 + 24 * int(i), presets[i], 16, c);
  }
  p.write(path);
}

void plotScaling(const std::string& path, const std::vector<Fit>& fits) {
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const Fit& f : fits)
    for (auto [x, y] : f.points) xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  if (fits.empty()) throw std::runtime_error("--plot needs --accuracy or a sweep of grid or size with >= 2 values");
  LogAxes ax;
  ax.right = 330;
  range(xmin, xmax, ax.x0, ax.x1);
  range(ymin, ymax, ax.y0, ax.y1);
  Plot p(ax);
  p.frame(fits.front().xMeaning, "GPU time [ms] (median)", "");
  for (size_t i = 0; i < fits.size(); ++i) {
    const Fit& f = fits[i];
    const float* c = kColours[i % 6];
    for (size_t k = 0; k < f.points.size(); ++k) {
      p.dot(ax.px(f.points[k].first), ax.py(f.points[k].second), c, 4);
      if (k) p.line(ax.px(f.points[k - 1].first), ax.py(f.points[k - 1].second), ax.px(f.points[k].first), ax.py(f.points[k].second), c);
    }
    char label[128];
    std::snprintf(label, sizeof label, "%s %s ~ %s^%.2f", f.preset.c_str(), f.quantity.c_str(), f.key == "grid" ? "N" : "px",
                  f.exponent);
    p.dot(ax.w - ax.right + 20, ax.top + 20 + 24 * int(i), c, 5);
    p.text(ax.w - ax.right + 32, ax.top + 26 + 24 * int(i), label, 15, c);
  }
  p.write(path);
}

}  // namespace lightshafts::bench
