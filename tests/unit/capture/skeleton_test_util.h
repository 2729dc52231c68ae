// Test helpers for capture/skeleton: reads a synthetic body sequence of ../shared/corpus/rgbd
// (depth PNGs and gt/joints.json) without the frame-folder source.
#pragma once

#include <png.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "capture/frame.h"
#include "capture/skeleton/skeleton_tracker.h"

namespace p25::capture::testing {

// 16-bit grey PNG (mm) -> Frame depth (m). False on any error.
inline bool ReadDepthPng(const std::string& path, Frame* f) {
  FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(fp);
    return false;
  }
  png_init_io(png, fp);
  png_read_png(png, info, PNG_TRANSFORM_SWAP_ENDIAN, nullptr);
  const int w = int(png_get_image_width(png, info)), h = int(png_get_image_height(png, info));
  const bool ok = png_get_bit_depth(png, info) == 16 && png_get_channels(png, info) == 1;
  if (ok) {
    png_bytepp rows = png_get_rows(png, info);
    f->intrinsics = KinectV1Intrinsics();
    f->intrinsics.width = w;
    f->intrinsics.height = h;
    f->depth.assign(size_t(w) * h, 0.f);
    for (int v = 0; v < h; ++v) {
      const uint16_t* row = reinterpret_cast<const uint16_t*>(rows[v]);
      for (int u = 0; u < w; ++u) f->depth[size_t(v) * w + u] = row[u] / 1000.f;
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(fp);
  return ok;
}

// 8-bit grey PNG (gt/labels) -> bytes, row-major. False on any error.
inline bool ReadGrayPng(const std::string& path, int* w, int* h, std::vector<uint8_t>* out) {
  FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(fp);
    return false;
  }
  png_init_io(png, fp);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  *w = int(png_get_image_width(png, info));
  *h = int(png_get_image_height(png, info));
  const bool ok = png_get_bit_depth(png, info) == 8 && png_get_channels(png, info) == 1;
  if (ok) {
    png_bytepp rows = png_get_rows(png, info);
    out->resize(size_t(*w) * *h);
    for (int v = 0; v < *h; ++v) std::copy(rows[v], rows[v] + *w, out->begin() + size_t(v) * *w);
  }
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(fp);
  return ok;
}

struct Sequence {
  std::vector<Frame> frames;
  std::vector<std::array<std::array<double, 3>, kJointCount>> gt;
  std::vector<std::string> joint_names;
};

// Reads frames.txt, depth/*.png, intrinsics.json and gt/joints.json of `dir`.
inline bool ReadSequence(const std::string& dir, Sequence* s, int max_frames = -1) {
  std::ifstream in_json(dir + "/intrinsics.json");
  if (!in_json) return false;
  const nlohmann::json intr = nlohmann::json::parse(in_json);
  std::ifstream list(dir + "/frames.txt");
  std::string line;
  int64_t index = 0;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (max_frames >= 0 && int(s->frames.size()) >= max_frames) break;
    std::istringstream ls(line);
    double t;
    std::string rgb, depth;
    ls >> t >> rgb >> depth;
    Frame f;
    if (!ReadDepthPng(dir + "/" + depth, &f)) return false;
    f.intrinsics.fx = intr["fx"];
    f.intrinsics.fy = intr["fy"];
    f.intrinsics.cx = intr["cx"];
    f.intrinsics.cy = intr["cy"];
    f.index = index++;
    f.timestamp = t;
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
