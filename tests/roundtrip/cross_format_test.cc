// Cross-format writer round trips on corpus scenes: each scene read, written by every other
// writer (X3D, COLLADA, XMT-A, glTF, GLB), read back; the geometry the node tree reaches must be
// the same (composed transforms within 1e-6, per-corner positions, normals, texture coordinates
// and colours after triangulation). Materials, animations and skins convert with format-specific
// losses that the writers report; they are compared in each writer's own tests.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "parsers/scene_io.h"
#include "scene/compare.h"
#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"

namespace p25 {
namespace {

// Geometry only, as the writers' documented conversion rules leave it on every format
// (parsers/*/..._writer.h): materials, animations, skins and extras dropped; instancing flags
// and node kinds (H-Anim, COLLADA joints) are format-specific; non-mesh geometry (X3D Sphere,
// Text...) survives only as X3D extras; texture coordinates of 3 or 4 components exist in COLLADA
// and X3D (TextureCoordinate3D/4D) only (XMT-A and glTF write 2-component sets; glTF keeps others
// as generic attributes).
scene::Scene GeometryOnly(scene::Scene s, const std::string& target) {
  s.animations.clear();
  s.skins.clear();
  s.materials.clear();
  s.textures.clear();
  s.extras.clear();
  for (scene::Node& n : s.nodes) {
    n.extras.clear();
    n.kind = scene::NodeKind::kGroup;
    n.bone_id = -1;
    for (scene::ChildRef& c : n.children) c.is_instance = false;
    std::vector<scene::GeometryInstance> kept;
    for (scene::GeometryInstance& gi : n.geometries) {
      if (gi.geometry < 0 || s.geometries[static_cast<size_t>(gi.geometry)].primitives.empty()) {
        continue;
      }
      gi.skin = -1;
      gi.controller_id.clear();
      gi.materials.clear();
      gi.def_name.clear();
      gi.is_use = false;
      kept.push_back(gi);
    }
    n.geometries = kept;
  }
  for (scene::Geometry& g : s.geometries) {
    g.extras.clear();
    for (scene::Mesh& m : g.primitives) {
      m.material = -1;
      m.material_symbol.clear();
      std::vector<scene::Attribute> attrs;
      for (scene::Attribute& a : m.attributes) {
        const bool texcoord = a.semantic == scene::AttributeSemantic::kTexCoord;
        // glTF's writer gives a UVW set whose W is 0 everywhere as TEXCOORD_n (2 components).
        if (texcoord && (target == "gltf" || target == "glb") && a.components == 3 && !a.is_int) {
          bool w_zero = true;
          for (size_t k = 2; k < a.floats.size(); k += 3) w_zero = w_zero && a.floats[k] == 0.0f;
          if (w_zero) {
            std::vector<float> uv;
            for (size_t k = 0; k < a.floats.size(); ++k) {
              if (k % 3 != 2) uv.push_back(a.floats[k]);
            }
            a.floats = std::move(uv);
            a.components = 2;
          }
        }
        const bool generic = a.semantic == scene::AttributeSemantic::kGeneric;
        const bool kept = target == "dae" || (target == "x3d" && texcoord && a.components <= 4) ||
                          (texcoord && a.components == 2);
        if ((texcoord || generic) && !kept) continue;
        attrs.push_back(std::move(a));
      }
      m.attributes = std::move(attrs);
      // X3D, XMT-A and glTF number texture coordinate sets by position: 0, 1, ...
      if (target != "dae") {
        int next = 0;
        for (scene::Attribute& a : m.attributes) {
          if (a.semantic == scene::AttributeSemantic::kTexCoord) a.set = next++;
        }
      }
    }
  }
  return s;
}

struct Case {
  const char* file;
  std::vector<const char*> outputs;
};

TEST(CrossFormat, CorpusGeometrySurvivesEveryWriter) {
  P25_REQUIRE_SHARED();
  const std::vector<Case> cases = {
      {"collada/assimp/duck.dae", {"x3d", "xmt", "gltf", "glb"}},
      {"collada/assimp/COLLADA.dae", {"x3d", "xmt", "gltf"}},
      {"collada/assimp/teapot_instancenodes.DAE", {"x3d", "xmt", "gltf"}},
      {"collada/assimp/cube_tristrips.dae", {"x3d", "xmt", "gltf"}},
      {"collada/assimp/ConcavePolygon.dae", {"x3d", "xmt", "gltf"}},
      {"x3d/assimp/models/X3D/HelloWorld.x3d", {"dae", "xmt", "gltf"}},
      {"x3d/hanim/DiamondManLOA2.x3d", {"dae", "xmt", "gltf"}},
      {"gltf/assimp/BoxTextured-glTF/BoxTextured.gltf", {"x3d", "dae", "xmt", "glb"}},
      {"gltf/trimesh/Duck.glb", {"x3d", "dae", "xmt", "gltf"}},
  };
  const std::string dir = testing::TempDir("cross_format");
  scene::CompareOptions co;
  co.compare_transform_ops = false;
  co.compare_names = false;
  co.compare_extras = false;
  co.expand_corners = true;
  co.triangulate = true;
  co.attribute_tolerance = 1e-6;
  co.normal_tolerance = 1e-5;  // writers may renormalise
  int compared = 0, turned_scenes = 0;
  for (const Case& c : cases) {
    const std::string in = testing::SharedPath(std::string("corpus/") + c.file);
    if (!testing::PathExists(in)) {
      ADD_FAILURE() << "corpus file missing: " << in;
      continue;
    }
    auto a = parsers::ReadScene(in, {}, nullptr);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    for (const char* ext : c.outputs) {
      SCOPED_TRACE(std::string(c.file) + " -> " + ext);
      std::string name = c.file;
      name = name.substr(name.rfind('/') + 1);
      const std::string out = dir + "/" + name + "." + ext;
      Status st = parsers::WriteScene(*a, out, {});
      ASSERT_TRUE(st.ok()) << st.ToString();
      auto b = parsers::ReadScene(out, {}, nullptr);
      ASSERT_TRUE(b.ok()) << b.status().ToString();
      // X3D, XMT-A and glTF are Y up: a Z_UP (or X_UP) scene comes back turned under one more
      // root (scene::AsYUp), and must be the same as the source so turned.
      const std::string target = ext;
      const bool y_up_target = target != "dae";
      scene::Scene turned;
      const scene::Scene& expected = y_up_target ? scene::AsYUp(*a, &turned) : *a;
      auto diff = scene::CompareScenes(GeometryOnly(expected, ext), GeometryOnly(*b, ext), co);
      for (const std::string& d : diff) ADD_FAILURE() << d;
      if (y_up_target && a->asset.up_axis == "Z_UP") {
        ++turned_scenes;
        EXPECT_FALSE(
            scene::CompareScenes(GeometryOnly(*a, ext), GeometryOnly(*b, ext), co).empty());
      }
      if (compared == 0) {
        // The comparison sees a moved vertex (it could not pass vacuously).
        scene::Scene moved = GeometryOnly(*b, ext);
        ASSERT_FALSE(moved.geometries.empty());
        moved.geometries[0].primitives.at(0).attributes.at(0).floats.at(0) += 0.01f;
        EXPECT_FALSE(scene::CompareScenes(GeometryOnly(*a, ext), moved, co).empty());
      }
      ++compared;
    }
  }
  EXPECT_GE(compared, 25);
  EXPECT_GE(turned_scenes, 6);  // Z_UP COLLADA sources written as X3D, XMT-A and glTF
}

}  // namespace
}  // namespace p25
