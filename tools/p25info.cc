// p25info: thin main over tools/p25info_lib.cc.
#include <iostream>

#include "tools/p25info_lib.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return p25::tools::P25InfoMain(args, std::cout, std::cerr);
}
