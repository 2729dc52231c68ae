// Test helpers for capture/skeleton: reads a synthetic body sequence of ../shared/corpus/rgbd
// (frames through OpenSource("frames:DIR"), gt/joints.json, gt/labels).
#pragma once

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "capture/frame.h"
#include "capture/image/png_io.h"
#include "capture/skeleton/skeleton_tracker.h"

namespace p25::capture::testing {

// 8-bit grey PNG (gt/labels) -> bytes, row-major. False on any error.
inline bool ReadGrayPng(const std::string& path, int* w, int* h, std::vector<uint8_t>* out) {
  auto img = ReadPng(path, DecodeLimits{});
  if (!img.ok() || img->channels != 1 || img->bit_depth != 8) return false;
  *w = img->width;
  *h = img->height;
  *out = img->u8;
  return true;
}

struct Sequence {
  std::vector<Frame> frames;
  std::vector<std::array<std::array<double, 3>, kJointCount>> gt;
  std::vector<std::string> joint_names;
};

// Reads the frames through the frames:DIR source, and gt/joints.json.
inline bool ReadSequence(const std::string& dir, Sequence* s, int max_frames = -1) {
  SourceOptions opt;
  opt.max_frames = max_frames;
  auto src = OpenSource("frames:" + dir, opt);
  if (!src.ok()) return false;
  for (;;) {
    Frame f;
    auto more = (*src)->Next(&f);
    if (!more.ok()) return false;
    if (!*more) break;
    s->frames.push_back(std::move(f));
  }
  std::ifstream gj(dir + "/gt/joints.json");
  if (!gj) return false;
  const nlohmann::json j = nlohmann::json::parse(gj);
  for (const auto& n : j["joint_names"]) s->joint_names.push_back(n.get<std::string>());
  for (size_t i = 0; i < s->frames.size(); ++i) {
    std::array<std::array<double, 3>, kJointCount> a{};
    const auto& jc = j["frames"][i]["joints_cam"];
    for (int k = 0; k < kJointCount; ++k) {
      for (int c = 0; c < 3; ++c) a[k][c] = jc[k][c].get<double>();
    }
    s->gt.push_back(a);
  }
  return !s->frames.empty();
}

}  // namespace p25::capture::testing
