// Skeleton extraction speed: frames per second of capture::SkeletonTracker::Process (segmentation,
// geodesics, capsule fit) and of FindPeople alone, on one core, over a recorded 640x480 sequence.
//   capture_skeleton_bench [FRAME_DIR] [--seconds S]
// FRAME_DIR defaults to ../shared/corpus/rgbd/synthetic/body_cmu_01_01 beside the repository.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "capture/skeleton/people.h"
#include "capture/skeleton/skeleton_tracker.h"

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = std::string(P25_SOURCE_DIR) + "/../shared/corpus/rgbd/synthetic/body_cmu_01_01";
  double seconds = 3;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      dir = argv[i];
    }
  }
  struct {
    std::vector<p25::capture::Frame> frames;
  } seq;
  auto src = p25::capture::OpenSource("frames:" + dir, p25::capture::SourceOptions{});
  if (!src.ok()) {
    std::fprintf(stderr, "capture_skeleton_bench: %s\n", src.status().ToString().c_str());
    return 2;
  }
  for (;;) {
    p25::capture::Frame f;
    auto more = (*src)->Next(&f);
    if (!more.ok()) {
      std::fprintf(stderr, "capture_skeleton_bench: %s\n", more.status().ToString().c_str());
      return 2;
    }
    if (!*more) break;
    seq.frames.push_back(std::move(f));
  }
  if (seq.frames.empty()) {
    std::fprintf(stderr, "capture_skeleton_bench: no frames in %s\n", dir.c_str());
    return 2;
  }
  const auto& f0 = seq.frames[0];
  std::printf("%s: %zu frames %dx%d\n", dir.c_str(), seq.frames.size(), f0.width(), f0.height());

  // FindPeople (planes found every frame).
  {
    size_t n = 0;
    const double t0 = Now();
    while (Now() - t0 < seconds / 2) {
      for (const auto& f : seq.frames) {
        auto r = p25::capture::FindPeople(f, p25::capture::PeopleOptions{});
        if (!r.ok()) return 2;
        ++n;
      }
    }
    const double dt = Now() - t0;
    std::printf("FindPeople (RANSAC planes every frame): %.1f fps (%.2f ms/frame)\n", n / dt,
                1000 * dt / n);
  }
  // Full tracker (planes cached and re-checked, as in a sequence).
  {
    size_t n = 0;
    const double t0 = Now();
    while (Now() - t0 < seconds) {
      p25::capture::SkeletonTracker tracker{p25::capture::SkeletonOptions{}};
      for (const auto& f : seq.frames) {
        auto r = tracker.Process(f);
        if (!r.ok()) return 2;
        ++n;
      }
    }
    const double dt = Now() - t0;
    std::printf("SkeletonTracker::Process: %.1f fps (%.2f ms/frame)\n", n / dt, 1000 * dt / n);
  }
  return 0;
}
