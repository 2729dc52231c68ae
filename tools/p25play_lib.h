// p25play: render a scene or an MPEG-4 Part 25 MP4, headless to PNG or in a window.
//
//   p25play IN --output FRAME.png [--time T | --frame N] [--frames A:B] [--size WxH]
//           [--camera ex,ey,ez,tx,ty,tz[,ux,uy,uz]] [--animation K] [--silhouette]
//   p25play IN                       (a window; see player/viewer.h for the controls)
// IN is an .mp4 (rebuilt from its streams, part25::DecodeSceneFile) or any plain scene file.
// Headless rendering uses EGL surfaceless (no display needed); --frames A:B writes
// FRAME_0000.png ... one file per frame N in [A, B], named by N.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace p25::tools {

// Runs p25play with `args` (without the program name). Returns the exit code (cli_common.h):
// 1 usage error, 2 unreadable or damaged input or no GL context.
int P25PlayMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace p25::tools
