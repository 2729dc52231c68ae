#include "scene/stream_split.h"

#include <utility>

namespace p25::scene {
namespace {

// Moves the arrays of `m` into a payload mesh, leaving descriptors behind.
Mesh TakeArrays(Mesh* m) {
  Mesh out;
  out.face_sizes = std::move(m->face_sizes);
  out.corner_indices = std::move(m->corner_indices);
  out.holes = std::move(m->holes);
  m->face_sizes.clear();
  m->corner_indices.clear();
  m->holes.clear();
  out.attributes.reserve(m->attributes.size());
  for (Attribute& a : m->attributes) {
    Attribute arrays;
    arrays.semantic = a.semantic;
    arrays.set = a.set;
    arrays.components = a.components;
    arrays.is_int = a.is_int;
    arrays.binding = a.binding;
    arrays.floats = std::move(a.floats);
    arrays.ints = std::move(a.ints);
    arrays.indices = std::move(a.indices);
    a.floats.clear();
    a.ints.clear();
    a.indices.clear();
    out.attributes.push_back(std::move(arrays));
  }
  return out;
}

}  // namespace

StreamPayloads SplitStreams(Scene* scene) {
  StreamPayloads p;
  for (size_t g = 0; g < scene->geometries.size(); ++g) {
    Geometry& geo = scene->geometries[g];
    for (size_t k = 0; k < geo.primitives.size(); ++k) {
      Mesh& m = geo.primitives[k];
      if (m.stream >= 0) continue;
      MeshPayload mp;
      mp.geometry = static_cast<int>(g);
      mp.primitive = static_cast<int>(k);
      mp.mesh = TakeArrays(&m);
      m.stream = static_cast<int>(p.meshes.size());
      p.meshes.push_back(std::move(mp));
    }
  }
  for (size_t t = 0; t < scene->textures.size(); ++t) {
    Texture& tex = scene->textures[t];
    if (tex.stream >= 0 || tex.bytes.empty()) continue;
    TexturePayload tp;
    tp.texture = static_cast<int>(t);
    tp.mime_type = tex.mime_type;
    tp.bytes = std::move(tex.bytes);
    tex.bytes.clear();
    tex.stream = static_cast<int>(p.textures.size());
    p.textures.push_back(std::move(tp));
  }
  for (size_t s = 0; s < scene->skins.size(); ++s) {
    Skin& skin = scene->skins[s];
    if (skin.stream >= 0) continue;
    SkinPayload sp;
    sp.skin = static_cast<int>(s);
    sp.inverse_bind_matrices = std::move(skin.inverse_bind_matrices);
    sp.influence_counts = std::move(skin.influence_counts);
    sp.influence_joints = std::move(skin.influence_joints);
    sp.influence_weights = std::move(skin.influence_weights);
    skin.inverse_bind_matrices.clear();
    skin.influence_counts.clear();
    skin.influence_joints.clear();
    skin.influence_weights.clear();
    skin.stream = static_cast<int>(p.skins.size());
    p.skins.push_back(std::move(sp));
  }
  for (size_t a = 0; a < scene->animations.size(); ++a) {
    Animation& anim = scene->animations[a];
    if (anim.stream >= 0) continue;
    AnimationPayload ap;
    ap.animation = static_cast<int>(a);
    ap.samplers = std::move(anim.samplers);
    anim.samplers.clear();
    anim.stream = static_cast<int>(p.animations.size());
    p.animations.push_back(std::move(ap));
  }
  return p;
}

Status MergeStreams(Scene* scene, StreamPayloads p) {
  for (size_t i = 0; i < p.meshes.size(); ++i) {
    MeshPayload& mp = p.meshes[i];
    if (mp.geometry < 0 || static_cast<size_t>(mp.geometry) >= scene->geometries.size() ||
        mp.primitive < 0 ||
        static_cast<size_t>(mp.primitive) >=
            scene->geometries[static_cast<size_t>(mp.geometry)].primitives.size()) {
      return CorruptDataError("mesh stream " + std::to_string(i) + " names geometry " +
                              std::to_string(mp.geometry) + " primitive " +
                              std::to_string(mp.primitive) + ", which the scene does not have");
    }
    Mesh& m = scene->geometries[static_cast<size_t>(mp.geometry)]
                  .primitives[static_cast<size_t>(mp.primitive)];
    if (m.stream != static_cast<int>(i)) {
      return CorruptDataError("mesh stream " + std::to_string(i) + " is not referenced by its mesh");
    }
    if (mp.mesh.attributes.size() != m.attributes.size()) {
      return CorruptDataError("mesh stream " + std::to_string(i) + " has " +
                              std::to_string(mp.mesh.attributes.size()) +
                              " attribute arrays, the scene describes " +
                              std::to_string(m.attributes.size()));
    }
    m.face_sizes = std::move(mp.mesh.face_sizes);
    m.corner_indices = std::move(mp.mesh.corner_indices);
    m.holes = std::move(mp.mesh.holes);
    for (size_t a = 0; a < m.attributes.size(); ++a) {
      Attribute& dst = m.attributes[a];
      Attribute& src = mp.mesh.attributes[a];
      dst.floats = std::move(src.floats);
      dst.ints = std::move(src.ints);
      dst.indices = std::move(src.indices);
    }
    m.stream = -1;
  }
  for (size_t i = 0; i < p.textures.size(); ++i) {
    TexturePayload& tp = p.textures[i];
    if (tp.texture < 0 || static_cast<size_t>(tp.texture) >= scene->textures.size() ||
        scene->textures[static_cast<size_t>(tp.texture)].stream != static_cast<int>(i)) {
      return CorruptDataError("texture stream " + std::to_string(i) + " names texture " +
                              std::to_string(tp.texture) + ", which does not reference it");
    }
    Texture& t = scene->textures[static_cast<size_t>(tp.texture)];
    t.bytes = std::move(tp.bytes);
    if (t.mime_type.empty()) t.mime_type = tp.mime_type;
    t.stream = -1;
  }
  for (size_t i = 0; i < p.skins.size(); ++i) {
    SkinPayload& sp = p.skins[i];
    if (sp.skin < 0 || static_cast<size_t>(sp.skin) >= scene->skins.size() ||
        scene->skins[static_cast<size_t>(sp.skin)].stream != static_cast<int>(i)) {
      return CorruptDataError("skin stream " + std::to_string(i) + " names skin " +
                              std::to_string(sp.skin) + ", which does not reference it");
    }
    Skin& s = scene->skins[static_cast<size_t>(sp.skin)];
    s.inverse_bind_matrices = std::move(sp.inverse_bind_matrices);
    s.influence_counts = std::move(sp.influence_counts);
    s.influence_joints = std::move(sp.influence_joints);
    s.influence_weights = std::move(sp.influence_weights);
    s.stream = -1;
  }
  for (size_t i = 0; i < p.animations.size(); ++i) {
    AnimationPayload& ap = p.animations[i];
    if (ap.animation < 0 || static_cast<size_t>(ap.animation) >= scene->animations.size() ||
        scene->animations[static_cast<size_t>(ap.animation)].stream != static_cast<int>(i)) {
      return CorruptDataError("animation stream " + std::to_string(i) + " names animation " +
                              std::to_string(ap.animation) + ", which does not reference it");
    }
    Animation& a = scene->animations[static_cast<size_t>(ap.animation)];
    a.samplers = std::move(ap.samplers);
    a.stream = -1;
  }
  // Every owner must have got its payload back.
  for (const Geometry& g : scene->geometries) {
    for (const Mesh& m : g.primitives) {
      if (m.stream >= 0) {
        return CorruptDataError("geometry '" + g.id + "' references mesh stream " +
                                std::to_string(m.stream) + ", which is missing");
      }
    }
  }
  for (const Texture& t : scene->textures) {
    if (t.stream >= 0) {
      return CorruptDataError("texture '" + t.id + "' references stream " +
                              std::to_string(t.stream) + ", which is missing");
    }
  }
  for (const Skin& s : scene->skins) {
    if (s.stream >= 0) return CorruptDataError("skin '" + s.id + "' stream is missing");
  }
  for (const Animation& a : scene->animations) {
    if (a.stream >= 0) return CorruptDataError("animation '" + a.id + "' stream is missing");
  }
  return Status::Ok();
}

std::vector<PayloadSummary> SummarizePayloads(const Scene& scene, const StreamPayloads& p) {
  std::vector<PayloadSummary> out;
  for (size_t i = 0; i < p.meshes.size(); ++i) {
    const MeshPayload& mp = p.meshes[i];
    std::string owner = "mesh";
    if (mp.geometry >= 0 && static_cast<size_t>(mp.geometry) < scene.geometries.size()) {
      owner = "geometry '" + scene.geometries[static_cast<size_t>(mp.geometry)].id +
              "' primitive " + std::to_string(mp.primitive);
    }
    PayloadSummary geo;
    geo.kind = "geometry";
    geo.owner = owner;
    geo.stream = static_cast<int>(i);
    geo.element_name = "vertices";
    int pos = mp.mesh.position_attribute();
    geo.elements = pos >= 0 ? mp.mesh.attributes[static_cast<size_t>(pos)].count() : 0;
    PayloadSummary con;
    con.kind = "connectivity";
    con.owner = owner;
    con.stream = static_cast<int>(i);
    con.element_name = "faces";
    con.elements = mp.mesh.face_sizes.size();
    con.bytes = mp.mesh.corner_indices.size() * 4;
    uint64_t polys = 0, tris = 0;
    for (uint32_t s : mp.mesh.face_sizes) {
      if (s > 3) ++polys;
      tris += s >= 3 ? s - 2 : 0;
    }
    con.detail = std::to_string(tris) + " triangles";
    if (polys) con.detail += ", " + std::to_string(polys) + " polygons of more than 3 corners";
    for (const Attribute& a : mp.mesh.attributes) {
      geo.bytes += (a.is_int ? a.ints.size() : a.floats.size()) * 4;
      if (!geo.detail.empty()) geo.detail += ", ";
      geo.detail += std::string(AttributeSemanticName(a.semantic));
      if (a.semantic == AttributeSemantic::kTexCoord || a.semantic == AttributeSemantic::kColor) {
        geo.detail += "[" + std::to_string(a.set) + "]";
      }
      geo.detail += " " + std::to_string(a.count()) + "x" + std::to_string(a.components);
      if (!a.indices.empty()) {
        con.bytes += a.indices.size() * 4;
        con.detail += ", " + std::string(AttributeSemanticName(a.semantic)) + " index " +
                      std::to_string(a.indices.size());
      }
    }
    out.push_back(geo);
    out.push_back(con);
  }
  for (size_t i = 0; i < p.textures.size(); ++i) {
    const TexturePayload& tp = p.textures[i];
    PayloadSummary s;
    s.kind = "texture";
    s.stream = static_cast<int>(i);
    s.owner = tp.texture >= 0 && static_cast<size_t>(tp.texture) < scene.textures.size()
                  ? "texture '" + scene.textures[static_cast<size_t>(tp.texture)].id + "'"
                  : "texture";
    s.elements = tp.bytes.size();
    s.element_name = "bytes";
    s.bytes = tp.bytes.size();
    s.detail = tp.mime_type.empty() ? "unknown image type" : tp.mime_type;
    out.push_back(s);
  }
  for (size_t i = 0; i < p.skins.size(); ++i) {
    const SkinPayload& sp = p.skins[i];
    PayloadSummary s;
    s.kind = "skin";
    s.stream = static_cast<int>(i);
    s.owner = sp.skin >= 0 && static_cast<size_t>(sp.skin) < scene.skins.size()
                  ? "skin '" + scene.skins[static_cast<size_t>(sp.skin)].id + "'"
                  : "skin";
    s.elements = sp.influence_weights.size();
    s.element_name = "influences";
    s.bytes = sp.inverse_bind_matrices.size() * 64 + sp.influence_counts.size() * 4 +
              sp.influence_joints.size() * 4 + sp.influence_weights.size() * 4;
    s.detail = std::to_string(sp.influence_counts.size()) + " vertices, " +
               std::to_string(sp.inverse_bind_matrices.size()) + " joints";
    out.push_back(s);
  }
  for (size_t i = 0; i < p.animations.size(); ++i) {
    const AnimationPayload& ap = p.animations[i];
    PayloadSummary s;
    s.kind = "animation";
    s.stream = static_cast<int>(i);
    s.owner = ap.animation >= 0 && static_cast<size_t>(ap.animation) < scene.animations.size()
                  ? "animation '" + scene.animations[static_cast<size_t>(ap.animation)].id + "'"
                  : "animation";
    s.element_name = "keys";
    for (const AnimationSampler& smp : ap.samplers) {
      s.elements += smp.input.size();
      s.bytes += (smp.input.size() + smp.output.size() + smp.in_tangents.size() +
                  smp.out_tangents.size()) * 4;
    }
    s.detail = std::to_string(ap.samplers.size()) + " samplers";
    out.push_back(s);
  }
  return out;
}

}  // namespace p25::scene
