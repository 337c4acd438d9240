// lightshafts-paper-plot: draws the conventional method's slab count vs error vs time curve of
// tools/paper_table.sh's table.tsv as a PNG (docs/images/paper-table.png), with OpenImageIO's
// ImageBufAlgo (no plotting package needed).
//
//   lightshafts-paper-plot table.tsv out.png
//
// Left: relative RMSE against the reference vs slabs K; right: median frame time vs K (both
// log-log); the proposed method is the horizontal line in each. Exit codes: 0 ok, 2 bad input.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using OIIO::ImageBuf;
using OIIO::ImageBufAlgo::render_line;
using OIIO::ImageBufAlgo::render_text;

namespace {

struct Row {
  std::string method;
  double slabs = 0, frameMs = 0, rmse = 0;
};

struct Panel {
  int x0, y0, w, h;              // pixel box of the plot area
  double lx0, lx1, ly0, ly1;     // log10 ranges
  int px(double x) const { return x0 + int(std::lround((std::log10(x) - lx0) / (lx1 - lx0) * w)); }
  int py(double y) const { return y0 + h - int(std::lround((std::log10(y) - ly0) / (ly1 - ly0) * h)); }
};

const float kBlack[] = {0, 0, 0, 1}, kGrey[] = {0.8f, 0.8f, 0.8f, 1}, kBlue[] = {0.1f, 0.3f, 0.9f, 1},
            kRed[] = {0.85f, 0.15f, 0.1f, 1};

// OpenImageIO finds no font of its own on Debian; DejaVu (fonts-dejavu-core) is used when present.
std::string gFont;
bool gTextFailed = false;

void text(ImageBuf& img, int x, int y, const std::string& s, int size = 15) {
  if (!render_text(img, x, y, s, size, gFont, kBlack)) gTextFailed = true;
}

void thickLine(ImageBuf& img, int xa, int ya, int xb, int yb, const float (&col)[4]) {
  const OIIO::cspan<float> c(col, 4);
  for (int d = -1; d <= 1; ++d) {
    render_line(img, xa, ya + d, xb, yb + d, c);
    render_line(img, xa + d, ya, xb + d, yb, c);
  }
}

std::string number(double v) {
  char b[32];
  if (v >= 1000) std::snprintf(b, sizeof b, "%.0f", v);
  else if (v >= 1) std::snprintf(b, sizeof b, "%g", v);
  else std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

void drawPanel(ImageBuf& img, const Panel& p, const std::vector<Row>& conv, const Row& prop, bool error,
               const std::string& title) {
  // axes, decade grid lines and labels
  for (int e = int(std::floor(p.ly0)); e <= int(std::ceil(p.ly1)); ++e) {
    const double y = std::pow(10.0, e);
    if (std::log10(y) < p.ly0 - 1e-9 || std::log10(y) > p.ly1 + 1e-9) continue;
    render_line(img, p.x0, p.py(y), p.x0 + p.w, p.py(y), kGrey);
    text(img, p.x0 - 58, p.py(y) + 5, number(y));
  }
  for (const Row& r : conv) {
    render_line(img, p.px(r.slabs), p.y0, p.px(r.slabs), p.y0 + p.h, kGrey);
    text(img, p.px(r.slabs) - 8, p.y0 + p.h + 20, number(r.slabs));
  }
  render_line(img, p.x0, p.y0 + p.h, p.x0 + p.w, p.y0 + p.h, kBlack);
  render_line(img, p.x0, p.y0, p.x0, p.y0 + p.h, kBlack);
  text(img, p.x0 + p.w / 2 - 60, p.y0 + p.h + 42, "slabs K (conventional)");
  text(img, p.x0, p.y0 - 12, title, 17);
  // proposed: horizontal line
  const double pv = error ? prop.rmse : prop.frameMs;
  thickLine(img, p.x0, p.py(pv), p.x0 + p.w, p.py(pv), kRed);
  text(img, p.x0 + 6, p.py(pv) - 6, "proposed " + number(pv), 14);
  // conventional: polyline with markers
  for (size_t i = 0; i < conv.size(); ++i) {
    const double v = error ? conv[i].rmse : conv[i].frameMs;
    const int x = p.px(conv[i].slabs), y = p.py(v);
    if (i > 0) {
      const double u = error ? conv[i - 1].rmse : conv[i - 1].frameMs;
      thickLine(img, p.px(conv[i - 1].slabs), p.py(u), x, y, kBlue);
    }
    OIIO::ImageBufAlgo::render_box(img, x - 3, y - 3, x + 3, y + 3, kBlue, true);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: lightshafts-paper-plot table.tsv out.png\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "lightshafts-paper-plot: cannot read %s\n", argv[1]);
    return 2;
  }
  std::vector<Row> conv;
  Row prop;
  bool haveProp = false;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string f[9];
    for (auto& x : f) std::getline(ls, x, '\t');
    Row r;
    r.method = f[0];
    try {
      r.slabs = std::stod(f[1]);
      r.frameMs = std::stod(f[2]);
      r.rmse = std::stod(f[7]);
    } catch (const std::exception&) {
      std::fprintf(stderr, "lightshafts-paper-plot: malformed row: %s\n", line.c_str());
      return 2;
    }
    if (r.method == "proposed") {
      prop = r;
      haveProp = true;
    } else if (r.method == "conventional") {
      conv.push_back(r);
    }
  }
  if (!haveProp || conv.empty() || prop.rmse <= 0 || prop.frameMs <= 0) {
    std::fprintf(stderr, "lightshafts-paper-plot: need a proposed row and conventional rows with positive values\n");
    return 2;
  }
  std::sort(conv.begin(), conv.end(), [](const Row& a, const Row& b) { return a.slabs < b.slabs; });
  auto range = [&](bool error) {
    double lo = error ? prop.rmse : prop.frameMs, hi = lo;
    for (const Row& r : conv) {
      const double v = error ? r.rmse : r.frameMs;
      if (!(v > 0)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    return std::pair<double, double>{std::floor(std::log10(lo)), std::ceil(std::log10(hi))};
  };
  for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"})
    if (std::ifstream(f)) gFont = f;
  const int W = 1000, H = 460;
  ImageBuf img(OIIO::ImageSpec(W, H, 4, OIIO::TypeDesc::UINT8));
  const float white[] = {1, 1, 1, 1};
  OIIO::ImageBufAlgo::fill(img, white);
  const double kx0 = std::log10(conv.front().slabs) - 0.15, kx1 = std::log10(conv.back().slabs) + 0.15;
  auto [e0, e1] = range(true);
  auto [t0, t1] = range(false);
  drawPanel(img, Panel{80, 50, 380, 330, kx0, kx1, e0, e1}, conv, prop, true, "relative RMSE vs reference");
  drawPanel(img, Panel{580, 50, 380, 330, kx0, kx1, t0, t1}, conv, prop, false, "median frame time [ms]");
  if (gTextFailed) std::fprintf(stderr, "lightshafts-paper-plot: warning: no font found, labels missing\n");
  if (!img.write(argv[2])) {
    std::fprintf(stderr, "lightshafts-paper-plot: cannot write %s: %s\n", argv[2], img.geterror().c_str());
    return 2;
  }
  return 0;
}
