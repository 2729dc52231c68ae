// p25 scene: evaluating an animation sampler at a time -- the one evaluator the player (pose.cc)
// and the BBA encoder's scene conversion (bba/scene_motion.cc) share, so that what p25 plays and
// what it compresses cannot drift apart.
//
// Keys are held before the first and after the last key time. Between keys: STEP holds the
// earlier key, LINEAR interpolates per component, glTF CUBICSPLINE (output laid out as in-tangent,
// value, out-tangent per key) evaluates the Hermite spline of glTF 2.0 Appendix C. Per-key
// interpolation (COLLADA INTERPOLATION) picks the mode of the interval's first key; COLLADA
// bezier/hermite tangents are not evaluated (those intervals are linear).
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "scene/scene.h"

namespace p25::scene {

enum class SampleMode {
  kComponents,             // every component on its own
  kQuaternion,             // 4 components x, y, z, w: shortest-arc slerp (normalized result)
  kQuaternionAsAxisAngle,  // keys x, y, z, w as kQuaternion (how the X3D reader stores an
                           // OrientationInterpolator's keys), the result as axis x, y, z, angle
                           // (for a kX3dTransform op's rotation field)
};

// Checks what SampleAnimation relies on: 1..16 output components, one value (or, for cubic
// splines, three) per key and component, per-key interpolation of the key count, finite ascending
// key times, finite values. `what` names the sampler in the message.
Status ValidateSampler(const AnimationSampler& sampler, const std::string& what);

// The value of `sampler` at time `t` in *out (output_components values). Precondition: the sampler
// passed ValidateSampler. The quaternion modes need 4 components (otherwise the components are
// interpolated on their own).
void SampleAnimation(const AnimationSampler& sampler, double t, SampleMode mode,
                     std::vector<double>* out);

}  // namespace p25::scene
