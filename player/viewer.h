// p25 player: the interactive window (GLFW). Controls:
//   left drag: orbit around the target      right or middle drag: pan
//   wheel: zoom (distance to the target)    R: reset to the start camera   F: frame the scene
//   Space: play / pause                     Left / Right arrow: one frame back / forward
//   S: screenshot (p25play_shot_NNNN.png in the working directory)        Esc or Q: quit
// Once a second a stats line goes to `out`: "fps 59.9 | 12345 triangles | t 1.250 s | decode
// 12.3 ms" (the load time, for an MP4 the description and stream decode times).
#pragma once

#include <ostream>
#include <string>

#include "base/status.h"
#include "player/camera.h"
#include "player/gl_context.h"
#include "player/pose.h"
#include "player/render_scene.h"
#include "player/renderer.h"

namespace p25::player {

struct ViewerInput {
  const scene::Scene* scene = nullptr;
  const RenderScene* render_scene = nullptr;
  Renderer* renderer = nullptr;
  Camera home;  // the start camera (R)
  PoseOptions pose;
  TimeRange range;  // animation time span; playback loops over it
  double fps = 30;  // animation frame rate (arrow keys step 1 / fps)
  double start_time = 0;
  std::string decode_stats;   // appended to the stats line
  int exit_after_frames = 0;  // > 0: close after this many frames (tests under Xvfb)
};

// Runs the event loop until the window closes. Errors: a pose that cannot be evaluated.
Status RunViewer(WindowContext* window, const ViewerInput& in, std::ostream& out);

}  // namespace p25::player
