// Running independent command-line tools from tests (mediainfo, ffprobe, node scripts, xmllint).
// A test that needs one calls P25_REQUIRE_TOOL: it skips with a message when the tool is missing,
// and fails instead under CI=true.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "tests/testing/shared_data.h"

namespace p25::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout (callers add 2>&1 to capture stderr too)
};

// Runs `cmd` through /bin/sh (test code only; arguments are test-controlled paths).
CommandResult RunCommand(const std::string& cmd);
bool HaveCommand(const char* name);
// Where the npm validators live ($P25_NODE_TOOLS, default /opt/p25-tools).
std::string NodeTools();
bool PathExists(const std::string& p);
size_t CountOccurrences(const std::string& hay, const std::string& needle);

}  // namespace p25::testing

#define P25_REQUIRE_TOOL(available, what)                                         \
  do {                                                                            \
    if (!(available)) {                                                           \
      if (::p25::testing::UnderCi()) FAIL() << what << " is missing (CI=true)";   \
      GTEST_SKIP() << what << " is not installed; skipping";                      \
    }                                                                             \
  } while (0)
