// tools/plot.py (matplotlib) as the docs use it: it draws what lightshafts-bench --json writes (a
// tiny run, one frame per configuration: no libbenchmark aggregates) and every docs/images figure
// from its data in docs/data, and refuses a file with nothing to plot (exit 2, one line, no PNG).
// Skipped, saying why, where the build's python3 (LIGHTSHAFTS_PYTHON3) has no matplotlib: the
// README does not install python3-matplotlib.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <tuple>

#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;

namespace lightshafts::testing {
namespace {

const std::string kPython = LIGHTSHAFTS_PYTHON3;
const fs::path kSource = LIGHTSHAFTS_SOURCE_DIR;

class PlotScript : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    if (kPython.empty()) GTEST_SKIP() << "no python3 was found when the build was configured";
    if (runCommand(kPython + " -c 'import matplotlib'").code != 0)
      GTEST_SKIP() << kPython << " has no matplotlib (Debian: python3-matplotlib), which tools/plot.py needs";
  }
  ToolRun plot(const std::string& kind, const fs::path& in, const fs::path& out) {
    return runCommand(kPython + " " + (kSource / "tools/plot.py").string() + " " + kind + " " + in.string() + " " + out.string());
  }
  // A readable PNG of a figure's size (matplotlib writes PNG whatever the name; OpenImageIO checks
  // what it wrote).
  void expectFigure(const fs::path& png) {
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_GT(fs::file_size(png), 10000u) << png;
    auto in = OIIO::ImageInput::open(png.string());
    ASSERT_TRUE(in) << png << ": " << OIIO::geterror();
    EXPECT_STREQ(in->format_name(), "png");
    EXPECT_GE(in->spec().width, 600) << png;
    EXPECT_GE(in->spec().height, 400) << png;
  }
};

TEST_F(PlotScript, DrawsATinyBenchRunsScalingAndParetoFront) {
  const fs::path grid = dir_ / "grid.json", acc = dir_ / "acc.json";
  const ToolRun g = runTool("lightshafts-bench", "--width 24 --height 16 --sweep grid=4,8 --warmup 0 --reps 1 -q --json " + grid.string());
  ASSERT_EQ(g.code, 0) << g.out;
  const ToolRun a = runTool("lightshafts-bench", "--width 24 --height 16 --resolution 4 --sweep quadrature=closed_form,gauss2 "
                                                 "--warmup 0 --reps 1 -q --accuracy --json " + acc.string());
  ASSERT_EQ(a.code, 0) << a.out;
  const ToolRun s = plot("scaling", grid, dir_ / "scaling.png");
  ASSERT_EQ(s.code, 0) << s.out;
  expectFigure(dir_ / "scaling.png");
  const ToolRun p = plot("pareto", acc, dir_ / "pareto.png");
  ASSERT_EQ(p.code, 0) << p.out;
  expectFigure(dir_ / "pareto.png");
  // The other way round there is nothing to draw: no errors in the grid run, no grid or size sweep
  // in the accuracy run.
  for (const auto& [kind, in, why] : {std::tuple{"pareto", grid, "--accuracy"}, std::tuple{"scaling", acc, "sweep grid or size"}}) {
    const ToolRun r = plot(kind, in, dir_ / "none.png");
    EXPECT_EQ(r.code, 2) << kind << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(why), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "none.png")) << kind;
  }
}

TEST_F(PlotScript, DrawsEveryDocsFigureFromItsData) {
  const std::tuple<const char*, const char*, const char*> figures[] = {
      {"scaling", "bench-grid.json", "bench-grid-scaling.png"},
      {"scaling", "bench-size.json", "bench-size-scaling.png"},
      {"pareto", "bench-pareto.json", "bench-pareto.png"},
      {"pareto", "bench-lod.json", "bench-lod-pareto.png"},
      {"pareto", "bench-lod-attenuation.json", "bench-lod-attenuation-pareto.png"},
      {"pareto", "bench-row-step-paper.json", "bench-row-step-pareto.png"},
      {"paper-table", "paper-table.tsv", "paper-table.png"},
  };
  for (const auto& [kind, data, png] : figures) {
    const ToolRun r = plot(kind, kSource / "docs/data" / data, dir_ / png);
    ASSERT_EQ(r.code, 0) << data << ": " << r.out;
    expectFigure(dir_ / png);
  }
}

}  // namespace
}  // namespace lightshafts::testing
