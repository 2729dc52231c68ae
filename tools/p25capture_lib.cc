#include "tools/p25capture_lib.h"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "base/file_io.h"
#include "bba/bba_encoder.h"
#include "bba/bvh_writer.h"
#include "bba/scene_motion.h"
#include "capture/face/face_mesh.h"
#include "capture/frame.h"
#include "capture/image/draw.h"
#include "capture/image/png_io.h"
#include "capture/skeleton/skeleton_motion.h"
#include "capture/skeleton/skeleton_tracker.h"
#include "capture/sources/frame_folder_writer.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "tools/cli_args.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

using capture::Frame;

const char* kUsage =
    "usage: p25capture --source SPEC [--face OUT] [--motion OUT] [--joints OUT.json]\n"
    "                  [--record DIR] [--preview DIR] [--frames N] [--start K] [options]\n";
const char* kHelp =
    "p25capture: Kinect / RGB-D capture to a textured face mesh and 16-joint motion.\n"
    "\n"
    "usage: p25capture --source SPEC [outputs] [options]\n"
    "sources (SPEC):\n"
    "  device           the first OpenNI2 device (live Kinect, depth registered to colour)\n"
    "  device:URI       an OpenNI2 device by URI (\"Dummy\" is OpenNI2's software test device)\n"
    "  oni:PATH         an OpenNI2 recording (experimental: docs/capture/sources.md)\n"
    "  frames:DIR       a recorded frame folder (rgb/ depth/ intrinsics.json frames.txt)\n"
    "  pcd:PATH         an organized .pcd cloud, or a folder of them (PCL grabber sequences)\n"
    "  tiff:DIR         PCL ImageGrabber TIFF pairs;  pclzf:DIR  PCL compressed pairs\n"
    "outputs:\n"
    "  --face OUT       the textured face mesh from the first --face-frames frames, in the\n"
    "                   capture camera's coordinates (metres): .x3d .dae .gltf .glb .ply .obj,\n"
    "                   or .mp4 (MPEG-4 Part 25, as p25enc writes it)\n"
    "  --motion OUT     the 16-joint motion: .bvh, .bba (the BBA stream) or .mp4 (its skeleton\n"
    "                   and a BBA track)\n"
    "  --joints OUT     per frame the 16 joints in camera coordinates (metres), JSON in the\n"
    "                   layout of the corpus' gt/joints.json\n"
    "  --record DIR     write the frames to DIR as a frame folder first (the other outputs are\n"
    "                   then made from the recording)\n"
    "  --preview DIR    PNGs: every frame with the joints and bones drawn (with --motion or\n"
    "                   --joints), and face.png with the face region and the mesh outline\n"
    "options:\n"
    "  --frames N       use at most N frames (needed for live sources with --motion/--record)\n"
    "  --start K        skip the first K frames\n"
    "  --face-frames N  frames the face is reconstructed from (default 5: temporal smoothing)\n"
    "  --triangulation grid|gp3  organized grid (default) or PCL greedy projection\n"
    "  -q               print nothing but errors;  --no-progress  no progress line\n"
    "  -h, --help       this help;  --version  print the version\n"
    "\n"
    "exit status: 0 ok, 1 usage error, 2 source, input or processing error (no device, damaged\n"
    "files, no face or person found)\n";

// The progress line: "frame 30/300, 29.5 fps" (a line every 30 frames when stderr is no terminal).
std::string FrameProgress(int64_t n, int64_t total, double fps) {
  char line[128];
  std::snprintf(line, sizeof line, "frame %lld%s%s, %.1f fps", static_cast<long long>(n),
                total > 0 ? "/" : "", total > 0 ? std::to_string(total).c_str() : "", fps);
  return line;
}

// Projects camera point p (metres) to pixel coordinates.
bool Project(const capture::Intrinsics& k, const std::array<double, 3>& p, double* u, double* v) {
  if (!(p[2] > 1e-6)) return false;
  *u = k.fx * p[0] / p[2] + k.cx;
  *v = k.fy * p[1] / p[2] + k.cy;
  return true;
}

void DrawJoints(const capture::Joints16& j, const capture::Intrinsics& k, capture::Image* im) {
  if (!j.person_found) return;
  const auto& parents = capture::JointParents();
  const capture::Rgb bone{255, 220, 0}, joint{255, 40, 40}, guessed{120, 120, 255};
  for (int i = 0; i < capture::kJointCount; ++i) {
    double u0, v0, u1, v1;
    if (parents[i] >= 0 && Project(k, j.cam[i], &u0, &v0) &&
        Project(k, j.cam[parents[i]], &u1, &v1)) {
      capture::DrawLine(im, u0, v0, u1, v1, bone, 2);
    }
  }
  for (int i = 0; i < capture::kJointCount; ++i) {
    double u, v;
    if (Project(k, j.cam[i], &u, &v)) {
      capture::DrawDisc(im, u, v, 3.0, j.confidence[i] > 0.75f ? joint : guessed);
    }
  }
}

// The face region and the mesh outline (its boundary edges: used by one face), projected into
// the frame.
void DrawFace(const capture::FaceResult& r, const Frame& frame, capture::Image* im) {
  const capture::Rgb box{0, 255, 0}, edge{255, 255, 255};
  if (!r.scene.geometries.empty() && !r.scene.geometries[0].primitives.empty()) {
    const scene::Mesh& m = r.scene.geometries[0].primitives[0];
    const int pa = m.position_attribute();
    if (pa >= 0) {
      const std::vector<float>& p = m.attributes[static_cast<size_t>(pa)].floats;
      std::map<std::pair<int32_t, int32_t>, int> uses;
      size_t c = 0;
      for (uint32_t s : m.face_sizes) {
        for (uint32_t i = 0; i < s; ++i) {
          const int32_t a = m.corner_indices[c + i], b = m.corner_indices[c + (i + 1) % s];
          ++uses[{std::min(a, b), std::max(a, b)}];
        }
        c += s;
      }
      for (const auto& [e, n] : uses) {
        if (n != 1) continue;
        const size_t a = static_cast<size_t>(e.first) * 3, b = static_cast<size_t>(e.second) * 3;
        if (b + 2 >= p.size() || a + 2 >= p.size()) continue;
        double u0, v0, u1, v1;
        if (Project(frame.intrinsics, {p[a], p[a + 1], p[a + 2]}, &u0, &v0) &&
            Project(frame.intrinsics, {p[b], p[b + 1], p[b + 2]}, &u1, &v1)) {
          capture::DrawLine(im, u0, v0, u1, v1, edge, 1);
        }
      }
    }
  }
  capture::DrawRect(im, r.face_box.x0, r.face_box.y0, r.face_box.x1, r.face_box.y1, box, 2);
}

Status WriteScene(const scene::Scene& sc, const std::string& path) {
  if (FileExtension(path) == "mp4") {
    P25_ASSIGN_OR_RETURN(mp4::Part25File file,
                         part25::EncodeScene(sc, part25::SceneEncodeSettings()));
    return mp4::WritePart25FileToPath(file, path);
  }
  parsers::WriteOptions wo;
  return parsers::WriteScene(sc, path, wo);
}

Status WriteMotion(const bba::Motion& m, const std::string& path) {
  const std::string ext = FileExtension(path);
  if (ext == "bvh") return bba::WriteBvh(m, path);
  if (ext == "bba") {
    P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, bba::EncodeBba(m, bba::BbaEncodeOptions()));
    return WriteFileAtomic(path, bytes);
  }
  // .mp4: the skeleton as joint nodes and the motion coded as it is in a BBA track.
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  s.source_path = path;
  P25_RETURN_IF_ERROR(bba::AddMotionToScene(m, "capture", &s).status());
  part25::SceneEncodeSettings settings;
  settings.animations = part25::SceneEncodeSettings::Animations::kBba;
  settings.clip = std::make_shared<const bba::Motion>(m);
  P25_ASSIGN_OR_RETURN(mp4::Part25File file, part25::EncodeScene(s, settings));
  return mp4::WritePart25FileToPath(file, path);
}

}  // namespace

int P25CaptureMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string source_spec, face_out, motion_out, joints_out, record_dir, preview_dir;
  std::string triangulation = "grid";
  long frames = -1, start = 0, face_frames = 5;
  bool quiet = false, progress_on = true;
  if (args.empty()) {
    err << kUsage;
    return kExitUsage;
  }
  ArgReader a("p25capture", args);
  while (a.Next()) {
    if (a.HelpOrVersion(out, kHelp)) {
      return kExitOk;
    } else if (a.Is("-q")) {
      quiet = true;
    } else if (a.Is("--no-progress")) {
      progress_on = false;
    } else if (a.Is("--source")) {
      a.Value(&source_spec, "a source SPEC (-h lists them)");
    } else if (a.Is("--face")) {
      a.Value(&face_out, "a mesh file");
    } else if (a.Is("--motion")) {
      a.Value(&motion_out, "a motion file");
    } else if (a.Is("--joints")) {
      a.Value(&joints_out, "a JSON file");
    } else if (a.Is("--record")) {
      a.Value(&record_dir, "a folder");
    } else if (a.Is("--preview")) {
      a.Value(&preview_dir, "a folder");
    } else if (a.Is("--frames")) {
      a.Int(&frames, 1L);
    } else if (a.Is("--start")) {
      a.Int(&start, 0L);
    } else if (a.Is("--face-frames")) {
      a.Int(&face_frames, 1L);
    } else if (a.Is("--triangulation")) {
      a.Choice(&triangulation, {"grid", "gp3"});
    } else {
      a.Unknown();
    }
  }
  if (a.failed()) return a.Usage(err, kUsage);
  if (source_spec.empty()) {
    err << "p25capture: --source is required\n" << kUsage;
    return kExitUsage;
  }
  if (face_out.empty() && motion_out.empty() && joints_out.empty() && record_dir.empty() &&
      preview_dir.empty()) {
    err << "p25capture: nothing to do: give --face, --motion, --joints, --record or --preview\n";
    return kExitUsage;
  }
  if (!face_out.empty()) {
    const std::string e = FileExtension(face_out);
    if (e != "x3d" && e != "dae" && e != "gltf" && e != "glb" && e != "ply" && e != "obj" &&
        e != "mp4") {
      err << "p25capture: --face " << face_out << ": use .x3d .dae .gltf .glb .ply .obj or .mp4\n";
      return kExitUsage;
    }
  }
  if (!motion_out.empty()) {
    const std::string e = FileExtension(motion_out);
    if (e != "bvh" && e != "bba" && e != "mp4") {
      err << "p25capture: --motion " << motion_out << ": use .bvh, .bba or .mp4\n";
      return kExitUsage;
    }
  }
  const bool live = source_spec == "device" || source_spec.rfind("device:", 0) == 0;
  const bool track = !motion_out.empty() || !joints_out.empty();
  if (live && frames < 0 && (track || !record_dir.empty())) {
    err << "p25capture: a live source needs --frames N with --motion, --joints or --record\n";
    return kExitUsage;
  }
  Progress progress("p25capture", progress_on && !quiet, err);
  capture::SourceOptions so;
  auto source = capture::OpenSource(source_spec, so);
  if (!source.ok()) {
    err << "p25capture: " << source.status().ToString() << "\n";
    return kExitError;
  }
  if (!quiet) out << "p25capture: source " << (*source)->Describe() << "\n";

  // Skip to --start (seek when the source can, else read and drop).
  auto skip = [&](capture::FrameSource* s) -> Status {
    if (start == 0) return Status::Ok();
    if (s->Seek(start).ok()) return Status::Ok();
    Frame f;
    for (long n = 0; n < start; ++n) {
      P25_ASSIGN_OR_RETURN(bool got, s->Next(&f));
      if (!got)
        return InvalidArgumentError("--start " + std::to_string(start) + ": the source has only " +
                                    std::to_string(n) + " frames");
    }
    return Status::Ok();
  };
  if (Status st = skip(source->get()); !st.ok()) {
    err << "p25capture: " << st.ToString() << "\n";
    return kExitError;
  }
  if (!record_dir.empty()) {
    capture::RecordStats rs;
    Status st = capture::RecordFrames(
        **source, record_dir, frames,
        [&](int64_t n, int64_t total) { progress.Log(n, 30, FrameProgress(n, total, 0)); }, &rs);
    progress.Done();
    if (!st.ok()) {
      err << "p25capture: --record " << record_dir << ": " << st.ToString() << "\n";
      return kExitError;
    }
    if (!quiet) {
      out << "p25capture: recorded " << rs.frames << " frames to " << record_dir << "\n";
    }
    if (face_out.empty() && !track && preview_dir.empty()) return kExitOk;
    source = capture::OpenSource("frames:" + record_dir, so);
    if (!source.ok()) {
      err << "p25capture: " << source.status().ToString() << "\n";
      return kExitError;
    }
    start = 0;
  }
  if (!preview_dir.empty()) ::mkdir(preview_dir.c_str(), 0777);

  // One pass over the frames: the face frames are kept, every frame goes to the tracker.
  capture::SkeletonTracker tracker{capture::SkeletonOptions()};
  std::vector<capture::Joints16> joints;
  std::vector<Frame> face_input;
  const bool want_face = !face_out.empty() || (!preview_dir.empty() && !track);
  const auto t0 = std::chrono::steady_clock::now();
  double track_ms = 0;
  int64_t n = 0;
  const int64_t total = frames > 0 ? frames : (*source)->FrameCount() - start;
  while (frames < 0 || n < frames) {
    // Without tracking the face frames are all that is needed.
    if (!track && !want_face) break;
    if (!track && static_cast<long>(face_input.size()) >= face_frames) break;
    Frame f;
    auto got = (*source)->Next(&f);
    if (!got.ok()) {
      progress.Done();
      err << "p25capture: " << got.status().ToString() << "\n";
      return kExitError;
    }
    if (!*got) break;
    ++n;
    if (want_face && static_cast<long>(face_input.size()) < face_frames) face_input.push_back(f);
    if (track) {
      const auto a = std::chrono::steady_clock::now();
      auto j = tracker.Process(f);
      track_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
      if (!j.ok()) {
        progress.Done();
        err << "p25capture: frame " << f.index << ": " << j.status().ToString() << "\n";
        return kExitError;
      }
      joints.push_back(*j);
      if (!preview_dir.empty()) {
        capture::Image im = capture::FrameImage(f);
        DrawJoints(*j, f.intrinsics, &im);
        char name[64];
        std::snprintf(name, sizeof name, "/%06lld.png", static_cast<long long>(f.index));
        if (Status st = capture::WritePng(preview_dir + name, im); !st.ok()) {
          err << "p25capture: --preview: " << st.ToString() << "\n";
          return kExitError;
        }
      }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.Log(n, 30, FrameProgress(n, total, s > 0 ? n / s : 0));
  }
  progress.Done();
  if (n == 0) {
    err << "p25capture: " << source_spec << ": no frames\n";
    return kExitError;
  }

  if (want_face) {
    capture::FaceOptions fo;
    fo.triangulation = triangulation == "gp3" ? capture::Triangulation::kGreedyProjection
                                              : capture::Triangulation::kOrganizedGrid;
    auto face = capture::ReconstructFace(face_input, fo);
    if (!face.ok()) {
      err << "p25capture: face: " << face.status().ToString() << "\n";
      return kExitError;
    }
    if (!face_out.empty()) {
      if (Status st = WriteScene(face->scene, face_out); !st.ok()) {
        err << "p25capture: --face " << face_out << ": " << st.ToString() << "\n";
        return kExitError;
      }
    }
    if (!preview_dir.empty()) {
      capture::Image im = capture::FrameImage(face_input.back());
      DrawFace(*face, face_input.back(), &im);
      if (Status st = capture::WritePng(preview_dir + "/face.png", im); !st.ok()) {
        err << "p25capture: --preview: " << st.ToString() << "\n";
        return kExitError;
      }
    }
    if (!quiet) {
      char line[256];
      std::snprintf(line, sizeof line,
                    "p25capture: face from %zu frames (%s region %dx%d): %lld vertices, %lld "
                    "triangles, %lld holes closed, %.0f ms%s%s",
                    face_input.size(), face->region_source.c_str(), face->face_box.width(),
                    face->face_box.height(), static_cast<long long>(face->stats.vertices),
                    static_cast<long long>(face->stats.triangles),
                    static_cast<long long>(face->stats.holes_closed), face->stats.ms_total,
                    face_out.empty() ? "" : " -> ", face_out.c_str());
      out << line << "\n";
    }
  }
  if (track) {
    size_t found = 0;
    for (const capture::Joints16& j : joints) found += j.person_found;
    if (found == 0) {
      err << "p25capture: no person found in " << joints.size() << " frames\n";
      return kExitError;
    }
    if (!joints_out.empty()) {
      if (Status st = capture::WriteJointsJson(joints_out, joints); !st.ok()) {
        err << "p25capture: --joints " << joints_out << ": " << st.ToString() << "\n";
        return kExitError;
      }
    }
    if (!motion_out.empty()) {
      auto motion = capture::BuildMotion(joints, capture::MotionOptions());
      Status st = motion.ok() ? WriteMotion(*motion, motion_out) : motion.status();
      if (!st.ok()) {
        err << "p25capture: --motion " << motion_out << ": " << st.ToString() << "\n";
        return kExitError;
      }
    }
    if (!quiet) {
      char line[256];
      std::snprintf(
          line, sizeof line,
          "p25capture: 16 joints on %zu of %zu frames, %.1f ms a frame (%.0f fps)%s%s%s%s", found,
          joints.size(), track_ms / joints.size(),
          track_ms > 0 ? 1000.0 * joints.size() / track_ms : 0.0, motion_out.empty() ? "" : " -> ",
          motion_out.c_str(), joints_out.empty() ? "" : " -> ", joints_out.c_str());
      out << line << "\n";
    }
  }
  return kExitOk;
}

}  // namespace p25::tools
