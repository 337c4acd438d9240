// lightshafts-host-example, the host engine in miniature: where its object does not cover, its image
// equals lightshafts-render's for the same scene; behind the object the shafts stop at the object's
// depth (flat water, a wall at a known view depth, against the independent closed form). Run with
// synchronization validation (the host's depth pass, the renderer's passes and the readback).
// docs/embedding.md's integration is the code between the example's [embed-begin]/[embed-end]
// markers, verbatim (so the manual cannot drift from compiled code).
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "closed_form.h"
#include "image_stats.h"
#include "temp_dir_test.h"
#include "tool_run.h"

namespace fs = std::filesystem;

namespace lightshafts::testing {
namespace {

ImageRgb readExr(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw std::runtime_error("cannot open " + p.string());
  const OIIO::ImageSpec& spec = in->spec();
  ImageRgb img(uint32_t(spec.width), uint32_t(spec.height));
  std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) throw std::runtime_error("cannot read " + p.string());
  for (size_t i = 0; i < img.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = px[i * spec.nchannels + c];
  return img;
}

class HostExample : public lightshafts::testing::TempDirTest {
 protected:
};

Scene flatScene() {
  Scene s;
  s.camera.position = {0, 0, -3};
  s.camera.lookAt = {8, 0, -1.5};
  s.camera.width = 96;
  s.camera.height = 64;
  s.sun.zenithDeg = 30;
  s.water.absorption = {0.06, 0.05, 0.04};
  s.water.scattering = {0.04, 0.05, 0.06};
  s.water.g = 0.8;
  s.surface.size = 400;
  s.surface.resolution = 8;
  s.surface.waves.clear();
  return s;
}

TEST_F(HostExample, ShaftsStopAtTheWallAndEqualTheRenderToolElsewhere) {
  const Scene scene = flatScene();
  const fs::path sceneFile = dir_ / "flat.json", host = dir_ / "host.exr", tool = dir_ / "tool.exr";
  std::ofstream(sceneFile) << sceneToJson(scene);
  const double wall = 5.0;
  const ToolRun h = runTool("lightshafts-host-example", "--scene " + sceneFile.string() + " --object wall --wall-depth 5 "
                                                        "--object-colour 0,0,0 --sync-validation -q --out " + host.string());
  ASSERT_EQ(h.code, 0) << h.out;
  const ToolRun t = runTool("lightshafts-render", "--scene " + sceneFile.string() + " -q --out " + tool.string());
  ASSERT_EQ(t.code, 0) << t.out;
  const ImageRgb a = readExr(host), b = readExr(tool);
  ASSERT_EQ(a.width, 96u);
  const uint32_t w = a.width, hgt = a.height;
  // Left half: the wall (black) at view depth 5 m; the ray of pixel (i, j) ends at 5 |d|.
  ImageRgb gotWall(w / 2, hgt), expWall(w / 2, hgt), gotOpen(w / 2, hgt), expOpen(w / 2, hgt);
  double maxOpen = 0;
  for (uint32_t j = 0; j < hgt; ++j)
    for (uint32_t i = 0; i < w; ++i) {
      if (i < w / 2) {
        Scene cut = scene;
        cut.render.maxDistance = wall * rayLengthPerViewDepth(scene, i, j);
        const Rgb e = flatWaterPixel(cut, i, j).total();
        for (int c = 0; c < 3; ++c) gotWall.at(i, j)[c] = a.at(i, j)[c], expWall.at(i, j)[c] = float(e[c]);
      } else {
        for (int c = 0; c < 3; ++c) {
          gotOpen.at(i - w / 2, j)[c] = a.at(i, j)[c];
          expOpen.at(i - w / 2, j)[c] = b.at(i, j)[c];
          maxOpen = std::max(maxOpen, double(std::abs(a.at(i, j)[c] - b.at(i, j)[c])));
        }
      }
    }
  const ErrorStats ws = compareImages(gotWall, expWall, 0.01);
  ASSERT_GT(ws.pixels, size_t(w / 2) * hgt / 2) << ws.describe();
  EXPECT_LE(ws.median, 1e-3) << ws.describe();
  EXPECT_LE(ws.p99, 1e-2) << ws.describe();
  EXPECT_LE(ws.max, 5e-2) << ws.describe();
  // Where nothing covers, the same renderer on the same scene: equal up to float rounding.
  const ErrorStats os = compareImages(gotOpen, expOpen, 0.0);
  EXPECT_LE(os.max, 1e-5) << os.describe();
  // The wall cut away most of the light: compare the left half with the uncut render.
  double sumHost = 0, sumTool = 0;
  for (uint32_t j = 0; j < hgt; ++j)
    for (uint32_t i = 0; i < w / 2; ++i) sumHost += a.at(i, j)[1], sumTool += b.at(i, j)[1];
  EXPECT_LT(sumHost, 0.8 * sumTool);
}

TEST_F(HostExample, BoxInTheDefaultSceneIsValidationClean) {
  const fs::path out = dir_ / "box.exr";
  const ToolRun h = runTool("lightshafts-host-example", "--width 64 --height 48 --resolution 12 --sync-validation -q --out " + out.string());
  ASSERT_EQ(h.code, 0) << h.out;
  const ImageRgb img = readExr(out);
  EXPECT_TRUE(allFinite(img));
  EXPECT_TRUE(allNonNegative(img));
  EXPECT_GT(imageMean(img), 0.0);
}

// The box handed over as an occluder and lit by the irradiance output (the default): over the
// scene's floor (docs/scenes/floor.json), against the same frame with --no-occluder-shadow, its top
// gets brighter (the refracted sun, caustics) and the floor and water in its shadow darker.
TEST_F(HostExample, BoxShadowsTheFloorAndCarriesTheSunlight) {
  const fs::path scene = dataDir().parent_path().parent_path() / "docs" / "scenes" / "floor.json";
  const std::string args = "--scene " + scene.string() + " --width 96 --height 72 --resolution 48 --box 5,0.5,-5,0.8,0.8,0.8 -q ";
  const fs::path lit = dir_ / "lit.exr", plain = dir_ / "plain.exr";
  const ToolRun a = runTool("lightshafts-host-example", args + "--sync-validation --out " + lit.string());
  ASSERT_EQ(a.code, 0) << a.out;
  const ToolRun b = runTool("lightshafts-host-example", args + "--no-occluder-shadow --out " + plain.string());
  ASSERT_EQ(b.code, 0) << b.out;
  const ImageRgb x = readExr(lit), y = readExr(plain);
  ASSERT_TRUE(allFinite(x));
  size_t brighter = 0, darker = 0;
  for (uint32_t j = 0; j < x.height; ++j)
    for (uint32_t i = 0; i < x.width; ++i) {
      const double p = x.at(i, j)[1], q = y.at(i, j)[1];
      if (p > 1.5 * q + 1e-3) ++brighter;
      if (p < 0.7 * q) ++darker;
    }
  std::printf("[ host example ] %zu pixels lit by the sun on the box, %zu darker in its shadow\n", brighter, darker);
  EXPECT_GT(brighter, 30u);  // of the box's top, about 14 x 6 pixels: 59 measured
  EXPECT_GT(darker, 100u);   // its shadow on the floor and in the water
}

TEST_F(HostExample, BadInputExits2) {
  for (const char* args : {"--object sphere", "--wall-depth -1", "--box 1,2,3", "--method reference", "--out x.png", "--box-albedo 2"}) {
    const ToolRun h = runTool("lightshafts-host-example", std::string(args) + " -q");
    EXPECT_EQ(h.code, 2) << args << ": " << h.out;
  }
}

// The manual's integration snippet is the compiled example's, verbatim, and under 60 lines.
TEST(EmbeddingDoc, SnippetIsTheCompiledHostExample) {
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const fs::path src = fs::path(LIGHTSHAFTS_SOURCE_DIR);
  const std::string code = slurp(src / "tools/host_example/main.cpp"), doc = slurp(src / "docs/embedding.md");
  const size_t a = code.find("// [embed-begin]"), b = code.find("// [embed-end]");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  // From the line after the begin marker to the line before the end marker, de-indented by 4.
  std::stringstream lines(code.substr(code.find('\n', a) + 1, code.rfind('\n', b) - code.find('\n', a)));
  std::string snippet, line;
  int n = 0;
  while (std::getline(lines, line)) {
    snippet += (line.size() >= 4 ? line.substr(4) : line) + "\n";
    ++n;
  }
  EXPECT_LT(n, 60);
  EXPECT_NE(doc.find(snippet), std::string::npos) << "docs/embedding.md must contain, verbatim:\n" << snippet;
}

}  // namespace
}  // namespace lightshafts::testing
