// capture/skeleton: 16-joint skeleton tracking from depth (the seed thesis, chapter 4.2, done in
// 3-D). Per frame: the person is segmented (people.h); on a coarse grid of the person's pixels the
// geodesic (shortest on-surface) distance from the body centre finds the extremities (head, hands,
// feet) as successive geodesic maxima; the level sets of the geodesic distance from each
// extremity are cross-sections of the limb ("contour midlines"), whose 3-D centroids pushed back
// along the viewing ray by a part-dependent fraction of the limb radius (the surface is in front
// of the bone) give points on the bone; joints sit at anthropometric arc lengths from the
// extremity. Torso joints follow from the head and the torso below it. Each limb is then an
// articulated chain of capsules fitted to the points from several starts (previous frame,
// heuristic, rest poses), keeping the best-explaining one. Across frames the extremities are
// matched to the previous ones (left/right stay consistent), missing limbs are predicted, and an
// optional one-euro filter smooths the output. docs/capture/skeleton.md describes each step.
//
// Trusted input only (frames from a FrameSource, which validates them).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "base/status.h"
#include "capture/frame.h"
#include "capture/skeleton/people.h"

namespace p25::capture {

inline constexpr int kJointCount = 16;
enum JointId : int {
  kPelvis = 0,
  kLeftHip,
  kLeftKnee,
  kLeftFoot,
  kRightHip,
  kRightKnee,
  kRightFoot,
  kUpperBack,
  kLeftUpperArm,
  kLeftElbow,
  kLeftHand,
  kRightUpperArm,
  kRightElbow,
  kRightHand,
  kNeck,
  kHead,
};
// "Pelvis", ..., "Head" in JointId order (the corpus' gt/joints.json joint_names).
const std::array<const char*, kJointCount>& JointNames();
// Parent of each joint in the 16-joint hierarchy (Pelvis root = -1; UpperBack -> Neck -> Head;
// UpperBack -> upper arms).
const std::array<int, kJointCount>& JointParents();

struct Joints16 {
  std::array<std::array<double, 3>, kJointCount> cam{};  // camera coordinates, metres
  std::array<float, kJointCount> confidence{};           // 1 measured, 0.5 predicted, 0 guessed
  bool person_found = false;
  double timestamp = 0;
  int64_t frame_index = 0;
};

struct SkeletonOptions {
  SkeletonOptions() { people.max_foot_height = 0.6; }  // the tracked person may jump
  PeopleOptions people;
  // Geodesic analysis runs on every grid_step-th pixel of the person (2: 320x240 for Kinect).
  int grid_step = 2;
  // Depth smoothing before geodesics: box of (2 smooth_radius + 1)^2 full-resolution pixels of
  // the person (the Kinect's depth is quantised in steps of 3.2 mm z^2).
  int smooth_radius = 3;
  // Geodesic graph: grid neighbours connect when their measured depths differ by less than
  // geodesic_jump_abs + geodesic_jump_z2 * z^2 (m): about 1.5 Kinect depth steps, so that a limb
  // in front of or beside the torso is not crossed.
  double geodesic_jump_abs = 0.01;
  double geodesic_jump_z2 = 0.004;
  // Extra cost (m) of crossing such a jump.
  double jump_penalty = 0.0;
  // Extremities: at most max_extremities geodesic maxima at least min_extremity_fraction * stature
  // from the centre.
  int max_extremities = 6;
  double min_extremity_fraction = 0.22;
  // Stature: median person height over the first stature_frames frames (m).
  int stature_frames = 15;
  // Half width of a level set (m; at least 0.75 grid spacings) and the corridor around the geodesic
  // that a cross-section may use (m).
  double level_half_width = 0.012;
  double corridor = 0.10;
  // Extremity matching gate (m): an extremity farther than this from every prediction is new.
  double match_gate = 0.45;
  // One-euro filter (Casiez et al. 2012) per joint coordinate; min_cutoff <= 0 turns it off.
  double euro_min_cutoff = 0;  // Hz
  double euro_beta = 1.0;      // 1/m
  double euro_d_cutoff = 1.0;  // Hz
  // Pelvis from the torso below the head (else from the legs' hip estimates).
  bool pelvis_from_torso = true;
  // Articulated capsule fit of the limbs: iterations (0: heuristic joints only), the distance
  // beyond a capsule's surface up to which a point is assigned to it (m), and the fewest points
  // that move a bone.
  int fit_iterations = 3;
  double fit_assign_distance = 0.08;
  double fit_first_assign_distance = 0.10;  // first iteration
  double fit_max_turn_deg = 25;             // largest turn of a bone per iteration
  bool fit_mean_direction = false;          // mean of the points (else principal axis)
  double fit_free_space_penalty = 20;       // score per bone sample off the person
  double fit_hidden_penalty = 10;           // per sample this far behind the person's surface
  double fit_hidden_depth = 0.15;
  // A bone sample closer to another limb's axis than this fraction of their radii' sum
  // collides (costs fit_free_space_penalty).
  double fit_collision_fraction = 1.2;
  int fit_min_points = 8;
};

class SkeletonTracker {
 public:
  explicit SkeletonTracker(SkeletonOptions options);
  // Processes the next frame of a sequence. With no person in the frame the result has
  // person_found = false and the previous joints (confidence 0). kInvalidArgument for a frame
  // that fails Validate() or a size different from the first frame's.
  StatusOr<Joints16> Process(const Frame& frame);
  // The person segmentation of the last processed frame (for diagnostics).
  const PeopleResult& last_people() const { return people_; }
  double stature() const { return stature_; }
  // The extremities of the last frame (camera coordinates) and which one is the head, left hand,
  // right hand, left foot and right foot (-1: none), for diagnostics.
  const std::vector<std::array<double, 3>>& last_extremities() const { return extremities_; }
  const std::array<int, 5>& last_roles() const { return roles_; }
  // Per grid node of the last frame: full-resolution pixel index and geodesic distance from the
  // centre (m; infinity when unreachable).
  const std::vector<std::pair<int32_t, float>>& last_geodesic() const { return geodesic_; }

 private:
  struct Tip {
    std::array<double, 3> p{0, 0, 0};
    std::array<double, 3> vel{0, 0, 0};
    bool valid = false;
  };
  SkeletonOptions opt_;
  std::vector<Plane> planes_;
  bool planes_known_ = false;
  PeopleResult people_;
  std::vector<double> heights_;
  double stature_ = 1.75;
  int frames_ = 0;
  double last_time_ = 0;
  Joints16 last_;
  bool have_last_ = false;
  std::array<Tip, 5> tips_;  // head, left hand, right hand, left foot, right foot
  // One-euro state per joint coordinate.
  std::array<std::array<double, 3>, kJointCount> euro_x_{}, euro_dx_{};
  std::array<std::array<double, 3>, 4> last_end_dir_{};  // feet and hands directions
  bool last_end_valid_ = false;
  int width_ = 0, height_ = 0;
  std::vector<std::array<double, 3>> extremities_;
  std::array<int, 5> roles_{{-1, -1, -1, -1, -1}};
  std::vector<std::pair<int32_t, float>> geodesic_;
};

}  // namespace p25::capture
