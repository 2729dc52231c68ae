#include "part25/scene_codec.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "base/file_io.h"
#include "bba/bba_decoder.h"
#include "bba/scene_motion.h"
#include "parsers/scene_io.h"
#include "parsers/x3d/x3d_skin.h"
#include "parsers/xmt/xmt_skin.h"
#include "part25/gzip.h"
#include "part25/mesh_sample.h"
#include "part25/motion_streams.h"
#include "part25/skin_influences.h"
#include "scene/stream_split.h"

namespace p25::part25 {
namespace {

constexpr uint8_t kOtiP25Image = 0xC1;  // p25 private: image bytes of a type MPEG-4 has no OTI for

mp4::SceneSchema SchemaOf(scene::SourceFormat f) {
  switch (f) {
    case scene::SourceFormat::kCollada:
      return mp4::SceneSchema::kCollada;
    case scene::SourceFormat::kXmt:
      return mp4::SceneSchema::kXmtA;
    default:
      return mp4::SceneSchema::kX3d;
  }
}

scene::SourceFormat FormatOf(mp4::SceneSchema s) {
  switch (s) {
    case mp4::SceneSchema::kCollada:
      return scene::SourceFormat::kCollada;
    case mp4::SceneSchema::kXmtA:
      return scene::SourceFormat::kXmt;
    case mp4::SceneSchema::kX3d:
      return scene::SourceFormat::kX3d;
  }
  return scene::SourceFormat::kX3d;
}

std::string OdUrl(uint16_t od) { return "od:" + std::to_string(od); }

// "od:12" or "od://12" -> 12; 0 when `url` is not an OD reference.
uint16_t ParseOdUrl(const std::string& url) {
  size_t p = 0;
  if (url.rfind("od://", 0) == 0) {
    p = 5;
  } else if (url.rfind("od:", 0) == 0) {
    p = 3;
  } else {
    return 0;
  }
  uint32_t v = 0;
  if (p >= url.size()) return 0;
  for (; p < url.size(); ++p) {
    if (url[p] < '0' || url[p] > '9' || v > 1023) return 0;
    v = v * 10 + static_cast<uint32_t>(url[p] - '0');
  }
  return v >= 1 && v <= 1023 ? static_cast<uint16_t>(v) : 0;
}

std::string MeshOwner(const scene::Scene& s, int g, int p) {
  return "geometry '" + s.geometries[static_cast<size_t>(g)].id + "' primitive " +
         std::to_string(p);
}

// Puts one payload's arrays back into its mesh (for meshes that stay inline).
void PutBack(scene::Mesh* m, scene::Mesh&& arrays) {
  m->face_sizes = std::move(arrays.face_sizes);
  m->corner_indices = std::move(arrays.corner_indices);
  m->holes = std::move(arrays.holes);
  for (size_t a = 0; a < m->attributes.size() && a < arrays.attributes.size(); ++a) {
    m->attributes[a].floats = std::move(arrays.attributes[a].floats);
    m->attributes[a].ints = std::move(arrays.attributes[a].ints);
    m->attributes[a].indices = std::move(arrays.attributes[a].indices);
  }
  m->stream = -1;
}

// True when every xyz triple has length 1 within 1e-3 (the surface-normal coding error stays
// well inside the 10-bit tolerance then).
bool UnitVectors(const std::vector<float>& v) {
  for (size_t i = 0; i + 2 < v.size(); i += 3) {
    double l2 = double{v[i]} * v[i] + double{v[i + 1]} * v[i + 1] + double{v[i + 2]} * v[i + 2];
    if (!(std::fabs(l2 - 1.0) <= 2e-3)) return false;
  }
  return true;
}

// What the scene description of schema `df` cannot say about skins and animations (the writers'
// conversion rules, parsers/x3d/x3d_writer.h and parsers/xmt/xmt_writer.h), one warning each.
void ReportSchemaLimits(const scene::Scene& s, scene::SourceFormat df,
                        std::vector<std::string>* out) {
  if (df == scene::SourceFormat::kXmt) {
    // Skins are SBSkinnedModels when BBA can say them (parsers/xmt/xmt_skin.h).
    const std::vector<parsers::XmtSkinPlan> plans = parsers::PlanXmtSkins(s);
    for (size_t k = 0; k < plans.size(); ++k) {
      if (plans[k].carried) continue;
      out->push_back("skin '" + s.skins[k].id +
                     "' is not carried by the XMT-A scene description (no SBSkinnedModel: " +
                     plans[k].why_not + "); its mesh stays unskinned");
    }
    size_t inline_animations = 0;
    for (const scene::Animation& a : s.animations) inline_animations += a.stream_url.empty();
    if (inline_animations) {
      out->push_back(std::to_string(inline_animations) +
                     " animations are not carried by the XMT-A scene description (BIFS carries "
                     "joint animations as BBA streams only)");
    }
    return;
  }
  if (df != scene::SourceFormat::kX3d) return;
  // X3D skins are H-Anim: a skin on a humanoid node, or one bound in its rest pose that the
  // writer turns into a humanoid (parsers/x3d/x3d_skin.h). Any other is written unskinned.
  const std::vector<parsers::X3dHumanoidPlan> plans = parsers::PlanX3dHumanoids(s);
  for (size_t k = 0; k < plans.size(); ++k) {
    if (plans[k].on_humanoid || plans[k].convert) continue;
    out->push_back("skin '" + s.skins[k].id +
                   "' is not carried by the X3D scene description (no H-Anim humanoid: " +
                   plans[k].why_not + "); its mesh is written unskinned");
  }
  size_t dropped = 0, converted = 0;
  for (const scene::Animation& a : s.animations) {
    for (const scene::AnimationChannel& ch : a.channels) {
      int comps = ch.sampler >= 0 && ch.sampler < static_cast<int>(a.samplers.size())
                      ? a.samplers[static_cast<size_t>(ch.sampler)].output_components
                      : 0;
      bool ok = (comps == 3 && (ch.target_path == "translation" || ch.target_path == "scale" ||
                                ch.target_path == "center")) ||
                (comps == 4 && ch.target_path == "rotation");
      (ok ? converted : dropped)++;
    }
  }
  if (dropped) {
    out->push_back(std::to_string(dropped) +
                   " animation channels (morph weights, other targets) have no X3D interpolator "
                   "and are not carried by the X3D scene description");
  }
  if (converted && s.source_format != scene::SourceFormat::kX3d) {
    out->push_back(std::to_string(converted) +
                   " animation channels become X3D interpolators: rotations as axis-angle "
                   "(renormalised), STEP/BEZIER/HERMITE as linear, tangents dropped");
  }
}

uint64_t RawBytes(const scene::Mesh& m) {
  uint64_t n = m.corner_indices.size() * 4 + m.face_sizes.size() * 4;
  for (const scene::Attribute& a : m.attributes) {
    n += (a.floats.size() + a.ints.size() + a.indices.size()) * 4;
  }
  return n;
}

// Where each input position of a mesh went in its decoded stream: decoded[p] = the decoded
// position id of input position p (-1 when no face uses it), and the decoded position count.
struct PositionRenumbering {
  std::vector<int32_t> decoded;
  size_t decoded_count = 0;
};

// Rewrites a skin's per-position influences in the decoded position order (positions no face
// uses get none).
void RenumberInfluences(const PositionRenumbering& r, scene::Skin* k) {
  std::vector<size_t> start(k->influence_counts.size() + 1, 0);
  for (size_t v = 0; v < k->influence_counts.size(); ++v)
    start[v + 1] = start[v] + k->influence_counts[v];
  std::vector<int32_t> source(r.decoded_count, -1);
  for (size_t p = 0; p < r.decoded.size(); ++p) {
    if (r.decoded[p] >= 0) source[static_cast<size_t>(r.decoded[p])] = static_cast<int32_t>(p);
  }
  std::vector<uint32_t> counts(r.decoded_count, 0);
  std::vector<int32_t> joints;
  std::vector<float> weights;
  for (size_t q = 0; q < r.decoded_count; ++q) {
    const int32_t p = source[q];
    if (p < 0 || static_cast<size_t>(p) >= k->influence_counts.size()) continue;
    counts[q] = k->influence_counts[static_cast<size_t>(p)];
    for (size_t i = start[static_cast<size_t>(p)]; i < start[static_cast<size_t>(p) + 1]; ++i) {
      joints.push_back(k->influence_joints[i]);
      weights.push_back(k->influence_weights[i]);
    }
  }
  k->influence_counts = std::move(counts);
  k->influence_joints = std::move(joints);
  k->influence_weights = std::move(weights);
}

// SceneEncodeSettings::animations = kBba: the joint animations of `s` become one BBA stream in
// `file` and one referencing animation in `s`. What cannot be coded stays inline, reported.
Status CodeJointAnimations(const SceneEncodeSettings& settings, scene::SourceFormat df,
                           scene::Scene* s, uint32_t* next_track, uint16_t* next_od,
                           mp4::Part25File* file, SceneEncodeReport* rep) {
  std::vector<int> joint_anims = JointAnimations(*s);
  if (joint_anims.empty()) return Status::Ok();
  const std::string what = std::to_string(joint_anims.size()) + " joint animation" +
                           (joint_anims.size() == 1 ? "" : "s");
  SceneClip clip;
  if (settings.clip) {
    P25_ASSIGN_OR_RETURN(clip.joint_nodes, bba::FindJointNodes(*s, settings.clip->skeleton));
    clip.motion = *settings.clip;
  } else {
    auto sampled = ClipFromAnimations(*s, joint_anims, DecodeLimits{});
    if (!sampled.ok()) {
      rep->warnings.push_back(what +
                              " stay in the scene description: " + sampled.status().message());
      return Status::Ok();
    }
    clip = std::move(sampled).value();
  }
  // X3D: the stream drives HAnimJoints, found again by name (docs/binding.md).
  if (df == scene::SourceFormat::kX3d) {
    const std::string problem = parsers::X3dStreamedClipProblem(*s, clip.joint_nodes);
    if (!problem.empty()) {
      if (settings.clip) {
        return InvalidArgumentError("the motion cannot drive an X3D description: " + problem);
      }
      rep->warnings.push_back(
          what + " stay in the X3D scene description (no BBA stream: " + problem + ")");
      return Status::Ok();
    }
    for (int j : clip.joint_nodes) {
      scene::Node& n = s->nodes[static_cast<size_t>(j)];
      if (n.name.empty()) n.name = n.id;  // HAnimJoint's name field, which the decoder looks up
    }
  }
  auto coded = bba::EncodeBba(clip.motion, settings.bba);
  if (!coded.ok()) {
    if (settings.clip) return coded.status();  // the user's own motion: nothing to fall back to
    rep->warnings.push_back(what + " stay in the scene description: " + coded.status().message());
    return Status::Ok();
  }
  const std::vector<uint8_t>& bba = *coded;
  const uint16_t od = (*next_od)++;
  StreamReport sr;
  sr.kind = "bba";
  sr.owner = what;
  sr.track_id = *next_track;
  sr.od_id = od;
  for (int a : joint_anims) {
    for (const scene::AnimationSampler& smp : s->animations[static_cast<size_t>(a)].samplers) {
      sr.raw_bytes += (smp.input.size() + smp.output.size() + smp.in_tangents.size() +
                       smp.out_tangents.size()) *
                      4;
    }
  }
  sr.coded_bytes = bba.size();
  sr.detail = std::to_string(clip.motion.skeleton.size()) + " joints, " +
              std::to_string(clip.motion.frame_count) + " frames at " +
              std::to_string(1.0 / clip.motion.frame_time) + " fps";
  rep->streams.push_back(sr);
  P25_ASSIGN_OR_RETURN(mp4::ElementaryStream es, MakeBbaStream((*next_track)++, od, bba));
  file->streams.push_back(std::move(es));
  // One animation references the stream, in place of the first joint animation.
  scene::Animation ref;
  const scene::Animation& first = s->animations[static_cast<size_t>(joint_anims[0])];
  ref.id = joint_anims.size() == 1 ? first.id : (first.id.empty() ? "p25_motion" : first.id);
  ref.name = joint_anims.size() == 1 ? first.name : "";
  ref.stream_url = OdUrl(od);
  std::vector<scene::Animation> kept;
  for (size_t a = 0; a < s->animations.size(); ++a) {
    if (static_cast<int>(a) == joint_anims[0]) {
      kept.push_back(ref);
    } else if (std::find(joint_anims.begin(), joint_anims.end(), static_cast<int>(a)) ==
               joint_anims.end()) {
      kept.push_back(std::move(s->animations[a]));
    }
  }
  s->animations = std::move(kept);
  return Status::Ok();
}

}  // namespace

scene::SourceFormat DescriptionSchemaFor(scene::SourceFormat input) {
  switch (input) {
    case scene::SourceFormat::kCollada:
    case scene::SourceFormat::kX3d:
    case scene::SourceFormat::kXmt:
      return input;
    default:
      return scene::SourceFormat::kX3d;
  }
}

codec::EncodeSettings MeshEncodeSettings(const scene::Mesh& m,
                                         const SceneEncodeSettings& settings) {
  codec::EncodeSettings cs = settings.mesh;
  cs.float_attributes.clear();
  int pos = m.position_attribute(), nrm = -1;
  for (size_t i = 0; i < m.attributes.size(); ++i) {
    const scene::Attribute& a = m.attributes[i];
    if (static_cast<int>(i) == pos) continue;
    if (nrm < 0 && a.semantic == scene::AttributeSemantic::kNormal && !a.is_int &&
        a.components == 3) {
      nrm = static_cast<int>(i);
      // Surface-normal prediction codes directions: it renormalises each normal (as Open3DGC
      // does). Normals that are not unit length (exporters write unnormalised or garbage ones)
      // would not come back, so they are coded as values over their range instead.
      if (cs.normal_prediction == codec::PredictionMode::kSurfaceNormal && !UnitVectors(a.floats)) {
        cs.normal_prediction = codec::PredictionMode::kDifferential;
      }
      continue;
    }
    if (a.is_int) continue;
    cs.float_attributes.push_back(
        a.semantic == scene::AttributeSemantic::kTexCoord ? settings.texcoord
        : a.semantic == scene::AttributeSemantic::kColor  ? settings.color
                                                          : settings.other);
  }
  return cs;
}

namespace {

// The joint node of each joint of a decoded BBA stream: by boneID when the description numbers
// its joints (XMT-A SBBone: stream joint j = the joint with boneID j), else by name.
StatusOr<std::vector<int>> JointNodesOf(const scene::Scene& s, const bba::Skeleton& sk) {
  std::map<int, int> by_bone;
  bool numbered = false;
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const scene::Node& n = s.nodes[i];
    if (n.kind != scene::NodeKind::kJoint || n.bone_id < 0) continue;
    numbered = true;
    if (!by_bone.emplace(n.bone_id, static_cast<int>(i)).second) {
      return CorruptDataError("boneID " + std::to_string(n.bone_id) + " names two joints");
    }
  }
  if (!numbered) return bba::FindJointNodes(s, sk);
  std::vector<int> out;
  for (size_t j = 0; j < sk.size(); ++j) {
    auto it = by_bone.find(static_cast<int>(j));
    if (it == by_bone.end()) {
      return CorruptDataError("the stream's joint " + std::to_string(j) + " ('" +
                              sk.joints[j].name + "') has no SBBone with that boneID");
    }
    out.push_back(it->second);
  }
  return out;
}

}  // namespace

StatusOr<mp4::Part25File> EncodeScene(const scene::Scene& input,
                                      const SceneEncodeSettings& settings,
                                      SceneEncodeReport* report) {
  SceneEncodeReport local;
  SceneEncodeReport& rep = report ? *report : local;
  scene::Scene s = input;
  // References the input already held (an XMT-A BitWrapper or ImageTexture naming a stream of its
  // own OD framework, a scene description read back) name streams of another file: they are
  // replaced by this file's streams below, or refused / reported when nothing replaces them.
  std::map<std::pair<size_t, size_t>, std::string> foreign_mesh_refs;
  for (size_t g = 0; g < s.geometries.size(); ++g) {
    for (size_t p = 0; p < s.geometries[g].primitives.size(); ++p) {
      scene::Mesh& m = s.geometries[g].primitives[p];
      if (!m.stream_url.empty()) foreign_mesh_refs[{g, p}] = std::move(m.stream_url);
      m.stream_url.clear();
    }
  }
  for (scene::Texture& t : s.textures) {
    if (t.stream_url.empty()) continue;
    if (t.bytes.empty()) {
      // No bytes to give it a stream of this file: the reference cannot stay a reference.
      std::string what = "texture '" + t.id + "' names stream " + t.stream_url +
                         " of its source, which the input does not hold: ";
      if (t.uri.empty() || t.uri == t.stream_url) {
        t.uri = t.stream_url;
        rep.warnings.push_back(what + "the scene description keeps it as the texture's URL");
      } else {
        rep.warnings.push_back(what + "dropped, the texture keeps its URL '" + t.uri + "'");
      }
    }
    t.stream_url.clear();
  }
  scene::SourceFormat df = settings.description;
  if (df == scene::SourceFormat::kUnknown) df = DescriptionSchemaFor(input.source_format);
  if (df != scene::SourceFormat::kX3d && df != scene::SourceFormat::kCollada &&
      df != scene::SourceFormat::kXmt) {
    return InvalidArgumentError(std::string("a scene description is COLLADA, X3D or XMT-A, not ") +
                                scene::SourceFormatName(df));
  }
  for (scene::Animation& a : s.animations) {
    if (!a.stream_url.empty()) {
      // A reference to a BBA stream of another file, without its motion: nothing can carry it.
      return UnsupportedError("animation '" + a.id + "' names stream " + a.stream_url +
                              " of its source, which this file cannot carry");
    }
  }
  // X3D skins are H-Anim (parsers/x3d/x3d_skin.h): plain skins bound in their rest pose become
  // humanoids here, before their meshes are coded (the positions move into the humanoid's
  // frame). A humanoid's skinCoord names its mesh's stream (docs/binding.md) when the joints
  // field can list the skin's joints in order; any other H-Anim skin's mesh stays in the XML.
  std::set<int> humanoid_skin_geometries;  // kept in the description
  std::set<int> streamed_humanoid_skins;   // skins whose influences may join their mesh's sample
  if (df == scene::SourceFormat::kX3d) {
    const std::vector<parsers::X3dHumanoidPlan> before = parsers::PlanX3dHumanoids(s);
    for (size_t k = 0; k < before.size(); ++k) {
      if (!before[k].convert) continue;
      rep.warnings.push_back("skin '" + s.skins[k].id +
                             "' becomes an H-Anim humanoid (X3D carries skins as H-Anim): its mesh "
                             "moves into the humanoid's frame and its inverse bind matrices become "
                             "its joints' rest pose");
    }
    scene::Scene humanoids;
    if (&parsers::AsHumanoids(s, &humanoids) == &humanoids) s = std::move(humanoids);
    const std::vector<parsers::X3dHumanoidPlan> plans = parsers::PlanX3dHumanoids(s);
    for (size_t k = 0; k < plans.size(); ++k) {
      if (!plans[k].on_humanoid) continue;
      const std::string problem = parsers::X3dStreamedSkinProblem(s, static_cast<int>(k));
      if (problem.empty()) {
        streamed_humanoid_skins.insert(static_cast<int>(k));
      } else {
        humanoid_skin_geometries.insert(s.skins[k].geometry);
        rep.warnings.push_back("skin '" + s.skins[k].id + "': its mesh stays in the X3D scene " +
                               "description (" + problem + ")");
      }
    }
  }
  scene::StreamPayloads payloads = scene::SplitStreams(&s);

  mp4::Part25File file;
  uint32_t next_track = 3;  // 1 = scene description, 2 = object descriptors
  uint16_t next_od = 10;    // ObjectDescriptorIDs of the elementary streams start at 10
  file.scene.track_id = 1;
  file.od_track_id = 2;

  std::set<int> skinned_geometries;
  for (const scene::Skin& k : s.skins) skinned_geometries.insert(k.geometry);
  std::map<int, PositionRenumbering> position_renumbering;  // geometry -> its mesh's
  std::map<int, size_t> coded_positions;  // geometry -> its (last) mesh's positions
  for (scene::MeshPayload& mp : payloads.meshes) {
    scene::Mesh& m = s.geometries[static_cast<size_t>(mp.geometry)]
                         .primitives[static_cast<size_t>(mp.primitive)];
    if (humanoid_skin_geometries.count(mp.geometry)) {
      PutBack(&m, std::move(mp.mesh));
      continue;
    }
    std::string owner = MeshOwner(s, mp.geometry, mp.primitive);
    // The payload mesh carries the arrays; give it the descriptors' names for the side info.
    for (size_t a = 0; a < mp.mesh.attributes.size() && a < m.attributes.size(); ++a) {
      mp.mesh.attributes[a].name = m.attributes[a].name;
    }
    mp.mesh.kind = m.kind;
    mp.mesh.ccw = m.ccw;
    mp.mesh.solid = m.solid;
    mp.mesh.convex = m.convex;
    mp.mesh.crease_angle = m.crease_angle;
    MeshSampleInfo info;
    codec::EncodeSettings mesh_settings = MeshEncodeSettings(mp.mesh, settings);
    // A skin's influences index its mesh's positions, which the stream renumbers: a one-mesh
    // skinned geometry gets its skins renumbered below (the encoder says where each position
    // went); a skinned geometry of several meshes shares one numbering the meshes' streams
    // cannot all keep, so each of its meshes keeps the input order.
    const bool skinned = skinned_geometries.count(mp.geometry) != 0;
    const bool shared_numbering =
        skinned && s.geometries[static_cast<size_t>(mp.geometry)].primitives.size() > 1;
    if (shared_numbering) mesh_settings.keep_vertex_order = true;
    const bool renumber = skinned && !shared_numbering && !mesh_settings.keep_vertex_order;
    StatusOr<std::vector<uint8_t>> sample =
        m.kind == scene::PrimitiveKind::kPolygons && !mp.mesh.face_sizes.empty()
            ? EncodeMeshSample(mp.mesh, mesh_settings, &info)
            : StatusOr<std::vector<uint8_t>>(UnsupportedError("not a non-empty polygon mesh"));
    if (sample.ok() && renumber) {
      PositionRenumbering& r = position_renumbering[mp.geometry];
      r.decoded = std::move(info.decoded_position);
      r.decoded_count = info.decoded_positions;
    }
    if (!sample.ok()) {
      rep.warnings.push_back(owner +
                             " stays in the scene description: " + sample.status().message());
      PutBack(&m, std::move(mp.mesh));
      continue;
    }
    if (info.dropped_values) {
      rep.warnings.push_back(owner + ": " + std::to_string(info.dropped_values) +
                             " attribute values no face uses were not coded");
    }
    uint16_t od = next_od++;
    StreamReport sr;
    sr.kind = "sc3dmc";
    sr.owner = owner;
    sr.track_id = next_track;
    sr.od_id = od;
    sr.raw_bytes = RawBytes(mp.mesh);
    sr.coded_bytes = sample->size();
    sr.detail = std::to_string(mp.mesh.vertex_count()) + " vertices, " +
                std::to_string(mp.mesh.face_sizes.size()) + " faces";
    if (info.merged_values) {
      sr.detail += ", " + std::to_string(info.merged_values) +
                   " per-corner values equal to another after quantization coded once";
    }
    if (mesh_settings.normal_prediction != settings.mesh.normal_prediction) {
      sr.detail += ", normals not unit length: coded over their range";
    }
    rep.streams.push_back(sr);
    file.streams.push_back(
        mp4::MakeAfxStream(next_track++, od, mp4::kAfxSc3dmc, std::move(sample).value()));
    m.stream = -1;
    m.stream_url = OdUrl(od);
    coded_positions[mp.geometry] = mp.mesh.vertex_count();  // decoded count when order is kept
  }
  for (const auto& [gp, url] : foreign_mesh_refs) {
    const scene::Mesh& m = s.geometries[gp.first].primitives[gp.second];
    if (m.stream_url.empty()) {
      return UnsupportedError(
          MeshOwner(s, static_cast<int>(gp.first), static_cast<int>(gp.second)) + " names stream " +
          url +
          " of its source, which this file cannot carry (only meshes coded here as SC3DMC "
          "get a stream)");
    }
  }
  for (scene::TexturePayload& tp : payloads.textures) {
    scene::Texture& t = s.textures[static_cast<size_t>(tp.texture)];
    uint16_t od = next_od++;
    uint8_t oti = tp.mime_type == "image/png"    ? mp4::kOtiPng
                  : tp.mime_type == "image/jpeg" ? mp4::kOtiJpeg
                                                 : kOtiP25Image;
    StreamReport sr;
    sr.kind = "texture";
    sr.owner = "texture '" + t.id + "'";
    sr.track_id = next_track;
    sr.od_id = od;
    sr.raw_bytes = sr.coded_bytes = tp.bytes.size();
    sr.detail = tp.mime_type.empty() ? "unknown image type" : tp.mime_type;
    rep.streams.push_back(sr);
    mp4::ElementaryStream es = mp4::MakeTextureStream(next_track++, od, oti, std::move(tp.bytes));
    if (oti == kOtiP25Image)
      es.decoder_specific_info.assign(tp.mime_type.begin(), tp.mime_type.end());
    file.streams.push_back(std::move(es));
    t.stream = -1;
    t.stream_url = OdUrl(od);
  }
  // Skins and animations travel in the scene description until the BBA streams land.
  std::map<int, int> skins_per_geometry;
  for (const scene::Skin& k : s.skins) ++skins_per_geometry[k.geometry];
  for (scene::SkinPayload& sp : payloads.skins) {
    scene::Skin& k = s.skins[static_cast<size_t>(sp.skin)];
    k.inverse_bind_matrices = std::move(sp.inverse_bind_matrices);
    k.influence_counts = std::move(sp.influence_counts);
    k.influence_joints = std::move(sp.influence_joints);
    k.influence_weights = std::move(sp.influence_weights);
    k.stream = -1;
    auto it = position_renumbering.find(k.geometry);
    if (it != position_renumbering.end()) RenumberInfluences(it->second, &k);
  }
  // Into the mesh's sample: the influences then list the sample's decoded positions. COLLADA
  // says so in the skin's vertex_weights, XMT-A by an SBSkinnedModel whose bones list none, X3D
  // by a humanoid whose streamed skinCoord has no joint weights.
  const std::vector<parsers::XmtSkinPlan> xmt_plans = df == scene::SourceFormat::kXmt
                                                          ? parsers::PlanXmtSkins(s, true)
                                                          : std::vector<parsers::XmtSkinPlan>();
  for (scene::SkinPayload& sp : payloads.skins) {
    scene::Skin& k = s.skins[static_cast<size_t>(sp.skin)];
    auto it = position_renumbering.find(k.geometry);
    const bool schema_carries =
        df == scene::SourceFormat::kCollada ||
        (df == scene::SourceFormat::kXmt && xmt_plans[static_cast<size_t>(sp.skin)].carried) ||
        (df == scene::SourceFormat::kX3d && streamed_humanoid_skins.count(sp.skin));
    if (!settings.skin_streams || !schema_carries || k.geometry < 0 ||
        skins_per_geometry[k.geometry] != 1) {
      continue;
    }
    const scene::Geometry& g = s.geometries[static_cast<size_t>(k.geometry)];
    if (g.primitives.size() != 1 || g.primitives[0].stream_url.empty()) continue;
    const size_t positions = it != position_renumbering.end()    ? it->second.decoded_count
                             : coded_positions.count(k.geometry) ? coded_positions[k.geometry]
                                                                 : 0;
    const uint16_t od = ParseOdUrl(g.primitives[0].stream_url);
    auto es = std::find_if(file.streams.begin(), file.streams.end(),
                           [&](const mp4::ElementaryStream& e) { return e.od_id == od; });
    if (k.influence_counts.size() != positions || es == file.streams.end() ||
        es->samples.size() != 1) {
      continue;  // the influences do not list the mesh's positions: they stay in the XML
    }
    SkinInfluences si;
    si.joint_count = static_cast<uint32_t>(std::max(k.joints.size(), k.joint_names.size()));
    si.counts = k.influence_counts;
    si.joints = k.influence_joints;
    si.weights = k.influence_weights;
    std::vector<uint8_t>& sample = es->samples[0].data;
    const size_t before = sample.size();
    Status st = AppendSkinInfluences(settings.other.quant_bits, &si, &sample);
    if (!st.ok()) {
      rep.warnings.push_back("skin '" + k.id + "' stays in the scene description: " + st.message());
      continue;
    }
    for (StreamReport& sr : rep.streams) {
      if (sr.od_id != od) continue;
      sr.coded_bytes = sample.size();
      sr.raw_bytes += k.influence_counts.size() * 4 + k.influence_joints.size() * 8;
      sr.detail += ", skin '" + k.id + "': " + std::to_string(si.joints.size()) +
                   " influences in " + std::to_string(sample.size() - before) + " bytes";
    }
    k.influence_counts.clear();
    k.influence_joints.clear();
    k.influence_weights.clear();
    k.stream_url = g.primitives[0].stream_url;
  }
  for (scene::AnimationPayload& ap : payloads.animations) {
    scene::Animation& a = s.animations[static_cast<size_t>(ap.animation)];
    a.samplers = std::move(ap.samplers);
    a.stream = -1;
  }

  if (settings.animations == SceneEncodeSettings::Animations::kBba) {
    P25_RETURN_IF_ERROR(CodeJointAnimations(settings, df, &s, &next_track, &next_od, &file, &rep));
  }
  // Elements kept opaque by another schema's reader (COLLADA cameras and lights, glTF
  // extensions...) cannot go into this schema's description: say so rather than lose them silently.
  {
    size_t foreign = 0;
    auto count = [&](const std::vector<scene::Extra>& v) {
      for (const scene::Extra& e : v)
        foreign += e.format != df && e.format != scene::SourceFormat::kUnknown;
    };
    count(s.extras);
    for (const scene::Node& n : s.nodes) count(n.extras);
    for (const scene::Geometry& g : s.geometries) count(g.extras);
    for (const scene::Material& m : s.materials) count(m.extras);
    ReportSchemaLimits(s, df, &rep.warnings);
    if (foreign) {
      rep.warnings.push_back(std::to_string(foreign) + " " +
                             scene::SourceFormatName(input.source_format) +
                             " elements kept opaque by the reader (cameras, lights, extensions...) "
                             "are not carried by the " +
                             scene::SourceFormatName(df) + " scene description");
    }
  }
  parsers::WriteOptions wo;
  wo.write_texture_files = false;
  P25_ASSIGN_OR_RETURN(std::string xml, parsers::WriteSceneToString(s, df, "", wo));
  rep.description_xml_bytes = xml.size();
  mp4::SceneConfig sc;
  sc.schema = SchemaOf(df);
  sc.binarization = settings.gzip ? mp4::Binarization::kGzip : mp4::Binarization::kNone;
  std::vector<uint8_t> desc =
      settings.gzip ? GzipCompress(reinterpret_cast<const uint8_t*>(xml.data()), xml.size())
                    : std::vector<uint8_t>(xml.begin(), xml.end());
  StreamReport sr;
  sr.kind = "scene";
  sr.owner = std::string(scene::SourceFormatName(df)) + " scene description" +
             (settings.gzip ? " (gzip)" : "");
  sr.track_id = 1;
  sr.raw_bytes = xml.size();
  sr.coded_bytes = desc.size();
  rep.streams.insert(rep.streams.begin(), sr);
  file.scene.object_type_indication = mp4::kOtiP25SceneXml;
  file.scene.stream_type = mp4::kStreamTypeSceneDescription;
  file.scene.decoder_specific_info = mp4::EncodeSceneConfig(sc);
  mp4::Sample smp;
  smp.data = std::move(desc);
  file.scene.samples.push_back(std::move(smp));
  P25_RETURN_IF_ERROR(mp4::ValidatePart25File(file));
  return file;
}

StatusOr<scene::Scene> DecodeScene(const mp4::Part25File& file, const DecodeLimits& limits,
                                   SceneDecodeReport* report) {
  SceneDecodeReport local;
  SceneDecodeReport& rep = report ? *report : local;
  auto t0 = std::chrono::steady_clock::now();
  if (file.scene.samples.empty())
    return CorruptDataError("mp4: the scene-description track has no sample");
  P25_ASSIGN_OR_RETURN(mp4::SceneConfig sc,
                       mp4::DecodeSceneConfig(file.scene.decoder_specific_info));
  const std::vector<uint8_t>& stored = file.scene.samples[0].data;
  std::vector<uint8_t> xml;
  if (sc.binarization == mp4::Binarization::kGzip) {
    P25_ASSIGN_OR_RETURN(
        xml, GzipDecompress(stored.data(), stored.size(), limits.max_decompressed_bytes));
  } else {
    xml = stored;
  }
  rep.description_xml_bytes = xml.size();
  parsers::ReadOptions ro;
  ro.limits = limits;
  ro.load_textures = false;  // textures come from their streams; nothing is read from disk
  scene::ReadReport rr;
  P25_ASSIGN_OR_RETURN(scene::Scene s,
                       parsers::ReadSceneFromMemory(xml.data(), xml.size(), "scene description",
                                                    FormatOf(sc.schema), ro, &rr));
  for (auto& w : rr.skipped) rep.warnings.push_back(w);
  auto t1 = std::chrono::steady_clock::now();

  std::map<uint16_t, const mp4::ElementaryStream*> by_od;
  for (const mp4::ElementaryStream& es : file.streams) {
    if (es.od_id) by_od[es.od_id] = &es;
  }
  auto find = [&](const std::string& url,
                  const std::string& who) -> StatusOr<const mp4::ElementaryStream*> {
    uint16_t od = ParseOdUrl(url);
    if (!od)
      return CorruptDataError(who + " names stream '" + url + "', which is not an od:N reference");
    auto it = by_od.find(od);
    if (it == by_od.end()) {
      return CorruptDataError(who + " names stream " + url + ", which the file does not have");
    }
    if (it->second->samples.empty())
      return CorruptDataError(who + ": stream " + url + " has no sample");
    return it->second;
  };
  // Skin influences found in mesh samples, by stream: the geometry decoded from it, and them.
  std::map<uint16_t, std::pair<int, SkinInfluences>> skin_influences;
  std::map<int, size_t> decoded_positions;  // one-mesh geometries decoded from a stream
  // Each mesh stream is decoded for one primitive (instancing shares the geometry): a stream
  // named again would decode again, a small description multiplying a stream's memory.
  std::set<std::string> mesh_streams;
  for (scene::Geometry& g : s.geometries) {
    for (size_t p = 0; p < g.primitives.size(); ++p) {
      scene::Mesh& m = g.primitives[p];
      if (m.stream_url.empty()) continue;
      std::string who = "geometry '" + g.id + "' primitive " + std::to_string(p);
      if (!mesh_streams.insert(m.stream_url).second) {
        return CorruptDataError(
            who + " names stream " + m.stream_url +
            ", which another primitive already names (a mesh stream codes one)");
      }
      P25_ASSIGN_OR_RETURN(const mp4::ElementaryStream* es, find(m.stream_url, who));
      if (es->object_type_indication != mp4::kOtiAfx || es->decoder_specific_info.empty() ||
          es->decoder_specific_info[0] != mp4::kAfxSc3dmc) {
        return CorruptDataError(who + ": stream " + m.stream_url + " is not an SC3DMC stream");
      }
      const std::vector<uint8_t>& data = es->samples[0].data;
      SkinInfluences influences;
      auto decoded = DecodeMeshSample(data.data(), data.size(), limits, &influences);
      if (!decoded.ok())
        return decoded.status().WithContext(who + " (stream " + m.stream_url + ")");
      if (!influences.counts.empty()) {
        const int geometry = static_cast<int>(&g - s.geometries.data());
        skin_influences[ParseOdUrl(m.stream_url)] = {geometry, std::move(influences)};
      }
      scene::Mesh d = std::move(decoded).value();
      if (g.primitives.size() == 1) {
        const int pa = d.position_attribute();
        decoded_positions[static_cast<int>(&g - s.geometries.data())] =
            pa < 0 ? 0 : d.attributes[static_cast<size_t>(pa)].count();
      }
      m.face_sizes = std::move(d.face_sizes);
      m.corner_indices = std::move(d.corner_indices);
      m.attributes = std::move(d.attributes);
      m.ccw = d.ccw;
      m.crease_angle = d.crease_angle;
      m.stream_url.clear();
    }
  }
  for (scene::Skin& k : s.skins) {
    if (k.stream_url.empty()) continue;
    const std::string who = "skin '" + k.id + "'";
    auto it = skin_influences.find(ParseOdUrl(k.stream_url));
    if (it == skin_influences.end()) {
      return CorruptDataError(who + " names stream " + k.stream_url +
                              ", which carries no skin influences (or not for a second skin)");
    }
    if (it->second.first != k.geometry) {
      return CorruptDataError(who + " names stream " + k.stream_url +
                              ", which is not the stream of the skin's geometry");
    }
    SkinInfluences& si = it->second.second;
    const size_t joints = std::max(k.joints.size(), k.joint_names.size());
    if (si.joint_count != joints) {
      return CorruptDataError(who + ": stream " + k.stream_url + " has influences for " +
                              std::to_string(si.joint_count) + " joints, the skin lists " +
                              std::to_string(joints));
    }
    k.influence_counts = std::move(si.counts);
    k.influence_joints = std::move(si.joints);
    k.influence_weights = std::move(si.weights);
    k.stream_url.clear();
    skin_influences.erase(it);  // one skin per stream
  }
  // Influences in the XML of a streamed mesh list its decoded positions; an X3D skinCoord that
  // names the stream lists them only up to the largest weighted one (the points are counted
  // now): the rest have no influence.
  for (scene::Skin& k : s.skins) {
    auto it = decoded_positions.find(k.geometry);
    if (it == decoded_positions.end() || k.influence_counts.empty()) continue;
    if (k.influence_counts.size() > it->second) {
      return CorruptDataError(
          "skin '" + k.id + "' has influences for " + std::to_string(k.influence_counts.size()) +
          " positions, its mesh's stream decodes " + std::to_string(it->second));
    }
    k.influence_counts.resize(it->second, 0);
  }
  uint64_t texture_bytes = 0;  // over every texture: one image stream may be named many times
  for (scene::Texture& t : s.textures) {
    if (t.stream_url.empty()) continue;
    std::string who = "texture '" + t.id + "'";
    uint16_t od = ParseOdUrl(t.stream_url);
    if (!od || !by_od.count(od)) {
      // A texture may name an image stream of another file (XMT-A input keeps its ImageTexture
      // "od:" URLs, docs/binding.md): it stays a URL without bytes, which a scene can be.
      rep.warnings.push_back(who + " names stream " + t.stream_url +
                             ", which the file does not have; kept as its URL");
      if (t.uri.empty()) t.uri = t.stream_url;
      t.stream_url.clear();
      continue;
    }
    P25_ASSIGN_OR_RETURN(const mp4::ElementaryStream* es, find(t.stream_url, who));
    if (es->stream_type != mp4::kStreamTypeVisual) {
      return CorruptDataError(who + ": stream " + t.stream_url + " is not a texture stream");
    }
    texture_bytes += es->samples[0].data.size();
    P25_RETURN_IF_ERROR(CheckLimit(texture_bytes, limits.max_bytes, "texture bytes"));
    t.bytes = es->samples[0].data;
    if (t.mime_type.empty()) {
      t.mime_type =
          es->object_type_indication == mp4::kOtiPng ? "image/png"
          : es->object_type_indication == mp4::kOtiJpeg
              ? "image/jpeg"
              : std::string(es->decoder_specific_info.begin(), es->decoder_specific_info.end());
    }
    t.embedded = true;
    t.stream_url.clear();
  }
  std::set<std::string> motion_streams;  // each BBA stream drives one animation
  for (size_t a = 0; a < s.animations.size(); ++a) {
    scene::Animation& an = s.animations[a];
    if (an.stream_url.empty()) continue;
    std::string who = "animation '" + an.id + "'";
    if (!motion_streams.insert(an.stream_url).second) {
      return CorruptDataError(who + " names stream " + an.stream_url +
                              ", which another animation already names (a BBA stream drives one)");
    }
    P25_ASSIGN_OR_RETURN(const mp4::ElementaryStream* es, find(an.stream_url, who));
    if (es->object_type_indication != mp4::kOtiAfx || es->decoder_specific_info.empty() ||
        es->decoder_specific_info[0] != mp4::kAfxBba) {
      return CorruptDataError(who + ": stream " + an.stream_url + " is not a BBA stream");
    }
    std::string ctx = who + " (stream " + an.stream_url + ")";
    auto bytes = BbaStreamBytes(*es, limits);
    if (!bytes.ok()) return bytes.status().WithContext(ctx);
    auto motion = bba::DecodeBba(bytes->data(), bytes->size(), limits);
    if (!motion.ok()) return motion.status().WithContext(ctx);
    auto nodes = JointNodesOf(s, motion->skeleton);
    if (!nodes.ok()) return nodes.status().WithContext(ctx);
    auto built = bba::AnimationFromMotion(*motion, *nodes, bba::AnimationStyle::kMatrix, &s);
    if (!built.ok()) return built.status().WithContext(ctx);
    built->id = an.id;
    built->name = an.name;
    DecodedMotion dm;
    dm.animation = static_cast<int>(a);
    dm.stream_url = an.stream_url;
    dm.motion = std::move(motion).value();
    dm.joint_nodes = std::move(nodes).value();
    an = std::move(built).value();
    rep.motions.push_back(std::move(dm));
  }
  auto t2 = std::chrono::steady_clock::now();
  rep.description_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  rep.streams_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  s.source_format = scene::SourceFormat::kMp4;
  return s;
}

StatusOr<scene::Scene> DecodeSceneFile(const std::string& path, const DecodeLimits& limits,
                                       SceneDecodeReport* report) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  auto file = mp4::ReadPart25File(bytes.data(), bytes.size(), limits);
  if (!file.ok()) return file.status().WithContext(path);
  auto s = DecodeScene(*file, limits, report);
  if (!s.ok()) return s.status().WithContext(path);
  s->source_path = path;
  return s;
}

}  // namespace p25::part25
