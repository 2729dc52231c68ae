// p25play: thin main over tools/p25play_lib.cc.
#include <iostream>

#include "tools/p25play_lib.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return p25::tools::P25PlayMain(args, std::cout, std::cerr);
}
