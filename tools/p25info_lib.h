// p25info: what a scene holds and how it splits into elementary streams.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace p25::tools {

// Runs p25info with `args` (without the program name). Data goes to `out`, diagnostics to `err`.
// Returns an exit code (0 ok, 1 usage, 2 input error).
int P25InfoMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace p25::tools
