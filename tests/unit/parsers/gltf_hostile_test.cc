// Hostile glTF/GLB input: each case must give a clear error (naming the file) without crashing,
// hanging or allocating from unchecked counts. Run under ASan/UBSan in CI.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/file_io.h"
#include "parsers/common/resolver.h"
#include "parsers/gltf/gltf_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

using nlohmann::json;

const char kPath[] = "/nonexistent/hostile/scene.gltf";

std::vector<uint8_t> TriangleBin() {
  std::vector<uint8_t> b(44, 0);
  float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::memcpy(b.data(), pos, 36);
  uint16_t idx[3] = {0, 1, 2};
  std::memcpy(b.data() + 36, idx, 6);
  return b;
}

// A valid one-triangle glTF with its buffer as a data: URI.
json Base() {
  json d;
  d["asset"] = {{"version", "2.0"}};
  d["buffers"] = json::array({{{"byteLength", 44},
                               {"uri", EncodeDataUri(TriangleBin(), "application/octet-stream")}}});
  d["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                  {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 6}}});
  d["accessors"] = json::array(
      {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
        {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
       {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}});
  d["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}},
                                                           {"indices", 1}}})}}});
  d["nodes"] = json::array({{{"mesh", 0}}});
  d["scenes"] = json::array({{{"nodes", {0}}}});
  d["scene"] = 0;
  return d;
}

StatusOr<scene::Scene> Read(const std::string& text, const ReadOptions& o = ReadOptions(),
                            scene::ReadReport* report = nullptr, const std::string& path = kPath) {
  return ReadGltf(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, o, report);
}
StatusOr<scene::Scene> Read(const json& d) { return Read(d.dump()); }

std::vector<uint8_t> Glb(const std::string& json_text, const std::vector<uint8_t>& bin) {
  std::string j = json_text;
  while (j.size() % 4) j += ' ';
  std::vector<uint8_t> b = bin;
  while (b.size() % 4) b.push_back(0);
  std::vector<uint8_t> out;
  auto u32 = [&](uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<uint8_t>(v >> (8 * k)));
  };
  u32(0x46546C67);
  u32(2);
  u32(static_cast<uint32_t>(12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size())));
  u32(static_cast<uint32_t>(j.size()));
  u32(0x4E4F534A);
  out.insert(out.end(), j.begin(), j.end());
  if (!b.empty()) {
    u32(static_cast<uint32_t>(b.size()));
    u32(0x004E4942);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

std::vector<uint8_t> BaseGlb() {
  json d = Base();
  d["buffers"][0].erase("uri");
  return Glb(d.dump(), TriangleBin());
}

StatusOr<scene::Scene> ReadBytes(const std::vector<uint8_t>& b) {
  return ReadGltf(b.data(), b.size(), "/nonexistent/hostile/scene.glb", ReadOptions(), nullptr);
}

void PutU32(std::vector<uint8_t>* b, size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k) (*b)[at + static_cast<size_t>(k)] = static_cast<uint8_t>(v >> (8 * k));
}

#define EXPECT_REFUSED(expr, substring)                                                  \
  do {                                                                                   \
    auto r_ = (expr);                                                                    \
    ASSERT_FALSE(r_.ok()) << "accepted, expected an error containing: " << (substring); \
    EXPECT_NE(r_.status().message().find(substring), std::string::npos)                  \
        << r_.status().message();                                                        \
    EXPECT_NE(r_.status().message().find("hostile/scene"), std::string::npos)            \
        << "message does not name the file: " << r_.status().message();                  \
  } while (0)

TEST(GltfHostile, BaseDocumentsAreValid) {
  auto a = Read(Base());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->geometries[0].primitives[0].TriangleCount(), 1u);
  auto b = ReadBytes(BaseGlb());
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->geometries[0].primitives[0].vertex_count(), 3u);
}

TEST(GltfHostile, MalformedJsonNamesLineAndColumn) {
  EXPECT_REFUSED(Read(std::string("{\"asset\": {\"version\": \"2.0\"},\n \"nodes\": [}")), "line 2");
  EXPECT_REFUSED(Read(std::string("")), "invalid JSON");
  EXPECT_REFUSED(Read(std::string("[1, 2, 3]")), "root is not an object");
  EXPECT_REFUSED(Read(std::string("{\"nodes\": []}")), "no \"asset\"");
  EXPECT_REFUSED(Read(std::string("{\"asset\": {\"version\": \"1.0\"}}")), "only 2.x");
}

TEST(GltfHostile, EveryTruncationOfJsonAndGlbFailsCleanly) {
  std::string text = Base().dump();
  for (size_t n = 0; n < text.size(); ++n) {
    auto r = Read(text.substr(0, n));
    EXPECT_FALSE(r.ok()) << "prefix " << n;
  }
  std::vector<uint8_t> glb = BaseGlb();
  for (size_t n = 0; n < glb.size(); ++n) {
    std::vector<uint8_t> cut(glb.begin(), glb.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(ReadBytes(cut).ok()) << "prefix " << n;
  }
}

TEST(GltfHostile, GlbBadChunkLengths) {
  std::vector<uint8_t> g = BaseGlb();
  {
    auto b = g;
    PutU32(&b, 8, static_cast<uint32_t>(g.size() + 100));  // total length larger than the file
    EXPECT_REFUSED(ReadBytes(b), "but the file has");
  }
  {
    auto b = g;
    b.push_back(0);  // trailing byte after the declared length
    EXPECT_REFUSED(ReadBytes(b), "trailing bytes");
  }
  {
    auto b = g;
    PutU32(&b, 12, 0xfffffff0u);  // JSON chunk longer than the file
    EXPECT_REFUSED(ReadBytes(b), "JSON chunk length");
  }
  {
    auto b = g;
    uint32_t json_len = b[12] | b[13] << 8 | b[14] << 16 | static_cast<uint32_t>(b[15]) << 24;
    PutU32(&b, 20 + json_len, 0x7ffffff0u);  // BIN chunk longer than the file
    EXPECT_REFUSED(ReadBytes(b), "exceeds the file");
  }
  {
    auto b = g;
    PutU32(&b, 4, 1);
    EXPECT_REFUSED(ReadBytes(b), "GLB version 1");
  }
  {
    auto b = g;
    PutU32(&b, 16, 0x12345678);
    EXPECT_REFUSED(ReadBytes(b), "is not JSON");
  }
  {
    json d = Base();
    d["buffers"][0].erase("uri");
    d["buffers"][0]["byteLength"] = 4000;  // more than the BIN chunk holds
    EXPECT_REFUSED(ReadBytes(Glb(d.dump(), TriangleBin())), "exceeds the GLB BIN chunk");
  }
}

TEST(GltfHostile, AccessorAndBufferViewRangesAreChecked) {
  {
    json d = Base();
    d["accessors"][0]["count"] = 1000;  // 1000 x 12 bytes in a 36-byte view
    EXPECT_REFUSED(Read(d), "exceed buffer view");
  }
  {
    json d = Base();
    d["bufferViews"][0]["byteStride"] = 256;
    EXPECT_REFUSED(Read(d), "byteStride");
  }
  {
    json d = Base();
    d["bufferViews"][0]["byteStride"] = 16;  // 3 elements of stride 16 need 44 > 36 bytes
    EXPECT_REFUSED(Read(d), "exceed buffer view");
  }
  {
    json d = Base();
    d["accessors"][0]["byteOffset"] = 30;
    EXPECT_REFUSED(Read(d), "exceed buffer view");
  }
  {
    json d = Base();
    d["bufferViews"][0]["byteLength"] = 1000;  // view outside the 44-byte buffer
    EXPECT_REFUSED(Read(d), "lies outside buffer");
  }
  {
    json d = Base();
    d["accessors"][0]["componentType"] = 5124;  // INT: not a glTF 2.0 accessor type
    EXPECT_REFUSED(Read(d), "componentType");
  }
  {
    json d = Base();
    d["accessors"][1]["componentType"] = 5126;  // float indices
    d["accessors"][1]["count"] = 1;
    EXPECT_REFUSED(Read(d), "integer component type");
  }
}

TEST(GltfHostile, FourBillionCountsAreRefusedBeforeAllocating) {
  json d = Base();
  d["accessors"][0]["count"] = 4294967296ull;
  EXPECT_REFUSED(Read(d), "exceeds the limit");
  d = Base();
  d["accessors"][1]["count"] = 4294967295ull;
  EXPECT_REFUSED(Read(d), "exceeds the limit");
  d = Base();
  d["buffers"][0]["byteLength"] = 1ull << 40;
  EXPECT_REFUSED(Read(d), "exceeds the limit");
  d = Base();
  d["accessors"][0]["count"] = 18446744073709551615ull;  // would overflow count x components
  EXPECT_FALSE(Read(d).ok());
}

TEST(GltfHostile, IndexValuesOutOfRange) {
  std::vector<uint8_t> bin = TriangleBin();
  uint16_t bad = 7;
  std::memcpy(bin.data() + 38, &bad, 2);
  json d = Base();
  d["buffers"][0]["uri"] = EncodeDataUri(bin, "application/octet-stream");
  EXPECT_REFUSED(Read(d), "index 1 is 7, but the primitive has 3 vertices");
}

TEST(GltfHostile, ReferencesToNonexistentObjects) {
  {
    json d = Base();
    d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 9;
    EXPECT_REFUSED(Read(d), "accessor 9 does not exist");
  }
  {
    json d = Base();
    d["meshes"][0]["primitives"][0]["indices"] = 5;
    EXPECT_REFUSED(Read(d), "indices accessor out of bounds");  // tinygltf's check
  }
  {
    json d = Base();
    d["nodes"][0]["children"] = {3};
    EXPECT_REFUSED(Read(d), "child 3, which does not exist");
  }
  {
    json d = Base();
    d["scenes"][0]["nodes"] = {4};
    EXPECT_REFUSED(Read(d), "node 4");
  }
  {
    json d = Base();
    d["meshes"][0]["primitives"][0]["material"] = 2;
    EXPECT_REFUSED(Read(d), "material 2 does not exist");
  }
  {
    json d = Base();
    d["nodes"][0]["mesh"] = 3;
    EXPECT_REFUSED(Read(d), "mesh 3 does not exist");
  }
  {
    json d = Base();
    d["nodes"][0]["skin"] = 0;
    EXPECT_REFUSED(Read(d), "skin 0 does not exist");
  }
  {
    json d = Base();
    d["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 4}}}}}}});
    EXPECT_REFUSED(Read(d), "texture 4 does not exist");
  }
  {
    json d = Base();
    d["accessors"][0]["bufferView"] = 7;
    EXPECT_REFUSED(Read(d), "buffer view 7 does not exist");
  }
  {
    json d = Base();
    d["skins"] = json::array({{{"joints", {0, 5}}}});
    d["nodes"][0]["skin"] = 0;
    EXPECT_REFUSED(Read(d), "joint node 5 does not exist");
  }
  {
    json d = Base();
    d["images"] = json::array({{{"bufferView", 1000}, {"mimeType", "image/png"}}});
    EXPECT_REFUSED(Read(d), "bufferView 1000 does not exist");
  }
  {
    json d = Base();  // image view inside the view table but outside its buffer
    d["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 40}, {"byteLength", 100}});
    d["images"] = json::array({{{"bufferView", 2}, {"mimeType", "image/png"}}});
    EXPECT_REFUSED(Read(d), "lies outside buffer");
  }
  {
    json d = Base();
    d["animations"] = json::array({{{"samplers", json::array({{{"input", 0}, {"output", 0}}})},
                                    {"channels", json::array({{{"sampler", 3},
                                                               {"target", {{"node", 0}, {"path", "translation"}}}}})}}});
    EXPECT_REFUSED(Read(d), "input must be SCALAR");
  }
}

TEST(GltfHostile, NodeCyclesAndSharedChildrenAreRefused) {
  {
    json d = Base();
    d["nodes"] = json::array({{{"children", {1}}}, {{"children", {0}}}});
    d["scenes"][0]["nodes"] = json::array();
    EXPECT_REFUSED(Read(d), "cycle");
  }
  {
    json d = Base();
    d["nodes"] = json::array({{{"children", {0}}}});
    EXPECT_REFUSED(Read(d), "its own child");
  }
  {
    json d = Base();
    d["nodes"] = json::array({{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}});
    d["scenes"][0]["nodes"] = {0, 1};
    EXPECT_REFUSED(Read(d), "has two parents");
  }
  {
    json d = Base();  // a long chain deeper than max_depth
    d["nodes"] = json::array();
    for (int i = 0; i < 300; ++i) d["nodes"].push_back({{"children", {i + 1}}});
    d["nodes"].push_back(json::object());
    EXPECT_REFUSED(Read(d), "nested deeper than");
  }
}

TEST(GltfHostile, UnsafeBufferUrisAreRefused) {
  for (const char* uri : {"../outside.bin", "sub/../../x.bin", "/etc/passwd", "http://example.com/x.bin",
                          "file:///etc/passwd", "%2e%2e/x.bin", "C:\\x.bin"}) {
    json d = Base();
    d["buffers"][0]["uri"] = uri;
    auto r = Read(d);
    ASSERT_FALSE(r.ok()) << uri;
    EXPECT_NE(r.status().message().find("hostile/scene"), std::string::npos) << r.status().message();
  }
  json d = Base();
  d["buffers"][0]["uri"] = "../outside.bin";
  EXPECT_REFUSED(Read(d), "climbs out of the scene folder");
  d["buffers"][0]["uri"] = "http://example.com/x.bin";
  EXPECT_REFUSED(Read(d), "scheme");
}

TEST(GltfHostile, UnsafeImageUrisAreNotLoadedButReported) {
  for (const char* uri : {"../secret.png", "/etc/passwd", "https://example.com/a.png"}) {
    json d = Base();
    d["images"] = json::array({{{"uri", uri}}});
    d["textures"] = json::array({{{"source", 0}}});
    scene::ReadReport report;
    auto r = Read(d.dump(), ReadOptions(), &report);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->textures.size(), 1u);
    EXPECT_TRUE(r->textures[0].bytes.empty());
    EXPECT_EQ(r->textures[0].uri, uri);
    bool reported = false;
    for (const auto& s : report.skipped) reported |= s.find(uri) != std::string::npos;
    EXPECT_TRUE(reported) << uri;
  }
}

TEST(GltfHostile, HugeDataUrisAndDeepNestingHitLimits) {
  ReadOptions tight;
  tight.limits.max_decompressed_bytes = 1000;
  {
    json d = Base();
    d["buffers"][0]["uri"] = EncodeDataUri(std::vector<uint8_t>(4000, 7), "application/octet-stream");
    d["buffers"][0]["byteLength"] = 4000;
    auto r = Read(d.dump(), tight);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kResourceLimit) << r.status().ToString();
    EXPECT_NE(r.status().message().find("data: URI"), std::string::npos);
  }
  {
    json d = Base();
    d["images"] = json::array({{{"uri", EncodeDataUri(std::vector<uint8_t>(4000, 7), "image/png")}}});
    auto r = Read(d.dump(), tight);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kResourceLimit);
  }
  {
    std::string deep(200000, '[');
    std::string text = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + deep;
    auto r = Read(text);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kResourceLimit) << r.status().ToString();
  }
  {
    // Nested within the limit but closed: accepted, kept as an extra.
    std::string text = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(100, '[') +
                       std::string(100, ']') + "}";
    auto r = Read(text);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->extras.size(), 1u);
  }
}

TEST(GltfHostile, WrongTypesAndBadValues) {
  {
    json d = Base();
    d["nodes"][0]["mesh"] = "zero";
    EXPECT_REFUSED(Read(d), "/nodes/0/mesh must be a non-negative integer");
  }
  {
    json d = Base();
    d["nodes"][0]["mesh"] = 4294967296ull;  // would truncate to 0 in tinygltf's int
    EXPECT_REFUSED(Read(d), "/nodes/0/mesh must be a non-negative integer below 2^31");
  }
  {
    json d = Base();
    d["meshes"][0]["primitives"][0]["mode"] = 9;
    EXPECT_REFUSED(Read(d), "mode 9");
  }
  {
    json d = Base();
    d["accessors"][1]["count"] = 2;  // 2 triangle indices
    EXPECT_REFUSED(Read(d), "not a multiple of 3");
  }
  {
    json d = Base();  // NORMAL with a different count than POSITION
    d["accessors"].push_back({{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}});
    d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 2;
    EXPECT_REFUSED(Read(d), "2 values for 3 vertices");
  }
  {
    json d = Base();
    d["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    auto r = Read(d);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  }
  {
    json d = Base();  // sparse index outside the accessor
    std::vector<uint8_t> bin = TriangleBin();
    d["accessors"][0]["sparse"] = {{"count", 1},
                                   {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                   {"values", {{"bufferView", 0}}}};
    std::vector<uint8_t> b2 = bin;
    uint16_t big = 9;
    std::memcpy(b2.data() + 36, &big, 2);
    d["buffers"][0]["uri"] = EncodeDataUri(b2, "application/octet-stream");
    auto r = Read(d);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("sparse index 0 is 9"), std::string::npos) << r.status().message();
  }
}

TEST(GltfHostile, StripsFansAndSparseAreDecoded) {
  json d = Base();
  d["meshes"][0]["primitives"][0].erase("indices");
  d["meshes"][0]["primitives"][0]["mode"] = 5;  // strip of 3 vertices: 1 triangle
  auto r = Read(d);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->geometries[0].primitives[0].corner_indices, (std::vector<int32_t>{0, 1, 2}));
  d["meshes"][0]["primitives"][0]["mode"] = 6;  // fan {v1, v2, v0}
  r = Read(d);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->geometries[0].primitives[0].corner_indices, (std::vector<int32_t>{1, 2, 0}));
  d["meshes"][0]["primitives"][0]["mode"] = 2;  // line loop: 3 segments
  r = Read(d);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->geometries[0].primitives[0].kind, scene::PrimitiveKind::kLines);
  EXPECT_EQ(r->geometries[0].primitives[0].face_sizes.size(), 3u);
  // Sparse: vertex 2 replaced by the value at offset 24 of view 0 (= vertex 2 itself) -> same.
  d = Base();
  d["accessors"][0]["sparse"] = {{"count", 1},
                                 {"indices", {{"bufferView", 1}, {"byteOffset", 4}, {"componentType", 5123}}},
                                 {"values", {{"bufferView", 0}, {"byteOffset", 12}}}};
  r = Read(d);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const auto& p = r->geometries[0].primitives[0].attributes[0].floats;
  EXPECT_EQ(p[6], 1.0f);  // vertex 2 now holds vertex 1's (1, 0, 0)
  EXPECT_EQ(p[7], 0.0f);
}

// Regression cases for fuzz/gltf_reader_fuzzer.cc finds. The runs so far (1.3 million inputs)
// found no crash; the list starts with a GLB header cut inside its length field.
TEST(GltfHostile, FuzzRegressions) {
  const std::vector<std::string> cases = {
      std::string("glTF\x02\x00\x00\x00", 8),
  };
  for (const std::string& c : cases) {
    auto r = ReadGltf(reinterpret_cast<const uint8_t*>(c.data()), c.size(), kPath, ReadOptions(), nullptr);
    EXPECT_FALSE(r.ok());
  }
}

}  // namespace
}  // namespace p25::parsers
