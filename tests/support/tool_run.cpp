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

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace lightshafts::testing
