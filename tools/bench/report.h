// lightshafts-bench: measured samples, their statistics, and the outputs (table, scaling fits,
// Pareto front; the JSON is bench/json_output.h, the plots tools/plot.py).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bench/config.h"
#include "lightshafts/renderer.h"

namespace lightshafts::bench {

// One timed frame.
struct Sample {
  PassTimes gpu;          // [ms] timestamp queries
  double wallMs = 0;      // CPU wall time around submit + wait
  double recordMs = 0;    // CPU time in Renderer::record
};

struct Counters {
  uint32_t volumes = 0, volumesKept = 0, triangles = 0, batches = 1;
  bool statistics = false;
  uint64_t fragments = 0, primitives = 0, vertices = 0;
  double crossings = 0, pixels = 0;  // --crossings: sub-volumes crossed, summed over the image's pixels
  double coveredFragments = 0;       // --crossings: fragments shaded, one per covered pixel
};

struct Stat {
  double min = 0, median = 0, max = 0, mean = 0;
};
Stat statOf(std::vector<double> v);

// Names of the timed quantities, in report order, and their value in a sample.
const std::vector<std::string>& quantityNames();  // surface, decomposition, raster, composite, frame, wall, record
double quantity(const Sample& s, size_t index);

struct Result {
  Config config;
  Scene scene;  // as rendered
  RenderSettings settings;
  std::vector<Sample> samples;
  Counters counters;
  std::optional<double> relativeRmse;  // against the reference (--accuracy)
  std::optional<double> meanRatio;     // image mean / reference image mean
  // --accuracy: against the first configuration of the same preset in the run (put the full
  // detail first, e.g. --sweep lod_pixels=0,8,16: the error each simplification adds)
  std::optional<double> rmseVsFirst;
  bool pareto = false;
  Stat stat(size_t quantityIndex) const;
};

struct Fit {
  std::string preset, key, quantity, fixed;  // fixed: the other settings of the group
  double exponent = 0;                       // time ~ x^exponent
  std::vector<std::pair<double, double>> points;  // (x, median ms)
  std::string xMeaning;
};

// Marks results on the Pareto front of (median frame time, relative RMSE), per preset.
void markPareto(std::vector<Result>& results);
// Least-squares slopes on log-log of median times against grid N and pixel count, over groups
// of results that differ only in that key (>= 2 distinct values).
std::vector<Fit> fitScaling(const std::vector<Result>& results);

void printTable(const std::vector<Result>& results, bool accuracy);
void printFits(const std::vector<Fit>& fits);

}  // namespace lightshafts::bench
