// Animated shots through lightshafts-render (docs/farm.md): a range through one renderer, frames
// with their metadata, chunks equal to one sequential run bit for bit, resuming after a kill, and
// bad shot input that writes nothing.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lightshafts/scene.h"
#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;

namespace {

using lightshafts::testing::lineCount;
using lightshafts::testing::ToolRun;

ToolRun render(const std::string& args) { return lightshafts::testing::runTool("lightshafts-render", args); }

// A small moving-camera shot over the default waves.
constexpr const char* kShot = R"({"camera": {"width": 48, "height": 32, "keyframes": [
  {"time": 0.0, "position": [0, 0, -8], "look_at": [10, 0, -3]},
  {"time": 0.2, "position": [0.5, 0.3, -7.5], "look_at": [10, 1, -3], "fov_y_deg": 50},
  {"time": 0.4, "position": [1, 0, -7], "look_at": [10, 0, -2]}]},
  "surface": {"resolution": 16}})";

std::vector<float> pixels(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return {};
  const OIIO::ImageSpec& s = in->spec();
  std::vector<float> v(size_t(s.width) * s.height * s.nchannels);
  if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, v.data())) return {};
  return v;
}

bool bitIdentical(const fs::path& a, const fs::path& b) {
  const std::vector<float> x = pixels(a), y = pixels(b);
  return !x.empty() && x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

int countFiles(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

class ShotCli : public lightshafts::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    fs::create_directories(dir_ / "out");
    scene_ = dir_ / "shot.json";
    std::ofstream(scene_) << kShot;
  }
  std::string base() const { return "--scene " + scene_.string() + " --validation "; }
  fs::path out(const char* name) const { return dir_ / "out" / name; }
  fs::path scene_;
};

TEST_F(ShotCli, RangeRendersEveryFrameThroughOneRendererWithMetadata) {
  const ToolRun r = render(base() + "--frames 0-5 --fps 24 --out " + (dir_ / "out/f_####.exr").string() + " --png " +
                           (dir_ / "out/f_####.png").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("6 rendered, 0 skipped"), std::string::npos) << r.out;
  size_t startups = 0;
  for (size_t p = r.out.find("start-up"); p != std::string::npos; p = r.out.find("start-up", p + 1)) ++startups;
  EXPECT_EQ(startups, 1u) << "one start-up for the whole range: " << r.out;
  EXPECT_EQ(countFiles(dir_ / "out"), 12);
  const lightshafts::Scene shot = lightshafts::loadScene(scene_.string());
  for (int f = 0; f <= 5; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "f_%04d.exr", f);
    auto in = OIIO::ImageInput::open(out(name).string());
    ASSERT_TRUE(in) << name;
    const OIIO::ImageSpec& s = in->spec();
    EXPECT_EQ(s.get_int_attribute("lightshafts:frame", -1), f);
    EXPECT_FLOAT_EQ(s.get_float_attribute("lightshafts:shot_time", -1.f), float(f / 24.0));
    EXPECT_FLOAT_EQ(s.get_float_attribute("lightshafts:fps", -1.f), 24.f);
    EXPECT_EQ(s.get_string_attribute("lightshafts:method"), "proposed");
    EXPECT_FALSE(s.get_string_attribute("lightshafts:version").empty());
    EXPECT_GT(s.get_float_attribute("lightshafts:gpu_frame_ms", 0.f), 0.f);
    EXPECT_GT(s.get_float_attribute("lightshafts:gpu_raster_ms", 0.f), 0.f);
    // The scene in the file is that frame's still scene: it renders the frame by itself.
    const lightshafts::Scene still = lightshafts::parseScene(s.get_string_attribute("lightshafts:scene"));
    const lightshafts::Scene expected = lightshafts::sceneAtShotTime(shot, f / 24.0);
    EXPECT_TRUE(still.camera.keyframes.empty());
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(still.camera.position[c], expected.camera.position[c], 1e-12) << name;
      EXPECT_NEAR(still.camera.lookAt[c], expected.camera.lookAt[c], 1e-12) << name;
    }
    EXPECT_NEAR(still.surface.time, f / 24.0, 1e-12);
  }
  // oiiotool (openimageio-tools) reads the metadata back.
  const ToolRun info = lightshafts::testing::runCommand("oiiotool --info -v " + out("f_0003.exr").string());
  ASSERT_EQ(info.code, 0) << info.out;
  for (const char* key : {"lightshafts:frame: 3", "lightshafts:method: \"proposed\"", "lightshafts:gpu_frame_ms", "lightshafts:scene"})
    EXPECT_NE(info.out.find(key), std::string::npos) << key << "\n" << info.out;
  // The camera moved and the waves advanced: consecutive frames differ.
  EXPECT_FALSE(bitIdentical(out("f_0000.exr"), out("f_0001.exr")));
}

TEST_F(ShotCli, ChunksEqualOneSequentialRunBitForBit) {
  fs::create_directories(dir_ / "seq");
  ASSERT_EQ(render(base() + "-q --frames 0-12:2 --out " + (dir_ / "seq/f_####.exr").string()).code, 0);
  ASSERT_EQ(countFiles(dir_ / "seq"), 7);
  int expectedPerChunk[3] = {2, 2, 3};
  for (int i = 0; i < 3; ++i) {
    const fs::path d = dir_ / ("chunk" + std::to_string(i));
    fs::create_directories(d);
    const ToolRun r = render(base() + "-q --frames 0-12:2 --chunk " + std::to_string(i) + "/3 --out " + (d / "f_####.exr").string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(countFiles(d), expectedPerChunk[i]);
    for (const auto& e : fs::directory_iterator(d))
      EXPECT_TRUE(bitIdentical(e.path(), dir_ / "seq" / e.path().filename())) << e.path();
  }
  // More chunks than frames: the empty ones say so and succeed.
  const ToolRun empty = render(base() + "--frames 0-1 --chunk 5/8 --out " + (dir_ / "out/f_##.exr").string());
  EXPECT_EQ(empty.code, 0) << empty.out;
  EXPECT_NE(empty.out.find("no frames"), std::string::npos) << empty.out;
  EXPECT_EQ(countFiles(dir_ / "out"), 0);
}

// A still render of an animated scene is its frame 0.
TEST_F(ShotCli, StillOfAnAnimatedSceneIsItsFrameZero) {
  ASSERT_EQ(render(base() + "-q --out " + out("still.exr").string()).code, 0);
  ASSERT_EQ(render(base() + "-q --frames 0 --out " + (dir_ / "out/f_#.exr").string()).code, 0);
  EXPECT_TRUE(bitIdentical(out("still.exr"), out("f_0.exr")));
}

// On a terminal the progress is one line rewritten per frame (carriage return, erase line) with the
// frame, its time, elapsed and ETA; `script` (util-linux, always in Debian) gives the tool a tty.
TEST_F(ShotCli, ProgressOnATerminalIsOneRewrittenLine) {
  const std::string tool = (lightshafts::testing::binDir() / "lightshafts-render").string();
  const ToolRun r = lightshafts::testing::runCommand("script -qec '" + tool + " " + base() + "--frames 0-2 --out " +
                                                     (dir_ / "out/f_####.exr").string() + "' /dev/null");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\r\033[Kframe 2  3/3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ETA"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << "no per-frame log lines on a terminal: " << r.out;
  EXPECT_EQ(countFiles(dir_ / "out"), 3);
}

TEST_F(ShotCli, SkipExistingResumesWithoutTouchingWrittenFrames) {
  const std::string pattern = (dir_ / "out/f_####.exr").string();
  ASSERT_EQ(render(base() + "-q --frames 0-3 --out " + pattern).code, 0);
  fs::remove(out("f_0002.exr"));
  const auto before = fs::last_write_time(out("f_0001.exr"));
  const ToolRun r = render(base() + "--frames 0-3 --skip-existing --out " + pattern);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 rendered, 3 skipped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame 1: exists, skipped"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out("f_0002.exr")));
  EXPECT_EQ(fs::last_write_time(out("f_0001.exr")), before);
}

// SIGTERM in the middle of a shot: the frames on disk are whole, no temporary file is left (the
// signal handler removes one being written), and --skip-existing completes the shot.
TEST_F(ShotCli, KilledShotLeavesOnlyWholeFramesAndResumes) {
  std::ofstream(scene_) << R"({"camera": {"width": 160, "height": 120}, "surface": {"resolution": 48}})";
  const std::string pattern = (dir_ / "out/f_####.exr").string();
  const std::string tool = (lightshafts::testing::binDir() / "lightshafts-render").string();
  const std::string cmd = tool + " --scene " + scene_.string() + " -q --frames 0-39 --out " + pattern + " & pid=$!; " +
                          "for i in $(seq 600); do [ $(ls " + (dir_ / "out").string() + " | grep -c '^f_') -ge 2 ] && break; sleep 0.05; done; " +
                          "kill -TERM $pid; wait $pid; echo status=$?";
  const ToolRun k = lightshafts::testing::runCommand(cmd);
  EXPECT_NE(k.out.find("status="), std::string::npos) << k.out;
  int whole = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary file left behind: " << name;
    EXPECT_FALSE(pixels(e.path()).empty()) << "not a whole image: " << name;
    ++whole;
  }
  EXPECT_GE(whole, 2);
  const ToolRun r = render("--scene " + scene_.string() + " --frames 0-39 --skip-existing --out " + pattern);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(countFiles(dir_ / "out"), 40);
}

TEST_F(ShotCli, BadShotInputExitsTwoWithOneLineAndWritesNothing) {
  const std::string o = (dir_ / "out").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--frames 5-3 --out " + o + "/f_#.exr", "--frames"},
      {"--frames 1-x --out " + o + "/f_#.exr", "--frames"},
      {"--frames 1-4:0 --out " + o + "/f_#.exr", "step"},
      {"--frames -3 --out " + o + "/f_#.exr", "--frames"},
      {"--frames 0-3 --out " + o + "/f.exr", "has no #"},
      {"--frames 0-3 --png " + o + "/f.png", "has no #"},
      {"--frames 0-3", "--out"},
      {"--frames 0-3 --out " + o + "/missing/f_#.exr", "does not exist"},
      {"--frames 0-3 --out /proc/f_#.exr", "not writable"},
      {"--frames 0-3 --chunk 4/4 --out " + o + "/f_#.exr", "out of range"},
      {"--frames 0-3 --chunk 1 --out " + o + "/f_#.exr", "--chunk"},
      {"--frames 0-3 --chunk 0/0 --out " + o + "/f_#.exr", "--chunk"},
      {"--chunk 0/2 --out " + o + "/f_#.exr", "needs --frames"},
      {"--frames 0-3 --fps 0 --out " + o + "/f_#.exr", "--fps"},
      {"--skip-existing --out " + o + "/f.exr", "needs --frames"},
  };
  for (const auto& [args, expect] : cases) {
    const ToolRun r = render(base() + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << args << ": " << r.out;
    EXPECT_EQ(r.out.rfind("lightshafts-render: ", 0), 0u) << args << ": " << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << ": " << r.out;
    EXPECT_EQ(countFiles(dir_ / "out"), 0) << args;
  }
  // A keyframe path whose interpolated view degenerates: caught before any frame is rendered.
  std::ofstream(scene_) << R"({"camera": {"keyframes": [
      {"time": 0, "position": [0, 0, -5], "look_at": [1, 0, -5]},
      {"time": 1, "position": [1, 0, -5], "look_at": [0, 0, -5]}]}})";  // they meet at t = 0.5 (frame 12)
  const ToolRun r = render(base() + "--frames 0-24 --out " + o + "/f_##.exr");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("camera.keyframes: at shot time"), std::string::npos) << r.out;
  EXPECT_EQ(countFiles(dir_ / "out"), 0);
}

}  // namespace
