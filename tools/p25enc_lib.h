// p25enc: encode a scene into an MPEG-4 Part 25 MP4 (or one mesh into a raw SC3DMC .s3d stream).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace p25::tools {

int P25EncMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace p25::tools
