#include "tools/p25enc_lib.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

#include "base/file_io.h"
#include "base/json_writer.h"
#include "bba/avatar_motion.h"
#include "bba/bvh_reader.h"
#include "bba/retarget.h"
#include "bba/scene_motion.h"
#include "codec/sc3dmc_encoder.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/mesh_adapter.h"
#include "part25/scene_codec.h"
#include "tools/cli_args.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage =
    "usage: p25enc [-h] [--version] -i SCENE -o OUT.mp4|OUT.s3d [-qp N -qn N -qt N -qc N -qw N]\n"
    "              [--motion CLIP.bvh [--avatar SCENE --bone-map MAP]] [--animations bba|inline]\n"
    "              [-m tfan|sva|qbcr] [-pp MODE] [-pn MODE] [-pt MODE] [-b MODE] [--keep-order] [--o3dgc]\n"
    "              [--report FILE.json] [-q|-v] [--no-progress]\n";

const char* kHelp =
    "p25enc: encode a scene into one MPEG-4 Part 25 MP4 file (SC3DMC meshes, texture\n"
    "streams, the XML scene description gzip'd), or one mesh into a raw SC3DMC stream (.s3d).\n"
    "\n"
    "input / output:\n"
    "  -i SCENE         .dae .zae .x3d .xmt .gltf .glb .obj .ply .off, or .bvh (a motion: its\n"
    "                   skeleton and one BBA stream)\n"
    "  -o OUT           .mp4 (Part 25 file) or .s3d (the first mesh as a raw SC3DMC stream,\n"
    "                   triangles only; Open3DGC decodes it when written with --o3dgc)\n"
    "  --description F  schema of the stored scene description: auto (default: the input's\n"
    "                   COLLADA/X3D/XMT-A, X3D for glTF/OBJ/PLY/OFF), x3d, dae, xmt\n"
    "\n"
    "quantization (bits per component, 0 = float32 kept exactly, 1..31):\n"
    "  -qp N            positions            (default 12)\n"
    "  -qn N            normals              (default 10; at most 30 with -pn normal)\n"
    "  -qt N            texture coordinates  (default 10)\n"
    "  -qc N            colors               (default 8)\n"
    "  -qw N            joint weights and other float attributes (default 8)\n"
    "  --range MODE     quantization range: extent (largest bounding-box extent, default),\n"
    "                   diagonal (bounding-box diagonal), axis (per axis)\n"
    "\n"
    "coding:\n"
    "  -m MODE          encoding mode: tfan (default, smallest), sva (input order, fast), qbcr\n"
    "                   (input order, no prediction, fastest)\n"
    "  -pp MODE         position prediction: parallelogram (default; in TFAN p25 codes the mean\n"
    "                   of each vertex's parallelograms instead where that is smaller, unless\n"
    "                   --o3dgc), mean (TFAN: always that mean), diff, none; SVA also xor,\n"
    "                   adaptive, circular (QBCR: none only)\n"
    "  -pn MODE         normal prediction: normal (surface normal, TFAN default; p25 smooths\n"
    "                   it where that is smaller, unless --o3dgc), smooth (TFAN: always smoothed,\n"
    "                   weight 2), diff, none, xor, adaptive, circular (SVA)\n"
    "  -pt MODE         texcoord prediction: parallelogram (default), diff, none, xor, adaptive,\n"
    "                   circular (SVA)\n"
    "  -b MODE          binarization: acegc (arithmetic + Exp-Golomb, TFAN default), fl (fixed\n"
    "                   length, QBCR default), bpc (SVA default), 4c, ac; ascii (7-bit ASCII\n"
    "                   flavour, TFAN .s3d only). docs/bitstream.md 1.7 lists what each mode "
    "takes\n"
    "  --keep-order     keep the input vertex and triangle order (costs bits)\n"
    "  --o3dgc          TFAN connectivity as Open3DGC's five sub-streams, which Open3DGC can\n"
    "                   decode (default: p25's context-coded block, 20-30 % smaller,\n"
    "                   docs/bitstream.md 1.4.1; --keep-order streams are p25-only either way)\n"
    "\n"
    "animation (MPEG-4 Bone-Based Animation, docs/bba.md):\n"
    "  --animations M   bba (default): the joint animations become one BBA stream (COLLADA\n"
    "                   descriptions); inline: they stay in the scene description\n"
    "  --motion CLIP    a BVH clip: alone (as -i), its skeleton and motion; with --avatar, the\n"
    "                   clip retargeted onto the avatar's skeleton replaces its joint animations\n"
    "  --avatar SCENE   the skinned scene the motion drives (-i may be omitted)\n"
    "  --bone-map MAP   source joint -> target bone(s) per line (docs/bba.md); default: joints\n"
    "                   mapped onto the bones of the same name\n"
    "  --tolerance T    BBA: bound on every joint's world-position error, in scene units\n"
    "                   (default: skeleton size / 2200)\n"
    "  --bba-quantizer Q\n"
    "                   BBA: chain (default): error feedback down the kinematic chain, coarser\n"
    "                   steps for the same bound; rounding: each value rounded (sessions 2-8)\n"
    "\n"
    "reporting:\n"
    "  --report F.json  machine-readable statistics (sizes per stream, times)\n"
    "  -q               print nothing but errors\n"
    "  -v               also list what the reader skipped and what stayed in the XML\n"
    "  --no-progress    no progress meter (it is shown on stderr only when it is a terminal)\n"
    "  -h, --help       this help;  --version  print the version\n"
    "\n"
    "exit status: 0 ok, 1 usage error, 2 input or processing error\n";

struct Flags {
  std::string input, output, report, mode = "tfan", binarization, description = "auto";
  std::string range = "extent";
  int qp = 12, qn = 10, qt = 10, qc = 8, qw = 8;
  std::string pp, pn, pt;  // empty: the encoding mode's default
  std::string motion, avatar, bone_map, animations = "bba", bba_quantizer = "chain";
  double tolerance = 0;  // 0: the BBA encoder's default
  bool keep_order = false, o3dgc = false, quiet = false, verbose = false, progress = true;
};

bool Prediction(const std::string& s, bool allow_normal, codec::PredictionMode* out) {
  static const std::map<std::string, codec::PredictionMode> kModes = {
      {"none", codec::PredictionMode::kNone},
      {"diff", codec::PredictionMode::kDifferential},
      {"xor", codec::PredictionMode::kXor},
      {"adaptive", codec::PredictionMode::kAdaptiveDifferential},
      {"circular", codec::PredictionMode::kCircularDifferential},
      {"parallelogram", codec::PredictionMode::kParallelogram},
      {"mean", codec::PredictionMode::kParallelogramMean},
      {"normal", codec::PredictionMode::kSurfaceNormal}};
  auto it = kModes.find(s);
  if (it == kModes.end()) return false;
  if (it->second == codec::PredictionMode::kSurfaceNormal && !allow_normal) return false;
  *out = it->second;
  return true;
}

// A BVH clip as a scene: its joints as kJoint nodes and its motion as one animation
// (bba::AddMotionToScene), named after the file; with `humanoid` (X3D descriptions, whose BBA
// binding drives HAnimJoints) under an H-Anim humanoid of that name, as p25dec writes X3D.
StatusOr<scene::Scene> SceneFromMotion(const std::string& path, const DecodeLimits& limits,
                                       bool humanoid, std::shared_ptr<const bba::Motion>* clip) {
  P25_ASSIGN_OR_RETURN(bba::Motion m, bba::ReadBvhFile(path, limits));
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  s.source_path = path;
  std::string name = path.substr(path.find_last_of('/') + 1);
  name = name.substr(0, name.find_last_of('.'));
  P25_ASSIGN_OR_RETURN(bba::MotionInScene placed,
                       bba::AddMotionToScene(m, name.empty() ? "motion" : name, &s));
  if (humanoid) bba::PlaceInHumanoid(placed, name.empty() ? "humanoid" : name, &s);
  *clip = std::make_shared<const bba::Motion>(std::move(m));
  return s;
}

// --motion with --avatar: the clip retargeted onto the avatar's skeleton (bba/avatar_motion.h).
Status ApplyMotion(const std::string& clip, const std::string& map_path, const DecodeLimits& limits,
                   scene::Scene* avatar, std::vector<std::string>* notes,
                   std::shared_ptr<const bba::Motion>* coded) {
  bba::Motion moved;
  P25_RETURN_IF_ERROR(bba::DriveAvatarFromFiles(clip, map_path, avatar, limits, notes, &moved));
  *coded = std::make_shared<const bba::Motion>(std::move(moved));
  return Status::Ok();
}

}  // namespace

int P25EncMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Flags f;
  // Every flag is checked before any work is done.
  ArgReader a("p25enc", args);
  while (a.Next()) {
    if (a.HelpOrVersion(out, kHelp)) {
      return kExitOk;
    } else if (a.Is("-i")) {
      a.Value(&f.input, "a scene file");
    } else if (a.Is("-o")) {
      a.Value(&f.output, "an output file");
    } else if (a.Is("--report")) {
      a.Value(&f.report, "a file");
    } else if (a.Is("-m")) {
      a.Value(&f.mode, "an encoding mode");
    } else if (a.Is("-b")) {
      a.Value(&f.binarization, "a binarization");
    } else if (a.Is("--description")) {
      a.Value(&f.description, "a schema");
    } else if (a.Is("--range")) {
      a.Value(&f.range, "a range mode");
    } else if (a.Is("-qp")) {
      a.Meaning("bits").Int(&f.qp, 0, 31);
    } else if (a.Is("-qn")) {
      a.Meaning("bits").Int(&f.qn, 0, 31);
    } else if (a.Is("-qt")) {
      a.Meaning("bits").Int(&f.qt, 0, 31);
    } else if (a.Is("-qc")) {
      a.Meaning("bits").Int(&f.qc, 0, 31);
    } else if (a.Is("-qw")) {
      a.Meaning("bits").Int(&f.qw, 0, 31);
    } else if (a.Is("-pp")) {
      a.Value(&f.pp, "a prediction mode");
    } else if (a.Is("-pn")) {
      a.Value(&f.pn, "a prediction mode");
    } else if (a.Is("-pt")) {
      a.Value(&f.pt, "a prediction mode");
    } else if (a.Is("--motion")) {
      a.Value(&f.motion, "a BVH file");
    } else if (a.Is("--avatar")) {
      a.Value(&f.avatar, "a scene file");
    } else if (a.Is("--bone-map")) {
      a.Value(&f.bone_map, "a bone map file");
    } else if (a.Is("--animations")) {
      a.Value(&f.animations, "bba or inline");
    } else if (a.Is("--bba-quantizer")) {
      a.Choice(&f.bba_quantizer, {"chain", "rounding"});
    } else if (a.Is("--tolerance")) {
      a.Meaning("scene units").PositiveDouble(&f.tolerance);
    } else if (a.Is("--keep-order")) {
      f.keep_order = true;
    } else if (a.Is("--o3dgc")) {
      f.o3dgc = true;
    } else if (a.Is("-q")) {
      f.quiet = true;
    } else if (a.Is("-v")) {
      f.verbose = true;
    } else if (a.Is("--no-progress")) {
      f.progress = false;
    } else {
      a.Unknown();
    }
  }
  if (a.failed()) return a.Usage(err, kUsage);
  if (!f.avatar.empty()) {
    if (!f.input.empty() && f.input != f.avatar) {
      err << "p25enc: -i " << f.input << " and --avatar " << f.avatar << " conflict (give one)\n";
      return kExitUsage;
    }
    if (f.motion.empty()) {
      err << "p25enc: --avatar needs --motion CLIP.bvh\n";
      return kExitUsage;
    }
    f.input = f.avatar;
  } else if (!f.motion.empty()) {
    if (!f.input.empty() && f.input != f.motion) {
      err << "p25enc: -i " << f.input << " and --motion " << f.motion
          << " conflict (use --avatar for the scene the motion drives)\n";
      return kExitUsage;
    }
    f.input = f.motion;
  }
  if (!f.bone_map.empty() && f.avatar.empty()) {
    err << "p25enc: --bone-map needs --avatar\n";
    return kExitUsage;
  }
  if (f.animations != "bba" && f.animations != "inline") {
    err << "p25enc: --animations " << f.animations << ": use bba or inline\n";
    return kExitUsage;
  }
  if (f.input.empty() || f.output.empty()) {
    err << kUsage;
    return kExitUsage;
  }
  if (FileExtension(f.input) == "bvh" && f.animations == "inline") {
    err << "p25enc: a BVH input is coded as BBA; --animations inline does not apply\n";
    return kExitUsage;
  }
  if (f.quiet && f.verbose) {
    err << "p25enc: -q and -v conflict (choose one)\n";
    return kExitUsage;
  }
  const std::string ext = FileExtension(f.output);
  if (ext != "mp4" && ext != "s3d") {
    err << "p25enc: -o " << f.output << ": the output must end in .mp4 or .s3d\n";
    return kExitUsage;
  }
  static const std::map<std::string, codec::EncodingMode> kEncodingModes = {
      {"tfan", codec::EncodingMode::kTfan},
      {"sva", codec::EncodingMode::kSva},
      {"qbcr", codec::EncodingMode::kQbcr}};
  static const std::map<std::string, codec::Binarization> kBinarizations = {
      {"fl", codec::Binarization::kFixedLength}, {"bpc", codec::Binarization::kBpc},
      {"4c", codec::Binarization::kFourC},       {"ac", codec::Binarization::kAc},
      {"acegc", codec::Binarization::kAcEgc},    {"ascii", codec::Binarization::kAscii}};
  auto mode_it = kEncodingModes.find(f.mode);
  if (mode_it == kEncodingModes.end()) {
    err << "p25enc: -m " << f.mode << ": unknown encoding mode (tfan, sva, qbcr)\n";
    return kExitUsage;
  }
  auto bin_it = kBinarizations.find(f.binarization.empty() ? "-" : f.binarization);
  if (!f.binarization.empty() && bin_it == kBinarizations.end()) {
    err << "p25enc: -b " << f.binarization << ": unknown binarization (fl, bpc, 4c, ac, acegc, ascii)\n";
    return kExitUsage;
  }
  if (f.binarization == "ascii" && ext == "mp4") {
    err << "p25enc: -b ascii and -o " << f.output << " conflict: MP4 files carry binary SC3DMC\n";
    return kExitUsage;
  }
  // The mode's own defaults (SVA: BPC, parallelogram positions; QBCR: FL, no prediction), then
  // what the flags say.
  codec::EncodeSettings cs = codec::DefaultSettingsFor(mode_it->second);
  cs.flavour = f.binarization == "ascii" ? codec::StreamFlavour::kAscii : codec::StreamFlavour::kBinary;
  if (bin_it != kBinarizations.end() && f.binarization != "ascii") cs.binarization = bin_it->second;
  cs.position_bits = static_cast<uint32_t>(f.qp);
  cs.normal_bits = static_cast<uint32_t>(f.qn);
  cs.keep_vertex_order = cs.keep_triangle_order = f.keep_order;
  cs.tfan_contexts = !f.o3dgc;  // binary TFAN streams only
  cs.parallelogram_mean = !f.o3dgc;  // [p25] prediction mode 7 where it is smaller
  cs.smoothed_normals = !f.o3dgc;    // [p25] smoothed surface normals where smaller
  if (f.range == "extent") {
    cs.range_mode = codec::RangeMode::kLargestExtent;
  } else if (f.range == "diagonal") {
    cs.range_mode = codec::RangeMode::kBoundingBoxDiagonal;
  } else if (f.range == "axis") {
    cs.range_mode = codec::RangeMode::kPerAxis;
  } else {
    err << "p25enc: --range " << f.range << ": use extent, diagonal or axis\n";
    return kExitUsage;
  }
  const bool qbcr = mode_it->second == codec::EncodingMode::kQbcr;
  codec::PredictionMode tex_pred =
      qbcr ? codec::PredictionMode::kNone : codec::PredictionMode::kParallelogram;
  if (!f.pp.empty() && !Prediction(f.pp, false, &cs.position_prediction)) {
    err << "p25enc: -pp " << f.pp
        << ": use parallelogram, mean, diff, xor, adaptive, circular or none\n";
    return kExitUsage;
  }
  if (f.pn == "smooth") {
    cs.normal_prediction = codec::PredictionMode::kSurfaceNormal;
    cs.smoothed_normal_weight = 2;  // [p25] docs/bitstream.md 1.5
  } else if (!f.pn.empty() && (!Prediction(f.pn, true, &cs.normal_prediction) ||
                               cs.normal_prediction == codec::PredictionMode::kParallelogram)) {
    err << "p25enc: -pn " << f.pn
        << ": use normal, smooth, diff, xor, adaptive, circular or none\n";
    return kExitUsage;
  }
  if (!f.pt.empty() && !Prediction(f.pt, false, &tex_pred)) {
    err << "p25enc: -pt " << f.pt << ": use parallelogram, diff, xor, adaptive, circular or none\n";
    return kExitUsage;
  }
  // What the modes refuse (docs/bitstream.md 1.7), said here rather than leaving every mesh
  // inline in the scene description.
  const bool tfan = mode_it->second == codec::EncodingMode::kTfan;
  if (qbcr) {
    for (const std::string* p : {&f.pp, &f.pn, &f.pt}) {
      if (!p->empty() && *p != "none") {
        err << "p25enc: -m qbcr codes values without prediction: drop the prediction flags or use "
               "-m sva\n";
        return kExitUsage;
      }
    }
  }
  if (!tfan && (f.pn == "normal" || f.pn == "smooth")) {
    err << "p25enc: -pn " << f.pn
        << " (surface-normal prediction) is TFAN's; use diff, xor, "
           "adaptive, circular or none with -m "
        << f.mode << "\n";
    return kExitUsage;
  }
  if (tfan) {
    for (const std::string* p : {&f.pp, &f.pn, &f.pt}) {
      if (*p == "xor" || *p == "adaptive" || *p == "circular") {
        err << "p25enc: prediction " << *p << " works in input order: use -m sva\n";
        return kExitUsage;
      }
    }
    if (bin_it != kBinarizations.end() && f.binarization != "acegc" && f.binarization != "ascii") {
      err << "p25enc: -b " << f.binarization << " with -m tfan: TFAN codes predicted arrays with "
             "acegc (use -m sva or qbcr for fl, bpc, 4c, ac)\n";
      return kExitUsage;
    }
  }
  if (f.binarization == "ascii" && !tfan) {
    err << "p25enc: -b ascii is TFAN's ASCII flavour\n";
    return kExitUsage;
  }
  if (cs.normal_prediction == codec::PredictionMode::kSurfaceNormal && f.qn > 30) {
    err << "p25enc: -qn " << f.qn << " with -pn normal: at most 30 bits\n";
    return kExitUsage;
  }
  scene::SourceFormat desc = scene::SourceFormat::kUnknown;
  if (f.description == "x3d") {
    desc = scene::SourceFormat::kX3d;
  } else if (f.description == "dae") {
    desc = scene::SourceFormat::kCollada;
  } else if (f.description == "xmt") {
    desc = scene::SourceFormat::kXmt;
  } else if (f.description != "auto") {
    err << "p25enc: --description " << f.description << ": use auto, x3d, dae or xmt\n";
    return kExitUsage;
  }

  Progress progress("p25enc", f.progress && !f.quiet, err);
  auto t0 = std::chrono::steady_clock::now();
  progress.Step("reading the scene");
  parsers::ReadOptions ro;
  scene::ReadReport rr;
  std::vector<std::string> motion_notes;
  std::shared_ptr<const bba::Motion> clip;
  auto loaded = FileExtension(f.input) == "bvh"
                    ? SceneFromMotion(f.input, ro.limits, desc == scene::SourceFormat::kX3d, &clip)
                    : parsers::ReadScene(f.input, ro, &rr);
  if (loaded.ok() && !f.avatar.empty()) {
    Status st = ApplyMotion(f.motion, f.bone_map, ro.limits, &*loaded, &motion_notes, &clip);
    if (!st.ok()) loaded = st;
  }
  if (!loaded.ok()) {
    progress.Done();
    err << "p25enc: " << loaded.status().ToString() << "\n";
    return kExitError;
  }
  // BBA streams are bound to COLLADA descriptions: a motion asks for one unless told otherwise.
  if (!f.motion.empty() && desc == scene::SourceFormat::kUnknown)
    desc = scene::SourceFormat::kCollada;
  part25::SceneEncodeSettings ss;
  ss.mesh = cs;
  ss.description = desc;
  ss.texcoord = {static_cast<uint32_t>(f.qt), tex_pred};
  ss.color.quant_bits = static_cast<uint32_t>(f.qc);
  ss.other.quant_bits = static_cast<uint32_t>(f.qw);
  if (qbcr) ss.color.prediction = ss.other.prediction = codec::PredictionMode::kNone;
  ss.animations = f.animations == "bba" ? part25::SceneEncodeSettings::Animations::kBba
                                        : part25::SceneEncodeSettings::Animations::kInline;
  ss.bba.tolerance = f.tolerance;
  ss.bba.quantizer = f.bba_quantizer == "rounding" ? bba::BbaEncodeOptions::Quantizer::kRounding
                                                   : bba::BbaEncodeOptions::Quantizer::kChain;
  ss.clip = clip;

  uint64_t input_bytes = 0;
  {
    std::vector<uint8_t> tmp;
    if (ReadFileBytes(f.input, ro.limits.max_input_bytes, &tmp).ok()) input_bytes = tmp.size();
  }
  JsonWriter report;
  report.BeginObject().Field("input", f.input).Field("output", f.output).Field("input_bytes", input_bytes);
  uint64_t output_bytes = 0;
  part25::SceneEncodeReport er;
  if (ext == "s3d") {
    const scene::Mesh* mesh = nullptr;
    for (const scene::Geometry& g : loaded->geometries) {
      for (const scene::Mesh& m : g.primitives) {
        if (!mesh && m.kind == scene::PrimitiveKind::kPolygons && !m.face_sizes.empty()) mesh = &m;
      }
    }
    // A scene whose only polygon mesh has no faces (points, or nothing) still makes a stream:
    // SC3DMC codes empty connectivity (docs/bitstream.md 1.7).
    for (const scene::Geometry& g : loaded->geometries) {
      for (const scene::Mesh& m : g.primitives) {
        if (!mesh && m.kind == scene::PrimitiveKind::kPolygons) mesh = &m;
      }
    }
    if (!mesh) {
      err << "p25enc: " << f.input << ": no polygon mesh to encode\n";
      return kExitError;
    }
    progress.Step("encoding SC3DMC");
    auto adapted = part25::MeshToArrays(*mesh);
    if (!adapted.ok()) {
      progress.Done();
      err << "p25enc: " << adapted.status().ToString() << "\n";
      return kExitError;
    }
    auto bytes = codec::EncodeSc3dmc(adapted->arrays, part25::MeshEncodeSettings(*mesh, ss));
    if (!bytes.ok()) {
      progress.Done();
      err << "p25enc: " << bytes.status().ToString() << "\n";
      return kExitError;
    }
    Status st = WriteFileAtomic(f.output, *bytes);
    if (!st.ok()) {
      progress.Done();
      err << "p25enc: " << st.ToString() << "\n";
      return kExitError;
    }
    output_bytes = bytes->size();
    if (!adapted->face_sizes.empty() && !f.quiet) {
      err << "p25enc: note: polygons were triangulated; a raw .s3d stream keeps triangles only\n";
    }
  } else {
    progress.Step("encoding streams");
    auto file = part25::EncodeScene(*loaded, ss, &er);
    if (!file.ok()) {
      progress.Done();
      err << "p25enc: " << file.status().ToString() << "\n";
      return kExitError;
    }
    progress.Step("writing the MP4");
    Status st = mp4::WritePart25FileToPath(*file, f.output);
    if (!st.ok()) {
      progress.Done();
      err << "p25enc: " << st.ToString() << "\n";
      return kExitError;
    }
    std::vector<uint8_t> tmp;
    if (ReadFileBytes(f.output, UINT64_MAX, &tmp).ok()) output_bytes = tmp.size();
  }
  progress.Done();
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const double ratio = output_bytes ? static_cast<double>(input_bytes) / static_cast<double>(output_bytes) : 0;

  report.Field("output_bytes", output_bytes).Field("ratio", ratio).Field("milliseconds", ms);
  report.Key("streams").BeginArray();
  for (const part25::StreamReport& s : er.streams) {
    report.BeginObject().Field("kind", s.kind).Field("owner", s.owner).Field("track_id", static_cast<uint64_t>(s.track_id));
    report.Field("od_id", static_cast<uint64_t>(s.od_id)).Field("raw_bytes", s.raw_bytes);
    report.Field("coded_bytes", s.coded_bytes).Field("detail", s.detail).EndObject();
  }
  report.EndArray().Key("warnings").BeginArray();
  for (const std::string& w : motion_notes) report.String(w);
  for (const std::string& w : er.warnings) report.String(w);
  report.EndArray().Key("reader_skipped").BeginArray();
  for (const std::string& w : rr.skipped) report.String(w);
  report.EndArray().EndObject();
  if (!f.report.empty()) {
    Status st = WriteFileAtomic(f.report, report.str() + "\n");
    if (!st.ok()) {
      err << "p25enc: --report: " << st.ToString() << "\n";
      return kExitError;
    }
  }
  if (!f.quiet) {
    char line[256];
    for (const part25::StreamReport& s : er.streams) {
      std::snprintf(line, sizeof line, "  %-8s %-44s %10llu -> %9llu bytes  %s\n", s.kind.c_str(),
                    s.owner.c_str(), static_cast<unsigned long long>(s.raw_bytes),
                    static_cast<unsigned long long>(s.coded_bytes), s.detail.c_str());
      out << line;
    }
    std::snprintf(line, sizeof line, "p25enc: %s (%llu bytes) -> %s (%llu bytes): %.1f:1 in %.0f ms\n",
                  f.input.c_str(), static_cast<unsigned long long>(input_bytes), f.output.c_str(),
                  static_cast<unsigned long long>(output_bytes), ratio, ms);
    out << line;
    if (f.verbose) {
      for (const std::string& w : motion_notes) out << "  note: " << w << "\n";
      for (const std::string& w : er.warnings) out << "  note: " << w << "\n";
      for (const std::string& w : rr.skipped) out << "  reader skipped: " << w << "\n";
    }
  }
  return kExitOk;
}

}  // namespace p25::tools
