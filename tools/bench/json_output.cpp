#include "bench/json_output.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace lightshafts::bench {

namespace {

// libbenchmark's cv of a counter whose mean is 0 (e.g. pareto = 0 in every frame) is 0/0, which
// its JSONReporter writes as a bare NaN: not JSON (nlohmann::json and jq reject it). This reporter
// leaves such counters out of the row they would spoil, and leaves out a row whose time itself is
// not finite (the cv of a GPU time that is 0 in every frame: a queue without timestamps).
class FiniteJsonReporter final : public benchmark::JSONReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> finite = runs;
    std::erase_if(finite, [](const Run& r) { return !std::isfinite(r.real_accumulated_time) || !std::isfinite(r.cpu_accumulated_time); });
    for (Run& r : finite) std::erase_if(r.counters, [](const auto& c) { return !std::isfinite(c.second.value); });
    if (!finite.empty()) JSONReporter::ReportRuns(finite);
  }
};

double minOf(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double maxOf(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// One timed frame's counters: the pass times other than the frame (that is the manual time), and
// the configuration's counters (the same in every frame).
benchmark::UserCounters countersOf(const Result& r, const Sample& s) {
  benchmark::UserCounters c;
  for (size_t q = 0; q < quantityNames().size(); ++q)
    if (quantityNames()[q] != "frame") c[quantityNames()[q] + "_ms"] = quantity(s, q);
  const Counters& n = r.counters;
  c["volumes"] = n.volumes;
  c["volumes_kept"] = n.volumesKept;
  c["triangles"] = n.triangles;
  c["vertices"] = 3.0 * n.triangles;
  c["batches"] = n.batches;
  if (n.pixels > 0) {
    c["crossings_per_pixel"] = n.crossings / n.pixels;
    c["fragments_per_pixel"] = n.coveredFragments / n.pixels;
    if (n.crossings > 0) c["fragments_per_crossing"] = n.coveredFragments / n.crossings;
    if (n.statistics && n.crossings > 0) c["invocations_per_crossing"] = double(n.fragments) / n.crossings;
  }
  if (n.statistics) {
    c["fragments_shaded"] = double(n.fragments);
    c["primitives_rasterised"] = double(n.primitives);
  }
  if (r.relativeRmse) {
    c["relative_rmse"] = *r.relativeRmse;
    c["mean_over_reference"] = r.meanRatio.value_or(0.0);
    c["relative_rmse_vs_first"] = r.rmseVsFirst.value_or(0.0);
    c["pareto"] = r.pareto ? 1 : 0;
  }
  return c;
}

// A benchmark whose repetitions replay r's timed frames in order (each repetition takes the next).
void registerReplay(const Result& r) {
  auto next = std::make_shared<size_t>(0);
  benchmark::RegisterBenchmark(r.config.name().c_str(),
                               [&r, next](benchmark::State& state) {
                                 const Sample& s = r.samples.at((*next)++);
                                 for (auto _ : state) state.SetIterationTime(s.gpu.frame * 1e-3);
                                 state.counters = countersOf(r, s);
                               })
      ->UseManualTime()
      ->Iterations(1)
      ->Repetitions(int(r.samples.size()))
      ->Unit(benchmark::kMillisecond)
      ->ComputeStatistics("min", minOf)
      ->ComputeStatistics("max", maxOf);
}

void addContext(const RunInfo& info) {
  benchmark::AddCustomContext("lightshafts_device", info.device);
  benchmark::AddCustomContext("lightshafts_driver", info.driver);
  benchmark::AddCustomContext("lightshafts_warmup_frames", std::to_string(info.warmup));
  benchmark::AddCustomContext("lightshafts_repetitions", std::to_string(info.repetitions));
  benchmark::AddCustomContext("lightshafts_settings", info.settings.dump());
  if (!info.referenceNote.empty()) benchmark::AddCustomContext("lightshafts_reference", info.referenceNote);
}

}  // namespace

nlohmann::json fitsToJson(const std::vector<Fit>& fits) {
  nlohmann::json out = nlohmann::json::array();
  for (const Fit& f : fits) {
    nlohmann::json p = nlohmann::json::array();
    for (auto [x, y] : f.points) p.push_back({x, y});
    out.push_back({{"preset", f.preset}, {"key", f.key}, {"x", f.xMeaning}, {"quantity", f.quantity}, {"fixed", f.fixed},
                   {"exponent", f.exponent}, {"points", p}});
  }
  return out;
}

void writeBenchmarkJson(const std::string& path, char* argv0, const std::vector<Result>& results, const RunInfo& info,
                        const nlohmann::json& extras) {
  int argc = 1;
  char* argv[] = {argv0, nullptr};
  benchmark::Initialize(&argc, argv);  // only for the context's "executable"
  addContext(info);
  for (const Result& r : results) registerReplay(r);
  std::ostringstream text;
  FiniteJsonReporter reporter;
  reporter.SetOutputStream(&text);
  reporter.SetErrorStream(&std::cerr);
  benchmark::RunSpecifiedBenchmarks(&reporter, ".");  // "." : all, whatever BENCHMARK_FILTER says
  benchmark::ClearRegisteredBenchmarks();              // their bodies refer to `results`
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text.str());  // keeps libbenchmark's order
  j["lightshafts"] = nlohmann::ordered_json::parse(extras.dump());
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error("cannot write " + path);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace lightshafts::bench
