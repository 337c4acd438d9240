// lightshafts-view as a scripted run under Xvfb: the screenshot (read back from the swapchain) has
// the shafts' content and equals lightshafts-render's PNG of the same scene and time (the viewer's
// GPU tone map is the PNG output's curve); bad input and a missing display get their exit codes.
// Skips (GTEST_SKIP) where xvfb-run is not installed or no display can be had (exit code 3).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/image_io.h"
#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;
using lightshafts::ImageRgb;
using lightshafts::testing::binDir;
using lightshafts::testing::ToolRun;

namespace {

// Any shell command line (xvfb-run, env): runCommand of tool_run.h.
ToolRun run(const std::string& cmd) { return lightshafts::testing::runCommand(cmd); }

bool haveXvfbRun() { return run("command -v xvfb-run").code == 0; }

// The scene of every run here: the default scene at a test size.
const std::string kScene = " --width 160 --height 120 --resolution 16";

// Runs the viewer under a private Xvfb server; code -2 when no display could be had (the caller
// skips).
ToolRun viewUnderXvfb(const std::string& args) {
  // -a picks a free server number, starting from one derived from the pid so that parallel runs
  // (ctest -j) rarely race for the same number.
  const std::string xvfb = "xvfb-run -a -n " + std::to_string(100 + ::getpid() % 800) + " -s '-screen 0 640x480x24' ";
  ToolRun r = run(xvfb + (binDir() / "lightshafts-view").string() + " " + args);
  if (r.code == 3 || r.out.find("Xvfb failed to start") != std::string::npos) r.code = -2;
  return r;
}

ToolRun render(const std::string& args) { return run((binDir() / "lightshafts-render").string() + " -q " + args); }

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

double meanLuminance(const ImageRgb& img, uint32_t y0, uint32_t y1) {
  double s = 0;
  for (uint32_t y = y0; y < y1; ++y)
    for (uint32_t x = 0; x < img.width; ++x) s += luminance(img.at(x, y));
  return s / double((y1 - y0) * img.width);
}

struct Diff {
  double max = 0, mean = 0;  // over channels, in 8-bit steps
};
Diff diff(const ImageRgb& a, const ImageRgb& b) {
  Diff d;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double e = std::abs(double(a.rgb[i]) - double(b.rgb[i])) * 255.0;
    d.max = std::max(d.max, e);
    d.mean += e;
  }
  d.mean /= double(a.rgb.size());
  return d;
}

class ViewCli : public lightshafts::testing::TempDirTest {
 protected:
  std::string path(const char* name) const { return (dir_ / name).string(); }
};

#define LIGHTSHAFTS_SKIP_WITHOUT_XVFB()                                                             \
  if (!haveXvfbRun()) GTEST_SKIP() << "xvfb-run is not installed (apt-get install xvfb xauth)"

#define LIGHTSHAFTS_VIEW_OR_SKIP(r, args)                                                          \
  const ToolRun r = viewUnderXvfb(args);                                                   \
  if (r.code == -2) GTEST_SKIP() << "no display could be had under xvfb-run: " << r.out; \
  ASSERT_EQ(r.code, 0) << r.out

// The screenshot of an animated run shows the shafts: not black, not constant, brighter toward the
// surface (the top of the image: the default camera looks up toward the sun's side).
TEST_F(ViewCli, ScreenshotShowsLightFromAbove) {
  LIGHTSHAFTS_SKIP_WITHOUT_XVFB();
  const std::string png = path("view.png");
  LIGHTSHAFTS_VIEW_OR_SKIP(r, "--screenshot " + png + " --frames 3" + kScene);
  ASSERT_TRUE(fs::exists(png)) << r.out;
  const ImageRgb img = lightshafts::tools::readImage(png);
  ASSERT_EQ(img.width, 160u);
  ASSERT_EQ(img.height, 120u);
  double lo = 1, hi = 0;
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) {
      lo = std::min(lo, luminance(img.at(x, y)));
      hi = std::max(hi, luminance(img.at(x, y)));
    }
  EXPECT_GT(hi, 0.5) << "the brightest pixel is dark: exposure or tone map wrong";
  EXPECT_GT(hi - lo, 0.2) << "the image is nearly constant";
  const double top = meanLuminance(img, 0, img.height / 3), bottom = meanLuminance(img, 2 * img.height / 3, img.height);
  EXPECT_GT(top, 1.5 * bottom) << "top third " << top << ", bottom third " << bottom;
  EXPECT_NE(r.out.find("GPU"), std::string::npos) << "no per-pass timings reported: " << r.out;
}

// Paused at t = 0 with automatic exposure: the window's image equals lightshafts-render's PNG to
// 8-bit rounding (the GPU tone map against the CPU one, the same exposure metering).
TEST_F(ViewCli, PausedScreenshotEqualsRenderToolPng) {
  LIGHTSHAFTS_SKIP_WITHOUT_XVFB();
  const std::string view = path("view.png"), ref = path("render.png");
  LIGHTSHAFTS_VIEW_OR_SKIP(r, "--paused --screenshot " + view + " --frames 3" + kScene);
  const ToolRun rr = render("--png " + ref + kScene);
  ASSERT_EQ(rr.code, 0) << rr.out;
  const Diff d = diff(lightshafts::tools::readImage(view), lightshafts::tools::readImage(ref));
  EXPECT_LE(d.max, 2.0) << "mean " << d.mean;
}

// Animated: 3 frames 0.25 s apart end at t = 0.5 s. With a fixed exposure the screenshot equals the
// render tool's image at --time 0.5 and differs from the one at t = 0 (the waves moved).
TEST_F(ViewCli, AnimatedScreenshotMatchesRenderToolAtItsTime) {
  LIGHTSHAFTS_SKIP_WITHOUT_XVFB();
  const std::string view = path("view.png"), at0 = path("t0.png"), at05 = path("t05.png");
  LIGHTSHAFTS_VIEW_OR_SKIP(r, "--screenshot " + view + " --frames 3 --time-step 0.25 --exposure 0.01 --moving-scale 1 --moving-lod-attenuation 0" + kScene);
  ASSERT_EQ(render("--png " + at0 + " --exposure 0.01" + kScene).code, 0);
  ASSERT_EQ(render("--png " + at05 + " --exposure 0.01 --time 0.5" + kScene).code, 0);
  const ImageRgb v = lightshafts::tools::readImage(view);
  const Diff same = diff(v, lightshafts::tools::readImage(at05));
  const Diff moved = diff(v, lightshafts::tools::readImage(at0));
  EXPECT_LE(same.max, 2.0) << "mean " << same.mean;
  EXPECT_GT(moved.mean, 4.0 * same.mean + 0.05) << "t=0: mean " << moved.mean << ", t=0.5: mean " << same.mean;
}

// While the waves run the viewer draws the interactive budget (here a grid of at most 8 vertices
// per side), paused the scene's own: the summary line says which, and only the budget differs
// between the two images (--time-step 0: the waves run but stay where they are).
TEST_F(ViewCli, MovingFramesUseTheInteractiveBudget) {
  LIGHTSHAFTS_SKIP_WITHOUT_XVFB();
  const std::string moving = path("moving.png"), still = path("still.png");
  const std::string common = " --frames 3 --exposure 0.01 --moving-resolution 8 --moving-scale 1" + std::string(kScene);
  LIGHTSHAFTS_VIEW_OR_SKIP(m, "--screenshot " + moving + " --time-step 0" + common);
  LIGHTSHAFTS_VIEW_OR_SKIP(f, "--paused --screenshot " + still + common);
  EXPECT_NE(m.out.find("(moving budget)"), std::string::npos) << m.out;
  EXPECT_NE(f.out.find("(full budget)"), std::string::npos) << f.out;
  const Diff d = diff(lightshafts::tools::readImage(moving), lightshafts::tools::readImage(still));
  EXPECT_GT(d.mean, 0.5) << "the 8^2 grid drew the same image as the scene's";
}

// While moving, the budget's render scale: frames are drawn at --moving-scale of the render size
// and shown upscaled (nearest neighbour). With the scene's grid and level of detail kept, the
// 160x120 window shows the render tool's 80x60 image, each pixel twice in x and y; paused, the
// viewer draws at the full size again.
TEST_F(ViewCli, MovingFramesAreDrawnAtTheMovingScale) {
  LIGHTSHAFTS_SKIP_WITHOUT_XVFB();
  const std::string moving = path("moving.png"), half = path("half.png");
  const std::string budget = " --frames 3 --exposure 0.01 --moving-resolution 0 --moving-lod-pixels 0 --moving-lod-attenuation 0 --moving-scale 0.5";
  LIGHTSHAFTS_VIEW_OR_SKIP(m, "--screenshot " + moving + " --time-step 0" + budget + kScene);
  EXPECT_NE(m.out.find("(moving budget), drawn at 80x60"), std::string::npos) << m.out;
  LIGHTSHAFTS_VIEW_OR_SKIP(f, "--paused --screenshot " + path("still.png") + budget + kScene);
  EXPECT_NE(f.out.find("(full budget), drawn at 160x120"), std::string::npos) << f.out;
  ASSERT_EQ(render("--png " + half + " --exposure 0.01 --width 80 --height 60 --resolution 16").code, 0);
  const ImageRgb v = lightshafts::tools::readImage(moving), h = lightshafts::tools::readImage(half);
  ASSERT_EQ(v.width, 160u);
  ASSERT_EQ(h.width, 80u);
  ImageRgb up(160, 120);
  for (uint32_t y = 0; y < 120; ++y)
    for (uint32_t x = 0; x < 160; ++x)
      for (int c = 0; c < 3; ++c) up.rgb[(size_t(y) * 160 + x) * 3 + c] = h.rgb[(size_t(y / 2) * 80 + x / 2) * 3 + c];
  const Diff d = diff(v, up);
  EXPECT_LE(d.max, 2.0) << "mean " << d.mean;
}

// Device loss (VK_LAYER_LIGHTSHAFTS_fault, tests/fault_layer) at the viewer's second submission:
// exit 1 with one line naming VK_ERROR_DEVICE_LOST, no screenshot, within a time bound.
TEST_F(ViewCli, DeviceLossExits1WithOneLine) {
  LIGHTSHAFTS_SKIP_WITHOUT_XVFB();
  const std::string faultEnv = lightshafts::testing::faultLayerEnv(1);
  if (faultEnv.empty()) GTEST_SKIP() << "LIGHTSHAFTS_FAULT_LAYER_DIR does not hold the fault layer (run through ctest)";
  const std::string png = path("view.png");
  const std::string xvfb = "xvfb-run -a -n " + std::to_string(100 + ::getpid() % 800) + " -s '-screen 0 640x480x24' ";
  // The viewer's own exit status is echoed (xvfb-run's may report its clean-up instead).
  const ToolRun r = run(xvfb + "sh -c '" + faultEnv + "timeout 300 " + (binDir() / "lightshafts-view").string() + " -q --screenshot " + png + " --frames 5" + kScene +
                        "; echo viewer-exit=$?'");
  if (r.out.find("viewer-exit=3") != std::string::npos || r.out.find("Xvfb failed to start") != std::string::npos)
    GTEST_SKIP() << "no display: " << r.out;
  const std::string out = lightshafts::testing::withoutFaultLayerNotice(r.out.substr(0, r.out.find("viewer-exit=")));
  EXPECT_NE(r.out.find("viewer-exit=1"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(out.rfind("lightshafts-view: ", 0), 0u) << r.out;
  EXPECT_NE(out.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(png));
}

// Bad input: exit 2, one line, no file, before any window is opened (no display needed).
TEST_F(ViewCli, BadInputExits2WithoutWritingAFile) {
  const std::string viewer = (binDir() / "lightshafts-view").string();
  const std::string txt = path("out.txt"), png = path("out.png");
  for (const std::string& args : std::vector<std::string>{"--screenshot " + txt, "--screenshot " + png + " --frames 0",
                                  "--screenshot " + path("nodir/out.png"), "--scene " + path("missing.json") + " --screenshot " + png,
                                  "--screenshot " + png + " --scale 0", "--screenshot " + png + " --moving-scale 1.5", "--no-such-flag"}) {
    const ToolRun r = run("env -u DISPLAY -u WAYLAND_DISPLAY " + viewer + " " + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(txt) || fs::exists(png)) << args;
  }
}

// No display: exit 3 with a message that says so, and no file.
TEST_F(ViewCli, NoDisplayExits3) {
  const std::string png = path("out.png");
  const ToolRun r = run("env -u DISPLAY -u WAYLAND_DISPLAY " + (binDir() / "lightshafts-view").string() + " --screenshot " + png + kScene);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("DISPLAY"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(png));
}

}  // namespace
