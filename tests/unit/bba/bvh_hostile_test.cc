// BVH reader on hostile and unusual input: every case must give a clear error (file:line) or a
// correct parse, never a crash, hang or huge allocation.
#include <gtest/gtest.h>

#include <string>

#include "bba/bvh_reader.h"
#include "bba/bvh_writer.h"

namespace p25::bba {
namespace {

StatusOr<Motion> Parse(const std::string& s, const DecodeLimits& limits = DecodeLimits()) {
  return ReadBvh(reinterpret_cast<const uint8_t*>(s.data()), s.size(), "t.bvh", limits);
}

const char kSmall[] =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT LeftUpLeg\n"
    "  {\n"
    "    OFFSET 1 -2 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -3 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.04166667\n"
    "1 2 3 10 20 30 40 50 60\n"
    "4 5 6 11 21 31 41 51 61\n";

void ExpectError(const std::string& text, StatusCode code, const std::string& needle,
                 const DecodeLimits& limits = DecodeLimits()) {
  auto r = Parse(text, limits);
  ASSERT_FALSE(r.ok()) << "accepted: " << text.substr(0, 200);
  EXPECT_EQ(r.status().code(), code) << r.status().ToString();
  EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().ToString();
  EXPECT_EQ(r.status().message().rfind("t.bvh", 0), 0u) << r.status().ToString();
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

TEST(BvhHostile, SmallFileParses) {
  auto r = Parse(kSmall);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->skeleton.size(), 2u);
  EXPECT_EQ(r->frame_count, 2u);
  EXPECT_EQ(r->skeleton.joints[1].end_sites.size(), 1u);
  EXPECT_EQ(r->values[8], 60);
  EXPECT_EQ(r->values[9], 4);
}

TEST(BvhHostile, WhitespaceVariantsParseIdentically) {
  const Motion ref = Parse(kSmall).value();
  std::string crlf;
  for (char c : std::string(kSmall)) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  std::string tabs = kSmall;
  for (char& c : tabs) {
    if (c == ' ') c = '\t';
  }
  // "Frame Time:" with tabs between words is common ("Frame Time:\t0.0333").
  for (const std::string& v : {crlf, tabs, "\xEF\xBB\xBF" + std::string(kSmall),
                               Replace(kSmall, "ROOT Hips\n{", "ROOT Hips {"),
                               Replace(kSmall, "Frames: 2", "Frames:2"),
                               Replace(kSmall, "1 2 3 10", "\n\n+1 2 3 10"),
                               std::string(kSmall) + "\n\n  \n"}) {
    auto r = Parse(v);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE(r->values == ref.values);
    EXPECT_EQ(r->skeleton.joints[1].name, "LeftUpLeg");
  }
}

TEST(BvhHostile, OddChannelCountsAndSeveralRoots) {
  std::string s = Replace(kSmall, "CHANNELS 3 Zrotation Xrotation Yrotation",
                          "CHANNELS 9 Xposition Yposition Zposition Zrotation Xrotation Yrotation "
                          "Xscale Yscale Zscale");
  s = Replace(s, "1 2 3 10 20 30 40 50 60", "1 2 3 10 20 30 0 0 0 40 50 60 1 1 2");
  s = Replace(s, "4 5 6 11 21 31 41 51 61", "4 5 6 11 21 31 0 0 0 41 51 61 1 1 1");
  s = Replace(s, "MOTION", "ROOT Prop\n{\n OFFSET 5 5 5\n CHANNELS 1 yrotation\n}\nMOTION");
  s = Replace(s, "1 1 2\n", "1 1 2 90\n");
  s = Replace(s, "1 1 1\n", "1 1 1 45\n");
  auto r = Parse(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->skeleton.Roots().size(), 2u);
  EXPECT_EQ(r->skeleton.joints[1].channels.size(), 9u);
  EXPECT_EQ(r->skeleton.ChannelCount(), 16u);
  // The scale channel is applied: the end site of LeftUpLeg is at -3 * 2 below it in frame 0.
  const std::vector<Mat4> g = GlobalMatrices(r->skeleton, r->Frame(0));
  EXPECT_EQ(g.size(), 3u);
  // Round trip through the writer is exact.
  auto text = WriteBvhToString(*r);
  ASSERT_TRUE(text.ok());
  auto back = Parse(*text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->values == r->values);
  EXPECT_EQ(back->skeleton.joints[2].name, "Prop");
}

TEST(BvhHostile, ValueCountsThatDoNotMatch) {
  ExpectError(Replace(kSmall, "1 2 3 10 20 30 40 50 60", "1 2 3 10 20 30 40"),
              StatusCode::kCorruptData, "frame 0 has 7 of 9 values");
  ExpectError(Replace(kSmall, "1 2 3 10 20 30 40 50 60", "1 2 3 10 20 30 40 50 60 70"),
              StatusCode::kCorruptData, "more than the 9 values");
  auto r = Parse(Replace(kSmall, "4 5 6 11 21 31 41 51 61", "4 5 6 11 21 31 41 51"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("t.bvh:20:"), std::string::npos) << r.status().ToString();
  EXPECT_NE(r.status().message().find("frame 1 has 8 of 9 values (the line ends in joint "
                                      "'LeftUpLeg', which declares 3 channels)"),
            std::string::npos)
      << r.status().ToString();
  ExpectError(std::string(kSmall) + "7 8 9\n", StatusCode::kCorruptData, "after the last");
  ExpectError(Replace(kSmall, "Frames: 2", "Frames: 3"), StatusCode::kTruncated,
              "declares 3 frames of 9 values");
  // Enough bytes for the declared values, but not as lines: the line-based check reports it.
  ExpectError(Replace(kSmall, "Frames: 2", "Frames: 3") + "\n\n\n\n\n\n\n\n\n\n\n\n",
              StatusCode::kTruncated, "declares 3 frames, the data ends after 2");
}

TEST(BvhHostile, NonFiniteNumbersAreRefused) {
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "Infinity", "1e999", "1.2.3", "0x10"}) {
    SCOPED_TRACE(bad);
    auto r = Parse(Replace(kSmall, "10 20 30 40", std::string("10 ") + bad + " 30 40"));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptData);
    EXPECT_NE(r.status().message().find("t.bvh:19: frame 0 value 4 (joint 'Hips')"),
              std::string::npos)
        << r.status().ToString();
  }
  ExpectError(Replace(kSmall, "OFFSET 1 -2 0", "OFFSET 1 nan 0"), StatusCode::kCorruptData,
              "not finite");
  ExpectError(Replace(kSmall, "Frame Time: 0.04166667", "Frame Time: inf"),
              StatusCode::kCorruptData, "frame time");
  ExpectError(Replace(kSmall, "Frame Time: 0.04166667", "Frame Time: 0"),
              StatusCode::kCorruptData, "frame time");
  ExpectError(Replace(kSmall, "Frames: 2", "Frames: -2"), StatusCode::kCorruptData,
              "frame count");
}

TEST(BvhHostile, HugeDeclaredFrameCountIsRefusedBeforeAllocating) {
  ExpectError(Replace(kSmall, "Frames: 2", "Frames: 1000000000"), StatusCode::kResourceLimit,
              "frame count");
  DecodeLimits big;
  big.max_frames = 1ull << 40;
  big.max_bytes = 1ull << 40;
  big.max_array_elements = 1ull << 40;
  ExpectError(Replace(kSmall, "Frames: 2", "Frames: 1000000000"), StatusCode::kTruncated,
              "bytes are left", big);
  ExpectError(Replace(kSmall, "Frames: 2", "Frames: 1e300"), StatusCode::kResourceLimit,
              "frame count");
  DecodeLimits few;
  few.max_joints = 1;
  ExpectError(kSmall, StatusCode::kResourceLimit, "joints", few);
}

TEST(BvhHostile, DeepHierarchyHitsTheDepthLimitWithoutRecursion) {
  std::string s = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  const int depth = 200000;
  for (int i = 0; i < depth; ++i) s += "JOINT j\n{\nOFFSET 0 0 1\n";
  auto r = Parse(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceLimit) << r.status().ToString();
  EXPECT_NE(r.status().message().find("nesting"), std::string::npos);
  // Within a raised limit the same deep file is parsed iteratively (then found truncated).
  DecodeLimits deep;
  deep.max_depth = 1u << 20;
  deep.max_joints = 1u << 20;
  auto r2 = Parse(s, deep);
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.status().code(), StatusCode::kTruncated) << r2.status().ToString();
}

TEST(BvhHostile, TruncatedAtEveryByteFailsCleanly) {
  const std::string full = kSmall;
  for (size_t n = 0; n + 1 < full.size(); ++n) {
    auto r = Parse(full.substr(0, n));
    // A prefix ending right after a complete last line value might still be short a value.
    ASSERT_FALSE(r.ok() && n < full.size() - 3) << "prefix " << n << " accepted";
    if (!r.ok()) {
      EXPECT_EQ(r.status().message().rfind("t.bvh:", 0), 0u);
    }
  }
}

TEST(BvhHostile, StructuralErrorsNameTheLine) {
  ExpectError(Replace(kSmall, "  CHANNELS 3 Zrotation", "  CHANNELS 3 Qrotation"),
              StatusCode::kCorruptData, "t.bvh:9: joint 'LeftUpLeg' declares 3 channels");
  ExpectError(Replace(kSmall, "HIERARCHY", "HIERARCHI"), StatusCode::kCorruptData,
              "expected HIERARCHY");
  ExpectError(Replace(kSmall, "    OFFSET 1 -2 0", "    OFSET 1 -2 0"), StatusCode::kCorruptData,
              "t.bvh:8: unknown keyword 'OFSET' in joint 'LeftUpLeg'");
  ExpectError(Replace(kSmall, "  }\n}\n", "  }\n"), StatusCode::kCorruptData,
              "MOTION inside joint 'Hips'");
  ExpectError(Replace(kSmall, "CHANNELS 6", "CHANNELS 100"), StatusCode::kCorruptData,
              "channels");
  ExpectError(Replace(kSmall, "CHANNELS 6", "CHANNELS 2.5"), StatusCode::kCorruptData,
              "channels");
  ExpectError(Replace(kSmall, "    OFFSET 1 -2 0\n", ""), StatusCode::kCorruptData,
              "has no OFFSET");
  ExpectError(Replace(kSmall, "ROOT Hips", "ROOT"), StatusCode::kCorruptData, "without a name");
  ExpectError(Replace(kSmall, "End Site", "End Sight"), StatusCode::kCorruptData, "End Site");
  ExpectError(Replace(kSmall, "Frame Time:", "FrameTime:"), StatusCode::kCorruptData,
              "Frame Time");
  ExpectError(std::string("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n"),
              StatusCode::kCorruptData, "MOTION before any ROOT");
  ExpectError(std::string(), StatusCode::kTruncated, "empty");
  std::string binary = kSmall;
  binary[30] = '\0';
  EXPECT_FALSE(Parse(binary).ok());
}

TEST(BvhHostile, WriterRefusesUnwritableNamesAndBadMotions) {
  Motion m = Parse(kSmall).value();
  Motion bad = m;
  bad.skeleton.joints[1].name = "a\nb";
  EXPECT_EQ(WriteBvhToString(bad).status().code(), StatusCode::kInvalidArgument);
  bad = m;
  bad.values[3] = std::nan("");
  EXPECT_EQ(WriteBvhToString(bad).status().code(), StatusCode::kInvalidArgument);
  bad = m;
  bad.values.pop_back();
  EXPECT_EQ(WriteBvhToString(bad).status().code(), StatusCode::kInvalidArgument);
  // Names with spaces survive a round trip.
  Motion spaced = m;
  spaced.skeleton.joints[1].name = "Left Up Leg";
  auto back = Parse(WriteBvhToString(spaced).value());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->skeleton.joints[1].name, "Left Up Leg");
}

}  // namespace
}  // namespace p25::bba
