// p25diff against an independent Metro-style tool: MeshLab's Hausdorff distance filter
// (pymeshlab, tests/tools/meshlab_distance.py) on the same pairs of meshes, with the same number
// of surface samples (vertices and faces). Mean, RMS and maximum distance, both directions, must
// agree within 1 % (the samples are random on both sides; the maxima sit at vertices, which both
// sample exactly).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"
#include "tools/cli_common.h"
#include "tools/p25dec_lib.h"
#include "tools/p25diff_lib.h"
#include "tools/p25enc_lib.h"

namespace p25::tools {
namespace {

std::string Python() { return p25::testing::NodeTools() + "/venv/bin/python"; }

bool HavePymeshlab() {
  return p25::testing::RunCommand(Python() + " -c 'import pymeshlab' 2>/dev/null").exit_code == 0;
}

// bunny.ply through SC3DMC at `bits` and back as PLY: a close, slightly different surface.
std::string Decoded(const std::string& dir, int bits) {
  const std::string s3d = dir + "/b" + std::to_string(bits) + ".s3d";
  const std::string ply = dir + "/b" + std::to_string(bits) + ".ply";
  std::ostringstream out, err;
  EXPECT_EQ(P25EncMain({"-q", "-i", p25::testing::SharedPath("corpus/meshes/bunny.ply"), "-o", s3d,
                        "-qp", std::to_string(bits)},
                       out, err),
            kExitOk)
      << err.str();
  EXPECT_EQ(P25DecMain({"-q", "-i", s3d, "-o", ply}, out, err), kExitOk) << err.str();
  return ply;
}

TEST(P25DiffMeshlab, AgreesWithinOnePercent) {
  P25_REQUIRE_SHARED();
  P25_REQUIRE_TOOL(HavePymeshlab(), "pymeshlab (scripts/setup.sh installs it in " +
                                        p25::testing::NodeTools() + "/venv)");
  const std::string dir = p25::testing::TempDir("p25diff_meshlab");
  const std::string a = p25::testing::SharedPath("corpus/meshes/bunny.ply");
  const std::string samples = "200000";
  for (int bits : {6, 10}) {
    const std::string b = Decoded(dir, bits);
    std::ostringstream out, err;
    ASSERT_EQ(P25DiffMain({"--json", "--no-transforms", "--samples", samples, a, b}, out, err),
              kExitOk)
        << err.str();
    const nlohmann::json mine = nlohmann::json::parse(out.str());
    const auto ml = p25::testing::RunCommand(
        Python() + " " + p25::testing::RepoPath("tests/tools/meshlab_distance.py") + " " + a + " " +
        b + " " + samples);
    ASSERT_EQ(ml.exit_code, 0) << ml.out;
    const nlohmann::json theirs = nlohmann::json::parse(ml.out);
    for (const char* side : {"a_to_b", "b_to_a"}) {
      const double mean = mine[side]["mean"], rms = mine[side]["rms"], max = mine[side]["max"];
      const double t_mean = theirs[side]["mean"], t_rms = theirs[side]["RMS"],
                   t_max = theirs[side]["max"];
      std::cout << bits << " bits " << side << ": p25diff mean " << mean << " rms " << rms
                << " max " << max << " | MeshLab mean " << t_mean << " rms " << t_rms << " max "
                << t_max << "\n";
      ASSERT_GT(t_rms, 0);
      EXPECT_NEAR(mean, t_mean, 0.01 * t_mean) << bits << " " << side;
      EXPECT_NEAR(rms, t_rms, 0.01 * t_rms) << bits << " " << side;
      EXPECT_NEAR(max, t_max, 0.01 * t_max) << bits << " " << side;
      // Both sampled the same number of points (the vertices plus the requested samples).
      EXPECT_EQ(mine[side]["samples"].get<double>(), theirs[side]["n_samples"].get<double>());
    }
  }
}

}  // namespace
}  // namespace p25::tools
