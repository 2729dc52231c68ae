// Skeletal animation through MPEG-4 Part 25 files: a scene's joint animations -> one BBA stream
// in an AFX 0x07 track -> the animation rebuilt on the scene's joints (part25/motion_streams.h,
// docs/binding.md "Animations"), and the retargeting of the CMU clip onto avatars (COLLADA
// stormtrooper and a glTF figure) that p25enc --motion --avatar --bone-map performs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "base/file_io.h"
#include "bba/bba_encoder.h"
#include "bba/bvh_reader.h"
#include "bba/bvh_writer.h"
#include "bba/motion.h"
#include "bba/retarget.h"
#include "bba/scene_motion.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/motion_streams.h"
#include "part25/scene_codec.h"
#include "tests/testing/part25_files.h"
#include "tests/testing/shared_data.h"
#include "tools/p25dec_lib.h"
#include "tools/p25diff_lib.h"
#include "tools/p25enc_lib.h"

namespace p25 {
namespace {

using bba::Mat4;
using bba::Motion;
using bba::Vec3;

StatusOr<scene::Scene> ThroughMp4(const scene::Scene& in, part25::SceneDecodeReport* rep,
                                  mp4::Part25File* file_out = nullptr) {
  part25::SceneEncodeSettings ss;
  ss.animations = part25::SceneEncodeSettings::Animations::kBba;
  ss.description = scene::SourceFormat::kCollada;
  P25_ASSIGN_OR_RETURN(mp4::Part25File file, part25::EncodeScene(in, ss));
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, mp4::WritePart25File(file));
  P25_ASSIGN_OR_RETURN(mp4::Part25File back, mp4::ReadPart25File(bytes.data(), bytes.size(), {}));
  if (file_out) *file_out = back;
  return part25::DecodeScene(back, {}, rep);
}

// Position of every node below the skeleton's root joints, in the space of the roots' parent
// (the armature), with the joints posed by `m` (joint j on node joint_nodes[j]) at frame f.
std::vector<Vec3> PosedNodePositions(const scene::Scene& s, const Motion* m, size_t f,
                                     const std::vector<int>& joint_nodes) {
  std::vector<Mat4> local(s.nodes.size());
  for (size_t i = 0; i < s.nodes.size(); ++i)
    local[i] = scene::ComposeTransform(s.nodes[i].transforms);
  {
    for (size_t j = 0; j < joint_nodes.size(); ++j) {
      local[static_cast<size_t>(joint_nodes[j])] =
          bba::LocalMatrix(m->skeleton, static_cast<int>(j), m->Frame(f));
    }
  }
  std::vector<Vec3> out(s.nodes.size(), Vec3{0, 0, 0});
  std::vector<bool> done(s.nodes.size(), false);
  std::vector<std::pair<int, Mat4>> stack;
  for (size_t j = 0; j < joint_nodes.size(); ++j) {
    if (m->skeleton.joints[j].parent < 0) stack.push_back({joint_nodes[j], scene::IdentityMat4()});
  }
  while (!stack.empty()) {
    auto [n, parent] = stack.back();
    stack.pop_back();
    if (done[static_cast<size_t>(n)]) continue;
    done[static_cast<size_t>(n)] = true;
    const Mat4 g = bba::MatMul(parent, local[static_cast<size_t>(n)]);
    out[static_cast<size_t>(n)] = bba::MatGetTranslation(g);
    for (const scene::ChildRef& c : s.nodes[static_cast<size_t>(n)].children)
      stack.push_back({c.node, g});
  }
  return out;
}

double Distance(const Vec3& a, const Vec3& b) { return bba::Norm(bba::Sub(a, b)); }

// The BBA stream of a decoded file's track list.
const mp4::ElementaryStream* BbaTrack(const mp4::Part25File& f) {
  for (const mp4::ElementaryStream& es : f.streams) {
    if (es.object_type_indication == mp4::kOtiAfx && !es.decoder_specific_info.empty() &&
        es.decoder_specific_info[0] == mp4::kAfxBba) {
      return &es;
    }
  }
  return nullptr;
}

TEST(Part25Motion, BvhClipComesBackWithinTheToleranceAndTheTrackIsTimed) {
  P25_REQUIRE_SHARED();
  auto src = bba::ReadBvhFile(testing::SharedPath("corpus/bvh/cmu/01_01.bvh"), {});
  ASSERT_TRUE(src.ok()) << src.status().ToString();
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  auto placed = bba::AddMotionToScene(*src, "01_01", &s);
  ASSERT_TRUE(placed.ok()) << placed.status().ToString();
  part25::SceneDecodeReport rep;
  mp4::Part25File file;
  auto back = ThroughMp4(s, &rep, &file);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  // One AFX 0x07 track: one sync sample per 120-frame segment, durations summing to the clip.
  const mp4::ElementaryStream* es = BbaTrack(file);
  ASSERT_NE(es, nullptr);
  EXPECT_EQ(es->samples.size(), (src->frame_count + 119) / 120);
  uint64_t duration = 0;
  for (const mp4::Sample& smp : es->samples) {
    EXPECT_TRUE(smp.sync);
    duration += smp.duration;
  }
  EXPECT_NEAR(static_cast<double>(duration) / es->timescale,
              static_cast<double>(src->frame_count) * src->frame_time, 2e-3);
  // The description holds a reference, not the keys; the decoder rebuilt one animation.
  ASSERT_EQ(back->animations.size(), 1u);
  EXPECT_TRUE(back->animations[0].stream_url.empty());
  ASSERT_EQ(rep.motions.size(), 1u);
  const Motion& m = rep.motions[0].motion;
  ASSERT_EQ(m.frame_count, src->frame_count);
  ASSERT_EQ(m.skeleton.size(), src->skeleton.size());
  // Every joint's world position on every frame within the encoder's tolerance (skeleton size
  // / 2200), plus float slack for the scene model's float keys.
  const double tol = bba::SkeletonSize(src->skeleton) / 2200 * 1.02;
  double worst = 0;
  for (size_t f = 0; f < src->frame_count; ++f) {
    const std::vector<Vec3> a = bba::WorldPositions(*src, f), b = bba::WorldPositions(m, f);
    for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, Distance(a[j], b[j]));
  }
  EXPECT_LE(worst, tol);
  // The scene animation the decoder built poses the scene's joint nodes the same way.
  bba::SceneMotionOptions o;
  o.frame_time = m.frame_time;
  auto sampled = bba::MotionFromScene(*back, o);
  ASSERT_TRUE(sampled.ok()) << sampled.status().ToString();
  ASSERT_EQ(sampled->frame_count, m.frame_count);
  double scene_worst = 0;
  for (size_t f = 0; f < m.frame_count; f += 7) {
    const std::vector<Vec3> a = bba::WorldPositions(m, f), b = bba::WorldPositions(*sampled, f);
    for (size_t j = 0; j < a.size(); ++j) scene_worst = std::max(scene_worst, Distance(a[j], b[j]));
  }
  EXPECT_LE(scene_worst, 1e-2 * tol);  // float key times and values only
}

// The CMU clip onto the stormtrooper's Mixamo rig through the bundled bone map.
struct Retargeted {
  scene::Scene avatar;
  Motion source, moved;
  std::vector<int> joint_nodes;
  bba::BoneMap map;
};

StatusOr<Retargeted> RetargetOnto(scene::Scene avatar) {
  Retargeted r;
  r.avatar = std::move(avatar);
  P25_ASSIGN_OR_RETURN(r.source,
                       bba::ReadBvhFile(testing::SharedPath("corpus/bvh/cmu/01_01.bvh"), {}));
  bba::SceneMotionOptions rest;
  rest.animation = -1;
  P25_ASSIGN_OR_RETURN(Motion target, bba::MotionFromScene(r.avatar, rest, &r.joint_nodes));
  std::vector<uint8_t> map;
  P25_RETURN_IF_ERROR(
      ReadFileBytes(testing::RepoPath("examples/bonemaps/cmu_to_mixamo.map"), 1 << 20, &map));
  P25_ASSIGN_OR_RETURN(r.map, bba::ParseBoneMap(map.data(), map.size(), "cmu_to_mixamo.map"));
  P25_ASSIGN_OR_RETURN(r.moved, bba::Retarget(r.source, target.skeleton, r.map, target.Frame(0)));
  return r;
}

// Mean world direction from joint j to its children (the bone's direction).
Vec3 BoneDirection(const std::vector<Vec3>& pos, const std::vector<std::vector<int>>& children,
                   int j) {
  Vec3 d{0, 0, 0};
  for (int c : children[static_cast<size_t>(j)])
    d = bba::Add(d, bba::Sub(pos[static_cast<size_t>(c)], pos[static_cast<size_t>(j)]));
  return d;
}

double AngleDeg(const Vec3& a, const Vec3& b) {
  const double c = bba::Dot(a, b) / (bba::Norm(a) * bba::Norm(b));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
}

// Mapped bones point where the source bones point, on every 10th frame; returns the worst angle.
double WorstMappedAngle(const Retargeted& r, const Motion& moved) {
  const auto sc = r.source.skeleton.Children(), tc = moved.skeleton.Children();
  double worst = 0;
  for (size_t f = 0; f < r.source.frame_count; f += 10) {
    const std::vector<Vec3> ps = bba::WorldPositions(r.source, f),
                            pt = bba::WorldPositions(moved, f);
    for (const bba::BoneMap::Entry& e : r.map.entries) {
      const int sj = r.source.skeleton.Find(e.source);
      for (const std::string& t : e.targets) {
        const int tj = moved.skeleton.Find(t);
        const Vec3 ds = BoneDirection(ps, sc, sj), dt = BoneDirection(pt, tc, tj);
        if (bba::Norm(ds) < 1e-6 || bba::Norm(dt) < 1e-6) continue;
        worst = std::max(worst, AngleDeg(ds, dt));
      }
    }
  }
  return worst;
}

TEST(Part25Motion, CmuClipOntoTheStormtrooperFollowsTheSourceBones) {
  P25_REQUIRE_SHARED();
  auto avatar = parsers::ReadScene(
      testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae"), {}, nullptr);
  ASSERT_TRUE(avatar.ok()) << avatar.status().ToString();
  auto r = RetargetOnto(std::move(avatar).value());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->moved.frame_count, r->source.frame_count);
  // Mapped bones follow the source's rotations: same world direction (exact up to rounding).
  EXPECT_LT(WorstMappedAngle(*r, r->moved), 0.05);
  // The clip's first frame is close to CMU's T-pose-like start, the rig's bind pose is a T-pose:
  // an unmapped bone (Spine2, between mapped Spine1 and Neck) keeps its bind local rotation.
  const int spine2 = r->moved.skeleton.Find("mixamorig:Spine2");
  ASSERT_GE(spine2, 0);
  bba::SceneMotionOptions rest;
  rest.animation = -1;
  auto bind = bba::MotionFromScene(r->avatar, rest);
  ASSERT_TRUE(bind.ok());
  for (size_t f = 0; f < r->moved.frame_count; f += 500) {
    const bba::Quat a = bba::LocalRotation(r->moved.skeleton, spine2, r->moved.Frame(f));
    const bba::Quat b = bba::LocalRotation(bind->skeleton, spine2, bind->Frame(0));
    EXPECT_GT(std::fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z), 1 - 1e-9) << "frame " << f;
  }

  // Through the MP4: the avatar with the motion as its animation, one BBA stream; the decoded
  // scene poses every joint within the BBA tolerance of the retargeted motion.
  auto anim =
      bba::AnimationFromMotion(r->moved, r->joint_nodes, bba::AnimationStyle::kMatrix, &r->avatar);
  ASSERT_TRUE(anim.ok()) << anim.status().ToString();
  r->avatar.animations = {std::move(anim).value()};
  part25::SceneDecodeReport rep;
  auto back = ThroughMp4(r->avatar, &rep);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(rep.motions.size(), 1u);
  const Motion& m = rep.motions[0].motion;
  ASSERT_EQ(m.frame_count, r->moved.frame_count);
  EXPECT_LT(WorstMappedAngle(*r, m), 1.0);
  const double tol = bba::SkeletonSize(r->moved.skeleton) / 2200 * 1.02;
  double worst = 0;
  for (size_t f = 0; f < m.frame_count; f += 11) {
    const std::vector<Vec3> a = PosedNodePositions(r->avatar, &r->moved, f, r->joint_nodes);
    const std::vector<Vec3> b = PosedNodePositions(*back, &m, f, rep.motions[0].joint_nodes);
    for (int n : r->joint_nodes)
      worst = std::max(worst, Distance(a[static_cast<size_t>(n)], b[static_cast<size_t>(n)]));
  }
  EXPECT_LE(worst, tol);
  // The skin is still bound to the same joints.
  ASSERT_EQ(back->skins.size(), 1u);
  EXPECT_EQ(back->skins[0].joints.size(), r->avatar.skins[0].joints.size());
}

TEST(Part25Motion, CmuClipOntoAGltfFigure) {
  P25_REQUIRE_SHARED();
  // The glTF figure: the stormtrooper's rig and skin written as glTF 2.0 by p25's writer and
  // read back (the corpus's glTF skins have 2 joints; this one has 65 and a T-pose bind).
  auto dae = parsers::ReadScene(
      testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae"), {}, nullptr);
  ASSERT_TRUE(dae.ok());
  const std::string glb = testing::TempDir("part25_motion_gltf") + "/figure.glb";
  ASSERT_TRUE(parsers::WriteScene(*dae, glb, {}).ok());
  auto figure = parsers::ReadScene(glb, {}, nullptr);
  ASSERT_TRUE(figure.ok()) << figure.status().ToString();
  ASSERT_EQ(figure->skins.size(), 1u);
  auto r = RetargetOnto(std::move(figure).value());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(WorstMappedAngle(*r, r->moved), 0.05);
  // glTF animates TRS: the motion as translation/rotation channels, written and read back.
  auto anim =
      bba::AnimationFromMotion(r->moved, r->joint_nodes, bba::AnimationStyle::kTrs, &r->avatar);
  ASSERT_TRUE(anim.ok()) << anim.status().ToString();
  r->avatar.animations = {std::move(anim).value()};
  const std::string out = testing::TempDir("part25_motion_gltf") + "/moved.glb";
  ASSERT_TRUE(parsers::WriteScene(r->avatar, out, {}).ok());
  auto again = parsers::ReadScene(out, {}, nullptr);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  bba::SceneMotionOptions o;
  o.frame_time = r->moved.frame_time;
  auto sampled = bba::MotionFromScene(*again, o);
  ASSERT_TRUE(sampled.ok()) << sampled.status().ToString();
  ASSERT_EQ(sampled->frame_count, r->moved.frame_count);
  EXPECT_LT(WorstMappedAngle(*r, *sampled), 0.05);
}

TEST(Part25Motion, ToolsEncodeAvatarAndMotionAndExportBvh) {
  P25_REQUIRE_SHARED();
  const std::string dir = testing::TempDir("part25_motion_tools");
  std::ostringstream out, err;
  const std::string clip = testing::SharedPath("corpus/bvh/cmu/01_01.bvh");
  int rc = tools::P25EncMain(
      {"--motion", clip, "--avatar",
       testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae"), "--bone-map",
       testing::RepoPath("examples/bonemaps/cmu_to_mixamo.map"), "-o", dir + "/st.mp4", "-v"},
      out, err);
  ASSERT_EQ(rc, 0) << err.str();
  EXPECT_NE(out.str().find("bba"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("65 joint animations of the avatar replaced"), std::string::npos);
  rc = tools::P25DecMain({"-i", dir + "/st.mp4", "-o", dir + "/st.bvh", "-o", dir + "/st.glb"}, out,
                         err);
  ASSERT_EQ(rc, 0) << err.str();
  auto bvh = bba::ReadBvhFile(dir + "/st.bvh", {});
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  EXPECT_EQ(bvh->skeleton.size(), 65u);
  EXPECT_EQ(bvh->frame_count, 2752u);
  // The exported BVH is the stream's motion: re-decoding the MP4 gives the same values.
  part25::SceneDecodeReport rep;
  auto dec = part25::DecodeSceneFile(dir + "/st.mp4", {}, &rep);
  ASSERT_TRUE(dec.ok());
  ASSERT_EQ(rep.motions.size(), 1u);
  EXPECT_EQ(bvh->values, rep.motions[0].motion.values);
  // The glTF export animates the joints with TRS channels (glTF cannot animate matrices).
  auto glb = parsers::ReadScene(dir + "/st.glb", {}, nullptr);
  ASSERT_TRUE(glb.ok()) << glb.status().ToString();
  ASSERT_EQ(glb->animations.size(), 1u);
  size_t rotations = 0;
  for (const auto& ch : glb->animations[0].channels) rotations += ch.target_path == "rotation";
  EXPECT_EQ(rotations, 65u);

  // A BVH alone goes in as its skeleton and one BBA stream, and comes back as BVH.
  rc = tools::P25EncMain({"-i", clip, "-o", dir + "/cmu.mp4", "-q"}, out, err);
  ASSERT_EQ(rc, 0) << err.str();
  rc = tools::P25DecMain({"-i", dir + "/cmu.mp4", "-o", dir + "/cmu.bvh", "-q"}, out, err);
  ASSERT_EQ(rc, 0) << err.str();
  auto cmu = bba::ReadBvhFile(dir + "/cmu.bvh", {});
  auto src = bba::ReadBvhFile(clip, {});
  ASSERT_TRUE(cmu.ok() && src.ok());
  ASSERT_EQ(cmu->frame_count, src->frame_count);
  const double tol = bba::SkeletonSize(src->skeleton) / 2200 * 1.02;
  double worst = 0;
  for (size_t f = 0; f < src->frame_count; ++f) {
    const auto a = bba::WorldPositions(*src, f), b = bba::WorldPositions(*cmu, f);
    for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, Distance(a[j], b[j]));
  }
  EXPECT_LE(worst, tol);
  // The BVH's own motion is coded (its channel layout, no resampling through the scene): the
  // track's bytes are exactly the BBA encoder's output for the clip.
  {
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(ReadFileBytes(dir + "/cmu.mp4", 1 << 26, &bytes).ok());
    auto file = mp4::ReadPart25File(bytes.data(), bytes.size(), {});
    ASSERT_TRUE(file.ok());
    const mp4::ElementaryStream* es = BbaTrack(*file);
    ASSERT_NE(es, nullptr);
    auto stream = part25::BbaStreamBytes(*es, {});
    auto direct = bba::EncodeBba(*src, {});
    ASSERT_TRUE(stream.ok() && direct.ok());
    EXPECT_EQ(*stream, *direct);
  }
  // p25diff compares the clips joint by joint and agrees with the measurement above.
  {
    std::ostringstream dout, derr;
    ASSERT_EQ(tools::P25DiffMain({"--json", clip, dir + "/cmu.bvh"}, dout, derr), 0) << derr.str();
    const std::string j = dout.str();
    const size_t at = j.find("\"max\":");
    ASSERT_NE(at, std::string::npos) << j;
    EXPECT_NEAR(std::stod(j.substr(at + 6)), worst, 1e-9 + worst * 1e-6) << j;
    EXPECT_NE(j.find("\"frames\":2752"), std::string::npos) << j;
  }

  // Usage errors name the conflict.
  EXPECT_EQ(tools::P25EncMain({"--avatar", clip, "-o", dir + "/x.mp4"}, out, err), 1);
  EXPECT_EQ(tools::P25EncMain({"--bone-map", clip, "-i", clip, "-o", dir + "/x.mp4"}, out, err), 1);
  EXPECT_EQ(
      tools::P25EncMain({"-i", clip, "--animations", "inline", "-o", dir + "/x.mp4"}, out, err), 1);
}

// Every corpus scene with joint animations (COLLADA and glTF, their descriptions COLLADA) goes
// through a BBA stream, and its clip comes back: joint positions within the BBA tolerance.
// The joint animation of a decoded scene, sampled at `frame_time`, moves the joints as `src`
// does at each of the first `frames` frames, within the BBA tolerance (2 % over for sampling).
void ExpectSceneFollows(const Motion& src, const scene::Scene& back, double frame_time,
                        size_t frames) {
  const double tol = bba::DefaultTolerance(src) * 1.02;
  bba::SceneMotionOptions o;
  o.frame_time = frame_time;
  auto sampled = bba::MotionFromScene(back, o);
  ASSERT_TRUE(sampled.ok()) << sampled.status().ToString();
  ASSERT_EQ(sampled->skeleton.size(), src.skeleton.size());
  for (size_t f = 0; f < frames; ++f) {
    const auto a = bba::WorldPositions(src, f), b = bba::WorldPositions(*sampled, f);
    for (size_t j = 0; j < a.size(); ++j) EXPECT_LE(Distance(a[j], b[j]), tol) << f << " " << j;
  }
}

// `path` validates against the X3D 4.0 schema (checked when ../shared and xmllint are here).
void ExpectValidX3d(const std::string& path) {
  if (testing::SharedDir().empty() || std::system("xmllint --version > /dev/null 2>&1") != 0)
    return;
  const std::string cmd = "xmllint --noout --nonet --schema '" +
                          testing::SharedPath("corpus/schemas/x3d-4.0.xsd") + "' '" + path +
                          "' > '" + path + ".xmllint.log' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "see " << path << ".xmllint.log";
}

TEST(Part25Motion, EveryCorpusJointAnimationThroughBba) {
  P25_REQUIRE_SHARED();
  namespace fs = std::filesystem;
  size_t clips = 0;
  std::vector<std::string> failures;
  for (const char* dir : {"collada", "gltf", "x3d"}) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(testing::SharedPath("corpus/") + dir, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      const std::string path = it->path().string();
      const std::string ext = FileExtension(path);
      if (!it->is_regular_file() || (ext != "dae" && ext != "gltf" && ext != "glb" && ext != "x3d"))
        continue;
      auto in = parsers::ReadScene(path, {}, nullptr);
      if (!in.ok()) continue;  // the corpus's malformed files
      const std::vector<int> anims = part25::JointAnimations(*in);
      if (anims.empty()) continue;
      auto src = part25::ClipFromAnimations(*in, anims, {});
      if (!src.ok()) {
        failures.push_back(path + ": clip: " + src.status().ToString());
        continue;
      }
      ++clips;
      std::printf("  %s: %zu animations\n", path.c_str(), anims.size());
      part25::SceneDecodeReport rep;
      auto back = ThroughMp4(*in, &rep);
      if (!back.ok()) {
        failures.push_back(path + ": " + back.status().ToString());
        continue;
      }
      if (rep.motions.size() != 1) {
        failures.push_back(path + ": " + std::to_string(rep.motions.size()) + " motions");
        continue;
      }
      const Motion& m = rep.motions[0].motion;
      const double tol = bba::DefaultTolerance(src->motion) * 1.03;
      double worst = 0;
      for (size_t f = 0; f < m.frame_count && f < src->motion.frame_count; ++f) {
        const auto a = bba::WorldPositions(src->motion, f), b = bba::WorldPositions(m, f);
        for (size_t j = 0; j < a.size() && j < b.size(); ++j)
          worst = std::max(worst, Distance(a[j], b[j]));
      }
      if (m.frame_count != src->motion.frame_count ||
          m.skeleton.size() != src->motion.skeleton.size() || worst > tol) {
        failures.push_back(path + ": " + std::to_string(m.frame_count) + " frames, worst " +
                           std::to_string(worst) + " > " + std::to_string(tol));
      }
    }
  }
  std::printf("%zu corpus scenes with joint animations\n", clips);
  EXPECT_GE(clips, 5u);
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << clips << ":\n"
                                << [&] {
                                     std::string t;
                                     for (const auto& f : failures) t += "  " + f + "\n";
                                     return t;
                                   }();
}

// Without ../shared: a tiny hand-written clip (tests/data/bba/tiny.bvh) through the tools.
TEST(Part25Motion, TinyClipThroughTheTools) {
  const std::string dir = testing::TempDir("part25_motion_tiny");
  const std::string clip = testing::RepoPath("tests/data/bba/tiny.bvh");
  std::ostringstream out, err;
  ASSERT_EQ(tools::P25EncMain({"-i", clip, "-o", dir + "/t.mp4", "-q"}, out, err), 0) << err.str();
  ASSERT_EQ(tools::P25DecMain({"-i", dir + "/t.mp4", "-o", dir + "/t.bvh", "-q"}, out, err), 0)
      << err.str();
  auto a = bba::ReadBvhFile(clip, {}), b = bba::ReadBvhFile(dir + "/t.bvh", {});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(b->frame_count, 12u);
  ASSERT_EQ(b->skeleton.size(), 2u);
  EXPECT_EQ(b->skeleton.joints[0].channels, a->skeleton.joints[0].channels);
  EXPECT_EQ(b->skeleton.joints[1].end_sites, a->skeleton.joints[1].end_sites);
  const double tol = bba::SkeletonSize(a->skeleton) / 2200;
  for (size_t f = 0; f < 12; ++f) {
    const auto pa = bba::WorldPositions(*a, f), pb = bba::WorldPositions(*b, f);
    for (size_t j = 0; j < 2; ++j) EXPECT_LE(Distance(pa[j], pb[j]), tol) << f << " " << j;
  }
}

// X3D H-Anim: a BVH clip written as X3D is an HAnimHumanoid of HAnimJoints (End Sites as
// HAnimSites in HAnimSegments) driven by interpolators, and reads back as the same motion. (Until
// session 9 the motion extraction took the X3D reader's quaternion keys for axis-angle ones:
// this clip came back 0.3 of its size off.)
TEST(Part25Motion, BvhThroughX3dHAnimComesBack) {
  const std::string dir = testing::TempDir("part25_motion_hanim");
  const std::string clip = testing::RepoPath("tests/data/bba/tiny.bvh");
  std::ostringstream out, err;
  ASSERT_EQ(tools::P25DecMain({"-i", clip, "-o", dir + "/t.x3d", "-q"}, out, err), 0) << err.str();
  std::vector<uint8_t> x3d;
  ASSERT_TRUE(ReadFileBytes(dir + "/t.x3d", 1 << 20, &x3d).ok());
  const std::string text(x3d.begin(), x3d.end());
  for (const char* tag : {"<HAnimHumanoid", "<HAnimJoint", "<HAnimSegment", "<HAnimSite",
                          "<OrientationInterpolator"}) {
    EXPECT_NE(text.find(tag), std::string::npos) << tag;
  }
  EXPECT_EQ(text.find("<Transform"), std::string::npos);
  ExpectValidX3d(dir + "/t.x3d");
  ASSERT_EQ(tools::P25DecMain({"-i", dir + "/t.x3d", "-o", dir + "/back.bvh", "-q"}, out, err), 0)
      << err.str();
  auto a = bba::ReadBvhFile(clip, {}), b = bba::ReadBvhFile(dir + "/back.bvh", {});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(b->frame_count, a->frame_count);
  ASSERT_EQ(b->skeleton.size(), a->skeleton.size());
  EXPECT_EQ(b->skeleton.joints[1].end_sites, a->skeleton.joints[1].end_sites);
  const double tol = 1e-5 * bba::SkeletonSize(a->skeleton);
  for (size_t f = 0; f < a->frame_count; ++f) {
    const auto pa = bba::WorldPositions(*a, f), pb = bba::WorldPositions(*b, f);
    for (size_t j = 0; j < pa.size(); ++j) EXPECT_LE(Distance(pa[j], pb[j]), tol) << f << " " << j;
  }
}

// XMT-A descriptions: joints as SBBone nodes numbered like the stream, the stream bound by an
// SBVCAnimation; the decoder maps stream joints onto bones by boneID.
TEST(Part25Motion, XmtDescriptionCarriesSbBonesAndSbvcAnimation) {
  auto src = bba::ReadBvhFile(testing::RepoPath("tests/data/bba/tiny.bvh"), {});
  ASSERT_TRUE(src.ok());
  scene::Scene s;
  s.source_format = scene::SourceFormat::kXmt;
  ASSERT_TRUE(bba::AddMotionToScene(*src, "tiny", &s).ok());
  part25::SceneEncodeSettings ss;
  ss.animations = part25::SceneEncodeSettings::Animations::kBba;
  ss.description = scene::SourceFormat::kXmt;
  part25::SceneEncodeReport er;
  auto file = part25::EncodeScene(s, ss, &er);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  ASSERT_NE(BbaTrack(*file), nullptr);
  part25::SceneDecodeReport rep;
  auto back = part25::DecodeScene(*file, {}, &rep);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(rep.motions.size(), 1u);
  const Motion& m = rep.motions[0].motion;
  ASSERT_EQ(m.frame_count, src->frame_count);
  // Joints came back as SBBone joints with boneIDs 0, 1 in stream order.
  for (size_t j = 0; j < 2; ++j) {
    const scene::Node& n = back->nodes[static_cast<size_t>(rep.motions[0].joint_nodes[j])];
    EXPECT_EQ(n.kind, scene::NodeKind::kJoint);
    EXPECT_EQ(n.bone_id, static_cast<int>(j));
  }
  ExpectSceneFollows(*src, *back, m.frame_time, m.frame_count);
  // The description as written: SBBone with boneID, SBVCAnimation naming the stream.
  scene::Scene described = s;
  described.animations[0].samplers.clear();
  described.animations[0].channels.clear();
  described.animations[0].stream_url = "od:10";
  auto xml = parsers::WriteSceneToString(described, scene::SourceFormat::kXmt, "", {});
  ASSERT_TRUE(xml.ok());
  EXPECT_NE(xml->find("<SBBone DEF=\"hips\" boneID=\"0\""), std::string::npos) << *xml;
  EXPECT_NE(xml->find("boneID=\"1\""), std::string::npos);
  EXPECT_NE(xml->find("<SBVCAnimation DEF=\"tiny\" url=\"&quot;od:10&quot;\"/>"), std::string::npos)
      << *xml;
  // Hostile descriptions: a boneID outside 0..1023, two bones with one boneID, a bone missing.
  auto read = [](const std::string& text) {
    return parsers::ReadSceneFromMemory(reinterpret_cast<const uint8_t*>(text.data()), text.size(),
                                        "t.xmt", scene::SourceFormat::kXmt, {}, nullptr);
  };
  auto edit = [&](const std::string& from, const std::string& to) {
    return testing::ReplacedOnce(*xml, from, to);
  };
  EXPECT_FALSE(read(edit("boneID=\"1\"", "boneID=\"5000\"")).ok());
  EXPECT_FALSE(read(edit("boneID=\"1\"", "boneID=\"x\"")).ok());
  EXPECT_FALSE(read(edit("url=\"&quot;od:10&quot;\"", "url=\"&quot;http://x&quot;\"")).ok());
  for (const char* to : {"boneID=\"0\"", "boneID=\"7\""}) {
    auto damaged = read(edit("boneID=\"1\"", to));
    ASSERT_TRUE(damaged.ok()) << damaged.status().ToString();
    // Re-encode only the description, keeping the BBA track: the decoder must refuse the map.
    std::string text = edit("boneID=\"1\"", to);
    text.replace(text.find("od:10"), 5, "od:" + std::to_string(BbaTrack(*file)->od_id));
    ASSERT_EQ(file->scene.samples.size(), 1u);
    auto r =
        part25::DecodeScene(testing::WithDescription(*file, text, mp4::SceneSchema::kXmtA), {});
    ASSERT_FALSE(r.ok()) << to;
    EXPECT_NE(r.status().message().find("boneID"), std::string::npos) << r.status().ToString();
  }
}

// X3D descriptions: the clip drives a humanoid's HAnimJoints from a BBA stream named by a
// TimeSensor's p25:stream metadata (docs/binding.md); the decoder finds the joints by name.
TEST(Part25Motion, X3dDescriptionBindsTheClipToHAnimJoints) {
  auto src = bba::ReadBvhFile(testing::RepoPath("tests/data/bba/tiny.bvh"), {});
  ASSERT_TRUE(src.ok());
  scene::Scene s;
  s.source_format = scene::SourceFormat::kX3d;
  auto placed = bba::AddMotionToScene(*src, "tiny", &s);
  ASSERT_TRUE(placed.ok());
  scene::Scene loose = s;  // the joints outside any humanoid: no X3D binding for them
  bba::PlaceInHumanoid(*placed, "tiny", &s);
  part25::SceneEncodeSettings ss;
  ss.animations = part25::SceneEncodeSettings::Animations::kBba;
  ss.description = scene::SourceFormat::kX3d;
  part25::SceneEncodeReport er;
  auto file = part25::EncodeScene(s, ss, &er);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  const mp4::ElementaryStream* bba_track = BbaTrack(*file);
  ASSERT_NE(bba_track, nullptr);
  for (const std::string& w : er.warnings) EXPECT_EQ(w.find("animation"), std::string::npos) << w;
  part25::SceneDecodeReport rep;
  auto back = part25::DecodeScene(*file, {}, &rep);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(rep.motions.size(), 1u);
  const Motion& m = rep.motions[0].motion;
  ASSERT_EQ(m.frame_count, src->frame_count);
  for (size_t j = 0; j < 2; ++j) {
    const scene::Node& n = back->nodes[static_cast<size_t>(rep.motions[0].joint_nodes[j])];
    EXPECT_EQ(n.kind, scene::NodeKind::kJoint);
    EXPECT_EQ(n.name, src->skeleton.joints[j].name);
  }
  ExpectSceneFollows(*src, *back, m.frame_time, m.frame_count);
  // The description: a TimeSensor naming the stream, no interpolator.
  ASSERT_EQ(file->scene.samples.size(), 1u);
  const std::string od = "od:" + std::to_string(bba_track->od_id);
  scene::Scene described = s;
  described.animations[0].samplers.clear();
  described.animations[0].channels.clear();
  described.animations[0].stream_url = od;
  auto xml = parsers::WriteSceneToString(described, scene::SourceFormat::kX3d, "", {});
  ASSERT_TRUE(xml.ok());
  EXPECT_EQ(xml->find("Interpolator"), std::string::npos) << *xml;
  const std::string value = "value=\"&quot;" + od + "&quot;\"";
  const size_t sensor =
      xml->find("<TimeSensor DEF=\"tiny_2\" loop=\"true\">");  // tiny: the humanoid
  ASSERT_NE(sensor, std::string::npos) << *xml;
  EXPECT_EQ(xml->find("<MetadataString name=\"p25:stream\" " + value + "/>"),
            xml->find("<MetadataString", sensor))
      << *xml;
  {
    const std::string dir = testing::TempDir("part25_motion_x3d_stream");
    ASSERT_TRUE(WriteFileAtomic(dir + "/d.x3d", *xml).ok());
    ExpectValidX3d(dir + "/d.x3d");
  }
  auto with = [&](const std::string& text) {
    return part25::DecodeScene(testing::WithDescription(*file, text, mp4::SceneSchema::kX3d), {});
  };
  auto edit = [&](const std::string& from, const std::string& to) {
    return testing::ReplacedOnce(*xml, from, to);
  };
  ASSERT_TRUE(with(*xml).ok()) << with(*xml).status().ToString();
  // Hostile descriptions: a second or a foreign URL, a ROUTE from the sensor, a joint renamed,
  // a second sensor naming the same stream (one decode per animation: no amplification).
  for (const std::string& bad :
       {edit("</TimeSensor>",
             "</TimeSensor><TimeSensor DEF='again'><MetadataString "
             "name='p25:stream' " +
                 value + "/></TimeSensor>"),
        edit(value, "value='\"" + od + "\" \"od:99\"'"), edit(value, "value='\"http://x\"'"),
        edit("</TimeSensor>",
             "</TimeSensor><PositionInterpolator DEF='P' key='0 1' "
             "keyValue='0 0 0 1 1 1'/><ROUTE fromNode='tiny_2' "
             "fromField='fraction_changed' toNode='P' toField='set_fraction'/>"),
        edit("name=\"" + src->skeleton.joints[1].name + "\"", "name=\"elsewhere\"")}) {
    auto r = with(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_TRUE(r.status().code() == StatusCode::kCorruptData ||
                r.status().code() == StatusCode::kInvalidArgument)
        << r.status().ToString();
  }
  EXPECT_NE(with(edit("name=\"" + src->skeleton.joints[1].name + "\"", "name=\"elsewhere\""))
                .status()
                .message()
                .find(src->skeleton.joints[1].name),
            std::string::npos);
  // Joints outside a humanoid stay X3D interpolators, reported.
  part25::SceneEncodeReport lr;
  auto lf = part25::EncodeScene(loose, ss, &lr);
  ASSERT_TRUE(lf.ok()) << lf.status().ToString();
  EXPECT_EQ(BbaTrack(*lf), nullptr);
  bool said = false;
  for (const std::string& w : lr.warnings)
    said |= w.find("not under an H-Anim humanoid") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(Part25Motion, DamagedBbaTracksAreErrorsNotCrashes) {
  // A small synthetic clip (no corpus needed): 3 joints, 40 frames, 2 segments.
  Motion m;
  m.frame_time = 1.0 / 30;
  m.frame_count = 40;
  bba::Joint root{"root", -1, {0, 0, 0}, {}, {}};
  root.channels = {bba::ChannelType::kXposition, bba::ChannelType::kYposition,
                   bba::ChannelType::kZposition, bba::ChannelType::kZrotation,
                   bba::ChannelType::kXrotation, bba::ChannelType::kYrotation};
  bba::Joint a{
      "a",
      0,
      {0, 1, 0},
      {bba::ChannelType::kZrotation, bba::ChannelType::kXrotation, bba::ChannelType::kYrotation},
      {}};
  bba::Joint b{
      "b",
      1,
      {0, 1, 0},
      {bba::ChannelType::kZrotation, bba::ChannelType::kXrotation, bba::ChannelType::kYrotation},
      {{0, 1, 0}}};
  m.skeleton.joints = {root, a, b};
  for (size_t f = 0; f < m.frame_count; ++f) {
    const double t = static_cast<double>(f);
    const double v[12] = {0.01 * t, 0, 0, 3 * std::sin(t / 5),  0, 0, 10 * std::sin(t / 7),
                          0,        2, 0, 20 * std::cos(t / 9), 0};
    m.values.insert(m.values.end(), v, v + 12);
  }
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  ASSERT_TRUE(bba::AddMotionToScene(m, "clip", &s).ok());
  part25::SceneEncodeSettings ss;
  ss.animations = part25::SceneEncodeSettings::Animations::kBba;
  ss.bba.intra_period = 30;
  auto file = part25::EncodeScene(s, ss);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  ASSERT_EQ(file->streams.size(), 1u);
  ASSERT_EQ(file->streams[0].samples.size(), 2u);
  ASSERT_TRUE(part25::DecodeScene(*file, {}).ok());
  // Samples cut short, dropped, or swapped: each a clear error naming the animation and stream.
  for (int damage = 0; damage < 4; ++damage) {
    mp4::Part25File bad = *file;
    auto& samples = bad.streams[0].samples;
    if (damage == 0) samples[1].data.resize(samples[1].data.size() / 2);
    if (damage == 1) samples.pop_back();
    if (damage == 2) std::swap(samples[0], samples[1]);
    if (damage == 3) bad.streams[0].decoder_specific_info = {mp4::kAfxSc3dmc};
    auto r = part25::DecodeScene(bad, {});
    ASSERT_FALSE(r.ok()) << "damage " << damage;
    EXPECT_NE(r.status().message().find("animation 'clip'"), std::string::npos)
        << r.status().ToString();
  }
  // Every prefix of every sample: no crash, an error or (when whole) the scene.
  for (size_t k = 0; k < 2; ++k) {
    for (size_t n = 0; n < file->streams[0].samples[k].data.size(); n += 3) {
      mp4::Part25File bad = *file;
      bad.streams[0].samples[k].data.resize(n);
      EXPECT_FALSE(part25::DecodeScene(bad, {}).ok()) << "sample " << k << " cut at " << n;
    }
  }
}

}  // namespace
}  // namespace p25
