// p25enc's encoding modes and binarizations end to end on the bundled duck (no ../shared needed):
// every (mode, binarization) p25enc accepts writes an MP4 whose decoded scene equals the input up
// to quantization and vertex renumbering; what a mode refuses is a usage error, not a crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"
#include "tools/p25enc_lib.h"

namespace p25 {
namespace {

double Extent(const scene::Scene& s, scene::AttributeSemantic sem) {
  double e = 0;
  for (const auto& g : s.geometries) {
    for (const auto& m : g.primitives) {
      for (const auto& a : m.attributes) {
        if (a.semantic != sem || a.floats.empty()) continue;
        for (int c = 0; c < a.components; ++c) {
          float lo = INFINITY, hi = -INFINITY;
          for (size_t i = static_cast<size_t>(c); i < a.floats.size();
               i += static_cast<size_t>(a.components)) {
            lo = std::min(lo, a.floats[i]);
            hi = std::max(hi, a.floats[i]);
          }
          e = std::max(e, double{hi} - lo);
        }
      }
    }
  }
  return e;
}

TEST(P25encModes, EveryModeAndBinarizationComesBack) {
  const std::string duck = testing::RepoPath("examples/duck/duck.dae");
  auto in = parsers::ReadScene(duck, {}, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  const std::string dir = testing::TempDir("p25enc_modes");
  struct Case {
    const char* mode;
    const char* binarization;
    const char* prediction;  // -pp/-pt, "" for the mode's default
  };
  const Case cases[] = {
      {"tfan", "acegc", ""}, {"sva", "bpc", ""},        {"sva", "fl", "diff"},
      {"sva", "4c", "xor"},  {"sva", "ac", "adaptive"}, {"sva", "acegc", "circular"},
      {"qbcr", "fl", ""},    {"qbcr", "bpc", ""},       {"qbcr", "4c", ""},
      {"qbcr", "ac", ""},    {"qbcr", "acegc", ""},
  };
  std::vector<size_t> sizes;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.mode) + " " + c.binarization + " " + c.prediction);
    const std::string out = dir + "/" + c.mode + "_" + c.binarization + ".mp4";
    std::vector<std::string> args = {"-q", "-i",   duck, "-o",          out,
                                     "-m", c.mode, "-b", c.binarization};
    if (*c.prediction) {
      args.insert(args.end(),
                  {"-pp", c.prediction, "-pt", c.prediction, "-pn",
                   std::string(c.prediction) == "parallelogram" ? "diff" : c.prediction});
    }
    std::ostringstream o, e;
    ASSERT_EQ(tools::P25EncMain(args, o, e), 0) << e.str();
    auto back = part25::DecodeSceneFile(out, {});
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    scene::CompareOptions opt;
    opt.allow_face_rotation = true;
    opt.any_face_order = true;  // TFAN's own order (the duck's quads as polygon edges)
    opt.renumbered_connectivity = true;
    opt.merged_values = true;  // welded samples (P25M version 4)
    opt.transform_tolerance = 1e-5;
    opt.compare_names = opt.compare_extras = opt.compare_transform_ops = true;
    // p25enc's defaults: 12-bit positions, 10-bit normals and texture coordinates.
    opt.position_tolerance =
        Extent(*in, scene::AttributeSemantic::kPosition) / ((1 << 12) - 1) * 0.5 * 1.0001;
    opt.texcoord_tolerance =
        Extent(*in, scene::AttributeSemantic::kTexCoord) / ((1 << 10) - 1) * 0.5 * 1.0001;
    opt.normal_tolerance =
        std::max(0.01, Extent(*in, scene::AttributeSemantic::kNormal) / ((1 << 10) - 1));
    const std::vector<std::string> diffs = scene::CompareScenes(*in, *back, opt);
    EXPECT_TRUE(diffs.empty()) << diffs.size() << " differences, first: " << diffs[0];
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(ReadFileBytes(out, 1 << 24, &bytes).ok());
    sizes.push_back(bytes.size());
  }
  // The complexity ladder in size: TFAN smallest, QBCR FL largest.
  EXPECT_LT(sizes.front(), *std::min_element(sizes.begin() + 1, sizes.end()));
  // Refused combinations are usage errors with a message (QBCR takes no prediction).
  std::ostringstream o, e;
  const int rc = tools::P25EncMain(
      {"-q", "-i", duck, "-o", dir + "/bad.mp4", "-m", "qbcr", "-pp", "diff"}, o, e);
  EXPECT_NE(rc, 0);
  EXPECT_FALSE(e.str().empty());
  EXPECT_NE(tools::P25EncMain({"-q", "-i", duck, "-o", dir + "/bad.mp4", "-m", "lzma"}, o, e), 0);
  EXPECT_NE(tools::P25EncMain(
                {"-q", "-i", duck, "-o", dir + "/bad.mp4", "-m", "sva", "-pn", "normal"}, o, e),
            0);
  EXPECT_NE(tools::P25EncMain({"-q", "-i", duck, "-o", dir + "/bad.mp4", "-pp", "xor"}, o, e), 0);
  EXPECT_NE(tools::P25EncMain({"-q", "-i", duck, "-o", dir + "/bad.mp4", "-b", "fl"}, o, e), 0);
  EXPECT_NE(tools::P25EncMain({"-q", "-i", duck, "-o", dir + "/bad.mp4", "-b", "huffman"}, o, e),
            0);
}

}  // namespace
}  // namespace p25
