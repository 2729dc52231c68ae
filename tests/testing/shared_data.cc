#include "tests/testing/shared_data.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace p25::testing {
namespace {

bool IsDir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string SourceDir() {
  const char* env = std::getenv("P25_SOURCE_DIR");
  if (env && *env) return env;
  return P25_SOURCE_DIR;
}

}  // namespace

std::string SharedDir() {
  const char* env = std::getenv("P25_SHARED");
  std::string dir = (env && *env) ? std::string(env) : SourceDir() + "/../shared";
  if (!IsDir(dir)) return "";
  char* real = ::realpath(dir.c_str(), nullptr);
  std::string out = real ? real : dir;
  std::free(real);
  return out;
}

std::string SharedPath(const std::string& rel) { return SharedDir() + "/" + rel; }

std::string RepoPath(const std::string& rel) { return SourceDir() + "/" + rel; }

bool UnderCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

std::string TempDir(const std::string& name) {
  const char* tmp = std::getenv("TMPDIR");
  std::string base = (tmp && *tmp) ? tmp : "/tmp";
  std::string dir = base + "/p25-test-" + std::to_string(::getpid()) + "-" + name;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  return dir;
}

}  // namespace p25::testing
