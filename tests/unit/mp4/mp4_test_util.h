// Shared fixtures for the mp4 tests: a small Part 25 file model with every kind of track.
#pragma once

#include <cstdint>
#include <vector>

#include "mp4/part25_file.h"

namespace p25::mp4::testing {

inline std::vector<uint8_t> Pattern(size_t n, uint8_t seed) {
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(seed + i * 7 + (i >> 5));
  return v;
}

// Scene (2 samples), OD track, 2 SC3DMC streams (one with 3 samples, one non-sync), a BBA stream,
// a PNG and a JPEG texture.
inline Part25File SampleFile() {
  Part25File f;
  f.scene.track_id = 1;
  f.scene.object_type_indication = kOtiP25SceneXml;
  f.scene.stream_type = kStreamTypeSceneDescription;
  f.scene.decoder_specific_info = EncodeSceneConfig({SceneSchema::kX3d, Binarization::kGzip});
  f.scene.samples.push_back({Pattern(300, 1), 1000, true});
  f.scene.samples.push_back({Pattern(40, 2), 500, true});
  f.od_track_id = 2;
  f.streams.push_back(MakeAfxStream(3, 10, kAfxSc3dmc, Pattern(1000, 3), 1000));
  ElementaryStream anim = MakeAfxStream(4, 11, kAfxSc3dmc, Pattern(64, 4), 40);
  anim.samples.push_back({Pattern(64, 5), 40, false});
  anim.samples.push_back({Pattern(70, 6), 40, true});
  anim.timescale = 25;
  f.streams.push_back(std::move(anim));
  f.streams.push_back(MakeAfxStream(5, 12, kAfxBba, Pattern(90, 7), 1000));
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  auto tail = Pattern(100, 8);
  png.insert(png.end(), tail.begin(), tail.end());
  ElementaryStream tex = MakeTextureStream(6, 13, kOtiPng, png);
  tex.width = 64;
  tex.height = 32;
  f.streams.push_back(std::move(tex));
  std::vector<uint8_t> jpg = {0xFF, 0xD8, 0xFF, 0xE0};
  tail = Pattern(77, 9);
  jpg.insert(jpg.end(), tail.begin(), tail.end());
  jpg.push_back(0xFF);
  jpg.push_back(0xD9);
  f.streams.push_back(MakeTextureStream(7, 14, kOtiJpeg, jpg));
  return f;
}

}  // namespace p25::mp4::testing
