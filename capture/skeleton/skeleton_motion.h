// capture/skeleton: tracked joints -> a BVH-style motion (bba::Motion, written by bba::WriteBvh
// and bba::EncodeBba) and the joints' JSON file (--joints OUT.json).
//
// The 16-joint hierarchy is JointParents() (Pelvis root). Coordinates: the camera's (x right,
// y down, z forward) turned half a turn about x into BVH's y-up frame (x, -y, -z), so a person
// facing the camera faces +z; BVH units are metres * MotionOptions::units_per_metre.
// The tracked joints need not form a rigid skeleton (the torso's three-child joints bend), so
// RigidifyJoints first gives each frame the constant-length skeleton closest to it; the motion's
// forward kinematics reproduces those positions exactly (to rounding).
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "bba/motion.h"
#include "capture/skeleton/skeleton_tracker.h"

namespace p25::capture {

struct MotionOptions {
  double units_per_metre = 100;  // BVH units per metre (100: centimetres)
  // Seconds per frame; 0 = the median timestamp step of the frames (1/30 s when unknown).
  double frame_time = 0;
};

// The same frames with constant bone lengths (each bone's median over the sequence) and, at
// joints with several children (Pelvis, UpperBack), the children's offsets fixed in the joint's
// frame (least-squares rotation per frame). Single-child bones keep their tracked direction.
// kInvalidArgument for an empty sequence or non-finite coordinates.
StatusOr<std::vector<Joints16>> RigidifyJoints(const std::vector<Joints16>& frames);

// The motion: rest offsets from the median bone lengths, Pelvis with Xposition Yposition
// Zposition, every joint with Zrotation Xrotation Yrotation (continuous Euler branches).
// WorldPositions(m, f) equals RigidifyJoints(frames)[f] in BVH coordinates.
StatusOr<bba::Motion> BuildMotion(const std::vector<Joints16>& frames,
                                  const MotionOptions& options);

// Camera coordinates (m) <-> BVH world coordinates (units).
bba::Vec3 CameraToBvh(const std::array<double, 3>& p, double units_per_metre);
std::array<double, 3> BvhToCamera(const bba::Vec3& p, double units_per_metre);

// The joints file: {"joint_names": [...16], "units": "metre", "frame": "camera ...",
// "frames": [{"index", "timestamp", "person_found", "joints_cam": [[x,y,z] x16],
// "confidence": [16]}]} (the layout of the corpus' gt/joints.json `frames[i].joints_cam`).
std::string JointsToJson(const std::vector<Joints16>& frames);
// Writes JointsToJson atomically; kIo on failure.
Status WriteJointsJson(const std::string& path, const std::vector<Joints16>& frames);

}  // namespace p25::capture
