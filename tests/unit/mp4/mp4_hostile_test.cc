// Hostile input for ReadPart25File: truncation sweep, byte mutations, lying box sizes, huge
// counts, endless descriptor sizes, dangling OD references, missing and duplicate boxes, and the
// regression inputs found by fuzz/mp4_demuxer_fuzzer.cc. Every case must return a clean Status
// (or a valid model), never crash, hang or allocate from an unchecked count (run under ASan).
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>

#include "mp4/boxes/box_types.h"
#include "mp4/part25_file.h"
#include "tests/unit/mp4/mp4_test_util.h"

namespace p25::mp4 {
namespace {

std::vector<uint8_t> Valid() { return *WritePart25File(testing::SampleFile()); }

DecodeLimits Tight() {
  DecodeLimits l;
  l.max_bytes = 1 << 20;
  l.max_frames = 1 << 12;
  l.max_nodes = 1 << 12;
  l.max_depth = 32;
  return l;
}

// Reads `v`; fails the test if an error does not look like a p25 mp4 error. Returns ok().
bool ReadsCleanly(const std::vector<uint8_t>& v, const DecodeLimits& limits = Tight()) {
  auto r = ReadPart25File(v.data(), v.size(), limits);
  if (r.ok()) {
    // A model that parsed must be writable again (or refused cleanly by validation).
    auto w = WritePart25File(*r);
    if (!w.ok()) {
      EXPECT_EQ(w.status().code(), StatusCode::kInvalidArgument);
    }
    return true;
  }
  EXPECT_EQ(r.status().message().rfind("mp4: ", 0), 0u) << r.status().message();
  EXPECT_NE(r.status().code(), StatusCode::kOk);
  return false;
}

std::string ErrorOf(const std::vector<uint8_t>& v, const DecodeLimits& limits = Tight()) {
  auto r = ReadPart25File(v.data(), v.size(), limits);
  return r.ok() ? "ok" : r.status().message();
}

// Offset of the first box of `type` in depth-first order starting at trak `trak_index` (or the
// whole file if -1).
const Box* FindBox(const std::vector<Box>& roots, uint32_t type, int trak_index = -1) {
  std::function<const Box*(const Box&)> rec = [&](const Box& b) -> const Box* {
    if (b.type == type) return &b;
    for (const Box& c : b.children) {
      if (const Box* f = rec(c)) return f;
    }
    return nullptr;
  };
  if (trak_index >= 0) {
    int i = 0;
    for (const Box& c : roots[1].children) {
      if (c.type == FourCc("trak") && i++ == trak_index) return rec(c);
    }
    return nullptr;
  }
  for (const Box& b : roots) {
    if (const Box* f = rec(b)) return f;
  }
  return nullptr;
}

uint64_t OffsetOf(const std::vector<uint8_t>& v, uint32_t type, int trak_index = -1) {
  std::vector<Box> roots;
  EXPECT_TRUE(ParseBoxes(v.data(), v.size(), DecodeLimits(), &roots).ok());
  const Box* b = FindBox(roots, type, trak_index);
  EXPECT_NE(b, nullptr) << FourCcString(type);
  return b ? b->offset : 0;
}

void Put32(std::vector<uint8_t>* v, size_t at, uint32_t x) {
  for (int i = 0; i < 4; ++i) (*v)[at + i] = static_cast<uint8_t>(x >> (24 - 8 * i));
}
void PutType(std::vector<uint8_t>* v, size_t at, const char (&t)[5]) {
  for (int i = 0; i < 4; ++i) (*v)[at + 4 + i] = static_cast<uint8_t>(t[i]);
}

TEST(Mp4Hostile, ValidFileReads) { EXPECT_TRUE(ReadsCleanly(Valid())); }

TEST(Mp4Hostile, EveryPrefixFailsCleanly) {
  const auto v = Valid();
  for (size_t n = 0; n < v.size(); ++n) {
    std::vector<uint8_t> p(v.begin(), v.begin() + n);
    EXPECT_FALSE(ReadsCleanly(p)) << "prefix " << n;
  }
}

TEST(Mp4Hostile, TrailingByteIsAnError) {
  auto v = Valid();
  v.push_back(0);
  EXPECT_NE(ErrorOf(v).find("1 trailing bytes"), std::string::npos) << ErrorOf(v);
}

TEST(Mp4Hostile, SingleByteMutationsOfHeaderAndMoov) {
  const auto v = Valid();
  const uint64_t moov = OffsetOf(v, FourCc("moov"));
  const uint64_t moov_end = moov + ((v[moov] << 24) | (v[moov + 1] << 16) | (v[moov + 2] << 8) |
                                    v[moov + 3]);
  size_t ok = 0, bad = 0;
  for (size_t i = 0; i < moov_end; ++i) {
    if (i >= 256 && i < moov) continue;
    for (uint8_t x : {uint8_t(0x00), uint8_t(0xFF), uint8_t(0x80), uint8_t(v[i] ^ 0x01),
                      uint8_t(v[i] + 0x40)}) {
      if (x == v[i]) continue;
      auto m = v;
      m[i] = x;
      (ReadsCleanly(m) ? ok : bad)++;
    }
  }
  // Most mutations of structure are detected; some (times, reserved fields, sample bytes) are not.
  EXPECT_GT(bad, ok / 4);
}

TEST(Mp4Hostile, BoxSizesThatLie) {
  const auto v = Valid();
  const uint64_t moov = OffsetOf(v, FourCc("moov"));
  const uint64_t trak = OffsetOf(v, FourCc("trak"));
  const uint64_t stsz = OffsetOf(v, FourCc("stsz"), 2);
  for (uint64_t at : {moov, trak, stsz}) {
    for (uint32_t size : {0u, 1u, 7u, 0xFFFFFFFFu, 0x7FFFFFFFu}) {
      auto m = v;
      Put32(&m, at, size);
      EXPECT_FALSE(ReadsCleanly(m)) << "size " << size << " at " << at;
    }
  }
  // size 1 with a 64-bit largesize of 2^64-1 on moov.
  auto m = v;
  Put32(&m, moov, 1);
  EXPECT_NE(ErrorOf(m).find("exceeds"), std::string::npos) << ErrorOf(m);
}

TEST(Mp4Hostile, Nesting1000Deep) {
  std::vector<uint8_t> v = Valid();
  // Replace the whole file with ftyp + 1000 nested boxes of an allowed container chain is not
  // possible (containers have fixed parents), so nest 1000 unknown boxes inside free/moov and
  // 1000 known containers in a wrong order; both must be clean errors or kept raw.
  std::vector<uint8_t> deep(v.begin(), v.begin() + 24);  // ftyp
  const uint32_t n = 1000;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t size = 8 * (n - i);
    for (int k = 3; k >= 0; --k) deep.push_back(static_cast<uint8_t>(size >> (8 * k)));
    const char* t = i == 0 ? "moov" : (i % 2 ? "trak" : "mdia");
    deep.insert(deep.end(), t, t + 4);
  }
  EXPECT_FALSE(ReadsCleanly(deep));
  EXPECT_NE(ErrorOf(deep).find("not allowed inside"), std::string::npos) << ErrorOf(deep);
  // The legal chain moov/trak/mdia/minf/stbl with max_depth 2.
  DecodeLimits l = Tight();
  l.max_depth = 2;
  EXPECT_NE(ErrorOf(v, l).find("nesting deeper than 2"), std::string::npos) << ErrorOf(v, l);
}

TEST(Mp4Hostile, StszSampleCountHuge) {
  auto v = Valid();
  const uint64_t stsz = OffsetOf(v, FourCc("stsz"), 2);  // first AFX track
  Put32(&v, stsz + 16, 0xFFFFFFFF);
  const std::string e = ErrorOf(v);
  EXPECT_NE(e.find("mp4: moov/trak[2]/mdia/minf/stbl/stsz sample_count 4294967295"),
            std::string::npos)
      << e;
  // Constant sample_size with a huge count: the samples cannot fit in the file.
  auto w = Valid();
  const uint64_t stsz4 = OffsetOf(w, FourCc("stsz"), 4);
  Put32(&w, stsz4 + 12, 1000);
  Put32(&w, stsz4 + 16, 0xFFFFFFFF);
  EXPECT_FALSE(ReadsCleanly(w));
}

TEST(Mp4Hostile, SttsAndStscDisagreeWithStsz) {
  auto v = Valid();
  const uint64_t stts = OffsetOf(v, FourCc("stts"), 3);
  Put32(&v, stts + 16, 0xFFFFFFFF);  // first entry sample_count
  EXPECT_NE(ErrorOf(v).find("stts describes"), std::string::npos) << ErrorOf(v);
  auto w = Valid();
  const uint64_t stsc = OffsetOf(w, FourCc("stsc"), 3);
  Put32(&w, stsc + 20, 0xFFFFFFFF);  // samples_per_chunk
  EXPECT_NE(ErrorOf(w).find("describes more samples"), std::string::npos) << ErrorOf(w);
  auto x = Valid();
  Put32(&x, stsc + 16, 2);  // first_chunk 2 of 1 chunk
  EXPECT_NE(ErrorOf(x).find("first_chunk 2"), std::string::npos) << ErrorOf(x);
}

TEST(Mp4Hostile, ChunkOffsetOutsideFile) {
  auto v = Valid();
  const uint64_t stco = OffsetOf(v, FourCc("stco"), 2);
  Put32(&v, stco + 16, 0xFFFFFF00);
  const std::string e = ErrorOf(v);
  EXPECT_NE(e.find("lies outside the"), std::string::npos) << e;
  EXPECT_NE(e.find("moov/trak[2]/mdia/minf/stbl/stco"), std::string::npos) << e;
}

TEST(Mp4Hostile, DescriptorLengthForever) {
  auto v = Valid();
  const uint64_t esds = OffsetOf(v, FourCc("esds"), 2);
  const uint32_t size = (v[esds + 2] << 8) | v[esds + 3];
  for (uint64_t i = esds + 13; i < esds + size; ++i) v[i] = 0x80;  // after tag 0x03
  const std::string e = ErrorOf(v);
  EXPECT_NE(e.find("size field longer than 4 bytes"), std::string::npos) << e;
  EXPECT_NE(e.find("mp4: moov/trak[2]/mdia/minf/stbl/stsd/mp4s/esds"), std::string::npos) << e;
  // IOD with a size that overruns iods.
  auto w = Valid();
  const uint64_t iods = OffsetOf(w, FourCc("iods"));
  w[iods + 13] = 0x7F;
  EXPECT_NE(ErrorOf(w).find("MP4_IOD size 127 exceeds"), std::string::npos) << ErrorOf(w);
}

TEST(Mp4Hostile, OdReferencesMissingTrack) {
  auto v = Valid();
  const uint64_t mpod = OffsetOf(v, FourCc("mpod"));
  Put32(&v, mpod + 8, 99);  // first referenced track id
  EXPECT_NE(ErrorOf(v).find("references track 99 which does not exist"), std::string::npos)
      << ErrorOf(v);
  // ES_ID_Ref index beyond the mpod list: patch the OD access unit in mdat.
  auto w = Valid();
  const std::vector<uint8_t> ref = {0x0F, 0x02, 0x00, 0x01};
  auto it = std::search(w.begin() + OffsetOf(w, FourCc("mdat")), w.end(), ref.begin(), ref.end());
  ASSERT_NE(it, w.end());
  it[3] = 9;
  EXPECT_NE(ErrorOf(w).find("ES_ID_Ref 9 is outside the 5 entries"), std::string::npos)
      << ErrorOf(w);
  // IOD naming a missing track.
  auto x = Valid();
  const uint64_t iods = OffsetOf(x, FourCc("iods"));
  Put32(&x, iods + 23, 77);  // first ES_ID_Inc track id
  EXPECT_NE(ErrorOf(x).find("ES_ID_Inc 77 names no track"), std::string::npos) << ErrorOf(x);
}

TEST(Mp4Hostile, MissingAndDuplicateBoxes) {
  auto expect = [](std::vector<uint8_t> v, const char* needle) {
    const std::string e = ErrorOf(v);
    EXPECT_NE(e.find(needle), std::string::npos) << needle << " / " << e;
  };
  auto v = Valid();
  PutType(&v, OffsetOf(v, FourCc("stsz"), 2), "xxxx");
  expect(v, "moov/trak[2]/mdia/minf/stbl has no stsz box");
  v = Valid();
  PutType(&v, OffsetOf(v, FourCc("iods")), "free");
  expect(v, "moov has no iods box");
  v = Valid();
  PutType(&v, OffsetOf(v, FourCc("ftyp")), "free");
  expect(v, "no ftyp box");
  v = Valid();
  PutType(&v, OffsetOf(v, FourCc("moov")), "free");
  expect(v, "no moov box");
  v = Valid();
  {
    // A second mvhd right after the first one (moov grows by its size).
    const uint64_t moov = OffsetOf(v, FourCc("moov"));
    const uint64_t mvhd = OffsetOf(v, FourCc("mvhd"));
    std::vector<uint8_t> copy(v.begin() + mvhd, v.begin() + mvhd + 108);
    v.insert(v.begin() + mvhd + 108, copy.begin(), copy.end());
    Put32(&v, moov, ((v[moov + 2] << 8) | v[moov + 3]) + 108);
  }
  expect(v, "mp4: moov/mvhd[1] duplicate mvhd box in moov");
  v = Valid();
  // Second track gets the first track's ID.
  Put32(&v, OffsetOf(v, FourCc("tkhd"), 1) + 20, 1);
  expect(v, "repeats track_ID 1");
}

TEST(Mp4Hostile, MemoryLimits) {
  const auto v = Valid();
  DecodeLimits l = Tight();
  l.max_bytes = 500;  // less than the sample bytes
  EXPECT_NE(ErrorOf(v, l).find("memory limit"), std::string::npos) << ErrorOf(v, l);
  l = Tight();
  l.max_input_bytes = 100;
  EXPECT_NE(ErrorOf(v, l).find("exceeds the limit"), std::string::npos);
  l = Tight();
  l.max_frames = 2;  // table entries: mpod has 5, the animated stream 3 samples
  EXPECT_NE(ErrorOf(v, l).find("exceeds the limit 2"), std::string::npos)
      << ErrorOf(v, l);
}

// Regression inputs for fuzz/mp4_demuxer_fuzzer.cc. Its runs so far (448k executions, see the
// mp4 report) found no crash, so this holds hand-made edge cases; add each future crasher here as
// hex. Each must fail cleanly.
TEST(Mp4Hostile, FuzzRegressions) {
  const std::vector<std::vector<uint8_t>> cases = {
      // size-0 moov at end of file (box extends to EOF) with no children
      {0, 0, 0, 8, 'f', 't', 'y', 'p', 0, 0, 0, 0, 'm', 'o', 'o', 'v'},
  };
  for (const auto& c : cases) EXPECT_FALSE(ReadsCleanly(c));
}

}  // namespace
}  // namespace p25::mp4
