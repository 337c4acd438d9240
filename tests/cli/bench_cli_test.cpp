// lightshafts-bench as a user runs it: a tiny sweep's JSON, written by Google Benchmark, holds every
// frame of every configuration with its pass times and counters, the accuracy and compare modes
// report what they promise, and bad flags or impossible sweeps exit 2 with one line naming the
// key, writing nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace lightshafts::testing {
namespace {

class BenchCli : public lightshafts::testing::TempDirTest {
 protected:
  json readJson(const fs::path& p) {
    std::ifstream in(p);
    return json::parse(in);  // throws (fails the test) if it does not parse
  }
};

// The configuration a libbenchmark row belongs to: its run name without what libbenchmark appends
// ("/iterations:1/repeats:N/manual_time").
std::string configurationOf(const json& row) {
  const std::string n = row["run_name"];
  return n.substr(0, n.find("/iterations:"));
}

const char* kPassCounters[] = {"surface_ms", "decomposition_ms", "raster_ms", "composite_ms", "wall_ms", "record_ms"};

TEST_F(BenchCli, TinySweepJsonIsGoogleBenchmarksOneBenchmarkPerConfiguration) {
  const fs::path out = dir_ / "b.json";
  const ToolRun r = runTool("lightshafts-bench", "--width 48 --height 32 --sweep grid=4,8 --sweep shader=full,trivial "
                                                 "--warmup 1 --reps 2 -q --json " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = readJson(out);
  // libbenchmark's context (it measures the CPUs), with the bench's entries added.
  const json& ctx = j["context"];
  for (const char* k : {"date", "host_name", "executable", "num_cpus", "mhz_per_cpu", "cpu_scaling_enabled", "caches",
                        "library_build_type"})
    EXPECT_TRUE(ctx.contains(k)) << k;
  EXPECT_GT(ctx["num_cpus"].get<int>(), 0);
  EXPECT_NE(ctx["executable"].get<std::string>().find("lightshafts-bench"), std::string::npos);
  EXPECT_FALSE(ctx["lightshafts_device"].get<std::string>().empty());
  EXPECT_TRUE(ctx.contains("lightshafts_driver"));
  EXPECT_EQ(ctx["lightshafts_repetitions"], "2");
  std::map<std::string, std::vector<json>> frames;              // iteration rows per configuration
  std::map<std::string, std::map<std::string, json>> aggregates;  // per configuration, by aggregate name
  for (const json& b : j["benchmarks"]) {
    ASSERT_EQ(b["time_unit"], "ms");
    ASSERT_TRUE(b["real_time"].is_number());
    // real_time is the manual time: the GPU frame time the bench measured.
    ASSERT_NE(b["run_name"].get<std::string>().find("/manual_time"), std::string::npos) << b["run_name"];
    if (b["run_type"] == "iteration") frames[configurationOf(b)].push_back(b);
    else aggregates[configurationOf(b)][b["aggregate_name"]] = b;
  }
  EXPECT_EQ(frames.size(), 4u);
  for (const char* grid : {"4", "8"})
    for (const char* shader : {"full", "trivial"}) {
      const std::string c = std::string("default/grid:") + grid + "/shader:" + shader;
      ASSERT_EQ(frames[c].size(), 2u) << c;
      for (const json& f : frames[c]) {
        EXPECT_EQ(f["iterations"], 1) << c;
        EXPECT_GT(f["real_time"].get<double>(), 0.0) << c;
        for (const char* pass : kPassCounters) ASSERT_TRUE(f.contains(pass)) << c << " " << pass;
        // The GPU frame lies inside the CPU wall time around submit + wait (in ms, both).
        EXPECT_LE(f["real_time"].get<double>(), 1.05 * f["wall_ms"].get<double>() + 1.0) << c;
      }
      for (const char* agg : {"mean", "median", "stddev", "cv", "min", "max"}) ASSERT_TRUE(aggregates[c].count(agg)) << c << " " << agg;
      const double a = frames[c][0]["real_time"], b = frames[c][1]["real_time"];
      EXPECT_NEAR(aggregates[c]["median"]["real_time"].get<double>(), 0.5 * (a + b), 1e-9 * (a + b)) << c;
      EXPECT_DOUBLE_EQ(aggregates[c]["min"]["real_time"].get<double>(), std::min(a, b)) << c;
      EXPECT_DOUBLE_EQ(aggregates[c]["max"]["real_time"].get<double>(), std::max(a, b)) << c;
    }
  // Counters that explain the time: the same geometry whatever the fragment shader, more of it on
  // the finer grid.
  auto median = [&](const char* grid, const char* shader) -> const json& {
    return aggregates[std::string("default/grid:") + grid + "/shader:" + shader]["median"];
  };
  for (const char* grid : {"4", "8"}) {
    const json& full = median(grid, "full");
    const json& triv = median(grid, "trivial");
    EXPECT_GT(full["triangles"].get<double>(), 0.0);
    EXPECT_EQ(full["triangles"], triv["triangles"]);
    EXPECT_EQ(full["volumes"], 2 * (std::stoi(grid) - 1) * (std::stoi(grid) - 1));
    ASSERT_TRUE(full.contains("fragments_shaded")) << "lavapipe has pipeline statistics";
    EXPECT_GT(full["fragments_shaded"].get<double>(), 0.0);
    EXPECT_EQ(full["fragments_shaded"], triv["fragments_shaded"]);
  }
  EXPECT_GT(median("8", "full")["triangles"].get<double>(), median("4", "full")["triangles"].get<double>());
  // A two-point grid sweep yields scaling fits.
  ASSERT_TRUE(j["lightshafts"]["fits"].is_array());
  EXPECT_FALSE(j["lightshafts"]["fits"].empty());
  EXPECT_NE(r.out.find("default grid=8 shader=trivial"), std::string::npos) << r.out;
}

TEST_F(BenchCli, AccuracyReportsErrorAgainstTheReferenceAndAParetoFront) {
  const fs::path out = dir_ / "a.json";
  const ToolRun r = runTool("lightshafts-bench", "--width 24 --height 16 --resolution 4 --sweep quadrature=closed_form,gauss2 "
                                                 "--warmup 0 --reps 1 -q --accuracy --json " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = readJson(out);
  int pareto = 0, frames = 0;
  for (const json& b : j["benchmarks"]) {
    const std::string n = configurationOf(b);
    ASSERT_EQ(b["run_type"], "iteration") << n << ": one frame per configuration, no aggregates";
    ++frames;
    ASSERT_TRUE(b.contains("relative_rmse")) << n;
    const double e = b["relative_rmse"];
    EXPECT_TRUE(std::isfinite(e));
    // Same grid as the reference: only the method's own error remains (a few per cent at most).
    EXPECT_LT(e, 0.1) << n;
    EXPECT_NEAR(b["mean_over_reference"].get<double>(), 1.0, 0.05) << n;
    pareto += b["pareto"].get<int>();
  }
  EXPECT_EQ(frames, 2);
  EXPECT_GE(pareto, 1);
  // The first configuration is the baseline of "vs first": its own error against itself is 0.
  EXPECT_EQ(j["benchmarks"][0]["relative_rmse_vs_first"].get<double>(), 0.0);
  EXPECT_GT(j["benchmarks"][1]["relative_rmse_vs_first"].get<double>(), 0.0) << "gauss2 draws another image than the closed form";
  EXPECT_NE(j["context"]["lightshafts_reference"].get<std::string>().find("CPU reference"), std::string::npos);
}

TEST_F(BenchCli, CompareReportsRatiosOfInterleavedRuns) {
  const fs::path out = dir_ / "c.json";
  const ToolRun r = runTool("lightshafts-bench", "--width 32 --height 24 --resolution 6 --warmup 0 --reps 2 -q "
                                                 "--compare defaults shader=trivial --json " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ratio B/A"), std::string::npos) << r.out;
  const json j = readJson(out);
  const json& c = j["lightshafts"]["compare"];
  EXPECT_EQ(c["b"], "default/shader:trivial");
  std::set<std::string> q;
  for (const json& x : c["ratios"]) {
    q.insert(x["quantity"]);
    EXPECT_GT(x["ratio_of_medians"].get<double>(), 0.0);
    EXPECT_LE(x["pair_min"].get<double>(), x["pair_max"].get<double>());
  }
  EXPECT_TRUE(q.count("frame"));
  EXPECT_TRUE(q.count("raster"));
}

TEST_F(BenchCli, BadFlagsAndImpossibleSweepsExit2WithOneLineAndNoOutput) {
  const fs::path out = dir_ / "x.json";
  const std::pair<const char*, const char*> cases[] = {
      {"--sweep colour=1,2", "colour"},
      {"--sweep grid=1,8", "grid"},
      {"--sweep grid=8,x", "grid"},
      {"--sweep grid=", "grid"},
      {"--sweep size=0x10", "size"},
      {"--sweep size=1000000x1000000", "size"},
      {"--sweep grid=100000", "grid"},
      {"--sweep quadrature=simpson", "quadrature"},
      {"--sweep shape_tolerance=-1", "shape_tolerance"},
      {"--sweep grid=4 --sweep grid=8", "grid"},
      {"--compare grid=4", "compare"},
      {"--compare grid=4 grid=8,grid=16", "grid"},
      {"--reps 0", "reps"},
      {"--preset nowhere", "preset"},
      {"--sweep method=reference", "method"},
      {"--sweep lod_pixels=-1", "lod_pixels"},
      {"--sweep lod_attenuation=11", "lod_attenuation"},
      {"--sweep floor=abc", "floor"},
      {"--sweep floor=-1", "floor"},
      {"--sweep objects=maybe", "objects"},
      {"--frobnicate", "frobnicate"},
  };
  for (const auto& [args, key] : cases) {
    const ToolRun r = runTool("lightshafts-bench", std::string(args) + " --json " + out.string());
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(key), std::string::npos) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

TEST_F(BenchCli, HelpListsEveryOptionAndKey) {
  const ToolRun r = runTool("lightshafts-bench", "--help");
  ASSERT_EQ(r.code, 0);
  for (const char* s : {"--sweep", "--json", "tools/plot.py", "--accuracy", "--reference-grid", "--reference-cache", "--compare", "--warmup",
                        "--reps", "--preset", "--scene", "--list", "grid", "size", "method", "quadrature", "shape_tolerance",
                        "focus_tolerance", "segments", "split_foci", "fold_preimages", "slabs", "target", "shader", "vertex_budget", "lod", "phase", "ambient", "calm", "choppy", "lookup", "flat"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

}  // namespace
}  // namespace lightshafts::testing
