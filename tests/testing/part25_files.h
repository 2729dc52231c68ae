// Test helpers for MPEG-4 Part 25 files: reading back what a file stores as its scene
// description, and swapping in a hand-edited description (hostile-input tests) while keeping
// the file's elementary streams. Header-only: for tests that link mp4/ and part25/.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/status.h"
#include "mp4/part25_file.h"
#include "part25/gzip.h"

namespace p25::testing {

// `f` written as MP4 bytes and read back, as a decoder meets it in a file.
inline StatusOr<mp4::Part25File> WrittenAndRead(const mp4::Part25File& f) {
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, mp4::WritePart25File(f));
  return mp4::ReadPart25File(bytes.data(), bytes.size(), {});
}

// The XML of the file's scene description (its one sample, gzip'd as p25enc writes it).
inline StatusOr<std::string> StoredDescription(const mp4::Part25File& f) {
  if (f.scene.samples.size() != 1) return CorruptDataError("not one scene description sample");
  const std::vector<uint8_t>& z = f.scene.samples[0].data;
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> xml,
                       part25::GzipDecompress(z.data(), z.size(), 1 << 26));
  return std::string(xml.begin(), xml.end());
}

// `f` with its scene description replaced by `xml`, stored uncompressed in `schema`.
inline mp4::Part25File WithDescription(const mp4::Part25File& f, const std::string& xml,
                                       mp4::SceneSchema schema) {
  mp4::Part25File out = f;
  mp4::SceneConfig sc;
  sc.schema = schema;
  sc.binarization = mp4::Binarization::kNone;
  out.scene.decoder_specific_info = mp4::EncodeSceneConfig(sc);
  out.scene.samples.resize(1);
  out.scene.samples[0].data.assign(xml.begin(), xml.end());
  return out;
}

// `text` with its first `from` replaced by `to`; a test failure when `from` is not in it.
inline std::string ReplacedOnce(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

}  // namespace p25::testing
