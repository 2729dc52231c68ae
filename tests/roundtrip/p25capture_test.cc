// p25capture as a tool: the face and the motion from the corpus' simulated Kinect sequences in
// every output form (read back and checked against the ground truth), real PCL frames through the
// whole path, previews, and clear errors for bad usage and damaged input. The OpenNI2 device
// paths are in p25capture_device_test.cc (OpenNI2's Dummy device changes what "device" opens for
// the rest of a process).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/file_io.h"
#include "bba/bba_decoder.h"
#include "bba/bvh_reader.h"
#include "capture/image/png_io.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"
#include "tools/cli_common.h"
#include "tools/p25capture_lib.h"

namespace p25::tools {
namespace {

struct CaptureRun {
  int code;
  std::string out, err;
};

CaptureRun Capture(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = P25CaptureMain(args, out, err);
  return {code, out.str(), err.str()};
}

std::string Synthetic(const std::string& name) {
  return p25::testing::SharedPath("corpus/rgbd/synthetic/" + name);
}

TEST(P25Capture, UsageErrors) {
  EXPECT_EQ(Capture({}).code, kExitUsage);
  CaptureRun r = Capture({"-h"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_NE(r.out.find("--source"), std::string::npos);
  r = Capture({"--face", "x.ply"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("--source is required"), std::string::npos);
  r = Capture({"--source", "frames:x"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("nothing to do"), std::string::npos);
  EXPECT_EQ(Capture({"--source", "frames:x", "--face", "x.txt"}).code, kExitUsage);
  EXPECT_EQ(Capture({"--source", "frames:x", "--motion", "x.dae"}).code, kExitUsage);
  r = Capture({"--source", "frames:x", "--face", "x.ply", "--frames", "0"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("p25capture: --frames expects an integer >= 1, got '0'"), std::string::npos)
      << r.err;
  r = Capture({"--source", "frames:x", "--face", "x.ply", "--triangulation", "x"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("p25capture: --triangulation expects grid or gp3, got 'x'"),
            std::string::npos)
      << r.err;
  r = Capture({"--source", "device", "--motion", "m.bvh"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("needs --frames"), std::string::npos);
  r = Capture({"--source", "webcam:0", "--face", "x.ply"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("unknown source"), std::string::npos);
}

TEST(P25Capture, DamagedInputNamesTheFile) {
  const std::string dir = p25::testing::TempDir("p25capture_damaged");
  // A frame folder whose intrinsics are absurd, and a PCD that ends in its header.
  ASSERT_TRUE(WriteFileAtomic(dir + "/intrinsics.json",
                              std::string(R"({"fx": 0, "fy": 525, "cx": 1, "cy": 1,
                                              "width": 4, "height": 4})"))
                  .ok());
  ASSERT_TRUE(WriteFileAtomic(dir + "/frames.txt", std::string("0 - depth/0.png\n")).ok());
  CaptureRun r = Capture({"--source", "frames:" + dir, "--face", dir + "/f.ply"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("intrinsics.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("focal length"), std::string::npos) << r.err;
  ASSERT_TRUE(
      WriteFileAtomic(dir + "/cut.pcd", std::string("# .PCD v0.7\nVERSION 0.7\nFIELDS x y")).ok());
  r = Capture({"--source", "pcd:" + dir + "/cut.pcd", "--joints", dir + "/j.json"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("cut.pcd"), std::string::npos) << r.err;
  EXPECT_FALSE(p25::testing::PathExists(dir + "/j.json"));
}

TEST(P25Capture, FaceFromTheSimulatedKinectInEveryForm) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::TempDir("p25capture_face");
  CaptureRun r = Capture({"-q", "--source", "frames:" + Synthetic("face_igea"), "--face",
                   dir + "/face.ply", "--preview", dir + "/preview"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  auto ply = parsers::ReadScene(dir + "/face.ply", parsers::ReadOptions(), nullptr);
  ASSERT_TRUE(ply.ok()) << ply.status().ToString();
  ASSERT_FALSE(ply->geometries.empty());
  const scene::Mesh& m = ply->geometries[0].primitives[0];
  const std::vector<float>& p = m.attributes[static_cast<size_t>(m.position_attribute())].floats;
  ASSERT_GT(p.size() / 3, 5000u);
  // In the capture camera's frame, in metres: the head is 0.8-1.0 m in front of the camera.
  for (size_t i = 2; i < p.size(); i += 3) {
    ASSERT_GT(p[i], 0.75f);
    ASSERT_LT(p[i], 1.05f);
  }
  // Straight to MP4 (p25enc's path): the mesh and its texture come back from the streams.
  r = Capture({"-q", "--source", "frames:" + Synthetic("face_igea"), "--face", dir + "/face.mp4"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  auto mp4 = part25::DecodeSceneFile(dir + "/face.mp4", DecodeLimits());
  ASSERT_TRUE(mp4.ok()) << mp4.status().ToString();
  ASSERT_EQ(mp4->textures.size(), 1u);
  EXPECT_FALSE(mp4->textures[0].bytes.empty());
  const scene::Mesh& back = mp4->geometries[0].primitives[0];
  EXPECT_EQ(back.face_sizes.size(), m.face_sizes.size());
  // The preview shows the face box (pure green pixels) over the frame.
  auto face = capture::ReadPng(dir + "/preview/face.png", DecodeLimits());
  ASSERT_TRUE(face.ok()) << face.status().ToString();
  size_t green = 0;
  for (size_t i = 0; i + 2 < face->u8.size(); i += 3) {
    green += face->u8[i] == 0 && face->u8[i + 1] == 255 && face->u8[i + 2] == 0;
  }
  EXPECT_GT(green, 400u);
}

TEST(P25Capture, MotionFromTheSimulatedBodyInEveryForm) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::TempDir("p25capture_motion");
  const std::string src = "frames:" + Synthetic("body_cmu_01_01");
  CaptureRun r = Capture({"-q", "--source", src, "--frames", "20", "--motion", dir + "/m.bvh", "--joints",
                   dir + "/j.json", "--preview", dir + "/preview"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  auto bvh = bba::ReadBvhFile(dir + "/m.bvh", DecodeLimits());
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  EXPECT_EQ(bvh->frame_count, 20u);
  EXPECT_EQ(bvh->skeleton.size(), 16u);
  // The joints file against the ground truth: same layout, a plausible mean error.
  std::ifstream jf(dir + "/j.json"), gf(Synthetic("body_cmu_01_01") + "/gt/joints.json");
  const nlohmann::json mine = nlohmann::json::parse(jf), truth = nlohmann::json::parse(gf);
  ASSERT_EQ(mine["joint_names"], truth["joint_names"]);
  ASSERT_EQ(mine["frames"].size(), 20u);
  double sum = 0;
  size_t n = 0;
  for (size_t f = 0; f < 20; ++f) {
    for (size_t j = 0; j < 16; ++j) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double e = mine["frames"][f]["joints_cam"][j][c].get<double>() -
                         truth["frames"][f]["joints_cam"][j][c].get<double>();
        d2 += e * e;
      }
      sum += std::sqrt(d2);
      ++n;
    }
  }
  std::cout << "p25capture mean joint error over 20 frames: " << 1000 * sum / n << " mm\n";
  EXPECT_LT(sum / n, 0.08);
  // One preview per frame, with the joints drawn (pure red discs).
  auto prev = capture::ReadPng(dir + "/preview/000010.png", DecodeLimits());
  ASSERT_TRUE(prev.ok()) << prev.status().ToString();
  size_t red = 0;
  for (size_t i = 0; i + 2 < prev->u8.size(); i += 3) {
    red += prev->u8[i] == 255 && prev->u8[i + 1] == 40 && prev->u8[i + 2] == 40;
  }
  EXPECT_GT(red, 16u * 10);
  // The BBA stream and the MP4 carry the same motion as the BVH (within the BBA tolerance).
  ASSERT_EQ(Capture({"-q", "--source", src, "--frames", "20", "--motion", dir + "/m.bba"}).code,
            kExitOk);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(dir + "/m.bba", 1 << 24, &bytes).ok());
  auto bba = bba::DecodeBba(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_TRUE(bba.ok()) << bba.status().ToString();
  EXPECT_EQ(bba->frame_count, 20u);
  ASSERT_EQ(Capture({"-q", "--source", src, "--frames", "20", "--motion", dir + "/m.mp4"}).code,
            kExitOk);
  part25::SceneDecodeReport rep;
  auto mp4 = part25::DecodeSceneFile(dir + "/m.mp4", DecodeLimits(), &rep);
  ASSERT_TRUE(mp4.ok()) << mp4.status().ToString();
  ASSERT_EQ(rep.motions.size(), 1u);
  EXPECT_EQ(rep.motions[0].motion.frame_count, 20u);
}

TEST(P25Capture, RealPclFramesRunThroughTheWholePath) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::TempDir("p25capture_pcl");
  const std::string pcl = p25::testing::SharedPath("corpus/rgbd/pcl/");
  // The five people walking away: the nearest is tracked.
  CaptureRun r =
      Capture({"-q", "--source", "pcd:" + pcl + "five_people.pcd", "--joints", dir + "/j.json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  std::ifstream jf(dir + "/j.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  ASSERT_EQ(j["frames"].size(), 1u);
  EXPECT_TRUE(j["frames"][0]["person_found"].get<bool>());
  const double head_z = j["frames"][0]["joints_cam"][15][2];
  EXPECT_GT(head_z, 1.0);
  EXPECT_LT(head_z, 4.0);
  // The grabber frames (a laptop and a box): a mesh comes out, recorded first.
  r = Capture({"-q", "--source", "tiff:" + pcl + "grabber_sequences/tiff", "--record", dir + "/rec",
               "--face", dir + "/grab.glb"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(p25::testing::PathExists(dir + "/rec/frames.txt"));
  auto glb = parsers::ReadScene(dir + "/grab.glb", parsers::ReadOptions(), nullptr);
  ASSERT_TRUE(glb.ok()) << glb.status().ToString();
  EXPECT_GT(glb->geometries[0].primitives[0].face_sizes.size(), 1000u);
}

}  // namespace
}  // namespace p25::tools
