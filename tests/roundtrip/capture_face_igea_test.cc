// The face mesh on the synthetic Kinect v1 sequence ../shared/corpus/rgbd/synthetic/face_igea
// (5 frames of a still head at 0.9 m, exact ground truth in gt/): surface error against the true
// mesh, area covered, and how well the textured mesh reproduces the RGB frame. Definitions of
// the three measures are in docs/capture/face.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "capture/face/face_mesh.h"
#include "capture/face/mesh_raster.h"
#include "capture/image/png_io.h"
#include "metrics/mesh_distance.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

const char kDir[] = "corpus/rgbd/synthetic/face_igea";

// The five frames through the frames:DIR source, as p25capture reads them.
std::vector<Frame> LoadFrames() {
  std::vector<Frame> frames;
  auto source = OpenSource("frames:" + testing::SharedPath(kDir), SourceOptions());
  EXPECT_TRUE(source.ok()) << source.status().ToString();
  if (!source.ok()) return frames;
  for (;;) {
    Frame f;
    auto more = (*source)->Next(&f);
    EXPECT_TRUE(more.ok()) << more.status().ToString();
    if (!more.ok() || !*more) break;
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<int> JsonInts(const std::string& text, const std::string& key) {
  std::vector<int> out;
  size_t p = text.find("\"" + key + "\"");
  if (p == std::string::npos) return out;
  p = text.find('[', p);
  const size_t e = text.find(']', p);
  std::stringstream ss(text.substr(p + 1, e - p - 1));
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoi(item));
  return out;
}

struct Corpus {
  std::vector<Frame> frames;
  Box head_box;
  Image band, clean;  // gt/head_band_mask.png (8-bit), gt/depth_clean.png (16-bit mm)
  metrics::TriangleMesh truth;
};

const Corpus& GetCorpus() {
  static Corpus* c = [] {
    auto* c = new Corpus;
    c->frames = LoadFrames();
    std::ifstream js(testing::SharedPath(std::string(kDir) + "/gt/face.json"));
    std::stringstream ss;
    ss << js.rdbuf();
    const std::vector<int> b = JsonInts(ss.str(), "head_bbox_xyxy");
    if (b.size() == 4) c->head_box = Box{b[0], b[1], b[2], b[3]};
    auto band =
        ReadPng(testing::SharedPath(std::string(kDir) + "/gt/head_band_mask.png"), DecodeLimits());
    auto clean =
        ReadPng(testing::SharedPath(std::string(kDir) + "/gt/depth_clean.png"), DecodeLimits());
    if (band.ok()) c->band = std::move(*band);
    if (clean.ok()) c->clean = std::move(*clean);
    auto gt = parsers::ReadScene(testing::SharedPath(std::string(kDir) + "/gt/head_mesh_cam.ply"),
                                 parsers::ReadOptions(), nullptr);
    if (gt.ok()) c->truth = metrics::FlattenScene(*gt, true);
    return c;
  }();
  return *c;
}

struct Measures {
  double rms_mm = 0, mean_mm = 0, max_mm = 0;
  double coverage = 0;  // covered / band pixels with a true depth
  double psnr_db = 0;   // over the covered band pixels, against frame 0
  int64_t band_pixels = 0;
};

Measures Measure(const FaceResult& r, const Corpus& c) {
  Measures m;
  const scene::Mesh& mesh = r.scene.geometries[0].primitives[0];
  metrics::DistanceOptions dopt;
  dopt.samples = 200000;
  auto d = metrics::OneSidedDistance(metrics::FlattenScene(r.scene, true), c.truth, dopt);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (d.ok()) {
    m.rms_mm = d->rms * 1000;
    m.mean_mm = d->mean * 1000;
    m.max_mm = d->max * 1000;
  }
  const Intrinsics k = c.frames[0].intrinsics;
  auto img = RasterizeMesh(mesh, k, RgbImage{r.texture.width, r.texture.height, r.texture.rgb});
  EXPECT_TRUE(img.ok()) << img.status().ToString();
  if (!img.ok()) return m;
  int64_t covered = 0;
  double se = 0;
  for (size_t p = 0; p < img->depth.size(); ++p) {
    if (c.band.u8[p * c.band.channels] == 0 || c.clean.u16[p] == 0) continue;
    ++m.band_pixels;
    if (img->depth[p] == 0) continue;
    ++covered;
    for (int ch = 0; ch < 3; ++ch) {
      const double e = double(img->rgb[3 * p + ch]) - c.frames[0].rgb[3 * p + ch];
      se += e * e;
    }
  }
  m.coverage = m.band_pixels ? double(covered) / m.band_pixels : 0;
  const double mse = covered ? se / (3.0 * covered) : 1e9;
  m.psnr_db = 10 * std::log10(255.0 * 255.0 / std::max(mse, 1e-12));
  return m;
}

class FaceIgeaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    P25_REQUIRE_SHARED();
    const Corpus& c = GetCorpus();
    ASSERT_EQ(c.frames.size(), 5u);
    ASSERT_FALSE(c.truth.triangles.empty()) << "gt/head_mesh_cam.ply did not load";
    ASSERT_EQ(c.band.bit_depth, 8);
    ASSERT_EQ(c.band.u8.size(), c.frames[0].pixels() * c.band.channels);
    ASSERT_EQ(c.clean.bit_depth, 16);
    ASSERT_EQ(c.clean.u16.size(), c.frames[0].pixels());
  }
};

TEST_F(FaceIgeaTest, DepthHeadFinderGivesTheTrueHeadBox) {
  const Corpus& c = GetCorpus();
  auto head = FindHeadFromDepth(c.frames.back(), HeadFinderOptions());
  ASSERT_TRUE(head.ok()) << head.status().ToString();
  const double iou = BoxIou(head->box, c.head_box);
  std::printf("head box %d %d %d %d, truth %d %d %d %d, IoU %.3f\n", head->box.x0, head->box.y0,
              head->box.x1, head->box.y1, c.head_box.x0, c.head_box.y0, c.head_box.x1,
              c.head_box.y1, iou);
  EXPECT_GT(iou, 0.85);
}

TEST_F(FaceIgeaTest, GridMeshMeetsTheAccuracyCoverageAndTextureTargets) {
  const Corpus& c = GetCorpus();
  auto r = ReconstructFace(c.frames, FaceOptions());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->region_source, "depth-head");  // the checkerboard head defeats the Haar cascade
  const Measures m = Measure(*r, c);
  std::printf(
      "grid: %lld vertices, %lld triangles, %lld holes closed; RMS %.3f mm (mean %.3f, "
      "max %.2f); coverage %.4f of %lld band pixels; PSNR %.2f dB; %.1f ms\n",
      (long long)r->stats.vertices, (long long)r->stats.triangles, (long long)r->stats.holes_closed,
      m.rms_mm, m.mean_mm, m.max_mm, m.coverage, (long long)m.band_pixels, m.psnr_db,
      r->stats.ms_total);
  EXPECT_LE(m.rms_mm, 1.5);
  EXPECT_GE(m.coverage, 0.90);
  EXPECT_GE(m.psnr_db, 25.0);
}

TEST_F(FaceIgeaTest, Gp3MeshMeetsTheAccuracyTarget) {
  const Corpus& c = GetCorpus();
  FaceOptions o;
  o.triangulation = Triangulation::kGreedyProjection;
  auto r = ReconstructFace(c.frames, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Measures m = Measure(*r, c);
  std::printf(
      "gp3: %lld vertices, %lld triangles, %lld holes closed; RMS %.3f mm (mean %.3f, "
      "max %.2f); coverage %.4f; PSNR %.2f dB; %.1f ms\n",
      (long long)r->stats.vertices, (long long)r->stats.triangles, (long long)r->stats.holes_closed,
      m.rms_mm, m.mean_mm, m.max_mm, m.coverage, m.psnr_db, r->stats.ms_total);
  EXPECT_LE(m.rms_mm, 1.5);
  EXPECT_GE(m.psnr_db, 25.0);
}

TEST_F(FaceIgeaTest, FiveFramesBeatOne) {
  const Corpus& c = GetCorpus();
  auto five = ReconstructFace(c.frames, FaceOptions());
  auto one = ReconstructFace({c.frames.back()}, FaceOptions());
  ASSERT_TRUE(five.ok() && one.ok());
  const Measures m5 = Measure(*five, c), m1 = Measure(*one, c);
  std::printf(
      "five frames: RMS %.3f mm, coverage %.4f; newest frame only: RMS %.3f mm, "
      "coverage %.4f\n",
      m5.rms_mm, m5.coverage, m1.rms_mm, m1.coverage);
  EXPECT_LT(m5.rms_mm, 0.9 * m1.rms_mm);
  EXPECT_GT(m5.coverage, m1.coverage);
}

TEST_F(FaceIgeaTest, TheWritersTakeTheFaceScene) {
  const Corpus& c = GetCorpus();
  auto r = ReconstructFace(c.frames, FaceOptions());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // The texture's PNG bytes decode to the texture image.
  const std::vector<uint8_t>& png = r->scene.textures[0].bytes;
  auto decoded = DecodePng(png.data(), png.size(), "face texture", DecodeLimits());
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->width, r->texture.width);
  EXPECT_EQ(decoded->height, r->texture.height);
  EXPECT_EQ(decoded->channels, 3);
  EXPECT_EQ(decoded->u8, r->texture.rgb);
  const size_t triangles = r->scene.geometries[0].primitives[0].TriangleCount();
  const std::string dir = testing::TempDir("capture_face_writers");
  for (const char* ext : {"x3d", "dae", "gltf", "ply"}) {
    const std::string path = dir + "/face." + ext;
    Status st = parsers::WriteScene(r->scene, path, parsers::WriteOptions());
    ASSERT_TRUE(st.ok()) << ext << ": " << st.ToString();
    auto back = parsers::ReadScene(path, parsers::ReadOptions(), nullptr);
    ASSERT_TRUE(back.ok()) << ext << ": " << back.status().ToString();
    size_t t = 0;
    for (const scene::Geometry& g : back->geometries) {
      for (const scene::Mesh& m : g.primitives) t += m.TriangleCount();
    }
    EXPECT_EQ(t, triangles) << ext;
    if (std::string(ext) != "ply") {
      ASSERT_FALSE(back->textures.empty()) << ext;
      EXPECT_EQ(back->textures[0].bytes, r->scene.textures[0].bytes) << ext;
    }
  }
}

TEST_F(FaceIgeaTest, TheMp4PathTakesTheFaceScene) {
  // What p25enc does with a scene: Part 25 encode (SC3DMC mesh, PNG texture track, X3D
  // description), mux, demux, decode; the face comes back within the quantization.
  const Corpus& c = GetCorpus();
  auto r = ReconstructFace(c.frames, FaceOptions());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  part25::SceneEncodeReport report;
  auto file = part25::EncodeScene(r->scene, part25::SceneEncodeSettings(), &report);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto bytes = mp4::WritePart25File(*file);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto read = mp4::ReadPart25File(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  auto back = part25::DecodeScene(*read, DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->textures.size(), 1u);
  EXPECT_EQ(back->textures[0].bytes, r->scene.textures[0].bytes);
  const metrics::TriangleMesh a = metrics::FlattenScene(r->scene, true);
  const metrics::TriangleMesh b = metrics::FlattenScene(*back, true);
  EXPECT_EQ(a.triangles.size(), b.triangles.size());
  metrics::DistanceOptions dopt;
  dopt.samples = 50000;
  auto d = metrics::MeshDistance(a, b, dopt);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  std::printf("mp4: %zu bytes; decoded face within %.4f mm RMS (Hausdorff %.4f mm)\n",
              bytes->size(), d->symmetric_rms() * 1000, d->symmetric_hausdorff() * 1000);
  // Default 12-bit positions over the face's ~0.25 m box: a step of about 0.06 mm.
  EXPECT_LT(d->symmetric_rms() * 1000, 0.1);
}

}  // namespace
}  // namespace p25::capture
