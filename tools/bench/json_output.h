// lightshafts-bench --json: the results written by Google Benchmark (libbenchmark) itself.
//
// The bench measures with its own loop (--warmup untimed frames, then --reps timed ones; --compare
// interleaves A and B frame by frame; then the CPU reference and the crossing counts), because
// libbenchmark runs one benchmark after the other, has no warm-up frames (1.7) and the Pareto
// front and the scaling fits exist only once every configuration ran. The measured frames are then
// handed to libbenchmark: one registered benchmark per configuration (UseManualTime), one
// repetition of one iteration per timed frame, whose body replays that frame's GPU time with
// SetIterationTime and sets the frame's counters (pass times, volumes, triangles, fragments, error).
// Repetitions rather than Iterations(reps): each frame keeps its own row, and libbenchmark adds
// the mean/median/stddev/cv (and the min/max registered here) over the frames, which is what the
// bench reports and what compare.py's U test needs. libbenchmark's JSONReporter writes the file
// (its context: CPUs, MHz, caches, frequency scaling, load); the scaling fits and --compare's
// ratios go under the extra top-level key "lightshafts".
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "bench/report.h"

namespace lightshafts::bench {

struct RunInfo {
  std::string device, driver;
  int warmup = 0, repetitions = 0;
  std::string referenceNote;  // how the reference was made (--accuracy)
  nlohmann::json settings;    // the command line's options
};

nlohmann::json fitsToJson(const std::vector<Fit>& fits);

// Writes `path` (through path.tmp, renamed when complete); `extras` becomes the "lightshafts" key.
// argv0 names the executable in the context. Call once per process (libbenchmark's context is
// global). Throws std::runtime_error when the file cannot be written.
void writeBenchmarkJson(const std::string& path, char* argv0, const std::vector<Result>& results, const RunInfo& info,
                        const nlohmann::json& extras);

}  // namespace lightshafts::bench
