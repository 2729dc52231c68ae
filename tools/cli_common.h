// Shared pieces of the p25 command-line tools: exit codes, version string.
#pragma once

namespace p25::tools {

// Exit codes (STYLE.md §7).
constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;
constexpr int kExitError = 2;
constexpr int kExitMismatch = 3;

constexpr const char* kVersion = "p25 0.1.0";

}  // namespace p25::tools
