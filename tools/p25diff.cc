// p25diff: thin main over tools/p25diff_lib.cc.
#include <iostream>

#include "tools/p25diff_lib.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return p25::tools::P25DiffMain(args, std::cout, std::cerr);
}
