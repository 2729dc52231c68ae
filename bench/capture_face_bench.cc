// Face reconstruction speed: ReconstructFace on the five frames of a recorded sequence (default
// ../shared/corpus/rgbd/synthetic/face_igea), ms per run and the split per step, for the grid and
// the GP3 triangulation, with and without the Haar detector. Single-threaded code except OpenCV;
// run it under `taskset -c 0` for the one-core figure.
//
//   capture_face_bench [frames:DIR] [runs]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "capture/face/face_mesh.h"
#include "capture/frame.h"

namespace {

using p25::capture::FaceOptions;
using p25::capture::FaceStats;
using p25::capture::Frame;

// The machine is shared: the minimum over the runs is the figure least disturbed by other
// processes (the median is printed beside the total).
double Min(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::min_element(v.begin(), v.end());
}
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

void Run(const char* label, const std::vector<Frame>& frames, const FaceOptions& options,
         int runs) {
  std::vector<double> cpu, total, region, range, temporal, outliers, holes_d, bilateral, normals,
      tri, holes_m, texture;
  FaceStats last;
  for (int i = 0; i < runs; ++i) {
    const std::clock_t c0 = std::clock();
    auto r = p25::capture::ReconstructFace(frames, options);
    cpu.push_back(1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC);
    if (!r.ok()) {
      std::fprintf(stderr, "%s: %s\n", label, r.status().ToString().c_str());
      std::exit(2);
    }
    const FaceStats& s = r->stats;
    total.push_back(s.ms_total);
    region.push_back(s.ms_region);
    range.push_back(s.filters.ms_range);
    temporal.push_back(s.filters.ms_temporal);
    outliers.push_back(s.filters.ms_outliers);
    holes_d.push_back(s.filters.ms_holes);
    bilateral.push_back(s.filters.ms_bilateral);
    normals.push_back(s.ms_normals);
    tri.push_back(s.ms_triangulation);
    holes_m.push_back(s.ms_holes);
    texture.push_back(s.ms_texture);
    last = s;
  }
  std::printf(
      "%-22s total %6.1f ms (median %6.1f, CPU %6.1f) | region %5.1f | filters: range %4.2f "
      "temporal %4.2f outliers %5.2f holes %4.2f bilateral %5.2f | normals %5.1f | "
      "triangulation %6.1f | mesh holes %5.1f | texture %5.1f | %lld vertices %lld "
      "triangles\n",
      label, Min(total), Median(total), Min(cpu), Min(region), Min(range), Min(temporal),
      Min(outliers), Min(holes_d), Min(bilateral), Min(normals), Min(tri), Min(holes_m),
      Min(texture), (long long)last.vertices, (long long)last.triangles);
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec = argc > 1 ? argv[1] : "";
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 10;
  if (spec.empty()) {
    const char* shared = std::getenv("P25_SHARED");
    spec = std::string("frames:") + (shared ? shared : P25_SOURCE_DIR "/../shared") +
           "/corpus/rgbd/synthetic/face_igea";
  }
  p25::capture::SourceOptions so;
  so.max_frames = 5;
  auto source = p25::capture::OpenSource(spec, so);
  if (!source.ok()) {
    std::fprintf(stderr, "capture_face_bench: %s\n", source.status().ToString().c_str());
    return 2;
  }
  std::vector<Frame> frames;
  for (;;) {
    Frame f;
    auto more = (*source)->Next(&f);
    if (!more.ok()) {
      std::fprintf(stderr, "capture_face_bench: %s\n", more.status().ToString().c_str());
      return 2;
    }
    if (!*more) break;
    frames.push_back(std::move(f));
  }
  std::printf("%s: %zu frames, %d runs each, minimum ms (Haar compiled in: %s)\n",
              (*source)->Describe().c_str(), frames.size(), runs,
              p25::capture::HaarAvailable() ? "yes" : "no");
  FaceOptions grid;
  grid.region.haar.enabled = false;
  Run("grid, depth head", frames, grid, runs);
  FaceOptions gp3 = grid;
  gp3.triangulation = p25::capture::Triangulation::kGreedyProjection;
  Run("gp3, depth head", frames, gp3, runs);
  if (p25::capture::HaarAvailable()) {
    FaceOptions haar;
    Run("grid, haar then head", frames, haar, runs);
  }
  return 0;
}
