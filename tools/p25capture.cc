// p25capture: thin main over tools/p25capture_lib.cc.
#include <iostream>

#include "tools/p25capture_lib.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return p25::tools::P25CaptureMain(args, std::cout, std::cerr);
}
