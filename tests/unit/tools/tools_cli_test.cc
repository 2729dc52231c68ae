// End-to-end tests of the command-line tools through their *_lib entry points, on the bundled
// example (examples/duck, in the repository) and, where noted, on the shared corpus.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "base/file_io.h"
#include "tests/testing/shared_data.h"
#include "tools/cli_common.h"
#include "tools/p25dec_lib.h"
#include "tools/p25diff_lib.h"
#include "tools/p25enc_lib.h"
#include "tools/p25info_lib.h"

namespace p25::tools {
namespace {

struct CliRun {
  int code;
  std::string out, err;
};

template <typename Fn>
CliRun Call(Fn fn, std::vector<std::string> args) {
  std::ostringstream out, err;
  int code = fn(args, out, err);
  return {code, out.str(), err.str()};
}

std::string Duck() { return testing::RepoPath("examples/duck/duck.dae"); }

bool Exists(const std::string& p) {
  std::vector<uint8_t> b;
  return ReadFileBytes(p, 1ull << 30, &b).ok();
}

TEST(P25Info, PrintsTreeAndStreamSplitOfTheExample) {
  CliRun r = Call(P25InfoMain, {Duck()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_NE(r.out.find("COLLADA"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2108 vertices, 2144 faces (4212 triangles)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stream split: "), std::string::npos);
  EXPECT_NE(r.out.find("connectivity"), std::string::npos);
  EXPECT_NE(r.out.find("texture"), std::string::npos);
  EXPECT_NE(r.out.find("image/png"), std::string::npos);
}

TEST(P25Info, JsonCarriesTheSameCounts) {
  CliRun r = Call(P25InfoMain, {"--json", Duck()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_NE(r.out.find("\"vertices\":2108"), std::string::npos) << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find("\"kind\":\"connectivity\""), std::string::npos);
  // 2144 polylist faces with 8436 corners: connectivity bytes are corners plus the normal and
  // texcoord index arrays, 4 bytes each.
  EXPECT_NE(r.out.find("\"elements\":2144"), std::string::npos);
}

TEST(P25Info, ErrorsAndUsage) {
  CliRun none = Call(P25InfoMain, {});
  EXPECT_EQ(none.code, kExitUsage);
  EXPECT_NE(none.err.find("usage"), std::string::npos);
  CliRun missing = Call(P25InfoMain, {"/nonexistent/x.dae"});
  EXPECT_EQ(missing.code, kExitError);
  EXPECT_NE(missing.err.find("/nonexistent/x.dae"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty());
  CliRun bad = Call(P25InfoMain, {"--frobnicate", Duck()});
  EXPECT_EQ(bad.code, kExitUsage);
  EXPECT_NE(bad.err.find("--frobnicate"), std::string::npos);
  CliRun conflict = Call(P25InfoMain, {"--json", "-q", Duck()});
  EXPECT_EQ(conflict.code, kExitUsage);
}

TEST(P25Enc, ChecksFlagsBeforeDoingAnyWork) {
  std::string dir = testing::TempDir("p25enc_flags");
  std::string out = dir + "/x.mp4";
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"-i", Duck(), "-o", out, "-qp", "32"},
           {"-i", Duck(), "-o", out, "-qp", "x"},
           {"-i", Duck(), "-o", out, "-m", "lzma"},
           {"-i", Duck(), "-o", out, "-m", "qbcr", "-pp", "diff"},
           {"-i", Duck(), "-o", out, "-b", "ascii"},
           {"-i", Duck(), "-o", dir + "/x.obj"},
           {"-i", Duck(), "-o", out, "-q", "-v"},
           {"-i", Duck(), "-o", out, "-pn", "parallelogram"},
           {"-o", out}}) {
    CliRun r = Call(P25EncMain, args);
    EXPECT_EQ(r.code, kExitUsage) << args.back() << ": " << r.err;
    EXPECT_FALSE(r.err.empty());
  }
  EXPECT_FALSE(Exists(out));  // nothing was written
  CliRun help = Call(P25EncMain, {"-h"});
  EXPECT_EQ(help.code, kExitOk);
  EXPECT_NE(help.out.find("-qp N"), std::string::npos);
  EXPECT_NE(help.out.find("(default 12)"), std::string::npos);
}

// Every tool words a bad flag through tools/cli_args.h: the tool, the flag, what it expects and
// what it got, then the usage line.
TEST(P25Tools, UsageErrorsNameTheToolTheFlagAndWhatWasExpected) {
  CliRun enc = Call(P25EncMain, {"-i", Duck(), "-o", "x.mp4", "-qp", "x"});
  EXPECT_EQ(enc.code, kExitUsage);
  EXPECT_EQ(enc.err.rfind("p25enc: -qp expects an integer 0..31 (bits), got 'x'\nusage: p25enc", 0),
            0u)
      << enc.err;
  CliRun dec = Call(P25DecMain, {"-i", Duck(), "--fps", "0"});
  EXPECT_EQ(dec.code, kExitUsage);
  EXPECT_NE(dec.err.find("p25dec: --fps expects a positive number <= 1e+06 (frames per second), "
                         "got '0'\n"),
            std::string::npos)
      << dec.err;
  CliRun info = Call(P25InfoMain, {Duck(), "--max-input-bytes"});
  EXPECT_EQ(info.code, kExitUsage);
  EXPECT_NE(info.err.find("p25info: --max-input-bytes expects a non-negative integer (bytes), but "
                          "it is the last argument\n"),
            std::string::npos)
      << info.err;
  CliRun diff = Call(P25DiffMain, {"--seed", "-1", Duck(), Duck()});
  EXPECT_EQ(diff.code, kExitUsage);
  EXPECT_NE(diff.err.find("p25diff: --seed expects a non-negative integer, got '-1'\n"),
            std::string::npos)
      << diff.err;
  CliRun stray = Call(P25DecMain, {"-i", Duck(), "--md5", "extra.dae"});
  EXPECT_EQ(stray.code, kExitUsage);
  EXPECT_NE(stray.err.find("p25dec: unexpected argument 'extra.dae'"), std::string::npos);
  CliRun two = Call(P25InfoMain, {Duck(), "b.dae"});
  EXPECT_EQ(two.code, kExitUsage);
  EXPECT_NE(two.err.find("p25info: more than one input ('" + Duck() + "' and 'b.dae')"),
            std::string::npos);
}

TEST(P25Dec, VerifyFailsWithExitThreeOnAWrongDigest) {
  CliRun md5 = Call(P25DecMain, {"-i", Duck(), "--md5"});
  ASSERT_EQ(md5.code, kExitOk) << md5.err;
  ASSERT_GE(md5.out.size(), 32u);
  std::string digest = md5.out.substr(0, 32);
  CliRun ok = Call(P25DecMain, {"-i", Duck(), "--verify", digest});
  EXPECT_EQ(ok.code, kExitOk) << ok.err;
  std::string wrong = digest;
  wrong[0] = wrong[0] == '0' ? '1' : '0';
  CliRun bad = Call(P25DecMain, {"-i", Duck(), "--verify", wrong});
  EXPECT_EQ(bad.code, kExitMismatch);
  EXPECT_NE(bad.err.find("mismatch"), std::string::npos);
}

TEST(P25Diff, IdenticalFilesAreZeroApartAndJsonHasBothSides) {
  CliRun r = Call(P25DiffMain, {"--samples", "2000", "--json", Duck(), Duck()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  size_t at = r.out.find("\"symmetric_hausdorff\":");
  ASSERT_NE(at, std::string::npos) << r.out;
  double h = std::stod(r.out.substr(at + 22));
  EXPECT_LT(h, 1e-9) << r.out;
  EXPECT_NE(r.out.find("\"a_to_b\""), std::string::npos);
  EXPECT_NE(r.out.find("\"b_to_a\""), std::string::npos);
  CliRun usage = Call(P25DiffMain, {Duck()});
  EXPECT_EQ(usage.code, kExitUsage);
}

TEST(P25Diff, MeasuresAnMp4RoundTripWithinTheQuantizationStep) {
  std::string mp4 = testing::TempDir("p25diff_mp4") + "/duck.mp4";
  CliRun enc = Call(P25EncMain, {"-q", "-i", Duck(), "-o", mp4});
  ASSERT_EQ(enc.code, kExitOk) << enc.err;
  CliRun r = Call(P25DiffMain, {"--samples", "20000", "--json", Duck(), mp4});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  size_t at = r.out.find("\"symmetric_hausdorff_rel\":");
  ASSERT_NE(at, std::string::npos) << r.out;
  double rel = std::stod(r.out.substr(at + 26));
  // 12-bit positions over the largest extent: a vertex moves at most sqrt(3)/2 steps of
  // extent/4095, and the extent is at most the diagonal.
  EXPECT_GT(rel, 0.0);
  EXPECT_LT(rel, std::sqrt(3.0) / 2 / 4095 * 1.01) << r.out;
}

}  // namespace
}  // namespace p25::tools
