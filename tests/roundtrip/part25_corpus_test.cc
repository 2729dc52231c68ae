// Every scene of the shared corpus (../shared/corpus/{collada,x3d,xmt,gltf}) that its reader
// accepts goes through the whole MPEG-4 Part 25 stack: EncodeScene -> WritePart25File ->
// ReadPart25File -> DecodeScene, and must come back equal up to quantization: the node tree,
// materials and names, texture bytes identical, connectivity identical (each face up to a rotation
// of its corners, every index array included), every attribute within half a quantization step.
// Files the readers refuse are counted and listed; a scene that does not come back fails the test
// unless it is one of the documented limitations below, whose exact difference is asserted.
//
// Every file, in both CI builds: each test takes about 1 s in RelWithDebInfo and 7 s in the
// Debug ASan+UBSan build (measured on the 2-core machine), so no sampling is needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/gzip.h"
#include "part25/scene_codec.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25 {
namespace {

namespace fs = std::filesystem;

constexpr int kPositionBits = 12, kNormalBits = 10, kTexcoordBits = 10, kColorBits = 8,
              kOtherBits = 8;

// Scene files of the corpus folders, sorted, relative to corpus/.
std::vector<std::string> SceneFiles() {
  std::vector<std::string> out;
  const std::string corpus = testing::SharedPath("corpus");
  for (const char* dir : {"collada", "x3d", "xmt", "gltf"}) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(corpus + "/" + dir, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (!it->is_regular_file()) continue;
      std::string ext = FileExtension(it->path().string());
      bool scene = ext == "dae" || ext == "zae" || ext == "x3d" || ext == "xmt" || ext == "gltf" ||
                   ext == "glb";
      if (ext == "xml") {  // COLLADA documents saved as .xml
        std::vector<uint8_t> b;
        if (ReadFileBytes(it->path().string(), 1 << 20, &b).ok()) {
          std::string head(b.begin(),
                           b.begin() + static_cast<long>(std::min<size_t>(b.size(), 4096)));
          scene = head.find("<COLLADA") != std::string::npos;
        }
      }
      if (scene) out.push_back(fs::relative(it->path(), corpus).string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Largest extent of any component over every attribute of `semantic` in the scene: an upper
// bound of the quantization range each mesh's stream uses for it.
double MaxExtent(const scene::Scene& s, scene::AttributeSemantic semantic) {
  double ext = 0;
  for (const auto& g : s.geometries) {
    for (const auto& m : g.primitives) {
      for (const auto& a : m.attributes) {
        if (a.semantic != semantic || a.is_int || a.floats.empty()) continue;
        for (int c = 0; c < a.components; ++c) {
          float lo = INFINITY, hi = -INFINITY;
          for (size_t i = static_cast<size_t>(c); i < a.floats.size();
               i += static_cast<size_t>(a.components)) {
            lo = std::min(lo, a.floats[i]);
            hi = std::max(hi, a.floats[i]);
          }
          ext = std::max(ext, static_cast<double>(hi) - lo);
        }
      }
    }
  }
  return ext;
}

double HalfStep(double extent, int bits) { return extent / ((1 << bits) - 1) * 0.5 * 1.001 + 1e-7; }

struct Outcome {
  bool encoded = false;
  std::vector<std::string> differences;  // empty: the scene came back
  std::vector<std::string> warnings;     // EncodeScene's report
  size_t sc3dmc_streams = 0, texture_streams = 0, mp4_bytes = 0;
  scene::SourceFormat description = scene::SourceFormat::kUnknown;
  std::string xml;  // the scene description as stored (gunzipped)
};

scene::SourceFormat DescriptionSchema(const mp4::Part25File& f) {
  auto sc = mp4::DecodeSceneConfig(f.scene.decoder_specific_info);
  if (!sc.ok()) return scene::SourceFormat::kUnknown;
  switch (sc->schema) {
    case mp4::SceneSchema::kCollada:
      return scene::SourceFormat::kCollada;
    case mp4::SceneSchema::kXmtA:
      return scene::SourceFormat::kXmt;
    case mp4::SceneSchema::kX3d:
      return scene::SourceFormat::kX3d;
  }
  return scene::SourceFormat::kUnknown;
}

// renumbered = false: the input vertex and triangle order are kept (--keep-order) and every index
// array must come back exactly. renumbered = true: only the triangle order is kept, so vertices
// and indexed values come back renumbered (P25M version 2 unweld map) and every index array must
// be a one-to-one renumbering of the input's.
Outcome RoundTrip(const scene::Scene& in, bool renumbered = false) {
  Outcome r;
  part25::SceneEncodeSettings settings;
  // Keeping the triangle order makes the comparison face by face (TFAN's own order is covered by
  // part25_roundtrip_test's DefaultOrder test).
  settings.mesh.keep_vertex_order = !renumbered;
  settings.mesh.keep_triangle_order = true;
  settings.mesh.position_bits = kPositionBits;
  settings.mesh.normal_bits = kNormalBits;
  settings.texcoord.quant_bits = kTexcoordBits;
  settings.color.quant_bits = kColorBits;
  settings.other.quant_bits = kOtherBits;
  part25::SceneEncodeReport report;
  auto file = part25::EncodeScene(in, settings, &report);
  if (!file.ok()) {
    r.differences.push_back("encode: " + file.status().ToString());
    return r;
  }
  r.encoded = true;
  r.warnings = report.warnings;
  for (const auto& s : report.streams) {
    r.sc3dmc_streams += s.kind == "sc3dmc";
    r.texture_streams += s.kind == "texture";
  }
  r.description = DescriptionSchema(*file);
  {
    const std::vector<uint8_t>& z = file->scene.samples[0].data;
    auto x = part25::GzipDecompress(z.data(), z.size(), 1u << 30);
    if (x.ok()) r.xml.assign(x->begin(), x->end());
  }
  auto bytes = mp4::WritePart25File(*file);
  if (!bytes.ok()) {
    r.differences.push_back("mux: " + bytes.status().ToString());
    return r;
  }
  r.mp4_bytes = bytes->size();
  auto read = mp4::ReadPart25File(bytes->data(), bytes->size(), DecodeLimits());
  if (!read.ok()) {
    r.differences.push_back("demux: " + read.status().ToString());
    return r;
  }
  auto out = part25::DecodeScene(*read, DecodeLimits());
  if (!out.ok()) {
    r.differences.push_back("decode: " + out.status().ToString());
    return r;
  }
  scene::CompareOptions o;
  o.allow_face_rotation = true;
  o.exact_connectivity = !renumbered;
  o.renumbered_connectivity = renumbered;
  o.merged_values = renumbered;  // welded samples code per-corner values that quantize alike once
  o.transform_tolerance = 1e-5;
  // The same schema in and out keeps names, extras and transform op lists; glTF input goes out
  // as X3D, which sanitizes DEF names, composes TRS into one Transform and cannot say glTF
  // extensions.
  const bool same_schema = r.description == in.source_format;
  o.compare_names = o.compare_extras = o.compare_transform_ops = same_schema;
  o.position_tolerance =
      HalfStep(MaxExtent(in, scene::AttributeSemantic::kPosition), kPositionBits);
  o.texcoord_tolerance =
      HalfStep(MaxExtent(in, scene::AttributeSemantic::kTexCoord), kTexcoordBits);
  // Unit normals are coded as surface-normal predictions over [-2, 2] and renormalised; others
  // (not unit length) over their range like any attribute.
  o.normal_tolerance =
      std::max(0.01, HalfStep(MaxExtent(in, scene::AttributeSemantic::kNormal), kNormalBits));
  o.color_tolerance = HalfStep(MaxExtent(in, scene::AttributeSemantic::kColor), kColorBits);
  // Skin weights travel in the mesh stream at the same bits (docs/binding.md), over their range.
  double skin_extent = 0;
  for (const scene::Skin& k : in.skins) {
    if (k.influence_weights.empty()) continue;
    const auto [lo, hi] =
        std::minmax_element(k.influence_weights.begin(), k.influence_weights.end());
    skin_extent = std::max(skin_extent, double(*hi) - double(*lo));
  }
  o.weight_tolerance = HalfStep(
      std::max(MaxExtent(in, scene::AttributeSemantic::kJointWeights), skin_extent), kOtherBits);
  o.attribute_tolerance = HalfStep(std::max(MaxExtent(in, scene::AttributeSemantic::kTangent),
                                            MaxExtent(in, scene::AttributeSemantic::kGeneric)),
                                   kOtherBits);
  r.differences = scene::CompareScenes(in, *out, o);
  return r;
}

// Scenes that cannot come back, for a reason outside the binding: the warning EncodeScene must
// give, and the only differences allowed (each one must contain one of these).
struct Limitation {
  const char* warning;
  std::vector<const char*> differences;
};
const std::map<std::string, Limitation>& Limitations() {
  // glTF input is stored as X3D (docs/binding.md). X3D says skins only as H-Anim humanoids, so a
  // glTF skin comes back as one (parsers/x3d/x3d_skin.h): a humanoid node takes its skeleton,
  // the mesh moves into the humanoid's frame and stays in the description, the weights are
  // H-Anim's per-joint lists without glTF's zero-weight padding; the structure differs, the
  // deformation does not (compared by sbskinnedmodel_test and part25_skin_test). Its rotation
  // keys travel as axis-angle OrientationInterpolators, which renormalises the file's
  // not-quite-unit quaternions (0.383, 0.924 -> 0.38291, 0.92379); morph weights have no X3D
  // interpolator.
  static const std::vector<const char*> kHumanoid = {"number of children",
                                                     "number of geometry instances",
                                                     "kind:",
                                                     "matrix[",
                                                     "skin[0] weight",
                                                     "skin[0] influence",
                                                     "skin[0] inverse bind",
                                                     "animation[0] sampler[0] value"};
  static const std::map<std::string, Limitation> m = {
      {"gltf/assimp/simple_skin/simple_skin.gltf", {"becomes an H-Anim humanoid", kHumanoid}},
      {"gltf/assimp/simple_skin/quad_skin.glb", {"becomes an H-Anim humanoid", kHumanoid}},
      {"gltf/assimp/SimpleMorph/glTF/SimpleMorph.gltf",
       {"have no X3D interpolator", {"number of animations: 1 vs 0"}}},
  };
  return m;
}

void RunCorpus(bool renumbered) {
  std::vector<std::string> files = SceneFiles();
  ASSERT_GE(files.size(), 250u) << "the corpus is incomplete";
  const bool filtered = std::getenv("P25_CORPUS_FILTER") && *std::getenv("P25_CORPUS_FILTER");
  size_t tried = 0, accepted = 0, passed = 0, with_streams = 0, same_schema = 0, limited = 0,
         textures = 0;
  std::map<std::string, size_t> by_schema;
  std::vector<std::string> refused, failed;
  auto t0 = std::chrono::steady_clock::now();
  // P25_CORPUS_FILTER=<substring> runs only the matching files and prints every difference.
  const char* filter = std::getenv("P25_CORPUS_FILTER");
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& rel = files[i];
    if (filter && *filter && rel.find(filter) == std::string::npos) continue;
    ++tried;
    parsers::ReadOptions ro;
    auto in = parsers::ReadScene(testing::SharedPath("corpus/" + rel), ro, nullptr);
    if (!in.ok()) {
      refused.push_back(rel + ": " + in.status().ToString());
      continue;
    }
    ++accepted;
    Outcome r = RoundTrip(*in, renumbered);
    if (r.encoded) {
      by_schema[std::string(scene::SourceFormatName(in->source_format)) + " -> " +
                scene::SourceFormatName(r.description)]++;
      same_schema += r.description == in->source_format;
    }
    with_streams += r.sc3dmc_streams > 0;
    textures += r.texture_streams;
    auto lim = Limitations().find(rel);
    if (lim != Limitations().end()) {
      ++limited;
      EXPECT_FALSE(r.differences.empty()) << rel << " now comes back: remove it from Limitations()";
      bool warned = false;
      for (const std::string& w : r.warnings)
        warned |= w.find(lim->second.warning) != std::string::npos;
      EXPECT_TRUE(warned) << rel << ": EncodeScene did not warn '" << lim->second.warning << "'";
      if (filter && *filter) {
        for (const std::string& d : r.differences)
          std::printf("  %s: %s\n", rel.c_str(), d.c_str());
      }
      for (const std::string& d : r.differences) {
        bool known = false;
        for (const char* k : lim->second.differences) known |= d.find(k) != std::string::npos;
        EXPECT_TRUE(known) << rel << ": a difference outside its known limitation: " << d;
      }
      continue;
    }
    if (r.differences.empty()) {
      ++passed;
      continue;
    }
    if (filter && *filter) {
      for (const std::string& w : r.warnings)
        std::printf("  %s: warning: %s\n", rel.c_str(), w.c_str());
      for (const std::string& d : r.differences) std::printf("  %s: %s\n", rel.c_str(), d.c_str());
    }
    std::string line = rel + ": " + r.differences[0];
    if (r.differences.size() > 1)
      line += " (+" + std::to_string(r.differences.size() - 1) + " more)";
    failed.push_back(line);
  }
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string summary =
      std::to_string(tried) + " scene files: " + std::to_string(accepted) + " accepted, " +
      std::to_string(refused.size()) + " refused by their reader, " + std::to_string(passed) +
      " came back, " + std::to_string(limited) + " with a known limitation, " +
      std::to_string(with_streams) + " with SC3DMC streams, " + std::to_string(same_schema) +
      " stored in their own schema, " + std::to_string(textures) + " texture streams; " +
      std::to_string(secs) + " s";
  std::printf("%s\n", summary.c_str());
  for (const auto& [schema, n] : by_schema)
    std::printf("  %s description: %zu\n", schema.c_str(), n);
  for (const std::string& r : refused) std::printf("  refused %s\n", r.c_str());
  for (const std::string& f : failed) std::printf("  FAILED %s\n", f.c_str());
  EXPECT_TRUE(failed.empty()) << failed.size() << " scenes did not come back; first: " << failed[0];
  // The readers accept most of the corpus; a regression there would hide scenes from this test.
  if (filtered) return;
  EXPECT_GE(accepted * 10, tried * 9) << summary;
  // Scenes without polygon meshes (X3D primitives, COLLADA cameras/lights/animations only) have
  // no SC3DMC stream; 70% of the accepted corpus has at least one.
  EXPECT_GE(with_streams * 100, accepted * 65) << summary;
  EXPECT_GT(textures, 10u) << summary;
}

TEST(Part25Corpus, EveryAcceptedSceneComesBackUpToQuantization) {
  P25_REQUIRE_SHARED();
  RunCorpus(false);
}

TEST(Part25Corpus, EveryAcceptedSceneComesBackRenumberedWithoutTheInputVertexOrder) {
  P25_REQUIRE_SHARED();
  RunCorpus(true);
}

// The corpus has no XMT-A scene the reader accepts (GPAC's bifs-all.xmt is not well-formed XML:
// an entity declaration before the root, mismatched tags). So every accepted scene is first
// converted to XMT-A (WriteSceneToString, read back): that is an XMT-A input, whose scene
// description must be XMT-A (BitWrapper url='"od:N"', ImageTexture url od:N) and which must
// come back like any other.
TEST(Part25Corpus, EveryCorpusSceneAsXmtAComesBackThroughAnXmtADescription) {
  P25_REQUIRE_SHARED();
  std::vector<std::string> files = SceneFiles();
  size_t tried = 0, passed = 0, with_streams = 0, bitwrappers = 0, textures = 0;
  std::vector<std::string> failed;
  for (size_t i = 0; i < files.size(); ++i) {
    parsers::ReadOptions ro;
    auto original = parsers::ReadScene(testing::SharedPath("corpus/" + files[i]), ro, nullptr);
    if (!original.ok()) continue;
    parsers::WriteOptions wo;
    wo.write_texture_files = false;
    auto xmt = parsers::WriteSceneToString(*original, scene::SourceFormat::kXmt, "", wo);
    ASSERT_TRUE(xmt.ok()) << files[i] << ": " << xmt.status().ToString();
    auto in =
        parsers::ReadSceneFromMemory(reinterpret_cast<const uint8_t*>(xmt->data()), xmt->size(),
                                     files[i] + ".xmt", scene::SourceFormat::kXmt, ro, nullptr);
    ASSERT_TRUE(in.ok()) << files[i] << " as XMT-A: " << in.status().ToString();
    // Texture bytes do not survive the conversion (nothing was written to disk): give them back,
    // so that texture streams are exercised as well.
    for (size_t t = 0; t < in->textures.size() && t < original->textures.size(); ++t) {
      if (in->textures[t].uri == original->textures[t].uri) {
        in->textures[t].bytes = original->textures[t].bytes;
        in->textures[t].mime_type = original->textures[t].mime_type;
      }
    }
    ++tried;
    Outcome r = RoundTrip(*in);
    EXPECT_EQ(r.description, scene::SourceFormat::kXmt) << files[i];
    with_streams += r.sc3dmc_streams > 0;
    textures += r.texture_streams;
    bitwrappers += r.xml.find("<BitWrapper url=\"&quot;od:") != std::string::npos ||
                   r.xml.find("<BitWrapper url='\"od:") != std::string::npos;
    if (r.differences.empty()) {
      ++passed;
    } else {
      failed.push_back(files[i] + ": " + r.differences[0]);
    }
  }
  std::printf(
      "%zu corpus scenes as XMT-A: %zu came back, %zu with SC3DMC streams, %zu descriptions "
      "with a BitWrapper, %zu texture streams\n",
      tried, passed, with_streams, bitwrappers, textures);
  for (const std::string& f : failed) std::printf("  FAILED %s\n", f.c_str());
  EXPECT_TRUE(failed.empty()) << failed.size()
                              << " XMT-A scenes did not come back; first: " << failed[0];
  EXPECT_EQ(bitwrappers, with_streams);
  EXPECT_GE(with_streams * 100, tried * 50);
  EXPECT_GT(textures, 0u);
}

}  // namespace
}  // namespace p25
