#include "tools/p25play_lib.h"

#include <chrono>
#include <cstdio>

#include "bba/avatar_motion.h"
#include "player/camera.h"
#include "player/gl_context.h"
#include "player/image_io.h"
#include "player/load_scene.h"
#include "player/pose.h"
#include "player/render_scene.h"
#include "player/renderer.h"
#include "player/viewer.h"
#include "tools/cli_args.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage =
    "usage: p25play [-h] [--version] IN [--output FRAME.png] [--time T | --frame N | --frames "
    "A:B]\n"
    "               [--size WxH] [--camera ex,ey,ez,tx,ty,tz[,ux,uy,uz]]\n"
    "       p25play --avatar AVATAR --motion CLIP.bvh [--bone-map MAP] [options]\n";
const char* kHelp =
    "p25play: render a scene rebuilt from an MPEG-4 Part 25 MP4 (or any plain scene file).\n"
    "\n"
    "usage: p25play IN [options]\n"
    "  IN               .mp4 (the scene is rebuilt from its streams) or .dae .zae .x3d .xmt .gltf .glb\n"
    "                   .obj .ply .off\n"
    "  --avatar AVATAR  a skinned scene (any IN format) to drive with --motion (replaces IN)\n"
    "  --motion CLIP    a BVH clip retargeted onto the avatar's skeleton, played instead of the\n"
    "                   avatar's own joint animations\n"
    "  --bone-map MAP   source joint -> target bone(s) per line (docs/bba.md); default: the\n"
    "                   clip's joints onto the avatar bones of the same name\n"
    "headless (no display needed, EGL surfaceless):\n"
    "  --output FRAME.png  render to a PNG instead of opening a window\n"
    "  --time T         animation time in seconds (default: the start of the animation)\n"
    "  --frame N        animation frame N (at the animation's frame rate)\n"
    "  --frames A:B     frames A..B, written as FRAME_%04d.png (N in the name)\n"
    "  --silhouette     white object on black, unlit (mask comparisons)\n"
    "both:\n"
    "  --size WxH       image / window size (default 640x480)\n"
    "  --camera E,T[,U] eye x,y,z, target x,y,z and optionally up x,y,z (default: frame the\n"
    "                   scene's bounding box from +Z looking down -Z, 45 degree vertical FOV)\n"
    "  --animation K    play animation K only (-1: all at once; default: 0 for glTF, else all)\n"
    "  -q               print nothing but errors\n"
    "  -h, --help       this help\n"
    "  --version        print the version\n"
    "window controls: left drag orbit, right/middle drag pan, wheel zoom, R reset, F frame,\n"
    "  Space play/pause, arrows step a frame, S screenshot, Esc quit; a stats line each second\n"
    "\n"
    "exit status: 0 ok, 1 usage error, 2 unreadable or damaged input, or no OpenGL context\n";

// --frames A:B: 0 <= A <= B, at most 100001 frames.
bool ParseFrameRange(const std::string& v, long* first, long* last) {
  const size_t colon = v.find(':');
  int64_t a = 0, b = 0;
  if (colon == std::string::npos || !ArgReader::ParseInt64(v.substr(0, colon), &a) ||
      !ArgReader::ParseInt64(v.substr(colon + 1), &b) || a < 0 || b < a || b - a > 100000) {
    return false;
  }
  *first = static_cast<long>(a);
  *last = static_cast<long>(b);
  return true;
}

std::string FrameName(const std::string& output, long n) {
  std::string base = output, ext;
  const size_t dot = output.find_last_of('.');
  const size_t slash = output.find_last_of('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    base = output.substr(0, dot);
    ext = output.substr(dot);
  }
  char num[32];
  std::snprintf(num, sizeof num, "_%04ld", n);
  return base + num + ext;
}

}  // namespace

int P25PlayMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string input, output, camera_text, avatar, motion, bone_map;
  bool has_time = false, has_frame = false, has_frames = false;
  double time = 0;
  long frame = 0, first = 0, last = -1, animation = -2, exit_after = 0;
  int width = 640, height = 480;
  bool quiet = false, silhouette = false;
  if (args.empty()) {
    err << kUsage;
    return kExitUsage;
  }
  ArgReader a("p25play", args);
  while (a.Next()) {
    if (a.HelpOrVersion(out, kHelp)) {
      return kExitOk;
    } else if (a.Is("-q")) {
      quiet = true;
    } else if (a.Is("--silhouette")) {
      silhouette = true;
    } else if (a.Is("--output", "-o")) {
      a.Value(&output, "a PNG file");
    } else if (a.Is("--time")) {
      has_time = a.Meaning("seconds").Double(&time);
    } else if (a.Is("--frame")) {
      has_frame = a.Meaning("a frame number").Int(&frame, 0L);
    } else if (a.Is("--frames")) {
      std::string v;
      has_frames = a.Value(&v, "A:B") && (ParseFrameRange(v, &first, &last) ||
                                          a.Reject("A:B with 0 <= A <= B <= A + 100000"));
    } else if (a.Is("--size")) {
      a.Size(&width, &height, 1, 16384);
    } else if (a.Is("--camera")) {
      a.Value(&camera_text, "ex,ey,ez,tx,ty,tz[,ux,uy,uz]");
    } else if (a.Is("--avatar")) {
      a.Value(&avatar, "a scene file");
    } else if (a.Is("--motion")) {
      a.Value(&motion, "a BVH file");
    } else if (a.Is("--bone-map")) {
      a.Value(&bone_map, "a bone map file");
    } else if (a.Is("--animation")) {
      a.Meaning("an animation index, -1 for all").Int(&animation, -1L);
    } else if (a.Is("--exit-after-frames")) {  // tests: close the window after N frames
      a.Meaning("frames").Int(&exit_after, 1L);
    } else {
      a.Positional(&input);
    }
  }
  if (a.failed()) return a.Usage(err, kUsage);
  if (!avatar.empty()) {
    if (!input.empty() && input != avatar) {
      err << "p25play: " << input << " and --avatar " << avatar << " conflict (give one)\n";
      return kExitUsage;
    }
    if (motion.empty()) {
      err << "p25play: --avatar needs --motion CLIP.bvh\n";
      return kExitUsage;
    }
    input = avatar;
  } else if (!motion.empty() || !bone_map.empty()) {
    err << "p25play: " << (motion.empty() ? "--bone-map" : "--motion")
        << " needs --avatar (the skinned scene the motion drives)\n";
    return kExitUsage;
  }
  if (input.empty()) {
    err << "p25play: no input file\n" << kUsage;
    return kExitUsage;
  }
  const int timing_flags = has_time + has_frame + has_frames;
  if (timing_flags > 1) {
    err << "p25play: --time, --frame and --frames exclude each other (got "
        << (has_time ? "--time " : "") << (has_frame ? "--frame " : "")
        << (has_frames ? "--frames" : "") << ")\n";
    return kExitUsage;
  }
  if (output.empty() && (has_frames || silhouette)) {
    err << "p25play: " << (silhouette ? "--silhouette" : "--frames") << " needs --output\n";
    return kExitUsage;
  }
  player::Camera explicit_cam;
  if (!camera_text.empty()) {
    auto c = player::ParseCamera(camera_text);
    if (!c.ok()) {
      err << "p25play: " << c.status().message() << "\n";
      return kExitUsage;
    }
    explicit_cam = *c;
  }

  // Load and flatten: every failure here is the input's.
  DecodeLimits limits;
  auto loaded = player::LoadSceneFile(input, limits);
  if (!loaded.ok()) {
    err << "p25play: " << loaded.status().ToString() << "\n";
    return kExitError;
  }
  if (!motion.empty()) {
    // The troll scenario: a clip retargeted onto the avatar (bba/avatar_motion.h).
    std::vector<std::string> notes;
    Status driven =
        bba::DriveAvatarFromFiles(motion, bone_map, &loaded->scene, limits, &notes, nullptr);
    if (!driven.ok()) {
      err << "p25play: " << driven.ToString() << "\n";
      return kExitError;
    }
    if (!quiet) {
      for (const std::string& n : notes) out << "p25play: " << n << "\n";
    }
    // Play the clip (the last animation) unless --animation says otherwise.
    if (animation < -1) animation = static_cast<long>(loaded->scene.animations.size()) - 1;
  }
  const scene::Scene& sc = loaded->scene;
  player::FlattenOptions fo;
  fo.limits = limits;
  auto rs = player::FlattenScene(sc, fo);
  Status valid = rs.ok() ? player::ValidateAnimations(sc) : rs.status();
  if (!valid.ok()) {
    err << "p25play: " << input << ": " << valid.ToString() << "\n";
    return kExitError;
  }
  player::PoseOptions po;
  po.limits = limits;
  const bool gltf = sc.source_format == scene::SourceFormat::kGltf ||
                    sc.source_format == scene::SourceFormat::kGlb;
  po.animation =
      animation >= -1 ? static_cast<int>(animation) : (gltf && !sc.animations.empty() ? 0 : -1);
  const player::TimeRange range = player::AnimationRange(sc, po.animation);
  const double fps = player::AnimationFrameRate(sc, po.animation);
  auto frame_time = [&](long n) { return range.start + double(n) / fps; };
  double t0 = range.start;
  if (has_time) t0 = time;
  if (has_frame) t0 = frame_time(frame);
  if (has_frames) t0 = frame_time(first);

  char decode[160];
  if (loaded->from_mp4) {
    std::snprintf(decode, sizeof decode, "decode %.1f ms (description %.1f, streams %.1f)",
                  loaded->load_ms, loaded->description_ms, loaded->streams_ms);
  } else {
    std::snprintf(decode, sizeof decode, "load %.1f ms", loaded->load_ms);
  }

  // The start camera: explicit, or framing the scene at the first frame's pose.
  auto first_pose = player::EvaluatePose(sc, t0, po);
  if (!first_pose.ok()) {
    err << "p25play: " << input << ": " << first_pose.status().ToString() << "\n";
    return kExitError;
  }
  const player::Box box = player::SceneBounds(sc, *rs, *first_pose);
  player::Camera cam = player::FrameBox(box, double(width) / height);
  if (!camera_text.empty()) {
    cam = explicit_cam;
    player::FitDepthRange(box, &cam);
  }

  if (output.empty()) {
    auto win = player::CreateWindowContext(width, height, "p25play " + input, true);
    if (!win.ok()) {
      err << "p25play: " << win.status().message() << "\n";
      return kExitError;
    }
    auto renderer = player::Renderer::Create(sc, *rs);
    if (!renderer.ok()) {
      err << "p25play: " << renderer.status().message() << "\n";
      return kExitError;
    }
    if (!quiet) {
      out << "p25play: " << input << ": " << rs->triangle_count << " triangles, "
          << sc.animations.size() << " animations, " << decode << "; " << (*win)->RendererString()
          << "\n";
    }
    player::ViewerInput vi;
    vi.scene = &sc;
    vi.render_scene = &*rs;
    vi.renderer = renderer->get();
    vi.home = cam;
    vi.pose = po;
    vi.range = range;
    vi.fps = fps;
    vi.start_time = t0;
    vi.decode_stats = decode;
    vi.exit_after_frames = static_cast<int>(exit_after);
    Status st = player::RunViewer(win->get(), vi, out);
    renderer->reset();
    if (!st.ok()) {
      err << "p25play: " << input << ": " << st.ToString() << "\n";
      return kExitError;
    }
    return kExitOk;
  }

  auto ctx = player::CreateHeadlessContext(width, height);
  if (!ctx.ok()) {
    err << "p25play: " << ctx.status().message() << "\n";
    return kExitError;
  }
  (*ctx)->BeginFrame();
  auto renderer = player::Renderer::Create(sc, *rs);
  if (!renderer.ok()) {
    err << "p25play: " << renderer.status().message() << "\n";
    return kExitError;
  }
  if (!quiet) {
    for (const std::string& w : (*renderer)->warnings()) err << "p25play: warning: " << w << "\n";
    char line[256];
    std::snprintf(line, sizeof line, "p25play: camera %.4g,%.4g,%.4g,%.4g,%.4g,%.4g (%s)",
                  cam.eye[0], cam.eye[1], cam.eye[2], cam.target[0], cam.target[1], cam.target[2],
                  camera_text.empty() ? "framing the scene" : "--camera");
    out << line << "\n";
  }
  player::RenderOptions ro;
  ro.silhouette = silhouette;
  const long n0 = has_frames ? first : 0, n1 = has_frames ? last : 0;
  for (long n = n0; n <= n1; ++n) {
    const double t = has_frames ? frame_time(n) : t0;
    auto pose = player::EvaluatePose(sc, t, po);
    if (!pose.ok()) {
      err << "p25play: " << input << ": " << pose.status().ToString() << "\n";
      return kExitError;
    }
    const auto r0 = std::chrono::steady_clock::now();
    (*ctx)->BeginFrame();
    (*renderer)->Draw(sc, *rs, *pose, cam, width, height, ro);
    const player::Image img = (*ctx)->ReadPixels();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - r0).count();
    const std::string path = has_frames ? FrameName(output, n) : output;
    Status st = player::WritePng(img, path);
    if (!st.ok()) {
      err << "p25play: " << st.ToString() << "\n";
      return kExitError;
    }
    if (!quiet) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "p25play: wrote %s (%dx%d, t %.4f s, %zu triangles, %s, render %.1f ms)",
                    path.c_str(), width, height, t, rs->triangle_count, decode, ms);
      out << line << "\n";
    }
  }
  renderer->reset();
  return kExitOk;
}

}  // namespace p25::tools
