// CLI test support: run a built tool as a user would and capture what it prints.
#pragma once

#include <filesystem>
#include <string>

namespace lightshafts::testing {

std::filesystem::path binDir();   // LIGHTSHAFTS_BIN_DIR, else the test binary's directory
std::filesystem::path dataDir();  // LIGHTSHAFTS_TEST_DATA, else tests/data

struct ToolRun {
  int code = -1;    // exit status, -1 if killed by a signal
  std::string out;  // stdout + stderr
};

// Runs `<command line> 2>&1` through the shell.
ToolRun runCommand(const std::string& commandLine);
// Runs `<bin dir>/<tool> <args> 2>&1` through the shell.
ToolRun runTool(const std::string& tool, const std::string& args);

int lineCount(const std::string& s);

// VK_LAYER_LIGHTSHAFTS_fault (tests/fault_layer): the environment assignments that make a command
// lose its device at the N-th queue submission, or "" when LIGHTSHAFTS_FAULT_LAYER_DIR does not
// hold the layer (outside ctest); and a tool's output with the layer's own notice removed (it can
// land in the middle of a progress line).
std::string faultLayerEnv(int loseAtSubmit);
std::string withoutFaultLayerNotice(std::string out);

}  // namespace lightshafts::testing
