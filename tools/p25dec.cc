// p25dec: thin main over tools/p25dec_lib.cc.
#include <iostream>

#include "tools/p25dec_lib.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return p25::tools::P25DecMain(args, std::cout, std::cerr);
}
