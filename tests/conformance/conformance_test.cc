// The conformance suite (conformance/suite.tsv, docs/conformance.md) as a ctest: every stream
// decodes to the MD5 of its canonical dump, and every p25 golden stream is still what p25enc
// writes from its source with its flags. Rows on ../shared (the Open3DGC reference streams) need
// the shared data (skipped without it, an error under CI=true).
#include <gtest/gtest.h>

#include <cstdlib>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "tests/conformance/suite_rows.h"
#include "tests/testing/shared_data.h"
#include "tools/p25dec_lib.h"
#include "tools/p25enc_lib.h"

namespace p25 {
namespace {

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

TEST(Conformance, SuiteIsComplete) {
  const std::vector<Row> rows = LoadSuite();
  int golden = 0, shared = 0;
  for (const Row& r : rows) {
    EXPECT_EQ(r.md5.size(), 32u) << r.file;
    (r.file.rfind("shared:", 0) == 0 ? shared : golden)++;
  }
  EXPECT_GE(golden, 19);
  EXPECT_GE(shared, 11);
}

TEST(Conformance, EveryStreamDecodesToItsMd5) {
  const std::vector<Row> rows = LoadSuite();
  ASSERT_FALSE(rows.empty());
  for (const Row& r : rows) {
    std::string path;
    if (r.file.rfind("shared:", 0) == 0) {
      if (testing::SharedDir().empty()) continue;  // P25_REQUIRE_SHARED below reports it
      path = testing::SharedPath(r.file.substr(7));
    } else {
      path = testing::RepoPath("conformance/" + r.file);
    }
    std::ostringstream out, err;
    const int code = tools::P25DecMain({"-q", "-i", path, "--verify", r.md5}, out, err);
    EXPECT_EQ(code, 0) << r.file << " (" << r.what << "): " << err.str() << out.str();
  }
  P25_REQUIRE_SHARED();
}

TEST(Conformance, GoldenStreamsAreStillWhatTheEncoderWrites) {
  // A COLLADA description of an input without dates (a BVH clip) carries the writer's time:
  // the golden streams were made at the epoch (conformance/make_golden.sh).
  ::setenv("SOURCE_DATE_EPOCH", "0", 1);
  const std::string dir = testing::TempDir("conformance");
  for (const Row& r : LoadSuite()) {
    if (r.source == "-") continue;
    const std::string out_path = dir + "/" + r.file.substr(r.file.rfind('/') + 1);
    std::vector<std::string> args = {
        "-q", "--no-progress", "-i", testing::RepoPath("conformance/" + r.source), "-o", out_path};
    for (const std::string& f : Split(r.flags)) args.push_back(f);
    std::ostringstream out, err;
    ASSERT_EQ(tools::P25EncMain(args, out, err), 0) << r.file << ": " << err.str();
    std::vector<uint8_t> a, b;
    ASSERT_TRUE(ReadFileBytes(out_path, 1 << 26, &a).ok());
    ASSERT_TRUE(ReadFileBytes(testing::RepoPath("conformance/" + r.file), 1 << 26, &b).ok());
    EXPECT_TRUE(a == b) << r.file << " no longer re-encodes byte for byte from " << r.source << " "
                        << r.flags << " (a format change must add new golden streams: "
                        << "docs/conformance.md)";
  }
}

// The verifier must notice a wrong MD5 and a changed stream (the suite could not fail otherwise).
TEST(Conformance, MismatchesAreReported) {
  const std::vector<Row> rows = LoadSuite();
  ASSERT_FALSE(rows.empty());
  const Row& r = rows.front();
  const std::string path = testing::RepoPath("conformance/" + r.file);
  std::string wrong = r.md5;
  wrong[0] = wrong[0] == '0' ? '1' : '0';
  std::ostringstream out, err;
  EXPECT_EQ(tools::P25DecMain({"-q", "-i", path, "--verify", wrong}, out, err), 3);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(path, 1 << 26, &bytes).ok());
  bytes[bytes.size() - 3] ^= 0x40;  // inside the last attribute's arithmetic-coded bytes
  const std::string changed = testing::TempDir("conformance") + "/changed.s3d";
  ASSERT_TRUE(WriteFileAtomic(changed, bytes).ok());
  std::ostringstream out2, err2;
  EXPECT_NE(tools::P25DecMain({"-q", "-i", changed, "--verify", r.md5}, out2, err2), 0);
}

}  // namespace
}  // namespace p25
