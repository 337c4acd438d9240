#include "tool_run.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>

namespace lightshafts::testing {

namespace fs = std::filesystem;

fs::path binDir() {
  const char* bin = std::getenv("LIGHTSHAFTS_BIN_DIR");
  return bin ? fs::path(bin) : fs::read_symlink("/proc/self/exe").parent_path();
}

fs::path dataDir() {
  const char* d = std::getenv("LIGHTSHAFTS_TEST_DATA");
  return d ? fs::path(d) : fs::path(__FILE__).parent_path().parent_path() / "data";
}

ToolRun runTool(const std::string& tool, const std::string& args) { return runCommand((binDir() / tool).string() + " " + args); }

ToolRun runCommand(const std::string& commandLine) {
  const std::string cmd = commandLine + " 2>&1";
  ToolRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string faultLayerEnv(int loseAtSubmit) {
  const char* dir = std::getenv("LIGHTSHAFTS_FAULT_LAYER_DIR");
  if (!dir || !fs::exists(fs::path(dir) / "VkLayer_lightshafts_fault.json")) return {};
  return "VK_LAYER_PATH=" + std::string(dir) + ":/usr/share/vulkan/explicit_layer.d VK_INSTANCE_LAYERS=VK_LAYER_LIGHTSHAFTS_fault " +
         "LIGHTSHAFTS_FAULT_LAYER=device_lost_at_submit=" + std::to_string(loseAtSubmit) + " ";
}

std::string withoutFaultLayerNotice(std::string out) {
  const std::string notice = "[VK_LAYER_LIGHTSHAFTS_fault] simulating VK_ERROR_DEVICE_LOST from this submission on\n";
  for (size_t p; (p = out.find(notice)) != std::string::npos;) out.erase(p, notice.size());
  return out;
}

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace lightshafts::testing
