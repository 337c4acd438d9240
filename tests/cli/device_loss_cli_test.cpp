// Device loss in the tools (docs/reliability.md): with VK_LAYER_LIGHTSHAFTS_fault (tests/fault_layer)
// the device is "lost" at a chosen queue submission; lightshafts-render (a still and a shot) and
// lightshafts-bench exit 1 with one line naming VK_ERROR_DEVICE_LOST, within a time bound (nothing
// waits forever), and write no partial output. The viewer's case is in tests/view/view_test.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;

namespace {

using lightshafts::testing::ToolRun;

class DeviceLossCli : public lightshafts::testing::TempDirTest {
 protected:
  void SetUp() override {
    if (lightshafts::testing::faultLayerEnv(0).empty())
      GTEST_SKIP() << "LIGHTSHAFTS_FAULT_LAYER_DIR does not hold the fault layer (run through ctest)";
    TempDirTest::SetUp();
  }
  // `timeout` bounds the run: 124 would mean something waited for a device that is gone.
  ToolRun lose(int atSubmit, const std::string& tool, const std::string& args) const {
    return lightshafts::testing::runCommand(lightshafts::testing::faultLayerEnv(atSubmit) + "timeout 300 " +
                                            (lightshafts::testing::binDir() / tool).string() + " " + args);
  }
};

TEST_F(DeviceLossCli, RenderExitsOneWithOneLineAndNoOutput) {
  const ToolRun r = lose(0, "lightshafts-render", "--width 32 --height 24 --resolution 8 --out " + (dir_ / "x.exr").string() +
                                                     " --png " + (dir_ / "x.png").string());
  const std::string out = lightshafts::testing::withoutFaultLayerNotice(r.out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(lightshafts::testing::lineCount(out), 1) << r.out;
  EXPECT_EQ(out.rfind("lightshafts-render: ", 0), 0u) << r.out;
  EXPECT_NE(out.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[VK_LAYER_LIGHTSHAFTS_fault]"), std::string::npos) << "the layer was not loaded: " << r.out;
  EXPECT_TRUE(fs::is_empty(dir_));
}

// A shot loses the device at its third frame: the two frames before it are whole, the run stops
// with one line naming the frame.
TEST_F(DeviceLossCli, ShotStopsAtTheLostFrameKeepingTheFramesBefore) {
  const ToolRun r = lose(2, "lightshafts-render", "-q --width 32 --height 24 --resolution 8 --frames 0-5 --out " +
                                                     (dir_ / "f_#.exr").string());
  const std::string out = lightshafts::testing::withoutFaultLayerNotice(r.out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(lightshafts::testing::lineCount(out), 1) << r.out;
  EXPECT_NE(out.find("frame 2: "), std::string::npos) << r.out;
  EXPECT_NE(out.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "f_0.exr"));
  EXPECT_TRUE(fs::exists(dir_ / "f_1.exr"));
  EXPECT_FALSE(fs::exists(dir_ / "f_2.exr"));
}

TEST_F(DeviceLossCli, BenchExitsOneWithOneLine) {
  const ToolRun r = lose(1, "lightshafts-bench", "--width 32 --height 24 --sweep grid=8 --warmup 0 --reps 2");
  const std::string out = lightshafts::testing::withoutFaultLayerNotice(r.out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(out.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.out;
  EXPECT_EQ(out.find("VK_ERROR_DEVICE_LOST"), out.rfind("VK_ERROR_DEVICE_LOST")) << "said once: " << r.out;
}

}  // namespace
