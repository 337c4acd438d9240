// lightshafts-bench: what a configuration is (a scene preset plus the values of the swept knobs),
// how sweeps are parsed and validated, and how a configuration is applied to a scene.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "lightshafts/scene.h"

namespace lightshafts::bench {

// A knob a user can set to trade speed for accuracy (or a scene size to measure scaling).
struct Knob {
  const char* key;
  const char* values;  // what it accepts, for --help and error messages
  const char* meaning;
};
const std::vector<Knob>& knobs();

using Setting = std::pair<std::string, std::string>;  // key, value (as written)

struct Config {
  std::string preset;
  std::vector<Setting> settings;  // swept keys, in the order of the --sweep flags
  std::string name() const;       // "preset/key:value/key:value" (Google Benchmark family name)
  std::string label() const;      // "key=value key=value" ("defaults" when empty)
};

// What a configuration changes outside the scene.
struct RenderSettings {
  bool halfTarget = false;  // target=rgba16f
  bool trivial = false;     // shader=trivial
  bool count = false;       // shader=count (Renderer::setCrossingCount)
  uint64_t vertexBudgetBytes = 0;  // vertex_budget=MiB (DeviceInfo::vertexBufferBytes; 0 = default)
};

// Parses "key=v1,v2,..." (throws std::invalid_argument naming the key / value).
std::pair<std::string, std::vector<std::string>> parseSweep(const std::string& text);
// Parses "key=v,key=v" for --compare (single values).
std::vector<Setting> parseSettings(const std::string& text);
// Applies one setting (throws std::invalid_argument "--sweep <key>: <reason>").
void apply(const Setting& s, Scene& scene, RenderSettings& rs);
// The cartesian product of the sweeps (first sweep outermost).
std::vector<std::vector<Setting>> product(const std::vector<std::pair<std::string, std::vector<std::string>>>& sweeps);

// Built-in scenes: "default" (the built-in default scene) and the docs/scenes/*.json files,
// embedded at build time.
std::vector<std::string> presetNames();
Scene presetScene(const std::string& name);  // throws std::invalid_argument on an unknown name

}  // namespace lightshafts::bench
