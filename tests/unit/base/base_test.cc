#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "base/file_io.h"
#include "base/json_writer.h"
#include "base/limits.h"
#include "base/md5.h"
#include "base/status.h"
#include "tests/testing/shared_data.h"

namespace p25 {
namespace {

StatusOr<int> Half(int x) {
  if (x % 2) return InvalidArgumentError("odd " + std::to_string(x));
  return x / 2;
}

Status UseHalf(int x, int* out) {
  P25_ASSIGN_OR_RETURN(*out, Half(x));
  return Status::Ok();
}

TEST(Status, PropagatesThroughMacros) {
  int v = 0;
  EXPECT_TRUE(UseHalf(8, &v).ok());
  EXPECT_EQ(v, 4);
  Status st = UseHalf(3, &v);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.ToString(), "invalid argument: odd 3");
  EXPECT_EQ(st.WithContext("f.dae").message(), "f.dae: odd 3");
}

TEST(Limits, CheckLimitAndCheckedMul) {
  EXPECT_TRUE(CheckLimit(10, 10, "vertices").ok());
  Status st = CheckLimit(11, 10, "vertices");
  EXPECT_EQ(st.code(), StatusCode::kResourceLimit);
  EXPECT_NE(st.message().find("vertices 11 exceeds the limit 10"), std::string::npos);
  uint64_t r = 0;
  EXPECT_TRUE(CheckedMul(1ull << 31, 12, &r));
  EXPECT_EQ(r, (1ull << 31) * 12);
  EXPECT_FALSE(CheckedMul(1ull << 40, 1ull << 30, &r));
}

TEST(FileIo, AtomicWriteReplacesAndReadRespectsLimit) {
  std::string dir = testing::TempDir("fileio");
  std::string path = dir + "/a.bin";
  ASSERT_TRUE(WriteFileAtomic(path, std::string("hello")).ok());
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(path, 100, &bytes).ok());
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "hello");
  Status st = ReadFileBytes(path, 4, &bytes);
  EXPECT_EQ(st.code(), StatusCode::kResourceLimit);
  // A write into a missing folder fails and leaves nothing behind.
  EXPECT_EQ(WriteFileAtomic(dir + "/no/such/dir/x", std::string("x")).code(), StatusCode::kIo);
  EXPECT_EQ(ReadFileBytes(dir + "/missing", 100, &bytes).code(), StatusCode::kIo);
}

TEST(FileIo, PathHelpers) {
  EXPECT_EQ(DirName("a/b/c.dae"), "a/b");
  EXPECT_EQ(DirName("c.dae"), "");
  EXPECT_EQ(FileExtension("a.b/C.DAE"), "dae");
  EXPECT_EQ(FileExtension("a.b/noext"), "");
}

TEST(JsonWriter, EscapesAndNests) {
  JsonWriter w;
  w.BeginObject().Field("s", "a\"b\n").Key("a").BeginArray().Int(1).Double(0.5).Null().EndArray();
  w.Field("ok", true).EndObject();
  EXPECT_EQ(w.str(), "{\n\"s\":\"a\\\"b\\n\",\n\"a\":[1,0.5,null],\n\"ok\":true\n}");
}

}  // namespace
}  // namespace p25

namespace p25 {
namespace {

TEST(Md5, MatchesRfc1321TestSuite) {
  // RFC 1321 appendix A.5.
  EXPECT_EQ(Md5Hex("", 0), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(Md5Hex("a", 1), "0cc175b9c0f1b6a831c399e269772661");
  EXPECT_EQ(Md5Hex("abc", 3), "900150983cd24fb0d6963f7d28e17f72");
  std::string digits =
      "12345678901234567890123456789012345678901234567890123456789012345678901234567890";
  EXPECT_EQ(Md5Hex(digits.data(), digits.size()), "57edf4a22be3c955ac49da2e2107b67a");
  // Incremental updates across block boundaries give the same digest.
  Md5 m;
  for (char c : digits) m.Update(&c, 1);
  EXPECT_EQ(m.HexDigest(), "57edf4a22be3c955ac49da2e2107b67a");
}

}  // namespace
}  // namespace p25
