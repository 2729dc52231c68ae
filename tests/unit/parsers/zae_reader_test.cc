// Zipped COLLADA (.zae) and the ZIP archive reader under it: the manifest, the fallback without
// one, textures read from the archive, unused entries reported, and hostile archives (every
// prefix, byte flips, lying sizes, CRC, ZIP64, encryption, methods, a root that is a ZIP).
#include "parsers/collada/zae_reader.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "parsers/common/zip_archive.h"
#include "parsers/scene_io.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

struct Member {
  std::string name;
  std::string bytes;
  bool deflate = true;
};

void Put16(std::string* s, uint32_t v) {
  s->push_back(static_cast<char>(v & 0xFF));
  s->push_back(static_cast<char>((v >> 8) & 0xFF));
}
void Put32(std::string* s, uint32_t v) {
  Put16(s, v & 0xFFFF);
  Put16(s, v >> 16);
}

std::string RawDeflate(const std::string& in) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&zs, static_cast<uLong>(in.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(&out[0]);
  zs.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// A ZIP archive written the way zip(1) does (local headers, central directory, end record).
std::string MakeZip(const std::vector<Member>& members) {
  std::string out, dir;
  for (const Member& m : members) {
    std::string data = m.deflate ? RawDeflate(m.bytes) : m.bytes;
    uint32_t crc = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(m.bytes.data()),
                                               static_cast<uInt>(m.bytes.size())));
    uint32_t offset = static_cast<uint32_t>(out.size());
    uint16_t method = m.deflate ? 8 : 0;
    Put32(&out, 0x04034b50);
    Put16(&out, 20), Put16(&out, 0), Put16(&out, method), Put16(&out, 0), Put16(&out, 0);
    Put32(&out, crc), Put32(&out, static_cast<uint32_t>(data.size()));
    Put32(&out, static_cast<uint32_t>(m.bytes.size()));
    Put16(&out, static_cast<uint32_t>(m.name.size())), Put16(&out, 0);
    out += m.name + data;
    Put32(&dir, 0x02014b50);
    Put16(&dir, 20), Put16(&dir, 20), Put16(&dir, 0), Put16(&dir, method), Put16(&dir, 0);
    Put16(&dir, 0), Put32(&dir, crc), Put32(&dir, static_cast<uint32_t>(data.size()));
    Put32(&dir, static_cast<uint32_t>(m.bytes.size()));
    Put16(&dir, static_cast<uint32_t>(m.name.size())), Put16(&dir, 0), Put16(&dir, 0);
    Put16(&dir, 0), Put16(&dir, 0), Put32(&dir, 0), Put32(&dir, offset);
    dir += m.name;
  }
  uint32_t dir_offset = static_cast<uint32_t>(out.size());
  out += dir;
  Put32(&out, 0x06054b50);
  Put16(&out, 0), Put16(&out, 0);
  Put16(&out, static_cast<uint32_t>(members.size())),
      Put16(&out, static_cast<uint32_t>(members.size()));
  Put32(&out, static_cast<uint32_t>(dir.size())), Put32(&out, dir_offset), Put16(&out, 0);
  return out;
}

// One textured triangle, its image named by `image_uri`.
std::string TriangleDae(const std::string& image_uri) {
  return R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <library_images><image id="img"><init_from>)" +
         image_uri + R"(</init_from></image></library_images>
 <library_geometries><geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
   <technique_common><accessor source="#pa" count="3" stride="3">
    <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
   </accessor></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n">
  <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

const std::string kPng = std::string("\x89PNG\r\n\x1a\n", 8) + "not really a png, but bytes";

StatusOr<scene::Scene> Read(const std::string& bytes, scene::ReadReport* report = nullptr,
                            ReadOptions options = {}) {
  return ReadCollada(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "dir/t.zae",
                     options, report);
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

TEST(Zae, ManifestNamesTheRootAndTexturesComeFromTheArchive) {
  std::string zip = MakeZip({
      {"manifest.xml", "<?xml version=\"1.0\"?><dae_root>./my%20scene.dae</dae_root>"},
      {"decoy.dae", "<COLLADA/>"},
      {"my scene.dae", TriangleDae("./tex/img%201.png")},
      {"tex/img 1.png", kPng, false},
      {"readme.txt", "unused"},
  });
  scene::ReadReport report;
  auto s = Read(zip, &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->source_path, "dir/t.zae");
  ASSERT_EQ(s->geometries.size(), 1u);
  ASSERT_EQ(s->geometries[0].primitives.size(), 1u);
  EXPECT_EQ(s->geometries[0].primitives[0].corner_indices.size(), 3u);
  ASSERT_EQ(s->textures.size(), 1u);
  EXPECT_EQ(std::string(s->textures[0].bytes.begin(), s->textures[0].bytes.end()), kPng);
  EXPECT_EQ(s->textures[0].mime_type, "image/png");
  std::string skipped = Join(report.skipped);
  EXPECT_NE(skipped.find("'decoy.dae' is not used"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("'readme.txt' is not used"), std::string::npos) << skipped;
  EXPECT_EQ(skipped.find("img 1.png"), std::string::npos) << skipped;
}

TEST(Zae, WithoutManifestTheTopLevelDaeIsReadAndTheChoiceReported) {
  std::string zip = MakeZip({{"sub/other.dae", "<COLLADA/>"},
                             {"a.dae", TriangleDae("missing.png")},
                             {"b.dae", "<COLLADA/>"}});
  scene::ReadReport report;
  auto s = Read(zip, &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->geometries.size(), 1u);
  EXPECT_NE(Join(report.warnings).find("2 .dae entries; read 'a.dae'"), std::string::npos)
      << Join(report.warnings);
  // A texture the archive lacks is reported, not fatal.
  EXPECT_NE(Join(report.skipped).find("no entry 'missing.png'"), std::string::npos)
      << Join(report.skipped);
  EXPECT_TRUE(s->textures[0].bytes.empty());
}

TEST(Zae, ErrorsNameTheArchiveAndTheEntry) {
  auto bad_xml = Read(MakeZip({{"a.dae", "<COLLADA><unclosed></COLLADA>"}}));
  ASSERT_FALSE(bad_xml.ok());
  EXPECT_NE(bad_xml.status().message().find("dir/t.zae/a.dae"), std::string::npos)
      << bad_xml.status().ToString();

  auto none = Read(MakeZip({{"x.txt", "hi"}}));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no manifest.xml and no .dae"), std::string::npos);

  auto missing = Read(MakeZip({{"manifest.xml", "<dae_root>gone.dae</dae_root>"}}));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("'gone.dae' is not in the archive"), std::string::npos);

  auto climbs = Read(MakeZip({{"manifest.xml", "<dae_root>../../etc/x.dae</dae_root>"}}));
  ASSERT_FALSE(climbs.ok());
  EXPECT_NE(climbs.status().message().find("manifest.xml:1: <dae_root>"), std::string::npos)
      << climbs.status().ToString();

  // A root that is itself an archive (a ZIP can contain itself) is not opened again.
  std::string inner = MakeZip({{"a.dae", TriangleDae("x.png")}});
  auto nested = Read(MakeZip({{"a.dae", inner}}));
  ASSERT_FALSE(nested.ok());
  EXPECT_EQ(nested.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(nested.status().message().find("itself a ZIP"), std::string::npos);
}

ZipEntry Only(const ZipArchive& z) { return z.entries().at(0); }

TEST(ZipArchive, SizeCrcAndMethodChecks) {
  const std::string body(5000, 'q');
  std::string zip = MakeZip({{"a.bin", body}});
  DecodeLimits limits;
  auto open = [&](const std::string& z) {
    return ZipArchive::Open(reinterpret_cast<const uint8_t*>(z.data()), z.size(), "t.zip", limits);
  };
  auto z = open(zip);
  ASSERT_TRUE(z.ok()) << z.status().ToString();
  auto bytes = z->Extract(Only(*z));
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  EXPECT_EQ(std::string(bytes->begin(), bytes->end()), body);

  // The declared size is checked against the limit before the buffer is allocated.
  limits.max_decompressed_bytes = 4999;
  auto big = open(zip);
  ASSERT_TRUE(big.ok());
  EXPECT_EQ(big->Extract(Only(*big)).status().code(), StatusCode::kResourceLimit);
  limits = DecodeLimits();

  // Central-directory fields lie: size smaller than the stream inflates to, CRC wrong, method.
  size_t cd = zip.size() - 22 - (46 + 5);
  std::string smaller = zip;
  smaller[cd + 24] = static_cast<char>(0x10);  // 5000 = 0x1388 -> 0x1310
  auto s1 = open(smaller);
  ASSERT_TRUE(s1.ok());
  auto e1 = s1->Extract(Only(*s1));
  ASSERT_FALSE(e1.ok());
  EXPECT_NE(e1.status().message().find("more than its declared"), std::string::npos)
      << e1.status().ToString();

  std::string crc = zip;
  crc[cd + 16] ^= 1;
  auto s2 = open(crc);
  ASSERT_TRUE(s2.ok());
  auto e2 = s2->Extract(Only(*s2));
  ASSERT_FALSE(e2.ok());
  EXPECT_NE(e2.status().message().find("CRC-32"), std::string::npos) << e2.status().ToString();

  std::string method = zip;
  method[cd + 10] = 12;  // bzip2
  auto s3 = open(method);
  ASSERT_TRUE(s3.ok());
  EXPECT_EQ(s3->Extract(Only(*s3)).status().code(), StatusCode::kUnsupported);

  // A declared size no deflate stream of this length can reach: refused before allocating.
  std::string bomb = zip;
  bomb[cd + 27] = static_cast<char>(0x7F);  // size ~2 GiB from a few dozen deflated bytes
  auto s5 = open(bomb);
  ASSERT_TRUE(s5.ok());
  auto e5 = s5->Extract(Only(*s5));
  ASSERT_FALSE(e5.ok());
  EXPECT_NE(e5.status().message().find("1032:1"), std::string::npos) << e5.status().ToString();

  std::string encrypted = zip;
  encrypted[cd + 8] = 1;
  auto s4 = open(encrypted);
  ASSERT_TRUE(s4.ok());
  EXPECT_NE(s4->Extract(Only(*s4)).status().message().find("encrypted"), std::string::npos);

  // ZIP64 markers and entry counts the directory cannot hold are refused at Open.
  std::string zip64 = zip;
  zip64[zip.size() - 22 + 10] = static_cast<char>(0xFF);
  zip64[zip.size() - 22 + 11] = static_cast<char>(0xFF);
  EXPECT_EQ(open(zip64).status().code(), StatusCode::kUnsupported);
  std::string many = zip;
  many[zip.size() - 22 + 8] = many[zip.size() - 22 + 10] = static_cast<char>(0x40);
  auto m = open(many);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("cannot fit"), std::string::npos) << m.status().ToString();
}

TEST(ZipArchive, EveryPrefixAndByteFlipFailsCleanlyOrDecodes) {
  std::string zip = MakeZip({{"manifest.xml", "<dae_root>a.dae</dae_root>"},
                             {"a.dae", TriangleDae("t.png")},
                             {"t.png", kPng, false}});
  int ok = 0;
  for (size_t n = 0; n < zip.size(); ++n) {
    auto s = Read(zip.substr(0, n));
    EXPECT_FALSE(s.ok()) << "prefix " << n;  // the end record is the last thing
  }
  for (size_t i = 0; i < zip.size(); ++i) {
    for (uint8_t bit : {0x01, 0x80}) {
      std::string m = zip;
      m[i] = static_cast<char>(m[i] ^ bit);
      auto s = Read(m);
      if (s.ok()) ++ok;
    }
  }
  // Flips in names, times, the texture's stored bytes... can leave a readable scene.
  EXPECT_GT(ok, 0);
}

TEST(ZaeCorpus, TheCorpusArchivesMatchTheirUnzippedTwins) {
  P25_REQUIRE_SHARED();
  std::string dir = testing::SharedPath("corpus/collada/assimp/");
  scene::ReadReport plain_report;
  auto plain = ReadScene(dir + "duck.dae", {}, &plain_report);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  for (const char* name : {"duck.zae", "duck_nomanifest.zae"}) {
    SCOPED_TRACE(name);
    scene::ReadReport report;
    auto z = ReadScene(dir + name, {}, &report);
    ASSERT_TRUE(z.ok()) << z.status().ToString();
    ASSERT_EQ(z->geometries.size(), plain->geometries.size());
    const scene::Mesh& a = plain->geometries[0].primitives[0];
    const scene::Mesh& b = z->geometries[0].primitives[0];
    EXPECT_EQ(a.corner_indices, b.corner_indices);
    ASSERT_EQ(a.attributes.size(), b.attributes.size());
    for (size_t k = 0; k < a.attributes.size(); ++k)
      EXPECT_EQ(a.attributes[k].floats, b.attributes[k].floats);
    ASSERT_EQ(z->textures.size(), 1u);
    // The archive's PNG (the unzipped duck uses a TGA instead), read from the archive.
    ASSERT_GT(z->textures[0].bytes.size(), 30000u);
    EXPECT_EQ(z->textures[0].mime_type, "image/png");
    EXPECT_TRUE(report.skipped.empty()) << Join(report.skipped);
  }
  scene::ReadReport report;
  auto human = ReadScene(dir + "human.zae", {}, &report);
  ASSERT_TRUE(human.ok()) << human.status().ToString();
  size_t corners = 0;
  for (const auto& g : human->geometries)
    for (const auto& m : g.primitives) corners += m.corner_indices.size();
  EXPECT_GT(corners, 10000u);
  bool eye = false;
  for (const auto& t : human->textures)
    eye |= t.uri.find("brown_eye.png") != std::string::npos && t.bytes.size() == 610817;
  EXPECT_TRUE(eye) << "textures/brown_eye.png read from the archive";
}

}  // namespace
}  // namespace p25::parsers
