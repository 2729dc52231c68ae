// Skinned meshes through MPEG-4 Part 25 files: the skin's influences index the mesh's positions,
// which the SC3DMC stream may renumber; every corner must keep the influences of its position
// (weights within half a quantization step: they travel in the mesh's stream).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bba/motion.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/motion_streams.h"
#include "part25/scene_codec.h"
#include "scene/compare.h"
#include "tests/testing/part25_files.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/skinning.h"

namespace p25 {
namespace {

// Influences of position p of skin k: (joint node name, weight) pairs sorted by name.
std::vector<std::pair<std::string, float>> Influences(const scene::Scene& s, const scene::Skin& k,
                                                      int32_t p) {
  std::vector<std::pair<std::string, float>> out;
  size_t at = 0;
  for (int32_t v = 0; v < p && static_cast<size_t>(v) < k.influence_counts.size(); ++v) {
    at += k.influence_counts[static_cast<size_t>(v)];
  }
  if (p < 0 || static_cast<size_t>(p) >= k.influence_counts.size()) return out;
  for (uint32_t i = 0; i < k.influence_counts[static_cast<size_t>(p)]; ++i) {
    const int32_t j = k.influence_joints[at + i];
    const int node =
        j >= 0 && static_cast<size_t>(j) < k.joints.size() ? k.joints[static_cast<size_t>(j)] : -1;
    out.push_back({node >= 0 ? s.nodes[static_cast<size_t>(node)].name + "/" +
                                   s.nodes[static_cast<size_t>(node)].sid
                             : "?",
                   k.influence_weights[at + i]});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Skins `a` (as given, or decoded from a description) and `b` (decoded from a stream) with the
// same counts and joints: each weight within half a quantization step, except that a normalized
// position's largest weight is 1 - the others (P25M version 7) and may carry their errors (count
// - 1 half steps); b's positions then sum to one.
void ExpectWeightsWithinQuantization(const scene::Skin& a, const scene::Skin& b, double half_step) {
  ASSERT_EQ(a.influence_counts, b.influence_counts);
  ASSERT_EQ(a.influence_weights.size(), b.influence_weights.size());
  for (size_t v = 0, w = 0; v < a.influence_counts.size(); ++v) {
    const uint32_t c = a.influence_counts[v];
    double sum_a = 0, sum_b = 0;
    for (uint32_t i = 0; i < c; ++i, ++w) {
      ASSERT_NEAR(a.influence_weights[w], b.influence_weights[w],
                  std::max<double>(1, double(c) - 1) * half_step)
          << "position " << v << " influence " << i;
      sum_a += a.influence_weights[w];
      sum_b += b.influence_weights[w];
    }
    if (c && std::fabs(sum_a - 1) <= half_step) {
      ASSERT_NEAR(sum_b, 1, 1e-6) << "position " << v;
    }
  }
}

TEST(Part25Skin, EveryCornerKeepsItsInfluences) {
  P25_REQUIRE_SHARED();
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const char* dir : {"collada", "x3d"}) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(testing::SharedPath("corpus/") + dir, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      const std::string ext = it->path().extension().string();
      if (it->is_regular_file() && (ext == ".dae" || ext == ".x3d")) {
        files.push_back(fs::relative(it->path(), testing::SharedPath("")).string());
      }
    }
  }
  std::sort(files.begin(), files.end());
  size_t skinned = 0, corners = 0, normalized_skins = 0;
  for (const std::string& rel : files) {
    SCOPED_TRACE(rel);
    auto in = parsers::ReadScene(testing::SharedPath(rel), {}, nullptr);
    if (!in.ok() || in->skins.empty()) continue;
    ++skinned;
    part25::SceneEncodeSettings ss;
    auto file = part25::EncodeScene(*in, ss);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    auto back_file = testing::WrittenAndRead(*file);
    ASSERT_TRUE(back_file.ok()) << back_file.status().ToString();
    auto out = part25::DecodeScene(*back_file, {});
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    ASSERT_EQ(out->skins.size(), in->skins.size());
    for (size_t k = 0; k < in->skins.size(); ++k) {
      if (in->skins[k].geometry < 0 ||
          in->geometries[static_cast<size_t>(in->skins[k].geometry)].primitives.empty()) {
        continue;
      }
      const scene::Skin& a = in->skins[k];
      const scene::Skin& b = out->skins[k];
      const scene::Mesh& ma = in->geometries[static_cast<size_t>(a.geometry)].primitives[0];
      const scene::Mesh& mb0 = out->geometries[static_cast<size_t>(b.geometry)].primitives[0];
      ASSERT_EQ(ma.corner_indices.size(), mb0.corner_indices.size());
      // Faces come back in TFAN's order, each maybe with its corners rotated: pair them with
      // the input's by position (within a 12-bit step), then align the corners.
      const std::vector<float>& pa =
          ma.attributes[static_cast<size_t>(ma.position_attribute())].floats;
      double extent = 0;
      for (int c = 0; c < 3; ++c) {
        float lo = 1e30f, hi = -1e30f;
        for (size_t v = size_t(c); v < pa.size(); v += 3)
          lo = std::min(lo, pa[v]), hi = std::max(hi, pa[v]);
        extent = std::max(extent, double(hi) - double(lo));
      }
      const scene::Mesh mb = scene::PermuteFaces(mb0, scene::PairFaces(ma, mb0, extent / 4095));
      const std::vector<float>& pb =
          mb.attributes[static_cast<size_t>(mb.position_attribute())].floats;
      auto d2 = [&](int32_t x, int32_t y) {
        double d = 0;
        for (int c = 0; c < 3; ++c) {
          const double t =
              double{pa[static_cast<size_t>(x) * 3 + c]} - pb[static_cast<size_t>(y) * 3 + c];
          d += t * t;
        }
        return d;
      };
      ASSERT_EQ(ma.face_sizes, mb.face_sizes);
      // Weights travel in the mesh stream at SceneEncodeSettings::other's bits over their range.
      double weight_tolerance = 0;
      if (!a.influence_weights.empty()) {
        const auto [lo, hi] =
            std::minmax_element(a.influence_weights.begin(), a.influence_weights.end());
        weight_tolerance =
            (double(*hi) - double(*lo)) / ((1u << ss.other.quant_bits) - 1) * 0.5 * 1.001 + 1e-7;
      }
      // Every position's weights sum to one within half a step: the decoded ones sum to one.
      bool normalized = !a.influence_weights.empty();
      for (size_t v = 0, w = 0; v < a.influence_counts.size() && normalized; ++v) {
        double sum = 0;
        for (uint32_t i = 0; i < a.influence_counts[v]; ++i) sum += a.influence_weights[w++];
        normalized = a.influence_counts[v] == 0 || std::fabs(sum - 1) <= weight_tolerance;
      }
      normalized_skins += normalized;
      size_t wrong = 0, at = 0;
      for (uint32_t n : ma.face_sizes) {
        uint32_t best = 0;
        double best_d = 1e300;
        for (uint32_t r = 0; r < n; ++r) {
          double d = 0;
          for (uint32_t i = 0; i < n; ++i)
            d += d2(ma.corner_indices[at + i], mb.corner_indices[at + (i + r) % n]);
          if (d < best_d) best_d = d, best = r;
        }
        for (uint32_t i = 0; i < n; ++i) {
          const int32_t p = ma.corner_indices[at + i], q = mb.corner_indices[at + (i + best) % n];
          const auto ia = Influences(*in, a, p), ib = Influences(*out, b, q);
          bool same = ia.size() == ib.size();
          // A normalized position's largest weight is 1 - the others (P25M version 7), so it may
          // carry their errors: count - 1 half steps. The sum then stays one.
          const double slack = std::max<double>(1, double(ia.size()) - 1);
          double sum_a = 0, sum_b = 0;
          for (size_t x = 0; same && x < ia.size(); ++x) {
            same = ia[x].first == ib[x].first &&
                   std::fabs(double(ia[x].second) - ib[x].second) <= slack * weight_tolerance;
            sum_a += ia[x].second;
            sum_b += ib[x].second;
          }
          if (same && normalized) same = std::fabs(sum_b - 1) <= 1e-6;
          if (!same && wrong < 2) {
            std::string t;
            for (auto& x : ia) t += x.first + ":" + std::to_string(x.second) + " ";
            t += " vs ";
            for (auto& x : ib) t += x.first + ":" + std::to_string(x.second) + " ";
            ADD_FAILURE() << "corner " << at + i << " position " << p << " -> " << q << ": " << t;
          }
          wrong += !same;
        }
        at += n;
      }
      EXPECT_EQ(wrong, 0u) << "of " << ma.corner_indices.size() << " corners";
      corners += ma.corner_indices.size();
    }
  }
  std::printf("%zu skinned corpus scenes (%zu normalized skins), %zu corners\n", skinned,
              normalized_skins, corners);
  EXPECT_GE(skinned, 10u);
  EXPECT_GE(normalized_skins, 5u);
}

// The stormtrooper (one skinned mesh, 65 joints): its influences travel in the mesh's sample, not
// in the description, which names the stream instead; the file is much smaller for it, and the
// same scene comes back with or without skin streams.
TEST(Part25Skin, InfluencesTravelInTheMeshStream) {
  P25_REQUIRE_SHARED();
  auto in = parsers::ReadScene(
      testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae"), {}, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  ASSERT_EQ(in->skins.size(), 1u);
  size_t sizes[3] = {0, 0, 0};
  std::vector<std::string> descriptions(2);
  std::vector<scene::Skin> skins(2);
  sizes[2] = 0;
  descriptions.resize(3);
  skins.resize(3);
  for (int streams = 0; streams < 3; ++streams) {
    part25::SceneEncodeSettings ss;
    ss.animations = part25::SceneEncodeSettings::Animations::kBba;  // as p25enc does
    ss.skin_streams = streams > 0;
    // 2: the file's own vertex order (--keep-order): the block lists the input's positions.
    ss.mesh.keep_vertex_order = ss.mesh.keep_triangle_order = streams == 2;
    auto file = part25::EncodeScene(*in, ss);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    auto bytes = mp4::WritePart25File(*file);
    ASSERT_TRUE(bytes.ok());
    sizes[streams] = bytes->size();
    auto back = mp4::ReadPart25File(bytes->data(), bytes->size(), {});
    ASSERT_TRUE(back.ok());
    auto out = part25::DecodeScene(*back, {});
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    ASSERT_EQ(out->skins.size(), 1u);
    skins[streams] = out->skins[0];
    auto stored = testing::StoredDescription(*back);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    descriptions[streams] = *stored;
  }
  std::printf("stormtrooper: %zu bytes with the influences in the XML, %zu in the stream\n",
              sizes[0], sizes[1]);
  EXPECT_LT(sizes[1] * 3, sizes[0] * 2);  // at least a third smaller (117 KB -> 64 KB here)
  EXPECT_NE(descriptions[0].find("<vcount>"), std::string::npos);
  EXPECT_EQ(descriptions[1].find("<vcount>"), std::string::npos);
  EXPECT_NE(descriptions[1].find("<stream url=\"od:"), std::string::npos);
  EXPECT_EQ(descriptions[2].find("<vcount>"), std::string::npos);
  // The bind poses come back bit for bit (written as the shortest float text: they were floats).
  EXPECT_TRUE(skins[1].inverse_bind_matrices == in->skins[0].inverse_bind_matrices);
  // Kept order: the same influences as the input's, position by position.
  EXPECT_EQ(skins[2].influence_counts, in->skins[0].influence_counts);
  EXPECT_EQ(skins[2].influence_joints, in->skins[0].influence_joints);
  // Same influences either way: counts and joints exactly, weights within half an 8-bit step.
  EXPECT_EQ(skins[0].influence_counts, skins[1].influence_counts);
  EXPECT_EQ(skins[0].influence_joints, skins[1].influence_joints);
  ExpectWeightsWithinQuantization(skins[0], skins[1], 0.5 / 255 + 1e-6);
}

// An XMT-A description carries the stormtrooper's skin as an SBSkinnedModel (its bind pose is
// its rest pose, parsers/xmt/xmt_skin.h): the influences travel in the mesh's stream, the bones
// in the tree are listed by USE, and the decoded scene deforms the mesh like the input, at rest
// and in another pose, within the quantization of positions and weights.
TEST(Part25Skin, XmtDescriptionCarriesAnSbSkinnedModel) {
  P25_REQUIRE_SHARED();
  auto in = parsers::ReadScene(
      testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae"), {}, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  part25::SceneEncodeSettings ss;
  ss.description = scene::SourceFormat::kXmt;
  ss.animations = part25::SceneEncodeSettings::Animations::kBba;
  ss.mesh.keep_vertex_order = ss.mesh.keep_triangle_order = true;  // compare vertex by vertex
  part25::SceneEncodeReport rep;
  auto file = part25::EncodeScene(*in, ss, &rep);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  for (const std::string& w : rep.warnings) EXPECT_EQ(w.find("skin"), std::string::npos) << w;
  auto back = testing::WrittenAndRead(*file);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  auto stored = testing::StoredDescription(*back);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  const std::string& description = *stored;
  EXPECT_NE(description.find("<SBSkinnedModel DEF=\"Armature_Stormtrooper-skin\""),
            std::string::npos);
  EXPECT_EQ(description.find("skinCoordIndex"), std::string::npos);  // in the stream instead
  auto out = part25::DecodeScene(*back, {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(out->skins.size(), 1u);
  const scene::Skin& a = in->skins[0];
  const scene::Skin& b = out->skins[0];
  ASSERT_EQ(b.joints.size(), a.joints.size());
  for (size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_EQ(out->nodes[static_cast<size_t>(b.joints[j])].id,  // the SBBone DEF
              in->nodes[static_cast<size_t>(a.joints[j])].id);
  }
  // Kept order: the input's influences, vertex by vertex (weights within half an 8-bit step).
  EXPECT_EQ(b.influence_counts, a.influence_counts);
  EXPECT_EQ(b.influence_joints, a.influence_joints);
  ExpectWeightsWithinQuantization(a, b, 0.5 / 255 + 1e-6);
  // Deformed alike, at rest and in a pose of every joint: as closely as the COLLADA description
  // of the same streams gives it (the error is the streams' 12-bit positions and 8-bit weights,
  // whose sum moves by up to a step), and within 1 % of the mesh's size.
  ss.description = scene::SourceFormat::kCollada;
  auto dae_file = part25::EncodeScene(*in, ss);
  ASSERT_TRUE(dae_file.ok());
  auto dae = part25::DecodeScene(*dae_file, {});
  ASSERT_TRUE(dae.ok());
  // The stormtrooper is Z_UP: BIFS is Y up, so the XMT-A scene is the input turned under one
  // more root (scene::AsYUp); the COLLADA one keeps Z_UP.
  scene::Scene turned;
  const scene::Scene& in_y_up = scene::AsYUp(*in, &turned);
  for (int posed = 0; posed < 2; ++posed) {
    SCOPED_TRACE(posed ? "posed" : "rest");
    scene::Scene sa = *in, sb = *out, sc = *dae, sa_y = in_y_up;
    if (posed) {
      testing::PoseSkinJoints(&sa, 0);
      testing::PoseSkinJoints(&sa_y, 0);
      testing::PoseSkinJoints(&sb, 0);
      testing::PoseSkinJoints(&sc, 0);
    }
    const std::vector<double> pa = testing::SkinnedPositions(sa, 0);
    const std::vector<double> pa_y = testing::SkinnedPositions(sa_y, 0);
    const std::vector<double> pb = testing::SkinnedPositions(sb, 0);
    const std::vector<double> pc = testing::SkinnedPositions(sc, 0);
    ASSERT_EQ(pa.size(), pb.size());
    ASSERT_EQ(pa.size(), pc.size());
    const double extent = testing::Extent3(pa);
    // XMT-A against the turned input, COLLADA against the input; "apart": the two decodes, the
    // COLLADA one turned the same way (y, z) -> (z, -y).
    double worst = 0, worst_dae = 0, apart = 0;
    for (size_t i = 0; i < pa.size(); ++i) {
      worst = std::max(worst, std::fabs(pa_y[i] - pb[i]));
      worst_dae = std::max(worst_dae, std::fabs(pa[i] - pc[i]));
      const double turned_c = i % 3 == 0 ? pc[i] : i % 3 == 1 ? pc[i + 1] : -pc[i - 1];
      apart = std::max(apart, std::fabs(pb[i] - turned_c));
    }
    EXPECT_LT(worst, 0.001 * extent);  // weights summing to one (P25M version 7)
    EXPECT_LT(apart, 1e-4 * extent);  // XMT-A and COLLADA descriptions: the same deformation
    std::printf(
        "stormtrooper %s: worst skinned coordinate error %.3g via XMT-A, %.3g via COLLADA "
        "(%.3g apart; mesh %.3g)\n",
        posed ? "posed" : "at rest", worst, worst_dae, apart, extent);
  }
}

// An X3D H-Anim skin through an MP4 with an X3D description: the humanoid's skinCoord names its
// mesh's stream (docs/binding.md), the influences travel in the mesh's sample, and the skin comes
// back whole. With skin_streams off, the weights stay on the joints while the points stream.
// (Until session 10 the mesh was streamed, the skinCoord written empty, and the decoder crashed
// on the description; in session 10 such meshes stayed in the description.)
TEST(Part25Skin, X3dHAnimSkinComesBackThroughAnX3dDescription) {
  const std::string x3d =
      "<?xml version='1.0'?><X3D profile='Full' version='4.0'><Scene>"
      "<HAnimHumanoid DEF='hum' name='hum' version='2.0'>"
      "<Coordinate DEF='pts' containerField='skinCoord' point='0 0 0 0 1 0 0 2 0 1 2 0 1 0 0 1 1 "
      "0 2 0 0'/>"
      "<Shape containerField='skin'><IndexedFaceSet coordIndex='0 1 5 4 -1 1 2 3 5 -1 4 5 6 -1'>"
      "<Coordinate USE='pts'/></IndexedFaceSet></Shape>"
      "<HAnimJoint DEF='hip' name='hip' containerField='skeleton' skinCoordIndex='0 1 2 4 5' "
      "skinCoordWeight='1 0.5 0.25 1 0.5'>"
      "<HAnimJoint DEF='knee' name='knee' center='0 1 0' skinCoordIndex='1 2 3 5' "
      "skinCoordWeight='0.5 0.75 1 0.5'/></HAnimJoint>"
      "<HAnimJoint USE='hip' containerField='joints'/><HAnimJoint USE='knee' "
      "containerField='joints'/>"
      "</HAnimHumanoid></Scene></X3D>";
  auto in = parsers::ReadSceneFromMemory(reinterpret_cast<const uint8_t*>(x3d.data()), x3d.size(),
                                         "skin.x3d", scene::SourceFormat::kX3d, {}, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  ASSERT_EQ(in->skins.size(), 1u);
  for (bool skin_streams : {true, false}) {
    SCOPED_TRACE(skin_streams ? "influences in the stream" : "influences in the XML");
    part25::SceneEncodeSettings ss;
    ss.skin_streams = skin_streams;
    ss.mesh.keep_vertex_order = ss.mesh.keep_triangle_order = true;  // compare vertex by vertex
    part25::SceneEncodeReport rep;
    auto file = part25::EncodeScene(*in, ss, &rep);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    for (const std::string& w : rep.warnings) EXPECT_EQ(w.find("skin"), std::string::npos) << w;
    auto back = testing::WrittenAndRead(*file);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    auto stored = testing::StoredDescription(*back);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    const std::string& description = *stored;
    const size_t coord = description.find("containerField=\"skinCoord\"");
    ASSERT_NE(coord, std::string::npos) << description;
    EXPECT_EQ(description.find("<MetadataString name=\"p25:stream\"", coord),
              description.find('<', coord))  // the skinCoord's first child
        << description;
    EXPECT_EQ(description.find("point="), std::string::npos);
    EXPECT_EQ(description.find("skinCoordIndex") == std::string::npos, skin_streams);
    auto out = part25::DecodeScene(*back, {});
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    ASSERT_EQ(out->skins.size(), 1u);
    const scene::Skin& a = in->skins[0];
    const scene::Skin& b = out->skins[0];
    EXPECT_EQ(b.joint_names, a.joint_names);
    EXPECT_EQ(b.influence_counts, a.influence_counts);
    EXPECT_EQ(b.influence_joints, a.influence_joints);
    if (skin_streams) {
      ExpectWeightsWithinQuantization(a, b, 0.5 / 255 + 1e-6);
    } else {
      EXPECT_EQ(b.influence_weights, a.influence_weights);
    }
    const std::vector<double> pa = testing::SkinnedPositions(*in, 0);
    const std::vector<double> pb = testing::SkinnedPositions(*out, 0);
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) EXPECT_NEAR(pa[i], pb[i], 2e-3) << i;
  }
}

// A skinCoord that names a stream: its points and, without joint weights, its influences are the
// stream's; inline weights list points up to the largest index, the rest padded when decoded.
// Hostile forms are refused naming the element.
TEST(Part25Skin, X3dStreamedSkinCoordIsReadAndCheckedAgainstItsStream) {
  auto read = [](const std::string& coord, const std::string& weights) {
    const std::string x3d =
        "<?xml version='1.0'?><X3D profile='Full' version='4.0'><Scene>"
        "<HAnimHumanoid DEF='hum' name='hum'>" +
        coord +
        "<Shape containerField='skin'><IndexedFaceSet><MetadataString name='p25:stream' "
        "value='\"od:10\"'/></IndexedFaceSet></Shape>"
        "<HAnimJoint DEF='hip' name='hip' containerField='skeleton' " +
        weights +
        "/>"
        "<HAnimJoint USE='hip' containerField='joints'/></HAnimHumanoid></Scene></X3D>";
    return parsers::ReadSceneFromMemory(reinterpret_cast<const uint8_t*>(x3d.data()), x3d.size(),
                                        "skin.x3d", scene::SourceFormat::kX3d, {}, nullptr);
  };
  const std::string streamed =
      "<Coordinate DEF='pts' containerField='skinCoord'><MetadataString name='p25:stream' "
      "value='\"od:10\"'/></Coordinate>";
  auto a = read(streamed, "");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->skins.size(), 1u);
  EXPECT_EQ(a->skins[0].stream_url, "od:10");
  EXPECT_TRUE(a->skins[0].influence_counts.empty());
  EXPECT_GE(a->skins[0].geometry, 0);
  auto b = read(streamed, "skinCoordIndex='0 2' skinCoordWeight='1 0.5'");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->skins.size(), 1u);
  EXPECT_TRUE(b->skins[0].stream_url.empty());
  EXPECT_EQ(b->skins[0].influence_counts, (std::vector<uint32_t>{1, 0, 1}));
  for (const std::string& bad :
       {std::string("<Coordinate containerField='skinCoord' point='0 0 0'><MetadataString "
                    "name='p25:stream' value='\"od:10\"'/></Coordinate>"),
        std::string("<Coordinate containerField='skinCoord'><MetadataString name='p25:stream' "
                    "value='\"http://x\"'/></Coordinate>"),
        std::string("<Coordinate containerField='skinCoord'><MetadataString name='p25:stream' "
                    "value='\"od:10\" \"od:11\"'/></Coordinate>")}) {
    auto c = read(bad, "");
    ASSERT_FALSE(c.ok()) << bad;
    EXPECT_EQ(c.status().code(), StatusCode::kCorruptData) << c.status().ToString();
    EXPECT_NE(c.status().message().find("skin.x3d"), std::string::npos) << c.status().ToString();
  }
  // A weight claiming point 50,000,000 of a stream: refused before allocating for it.
  {
    auto c = read(streamed, "skinCoordIndex='50000000' skinCoordWeight='1'");
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.status().code(), StatusCode::kCorruptData) << c.status().ToString();
    EXPECT_NE(c.status().message().find("skin.x3d"), std::string::npos) << c.status().ToString();
  }
}

// The stormtrooper with an X3D description: its skin becomes an H-Anim humanoid (parsers/x3d/
// x3d_skin.h) whose mesh and influences travel in the mesh's stream, and the decoded scene deforms
// like the input turned Y up, at rest and in a pose of every joint, within the streams' 12-bit
// positions and 8-bit weights (0.1 % of the mesh's size; the COLLADA and XMT-A descriptions of the
// same streams measure the same).
TEST(Part25Skin, X3dDescriptionTurnsAPlainSkinIntoAHumanoid) {
  P25_REQUIRE_SHARED();
  auto in = parsers::ReadScene(
      testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae"), {}, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  part25::SceneEncodeSettings ss;
  ss.description = scene::SourceFormat::kX3d;
  ss.animations = part25::SceneEncodeSettings::Animations::kBba;
  ss.mesh.keep_vertex_order = ss.mesh.keep_triangle_order = true;  // compare vertex by vertex
  part25::SceneEncodeReport rep;
  auto file = part25::EncodeScene(*in, ss, &rep);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  size_t converted = 0;
  for (const std::string& w : rep.warnings) {
    if (w.find("becomes an H-Anim humanoid") != std::string::npos) {
      ++converted;
    } else {
      EXPECT_EQ(w.find("skin"), std::string::npos) << w;
    }
  }
  EXPECT_EQ(converted, 1u);
  size_t mesh_streams = 0;
  for (const part25::StreamReport& sr : rep.streams) mesh_streams += sr.kind == "sc3dmc";
  EXPECT_EQ(mesh_streams, 1u);
  EXPECT_LT(rep.description_xml_bytes, 100000u);  // 1,003,126 with the mesh inline (session 10)
  part25::SceneDecodeReport drep;
  auto out = part25::DecodeScene(*file, {}, &drep);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  // Its 65 joint animations travel as one BBA stream driving the HAnimJoints (session 11; until
  // then X3D descriptions kept them inline, where their matrices have no interpolator).
  auto src = part25::ClipFromAnimations(*in, part25::JointAnimations(*in), {});
  ASSERT_TRUE(src.ok()) << src.status().ToString();
  ASSERT_EQ(drep.motions.size(), 1u);
  const bba::Motion& m = drep.motions[0].motion;
  ASSERT_EQ(m.frame_count, src->motion.frame_count);
  ASSERT_EQ(m.skeleton.size(), 65u);
  {
    const double tol = bba::DefaultTolerance(src->motion) * 1.03;
    double worst = 0;
    for (size_t f = 0; f < m.frame_count; ++f) {
      const auto a = bba::WorldPositions(src->motion, f), b = bba::WorldPositions(m, f);
      ASSERT_EQ(a.size(), b.size());
      for (size_t j = 0; j < a.size(); ++j) {
        worst = std::max(worst, bba::Norm(bba::Sub(a[j], b[j])));
      }
    }
    std::printf("stormtrooper via X3D: motion worst %g (tolerance %g)\n", worst, tol);
    EXPECT_LE(worst, tol);
  }
  ASSERT_EQ(out->skins.size(), 1u);
  bool humanoid = false;
  for (const scene::Node& n : out->nodes) {
    for (const scene::GeometryInstance& gi : n.geometries) {
      humanoid |= gi.skin == 0 && n.kind == scene::NodeKind::kHumanoid;
    }
  }
  EXPECT_TRUE(humanoid);
  EXPECT_EQ(out->skins[0].influence_counts, in->skins[0].influence_counts);
  EXPECT_EQ(out->skins[0].influence_joints, in->skins[0].influence_joints);
  scene::Scene turned;
  const scene::Scene& in_y_up = scene::AsYUp(*in, &turned);
  for (bool posed : {false, true}) {
    double extent = 0;
    const double worst = testing::SkinnedDifference(in_y_up, *out, 0, posed, &extent);
    // measured: 0.012 % of the mesh's size at rest, 0.04 % posed
    EXPECT_LT(worst, 1e-3 * extent) << (posed ? "posed" : "rest");
  }
}

}  // namespace
}  // namespace p25
