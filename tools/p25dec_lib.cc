#include "tools/p25dec_lib.h"

#include <algorithm>
#include <set>

#include "base/file_io.h"
#include "bba/bvh_reader.h"
#include "bba/bvh_writer.h"
#include "bba/scene_motion.h"
#include "codec/sc3dmc_decoder.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "scene/canonical.h"
#include "tools/cli_args.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage =
    "usage: p25dec [-h] [--version] [-q] [-v] -i IN [-o OUT ...] [--md5 | --verify MD5]\n";
const char* kHelp =
    "p25dec: rebuild a scene and write it in any supported format.\n"
    "\n"
    "usage: p25dec [options] -i IN -o OUT...\n"
    "  -i IN            .mp4 (MPEG-4 Part 25 file: the scene is rebuilt from its streams), a raw\n"
    "                   SC3DMC stream (.s3d), a scene (.dae .zae .x3d .xmt .gltf .glb .obj .ply .off)\n"
    "                   or a BVH clip (.bvh: its skeleton and motion)\n"
    "  -o OUT           output; the extension picks the writer: .x3d .dae .xmt .gltf .glb .obj\n"
    "                   .ply .off, or .bvh for the scene's motion (a BBA stream's motion as the\n"
    "                   stream carries it; else the joint animations sampled) (repeat -o)\n"
    "  --fps F          -o X.bvh from scene animations: sample at F frames per second (default:\n"
    "                   the densest sampler's mean key spacing)\n"
    "  --embed-textures put texture bytes inside the output where the format allows it\n"
    "  --md5            print the MD5 of the decoded scene's canonical dump (docs/conformance.md)\n"
    "  --verify MD5     compare that MD5 with MD5; exit 3 on a mismatch\n"
    "  --max-bytes N    refuse a decode that would allocate more than N bytes (default 4 GiB)\n"
    "  -q               print nothing but errors\n"
    "  -v               list every element the reader skipped or kept opaque\n"
    "  -h, --help       this help\n"
    "  --version        print the version\n"
    "\n"
    "exit status: 0 ok, 1 usage error, 2 input or processing error, 3 verification mismatch\n";

// A raw SC3DMC stream as a one-mesh scene (positions, normals, float and int attributes).
StatusOr<scene::Scene> ReadS3d(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  auto decoded = codec::DecodeSc3dmc(bytes.data(), bytes.size(), limits);
  if (!decoded.ok()) return decoded.status().WithContext(path);
  codec::MeshArrays a = std::move(decoded).value();
  P25_RETURN_IF_ERROR(codec::RestoreInputVertexOrder(&a));
  scene::Scene s;
  s.source_path = path;
  scene::Geometry g;
  g.id = "sc3dmc";
  scene::Mesh m;
  m.face_sizes.assign(a.num_triangles(), 3);
  m.corner_indices = std::move(a.triangles);
  m.ccw = a.ccw;
  m.crease_angle = a.crease_angle;
  scene::Attribute pos;
  pos.semantic = scene::AttributeSemantic::kPosition;
  pos.floats = std::move(a.positions);
  m.attributes.push_back(std::move(pos));
  if (!a.normals.empty()) {
    scene::Attribute n;
    n.semantic = scene::AttributeSemantic::kNormal;
    n.floats = std::move(a.normals);
    m.attributes.push_back(std::move(n));
  }
  int sets[8] = {0};
  for (codec::FloatAttribute& fa : a.float_attributes) {
    scene::Attribute x;
    switch (fa.type) {
      case codec::FloatAttributeType::kTexCoord: x.semantic = scene::AttributeSemantic::kTexCoord; break;
      case codec::FloatAttributeType::kColor: x.semantic = scene::AttributeSemantic::kColor; break;
      case codec::FloatAttributeType::kNormal: x.semantic = scene::AttributeSemantic::kNormal; break;
      case codec::FloatAttributeType::kWeight: x.semantic = scene::AttributeSemantic::kJointWeights; break;
      default: x.semantic = scene::AttributeSemantic::kGeneric;
    }
    x.set = sets[static_cast<int>(x.semantic)]++;
    if (x.semantic == scene::AttributeSemantic::kNormal) x.set += 1;  // set 0 is MeshArrays::normals
    x.components = static_cast<int>(fa.dim);
    x.floats = std::move(fa.values);
    m.attributes.push_back(std::move(x));
  }
  for (codec::IntAttribute& ia : a.int_attributes) {
    scene::Attribute x;
    x.semantic = ia.type == codec::IntAttributeType::kJointId ? scene::AttributeSemantic::kJointIndices
                                                              : scene::AttributeSemantic::kGeneric;
    x.set = sets[static_cast<int>(x.semantic)]++;
    x.is_int = true;
    x.components = static_cast<int>(ia.dim);
    x.ints = std::move(ia.values);
    m.attributes.push_back(std::move(x));
  }
  g.primitives.push_back(std::move(m));
  s.geometries.push_back(std::move(g));
  scene::Node n;
  n.id = "sc3dmc";
  n.geometries.push_back({0, -1, "", {}, "", false});
  s.nodes.push_back(std::move(n));
  s.roots = {0};
  return s;
}

// A BVH clip as a scene (its joints as nodes, its motion as an animation), the motion itself in
// `rep` as a decoded stream's would be. With `humanoid` (an X3D output), the joints go under an
// H-Anim humanoid named after the file (bba::PlaceInHumanoid).
StatusOr<scene::Scene> ReadMotionScene(const std::string& path, const DecodeLimits& limits,
                                       bool humanoid, part25::SceneDecodeReport* rep) {
  P25_ASSIGN_OR_RETURN(bba::Motion m, bba::ReadBvhFile(path, limits));
  scene::Scene s;
  s.source_path = path;
  std::string name = path.substr(path.find_last_of('/') + 1);
  name = name.substr(0, name.find_last_of('.'));
  P25_ASSIGN_OR_RETURN(bba::MotionInScene placed,
                       bba::AddMotionToScene(m, name.empty() ? "motion" : name, &s));
  if (humanoid) bba::PlaceInHumanoid(placed, name.empty() ? "humanoid" : name, &s);
  part25::DecodedMotion dm;
  dm.animation = placed.animation;
  dm.motion = std::move(m);
  dm.joint_nodes = std::move(placed.joint_nodes);
  rep->motions.push_back(std::move(dm));
  return s;
}

// -o X.bvh: the motion of a BBA stream exactly as decoded, else the scene's joint animations
// sampled (bba::MotionFromScene); a scene without joints is an error.
Status WriteMotion(const scene::Scene& s, const part25::SceneDecodeReport& rep,
                   const DecodeLimits& limits, double fps, const std::string& path) {
  if (rep.motions.size() > 1) {
    return UnsupportedError(std::to_string(rep.motions.size()) +
                            " motions in the file; a BVH file holds one");
  }
  if (!rep.motions.empty()) return bba::WriteBvh(rep.motions[0].motion, path);
  bba::SceneMotionOptions o;
  o.limits = limits;
  o.animation = s.animations.empty() ? -1 : 0;
  o.frame_time = fps > 0 ? 1.0 / fps : 0;
  bool joints = false;
  for (const scene::Node& n : s.nodes) joints |= n.kind == scene::NodeKind::kJoint;
  if (!joints && !s.animations.empty()) {
    // An animated node tree without a skin (glTF names joints only through skins): its nodes
    // are the skeleton.
    scene::Scene t = s;
    for (scene::Node& n : t.nodes) n.kind = scene::NodeKind::kJoint;
    P25_ASSIGN_OR_RETURN(bba::Motion m, bba::MotionFromScene(t, o));
    return bba::WriteBvh(m, path);
  }
  P25_ASSIGN_OR_RETURN(bba::Motion m, bba::MotionFromScene(s, o));
  return bba::WriteBvh(m, path);
}

}  // namespace

int P25DecMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string input;
  std::vector<std::string> outputs;
  bool quiet = false, verbose = false, md5 = false;
  double fps = 0;
  std::string verify;
  parsers::ReadOptions read_options;
  parsers::WriteOptions write_options;
  std::vector<std::string> notes;
  write_options.notes = &notes;
  ArgReader a("p25dec", args);
  while (a.Next()) {
    if (a.HelpOrVersion(out, kHelp)) {
      return kExitOk;
    } else if (a.Is("-i")) {
      if (!input.empty()) {
        a.Fail("-i given twice");
      } else {
        a.Value(&input, "a file");
      }
    } else if (a.Is("-o")) {
      a.Append(&outputs, "a file");
    } else if (a.Is("--md5")) {
      md5 = true;
    } else if (a.Is("--verify")) {
      a.Value(&verify, "an MD5");
    } else if (a.Is("--max-bytes")) {
      a.Meaning("bytes").Int(&read_options.limits.max_bytes);
    } else if (a.Is("--fps")) {
      a.Meaning("frames per second").PositiveDouble(&fps, 1e6);
    } else if (a.Is("--embed-textures")) {
      write_options.embed_textures = true;
    } else if (a.Is("-q")) {
      quiet = true;
    } else if (a.Is("-v")) {
      verbose = true;
    } else {
      a.Unknown();
    }
  }
  if (a.failed()) return a.Usage(err, kUsage);
  if (input.empty() || (outputs.empty() && !md5 && verify.empty())) {
    err << kUsage;
    return kExitUsage;
  }
  if (md5 && !verify.empty()) {
    err << "p25dec: --md5 and --verify conflict (--verify prints the MD5 too)\n";
    return kExitUsage;
  }
  if (quiet && verbose) {
    err << "p25dec: -q and -v conflict (choose one)\n";
    return kExitUsage;
  }
  for (const std::string& o : outputs) {
    if (FileExtension(o) == "bvh") continue;
    if (parsers::DetectFormat(o, nullptr, 0) == scene::SourceFormat::kUnknown ||
        parsers::DetectFormat(o, nullptr, 0) == scene::SourceFormat::kMp4) {
      err << "p25dec: -o " << o << ": unknown output extension (use .x3d .dae .xmt .gltf .glb "
          << ".obj .ply .off)\n";
      return kExitUsage;
    }
  }

  scene::ReadReport report;
  const std::string in_ext = FileExtension(input);
  part25::SceneDecodeReport decode_report;
  const bool x3d_out = std::any_of(outputs.begin(), outputs.end(),
                                   [](const std::string& o) { return FileExtension(o) == "x3d"; });
  StatusOr<scene::Scene> loaded =
      in_ext == "mp4"   ? part25::DecodeSceneFile(input, read_options.limits, &decode_report)
      : in_ext == "bvh" ? ReadMotionScene(input, read_options.limits, x3d_out, &decode_report)
      : in_ext == "s3d" ? ReadS3d(input, read_options.limits)
                        : parsers::ReadScene(input, read_options, &report);
  if (!loaded.ok()) {
    err << "p25dec: " << loaded.status().ToString() << "\n";
    return kExitError;
  }
  if (verbose) {
    for (const std::string& m : report.skipped) err << "p25dec: skipped: " << m << "\n";
    for (const std::string& m : report.kept) err << "p25dec: kept: " << m << "\n";
    for (const std::string& m : report.warnings) err << "p25dec: repaired: " << m << "\n";
  }
  if (md5 || !verify.empty()) {
    std::string digest = scene::CanonicalMd5(*loaded);
    out << digest << "  " << input << "\n";
    if (!verify.empty() && digest != verify) {
      err << "p25dec: " << input << ": MD5 mismatch: decoded " << digest << ", expected " << verify << "\n";
      return kExitMismatch;
    }
  }
  for (const std::string& o : outputs) {
    const std::string ext = FileExtension(o);
    Status st;
    if (ext == "bvh") {
      st = WriteMotion(*loaded, decode_report, read_options.limits, fps, o);
    } else if ((ext == "gltf" || ext == "glb") && !decode_report.motions.empty()) {
      // glTF animates TRS, not matrices: the motions drive the joints as translation/rotation.
      scene::Scene trs = *loaded;
      for (const part25::DecodedMotion& dm : decode_report.motions) {
        auto a =
            bba::AnimationFromMotion(dm.motion, dm.joint_nodes, bba::AnimationStyle::kTrs, &trs);
        if (!a.ok()) {
          st = a.status();
          break;
        }
        a->id = trs.animations[static_cast<size_t>(dm.animation)].id;
        a->name = trs.animations[static_cast<size_t>(dm.animation)].name;
        trs.animations[static_cast<size_t>(dm.animation)] = std::move(a).value();
      }
      if (st.ok()) st = parsers::WriteScene(trs, o, write_options);
    } else {
      st = parsers::WriteScene(*loaded, o, write_options);
    }
    if (!st.ok()) {
      err << "p25dec: " << o << ": " << st.ToString() << "\n";
      return kExitError;
    }
    // What the output format could not carry (WriteOptions::notes), even with -q; a note
    // repeated (a mesh drawn by several instances) is printed once.
    std::set<std::string> printed;
    for (const std::string& n : notes) {
      if (printed.insert(n).second) err << "p25dec: not written: " << n << "\n";
    }
    notes.clear();
    if (!quiet) out << "p25dec: wrote " << o << "\n";
  }
  return kExitOk;
}

}  // namespace p25::tools
