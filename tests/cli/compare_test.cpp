// lightshafts-compare driven as a user would: small EXRs in a temporary directory, the binary from
// $LIGHTSHAFTS_BIN_DIR, exit codes and printed metrics checked.
//
// The EXRs are written by a minimal uncompressed scanline OpenEXR writer below, so this test needs
// neither OpenImageIO nor the tools' image_io.h (the CLI test target links neither).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Image {
  uint32_t width, height;
  std::vector<float> rgb;  // row 0 at the top
};

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the test machines are little-endian, as EXR is
  out.append(b, sizeof(T));
}

void attribute(std::string& out, const char* name, const char* type, const std::string& value) {
  out += name;
  out += '\0';
  out += type;
  out += '\0';
  put<int32_t>(out, int32_t(value.size()));
  out += value;
}

// OpenEXR 2 scanline file, FLOAT channels B, G, R (sorted), no compression, one line per block.
void writeExr(const fs::path& path, const Image& img) {
  std::string h;
  put<uint32_t>(h, 20000630u);
  put<uint32_t>(h, 2u);
  std::string ch;
  for (const char* c : {"B", "G", "R"}) {
    ch += c;
    ch += '\0';
    put<int32_t>(ch, 2);  // FLOAT
    put<uint32_t>(ch, 0);  // pLinear + reserved
    put<int32_t>(ch, 1);
    put<int32_t>(ch, 1);
  }
  ch += '\0';
  attribute(h, "channels", "chlist", ch);
  attribute(h, "compression", "compression", std::string(1, '\0'));
  std::string box;
  put<int32_t>(box, 0);
  put<int32_t>(box, 0);
  put<int32_t>(box, int32_t(img.width) - 1);
  put<int32_t>(box, int32_t(img.height) - 1);
  attribute(h, "dataWindow", "box2i", box);
  attribute(h, "displayWindow", "box2i", box);
  attribute(h, "lineOrder", "lineOrder", std::string(1, '\0'));
  std::string one, zero2;
  put<float>(one, 1.0f);
  put<float>(zero2, 0.0f);
  put<float>(zero2, 0.0f);
  attribute(h, "pixelAspectRatio", "float", one);
  attribute(h, "screenWindowCenter", "v2f", zero2);
  attribute(h, "screenWindowWidth", "float", one);
  h += '\0';
  const uint64_t lineBytes = 8 + uint64_t(img.width) * 3 * 4;
  const uint64_t first = h.size() + 8ull * img.height;
  for (uint32_t y = 0; y < img.height; ++y) put<uint64_t>(h, first + y * lineBytes);
  for (uint32_t y = 0; y < img.height; ++y) {
    put<int32_t>(h, int32_t(y));
    put<int32_t>(h, int32_t(img.width * 3 * 4));
    for (int c : {2, 1, 0})
      for (uint32_t x = 0; x < img.width; ++x) put<float>(h, img.rgb[(size_t(y) * img.width + x) * 3 + c]);
  }
  std::ofstream(path, std::ios::binary).write(h.data(), std::streamsize(h.size()));
}

Image pattern(uint32_t w, uint32_t hgt, float scale = 1.0f) {
  Image img{w, hgt, std::vector<float>(size_t(w) * hgt * 3)};
  for (uint32_t y = 0; y < hgt; ++y)
    for (uint32_t x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img.rgb[(size_t(y) * w + x) * 3 + c] = scale * float(0.5 + x * 0.37 + y * 0.11 + c * 0.2 + 0.05 * ((x * 7 + y * 3) % 5));
  return img;
}

struct ToolRun {
  int code;
  std::string out;
};

class CompareCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // The tools sit beside the test binary (build/bin); LIGHTSHAFTS_BIN_DIR overrides.
    const char* bin = std::getenv("LIGHTSHAFTS_BIN_DIR");
    const fs::path dir = bin ? fs::path(bin) : fs::read_symlink("/proc/self/exe").parent_path();
    tool_ = dir / "lightshafts-compare";
    ASSERT_TRUE(fs::exists(tool_)) << tool_;
    dir_ = fs::temp_directory_path() /
           ("lightshafts_compare_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path file(const std::string& name) const { return dir_ / name; }
  ToolRun run(const std::string& args) const {
    const std::string cmd = "'" + tool_.string() + "' " + args + " 2>&1";
    ToolRun r{-1, {}};
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  }
  nlohmann::json runJson(const std::string& args) const {
    const ToolRun r = run(args + " --json");
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(r.out);
  }
  std::string q(const fs::path& p) const { return "'" + p.string() + "'"; }

  fs::path tool_, dir_;
};

TEST_F(CompareCli, IdenticalImagesHaveZeroError) {
  writeExr(file("a.exr"), pattern(16, 12));
  const nlohmann::json j = runJson(q(file("a.exr")) + " " + q(file("a.exr")));
  EXPECT_EQ(j["width"], 16);
  EXPECT_EQ(j["height"], 12);
  EXPECT_EQ(j["maskedPixels"], 16 * 12);
  EXPECT_EQ(j["relativeRmse"].get<double>(), 0.0);
  EXPECT_EQ(j["meanRelativeError"].get<double>(), 0.0);
  EXPECT_EQ(j["p99RelativeError"].get<double>(), 0.0);
  EXPECT_EQ(j["maxRelativeError"].get<double>(), 0.0);
  EXPECT_TRUE(j["psnrDb"].is_null());
  const ToolRun text = run(q(file("a.exr")) + " " + q(file("a.exr")));
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("relative RMSE"), std::string::npos) << text.out;
}

TEST_F(CompareCli, ScaledImageHasOnePercentError) {
  writeExr(file("a.exr"), pattern(16, 12, 1.01f));
  writeExr(file("b.exr"), pattern(16, 12));
  const nlohmann::json j = runJson(q(file("a.exr")) + " " + q(file("b.exr")));
  EXPECT_NEAR(j["relativeRmse"].get<double>(), 0.01, 1e-6);
  EXPECT_NEAR(j["meanRelativeError"].get<double>(), 0.01, 1e-6);
  EXPECT_NEAR(j["p99RelativeError"].get<double>(), 0.01, 1e-6);
  EXPECT_NEAR(j["maxRelativeError"].get<double>(), 0.01, 1e-6);
  ASSERT_TRUE(j["psnrDb"].is_number());
  EXPECT_GT(j["psnrDb"].get<double>(), 20.0);
  // Large errors still exit 0: the tool measures, callers judge.
  writeExr(file("c.exr"), pattern(16, 12, 3.0f));
  EXPECT_EQ(run(q(file("c.exr")) + " " + q(file("b.exr"))).code, 0);
}

TEST_F(CompareCli, ThresholdMasksDimPixels) {
  Image b = pattern(8, 8), a = b;
  for (int c = 0; c < 3; ++c) {
    b.rgb[c] = 1e-4f;  // pixel (0, 0): far below 1% of the max
    a.rgb[c] = 1.0f;   // and wildly wrong
  }
  writeExr(file("a.exr"), a);
  writeExr(file("b.exr"), b);
  const nlohmann::json masked = runJson(q(file("a.exr")) + " " + q(file("b.exr")));
  EXPECT_EQ(masked["maskedPixels"], 63);
  EXPECT_EQ(masked["maxRelativeError"].get<double>(), 0.0);
  const nlohmann::json all = runJson(q(file("a.exr")) + " " + q(file("b.exr")) + " --threshold 0");
  EXPECT_EQ(all["maskedPixels"], 64);
  EXPECT_GT(all["maxRelativeError"].get<double>(), 100.0);
  EXPECT_EQ(all["maxErrorPixel"][0], 0);
  EXPECT_EQ(all["maxErrorPixel"][1], 0);
}

TEST_F(CompareCli, WritesHeatmapPng) {
  writeExr(file("a.exr"), pattern(16, 12, 1.02f));
  writeExr(file("b.exr"), pattern(16, 12));
  const ToolRun r = run(q(file("a.exr")) + " " + q(file("b.exr")) + " --heatmap " + q(file("err.png")));
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(file("err.png"), std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8), 0);
  // The heatmap is an image of the same size: comparing it with itself works and reports its size.
  const nlohmann::json j = runJson(q(file("err.png")) + " " + q(file("err.png")));
  EXPECT_EQ(j["width"], 16);
  EXPECT_EQ(j["height"], 12);
  // A heatmap path that is not a PNG is bad input.
  EXPECT_EQ(run(q(file("a.exr")) + " " + q(file("b.exr")) + " --heatmap " + q(file("err.jpg"))).code, 2);
}

TEST_F(CompareCli, MismatchedSizesExit2) {
  writeExr(file("a.exr"), pattern(16, 12));
  writeExr(file("b.exr"), pattern(12, 16));
  const ToolRun r = run(q(file("a.exr")) + " " + q(file("b.exr")));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("size"), std::string::npos) << r.out;
}

TEST_F(CompareCli, MissingOrUnreadableFileExits2) {
  writeExr(file("a.exr"), pattern(4, 4));
  EXPECT_EQ(run(q(file("a.exr")) + " " + q(file("missing.exr"))).code, 2);
  EXPECT_EQ(run(q(file("missing.exr")) + " " + q(file("a.exr"))).code, 2);
  std::ofstream(file("junk.exr")) << "not an image";
  EXPECT_EQ(run(q(file("junk.exr")) + " " + q(file("a.exr"))).code, 2);
}

TEST_F(CompareCli, FlagsAndHelp) {
  const ToolRun help = run("--help");
  EXPECT_EQ(help.code, 0);
  for (const char* flag : {"--threshold", "--heatmap", "--json", "luminance"})
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
  writeExr(file("a.exr"), pattern(4, 4));
  const ToolRun bad = run(q(file("a.exr")) + " " + q(file("a.exr")) + " --no-such-flag");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 1) << bad.out;
  EXPECT_EQ(run(q(file("a.exr"))).code, 2);  // B missing
  EXPECT_EQ(run(q(file("a.exr")) + " " + q(file("a.exr")) + " --threshold -1").code, 2);
  EXPECT_EQ(run(q(file("a.exr")) + " " + q(file("a.exr")) + " --threshold abc").code, 2);
}

}  // namespace
