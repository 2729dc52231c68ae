// p25enc: thin main over tools/p25enc_lib.cc.
#include <iostream>

#include "tools/p25enc_lib.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return p25::tools::P25EncMain(args, std::cout, std::cerr);
}
