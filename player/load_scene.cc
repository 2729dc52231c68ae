#include "player/load_scene.h"

#include <chrono>
#include <cstring>
#include <fstream>

#include "base/file_io.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"

namespace p25::player {

namespace {

// The readers name the file in their messages already; add it only when one does not.
Status NameFile(const Status& st, const std::string& path) {
  return st.message().find(path) != std::string::npos ? st : st.WithContext(path);
}

}  // namespace

bool LooksLikeMp4(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char head[8] = {0};
  if (f.read(head, 8)) {
    static const char* kBoxes[] = {"ftyp", "moov", "mdat", "free", "skip", "wide", "styp"};
    for (const char* b : kBoxes) {
      if (std::memcmp(head + 4, b, 4) == 0) return true;
    }
    return false;
  }
  const std::string ext = FileExtension(path);
  return ext == "mp4" || ext == "m4a" || ext == "3gp";
}

StatusOr<LoadedScene> LoadSceneFile(const std::string& path, const DecodeLimits& limits) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedScene out;
  if (LooksLikeMp4(path)) {
    part25::SceneDecodeReport rep;
    auto s = part25::DecodeSceneFile(path, limits, &rep);
    if (!s.ok()) return NameFile(s.status(), path);
    out.scene = std::move(s).value();
    out.from_mp4 = true;
    out.description_ms = rep.description_ms;
    out.streams_ms = rep.streams_ms;
    out.warnings = rep.warnings;
  } else {
    parsers::ReadOptions ro;
    ro.limits = limits;
    scene::ReadReport rr;
    auto s = parsers::ReadScene(path, ro, &rr);
    if (!s.ok()) return NameFile(s.status(), path);
    out.scene = std::move(s).value();
    out.warnings = rr.warnings;
  }
  out.load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace p25::player
