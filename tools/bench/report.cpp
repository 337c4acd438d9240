#include "bench/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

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
  if (accuracy) std::printf(" %9s %7s %9s %s", "rel.RMSE", "mean/ref", "vs first", "pareto");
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
      if (r.relativeRmse)
        std::printf(" %9.4f %7.4f %9.4f %s", *r.relativeRmse, r.meanRatio.value_or(0.0), r.rmseVsFirst.value_or(0.0), r.pareto ? "*" : "");
      else std::printf(" %9s", "-");
    }
    std::printf("\n");
  }
  std::printf("(medians over the timed frames; sum/fr = (surface+decomp+raster+composite) / frame; wall = CPU time\n"
              " around submit+wait; record = CPU time in Renderer::record%s)\n",
              accuracy ? "; rel.RMSE, mean/ref: against the CPU reference; vs first: relative RMSE against the preset's first configuration" : "");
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

}  // namespace lightshafts::bench
