// lightshafts-render as a user runs it: bad input gets one clear line, exit code 2 and no output
// file; a good run writes the files it was asked for.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <string>

#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;

namespace {

using lightshafts::testing::dataDir;
using lightshafts::testing::lineCount;
using lightshafts::testing::ToolRun;

ToolRun runTool(const std::string& args) { return lightshafts::testing::runTool("lightshafts-render", args); }

class RenderCli : public lightshafts::testing::TempDirTest {
 protected:
};


// Every malformed scene in tests/data/bad: exit 2, exactly one line naming the key or the file
// problem, and neither output written.
TEST_F(RenderCli, MalformedScenesExit2WithOneLineAndNoOutput) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(dataDir() / "bad")) {
    ++files;
    const fs::path exr = dir_ / "out.exr", png = dir_ / "out.png";
    const ToolRun r = runTool("--scene " + e.path().string() + " --out " + exr.string() + " --png " + png.string());
    EXPECT_EQ(r.code, 2) << e.path() << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << e.path() << ": " << r.out;
    EXPECT_EQ(r.out.rfind("lightshafts-render: ", 0), 0u) << r.out;
    EXPECT_FALSE(fs::exists(exr)) << e.path();
    EXPECT_FALSE(fs::exists(png)) << e.path();
  }
  EXPECT_GT(files, 10);
}

TEST_F(RenderCli, MissingSceneFileNamesTheFile) {
  const ToolRun r = runTool("--scene " + (dir_ / "nope.json").string() + " --png " + (dir_ / "x.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("nope.json"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(RenderCli, BadFlagsExit2) {
  EXPECT_EQ(runTool("--width -5").code, 2);
  EXPECT_EQ(runTool("--no-such-flag").code, 2);
  EXPECT_EQ(runTool("--shafts-row-step 0 --png " + (dir_ / "x.png").string()).code, 2);
  EXPECT_EQ(runTool("--shafts-row-step 9 --png " + (dir_ / "x.png").string()).code, 2);
  EXPECT_EQ(runTool("--method nonsense --png " + (dir_ / "x.png").string()).code, 2);
  EXPECT_EQ(runTool("--out " + (dir_ / "x.png").string()).code, 2);  // --out must be .exr
  EXPECT_EQ(runTool("--png " + (dir_ / "missing_dir" / "x.png").string()).code, 2);
}

TEST_F(RenderCli, HelpDocumentsTheOptions) {
  const ToolRun r = runTool("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--scene", "--out", "--png", "--width", "--height", "--method", "--quadrature", "--resolution"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

TEST_F(RenderCli, RendersSmallImageToExrAndPng) {
  const fs::path exr = dir_ / "s.exr", png = dir_ / "s.png";
  const ToolRun r = runTool("--width 48 --height 32 --resolution 16 --validation --out " + exr.string() + " --png " + png.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(exr));
  EXPECT_TRUE(fs::exists(png));
  EXPECT_NE(r.out.find("GPU frame"), std::string::npos) << r.out;
}

// The conventional method through the CLI: renders, prints its CPU and GPU times and counters, and
// the median of repeated frames; a slab count out of range is bad input.
TEST_F(RenderCli, ConventionalMethodRendersAndPrintsStats) {
  const fs::path png = dir_ / "c.png";
  const ToolRun r = runTool("--method conventional --slabs 4 --repeat 3 --width 48 --height 32 --resolution 16 --validation --png " +
                            png.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(png));
  for (const char* s : {"conventional on", "CPU prepare", "GPU frame", "tetrahedra", "median over 2 frames"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << ": " << r.out;
  const ToolRun bad = runTool("--method conventional --slabs 0 --png " + (dir_ / "b.png").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("slabs"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir_ / "b.png"));
}

// A full disk (a 64 KiB tmpfs, where the test may mount one): exit 1, one line with the cause, and
// neither the output nor its temporary file left behind.
TEST_F(RenderCli, FullDiskExitsOneWithTheCauseAndLeavesNoFile) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a 64 KiB tmpfs needs root";
  const fs::path tiny = dir_ / "tiny";
  fs::create_directories(tiny);
  if (std::system(("mount -t tmpfs -o size=64k tmpfs " + tiny.string() + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (no CAP_SYS_ADMIN in this container)";
  struct Unmount {
    fs::path p;
    ~Unmount() { (void)std::system(("umount " + p.string()).c_str()); }
  } unmount{tiny};
  const ToolRun r = runTool("--width 320 --height 240 --resolution 16 --out " + (tiny / "x.exr").string() + " --png " +
                            (tiny / "x.png").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("no space left"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(tiny)) << "a file was left on the full disk";
}

// SIGINT while the output is being written: the temporary file is removed and no output appears.
// The image is large enough (2048 x 2048 floats, 48 MiB) for the write to be caught in progress.
TEST_F(RenderCli, InterruptDuringTheWriteRemovesTheTemporaryFile) {
  const std::string tool = (lightshafts::testing::binDir() / "lightshafts-render").string();
  const std::string out = (dir_ / "big.exr").string();
  const std::string cmd = tool + " -q --width 2048 --height 2048 --resolution 8 --out " + out + " & pid=$!; seen=0; " +
                          "for i in $(seq 6000); do if ls -a " + dir_.string() + " | grep -q '^\\.big\\.tmp'; then seen=1; kill -INT $pid; break; fi; " +
                          "kill -0 $pid 2>/dev/null || break; sleep 0.01; done; wait $pid; echo \"status=$? seen=$seen\"";
  const ToolRun r = lightshafts::testing::runCommand(cmd);
  ASSERT_NE(r.out.find("seen=1"), std::string::npos) << "the write was never caught in progress: " << r.out;
  EXPECT_NE(r.out.find("status=130"), std::string::npos) << "killed by SIGINT (128 + 2): " << r.out;
  EXPECT_TRUE(fs::is_empty(dir_)) << "left behind: " << (fs::is_empty(dir_) ? "" : fs::directory_iterator(dir_)->path().string());
}

}  // namespace
