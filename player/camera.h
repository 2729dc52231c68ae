// p25 player: the camera. Right-handed, Y up, as OpenGL and glTF: the default camera looks down
// -Z from the +Z side of the scene: target = centre of the bounding box, eye = target +
// (0, 0, d), up = +Y, with d chosen so the box's bounding sphere (radius r = half the diagonal)
// fits the 45 degree vertical field of view (and the horizontal one when the image is taller
// than wide): d = r / sin(fov / 2). Near and far planes: max(d - 1.5 r, d / 1000) and d + 1.5 r
// (fixed for a camera, so every frame of an animation uses the same depth mapping).
// An explicit camera is "eye_x,eye_y,eye_z,target_x,target_y,target_z[,up_x,up_y,up_z]"
// (p25play --camera); its near/far planes come from the scene box the same way.
#pragma once

#include <array>
#include <string>

#include "base/status.h"
#include "player/render_scene.h"

namespace p25::player {

inline constexpr double kDefaultFovYDegrees = 45.0;

struct Camera {
  std::array<double, 3> eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
  double fov_y_degrees = kDefaultFovYDegrees;
  double znear = 0.01, zfar = 100;
};

// The default camera for `box` at `aspect` = width / height (an empty box frames the unit cube).
Camera FrameBox(const Box& box, double aspect);
// Sets znear/zfar of `cam` so that `box` lies between the planes (see above).
void FitDepthRange(const Box& box, Camera* cam);
// Parses the --camera value (6 or 9 finite numbers); kInvalidArgument naming the problem.
StatusOr<Camera> ParseCamera(const std::string& text);

// Column-major view and projection matrices (OpenGL conventions).
Mat4 ViewMatrix(const Camera& cam);
Mat4 ProjectionMatrix(const Camera& cam, double aspect);

}  // namespace p25::player
