#include "tests/testing/external_tools.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>

namespace p25::testing {

CommandResult RunCommand(const std::string& cmd) {
  CommandResult r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  int st = ::pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

bool HaveCommand(const char* name) {
  const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1 && echo yes";
  return RunCommand(cmd).out == "yes\n";
}

std::string NodeTools() {
  const char* env = std::getenv("P25_NODE_TOOLS");
  return (env && *env) ? env : "/opt/p25-tools";
}

bool PathExists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

size_t CountOccurrences(const std::string& hay, const std::string& needle) {
  size_t n = 0;
  for (size_t pos = hay.find(needle); pos != std::string::npos; pos = hay.find(needle, pos + 1)) ++n;
  return n;
}

}  // namespace p25::testing
