// Benchmark: decode speed of the capture sources on the PCL corpus and the synthetic frames, and
// RecordFrames' write speed. Prints one line per source: frames, ms per frame, frames per second.
// Usage: capture_sources_bench SHARED_DIR [repeats=3] [record_dir=/tmp/p25_record_bench]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "capture/frame.h"
#include "capture/sources/frame_folder_writer.h"
#include "capture/sources/pcd_reader.h"

#ifdef P25_BENCH_PCL_IO
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#endif

using Clock = std::chrono::steady_clock;

static double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SHARED_DIR [repeats=3] [record_dir]\n", argv[0]);
    return 1;
  }
  const std::string shared = argv[1];
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const std::string record_dir = argc > 3 ? argv[3] : "/tmp/p25_record_bench";
  const std::string pcl = shared + "/corpus/rgbd/pcl/";
  const std::vector<std::string> specs = {"pcd:" + pcl + "five_people.pcd",
                                          "pcd:" + pcl + "grabber_sequences/pcd",
                                          "tiff:" + pcl + "grabber_sequences/tiff",
                                          "pclzf:" + pcl + "grabber_sequences/pclzf",
                                          "frames:" + shared + "/corpus/rgbd/synthetic/face_igea",
                                          "device:Dummy"};
  for (const std::string& spec : specs) {
    double best = 1e300;
    int64_t frames = 0;
    for (int r = 0; r < repeats; ++r) {
      p25::capture::SourceOptions options;
      if (spec == "device:Dummy") options.max_frames = 30;
      const auto t0 = Clock::now();
      auto source = p25::capture::OpenSource(spec, options);
      if (!source.ok()) {
        std::printf("%-60s error: %s\n", spec.c_str(), source.status().ToString().c_str());
        break;
      }
      p25::capture::Frame f;
      frames = 0;
      while (true) {
        auto got = (*source)->Next(&f);
        if (!got.ok() || !*got) break;
        ++frames;
      }
      best = std::min(best, Ms(t0, Clock::now()));
      if (spec == "device:Dummy") break;  // paced by the device clock; one run is enough
    }
    if (frames > 0) {
      std::printf("%-60s %3lld frames  %8.2f ms/frame  %7.1f fps (open + decode, best of %d)\n",
                  spec.c_str(), (long long)frames, best / frames, 1000.0 * frames / best,
                  spec == "device:Dummy" ? 1 : repeats);
    }
  }
  // ReadPcd alone (no frame conversion) on the largest file.
  {
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      auto c = p25::capture::ReadPcd(pcl + "five_people.pcd", p25::DecodeLimits());
      best = std::min(best, Ms(t0, Clock::now()));
      if (!c.ok()) return 2;
    }
    std::printf("%-60s %8.2f ms (ReadPcd, binary_compressed 2.0 MB -> 307200 points)\n",
                "ReadPcd five_people.pcd", best);
  }
#ifdef P25_BENCH_PCL_IO
  {
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
      pcl::PointCloud<pcl::PointXYZRGBA> cloud;
      const auto t0 = Clock::now();
      if (pcl::io::loadPCDFile(pcl + "five_people.pcd", cloud) != 0) return 2;
      best = std::min(best, Ms(t0, Clock::now()));
    }
    std::printf("%-60s %8.2f ms (PCL 1.13, PointXYZRGBA)\n", "pcl::io::loadPCDFile five_people.pcd",
                best);
  }
#endif
  // RecordFrames: the tiff sequence to a frame folder.
  {
    std::system(("rm -rf " + record_dir).c_str());
    auto source = p25::capture::OpenSource("tiff:" + pcl + "grabber_sequences/tiff", {});
    if (!source.ok()) return 2;
    const auto t0 = Clock::now();
    p25::capture::RecordStats stats;
    p25::Status s = p25::capture::RecordFrames(**source, record_dir, -1, nullptr, &stats);
    const double ms = Ms(t0, Clock::now());
    if (!s.ok()) {
      std::printf("RecordFrames error: %s\n", s.ToString().c_str());
      return 2;
    }
    std::printf("%-60s %3lld frames  %8.2f ms/frame (read tiff + write 2 PNGs)\n",
                ("RecordFrames -> " + record_dir).c_str(), (long long)stats.frames,
                ms / stats.frames);
  }
  return 0;
}
