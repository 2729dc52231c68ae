// p25dec: rebuild a scene and write it in any supported format.
//
// Today the input is a scene file (.dae .zae .x3d .xmt .gltf .glb .obj .ply .off), converted through
// the scene model; MP4 input (the Part 25 decode path) arrives with mp4/.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace p25::tools {

// Runs p25dec with `args` (without the program name). Returns the exit code.
int P25DecMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace p25::tools
