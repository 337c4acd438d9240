// Animated shots for lightshafts-render: frame ranges, output patterns, chunks for farm schedulers,
// and the loop that renders a range through one RenderSession (docs/farm.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/cli.h"
#include "lightshafts/scene.h"

namespace lightshafts::tools {

constexpr int64_t kMaxFrameNumber = 9'999'999;

// "A-B[:STEP]" or "A": frames A, A+STEP, ... <= B. Throws SceneError naming --frames.
std::vector<int64_t> parseFrameRange(const std::string& text);

// "I/N", 0 <= I < N: the I-th of N contiguous parts of `frames` (sizes differ by at most one; a part
// may be empty when N exceeds the frame count). Throws SceneError naming --chunk.
struct Chunk {
  uint32_t index = 0, count = 1;
};
Chunk parseChunk(const std::string& text);
std::vector<int64_t> chunkOf(const std::vector<int64_t>& frames, Chunk chunk);

// Every run of '#' becomes the frame number, zero-padded to the run's length ("frame_####.exr", 7
// -> "frame_0007.exr"; a number longer than the run is written whole).
bool hasFramePlaceholder(const std::string& pattern);
std::string expandFramePattern(const std::string& pattern, int64_t frame);

struct ShotOptions {
  std::vector<int64_t> frames;  // this run's frames (after --chunk)
  std::string rangeText, chunkText;
  double fps = 24.0;
  std::string exrPattern, pngPattern;
  // PNG exposure; <= 0: automatic, from the range's first frame (exposureFrame) for the whole shot,
  // so the PNGs do not flicker and every chunk uses the same one.
  double exposure = 0.0;
  int64_t exposureFrame = 0;
  bool skipExisting = false;
};

// Checks the patterns and the folders of every frame's outputs (exist, are writable) and evaluates
// every frame's scene (keyframes) before anything is rendered: on bad input prints one line
// "lightshafts-render: ..." and returns 2, having written nothing. Then renders the frames with one
// renderer, writing each frame atomically; returns 0, or 1 on a render or write failure.
int renderShot(const Scene& scene, const RenderOptions& opt, const ShotOptions& shot);

}  // namespace lightshafts::tools
