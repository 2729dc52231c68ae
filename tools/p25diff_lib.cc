#include "tools/p25diff_lib.h"

#include <cmath>
#include <cstdio>

#include "base/file_io.h"
#include "base/json_writer.h"
#include "bba/bvh_reader.h"
#include "bba/motion.h"
#include "metrics/mesh_distance.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "tools/cli_args.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage = "usage: p25diff [-h] [--version] [--samples N] [--seed S] [--json] A B\n";
const char* kHelp =
    "p25diff: distance between the surfaces of two meshes (like the MESH and Metro tools).\n"
    "\n"
    "usage: p25diff [options] A B\n"
    "  A, B              scenes or meshes (.ply .obj .off .dae .zae .x3d .xmt .gltf .glb .mp4); every\n"
    "                    polygon mesh is triangulated and node transforms are applied\n"
    "  --samples N       random points sampled on each surface (default 1000000); every\n"
    "                    vertex is sampled too\n"
    "  --seed S          random seed (default 1); the result is deterministic for a seed\n"
    "  --no-transforms   ignore node transforms (compare the meshes as stored)\n"
    "  --json            print the result as JSON\n"
    "  -h, --help        this help\n"
    "  --version         print the version\n"
    "\n"
    "Reports A->B and B->A (mean, RMS, max = one-sided Hausdorff), the symmetric RMS and Hausdorff\n"
    "(the larger of the two sides), absolute and relative to A's bounding-box diagonal.\n"
    "\n"
    "Two BVH clips (A.bvh B.bvh): the distance between the world positions of the joints of the\n"
    "same name on every frame (forward kinematics), RMS and max with the joint and frame, absolute\n"
    "and relative to A's skeleton size; the clips must have the same frame count.\n"
    "exit status: 0 ok, 1 usage error, 2 input or processing error\n";

void SideJson(JsonWriter* w, const char* key, const metrics::OneSided& s, double diag) {
  w->Key(key).BeginObject();
  w->Field("samples", s.samples).Field("mean", s.mean).Field("rms", s.rms).Field("max", s.max);
  w->Field("mean_rel", diag > 0 ? s.mean / diag : 0.0).Field("rms_rel", diag > 0 ? s.rms / diag : 0.0);
  w->Field("max_rel", diag > 0 ? s.max / diag : 0.0);
  w->EndObject();
}

// p25diff A.bvh B.bvh: joint world-position distances, joints matched by name.
int MotionDiff(const std::string& a_path, const std::string& b_path, bool json, std::ostream& out,
               std::ostream& err) {
  DecodeLimits limits;
  auto a = bba::ReadBvhFile(a_path, limits);
  auto b = a.ok() ? bba::ReadBvhFile(b_path, limits) : a;
  if (!a.ok() || !b.ok()) {
    err << "p25diff: " << (!a.ok() ? a : b).status().ToString() << "\n";
    return kExitError;
  }
  if (a->frame_count != b->frame_count) {
    err << "p25diff: " << a_path << " has " << a->frame_count << " frames, " << b_path << " has "
        << b->frame_count << "\n";
    return kExitError;
  }
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t j = 0; j < a->skeleton.size(); ++j) {
    const int k = b->skeleton.Find(a->skeleton.joints[j].name);
    if (k >= 0) pairs.push_back({j, static_cast<size_t>(k)});
  }
  if (pairs.empty()) {
    err << "p25diff: " << a_path << " and " << b_path << " share no joint name\n";
    return kExitError;
  }
  double sum2 = 0, worst = 0;
  size_t worst_frame = 0, worst_joint = 0, n = 0;
  for (size_t f = 0; f < a->frame_count; ++f) {
    const std::vector<bba::Vec3> pa = bba::WorldPositions(*a, f), pb = bba::WorldPositions(*b, f);
    for (const auto& [ja, jb] : pairs) {
      const double d = bba::Norm(bba::Sub(pa[ja], pb[jb]));
      sum2 += d * d;
      ++n;
      if (d > worst) {
        worst = d;
        worst_frame = f;
        worst_joint = ja;
      }
    }
  }
  const double rms = n ? std::sqrt(sum2 / static_cast<double>(n)) : 0;
  const double size = bba::SkeletonSize(a->skeleton);
  const std::string& wj = a->skeleton.joints[worst_joint].name;
  if (json) {
    JsonWriter w;
    w.BeginObject().Field("a", a_path).Field("b", b_path);
    w.Field("joints", static_cast<uint64_t>(pairs.size()))
        .Field("joints_a", static_cast<uint64_t>(a->skeleton.size()))
        .Field("frames", static_cast<uint64_t>(a->frame_count));
    w.Field("skeleton_size", size).Field("rms", rms).Field("max", worst);
    w.Field("rms_rel", rms / size).Field("max_rel", worst / size);
    w.Field("max_joint", wj).Field("max_frame", static_cast<uint64_t>(worst_frame));
    w.EndObject();
    out << w.str() << "\n";
    return kExitOk;
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "%s -> %s: %zu of %zu joints, %zu frames; joint world-position distance RMS %.6g "
                "(%.3g of the skeleton size %.6g), max %.6g (%.3g) at joint '%s' frame %zu\n",
                a_path.c_str(), b_path.c_str(), pairs.size(), a->skeleton.size(), a->frame_count,
                rms, rms / size, size, worst, worst / size, wj.c_str(), worst_frame);
  out << line;
  return kExitOk;
}

}  // namespace

int P25DiffMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  metrics::DistanceOptions options;
  bool json = false, transforms = true;
  std::vector<std::string> inputs;
  ArgReader a("p25diff", args);
  while (a.Next()) {
    if (a.HelpOrVersion(out, kHelp)) {
      return kExitOk;
    } else if (a.Is("--json")) {
      json = true;
    } else if (a.Is("--no-transforms")) {
      transforms = false;
    } else if (a.Is("--samples")) {
      a.Meaning("points per surface").Int(&options.samples);
    } else if (a.Is("--seed")) {
      a.Int(&options.seed);
    } else {
      a.Positionals(&inputs);
    }
  }
  if (a.failed()) return a.Usage(err, kUsage);
  if (inputs.size() != 2) {
    err << kUsage;
    return kExitUsage;
  }
  if (FileExtension(inputs[0]) == "bvh" || FileExtension(inputs[1]) == "bvh") {
    if (FileExtension(inputs[0]) != FileExtension(inputs[1])) {
      err << "p25diff: a BVH clip compares with another BVH clip\n";
      return kExitUsage;
    }
    return MotionDiff(inputs[0], inputs[1], json, out, err);
  }
  metrics::TriangleMesh mesh[2];
  for (int k = 0; k < 2; ++k) {
    parsers::ReadOptions ro;
    ro.load_textures = false;
    const std::string& in = inputs[static_cast<size_t>(k)];
    // MP4 input is rebuilt from its streams, so a round trip can be measured directly.
    auto s = FileExtension(in) == "mp4" ? part25::DecodeSceneFile(in, ro.limits)
                                        : parsers::ReadScene(in, ro, nullptr);
    if (!s.ok()) {
      err << "p25diff: " << s.status().ToString() << "\n";
      return kExitError;
    }
    mesh[k] = metrics::FlattenScene(*s, transforms);
    if (mesh[k].triangles.empty()) {
      err << "p25diff: " << inputs[static_cast<size_t>(k)] << ": no triangles to compare\n";
      return kExitError;
    }
  }
  auto r = metrics::MeshDistance(mesh[0], mesh[1], options);
  if (!r.ok()) {
    err << "p25diff: " << r.status().ToString() << "\n";
    return kExitError;
  }
  const double d = r->diagonal;
  if (json) {
    JsonWriter w;
    w.BeginObject().Field("a", inputs[0]).Field("b", inputs[1]).Field("diagonal", d);
    SideJson(&w, "a_to_b", r->a_to_b, d);
    SideJson(&w, "b_to_a", r->b_to_a, d);
    w.Field("symmetric_rms", r->symmetric_rms()).Field("symmetric_hausdorff", r->symmetric_hausdorff());
    w.Field("symmetric_rms_rel", d > 0 ? r->symmetric_rms() / d : 0.0);
    w.Field("symmetric_hausdorff_rel", d > 0 ? r->symmetric_hausdorff() / d : 0.0);
    w.EndObject();
    out << w.str() << "\n";
    return kExitOk;
  }
  char line[256];
  std::snprintf(line, sizeof line, "bounding-box diagonal of A: %.9g\n", d);
  out << line;
  out << "               samples        mean         rms    max (Hausdorff)   rms/diag   max/diag\n";
  for (int k = 0; k < 2; ++k) {
    const metrics::OneSided& s = k == 0 ? r->a_to_b : r->b_to_a;
    std::snprintf(line, sizeof line, "%-8s %12llu %11.6g %11.6g %15.6g %10.3e %10.3e\n",
                  k == 0 ? "A -> B" : "B -> A", static_cast<unsigned long long>(s.samples), s.mean,
                  s.rms, s.max, d > 0 ? s.rms / d : 0.0, d > 0 ? s.max / d : 0.0);
    out << line;
  }
  std::snprintf(line, sizeof line, "symmetric: rms %.6g (%.3e of diagonal), Hausdorff %.6g (%.3e)\n",
                r->symmetric_rms(), d > 0 ? r->symmetric_rms() / d : 0.0, r->symmetric_hausdorff(),
                d > 0 ? r->symmetric_hausdorff() / d : 0.0);
  out << line;
  return kExitOk;
}

}  // namespace p25::tools
