// p25capture: RGB-D capture (capture/) from a Kinect (OpenNI2, live or .oni), a recorded frame
// folder or PCL clouds to a textured face mesh (any writer format, or straight to an MPEG-4 Part
// 25 MP4 through p25enc's path) and 16-joint motion (BVH, a BBA stream, an MP4 with it, and the
// joints as JSON), with recording and preview images.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace p25::tools {

int P25CaptureMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace p25::tools
