// p25diff: surface distance between two meshes or scenes (RMS, mean, Hausdorff; one-sided and
// symmetric; absolute and relative to the first mesh's bounding-box diagonal), like MESH/Metro.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace p25::tools {

int P25DiffMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace p25::tools
