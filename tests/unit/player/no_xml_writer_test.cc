// "The rebuild never regenerates XML": p25play is linked with --gc-sections over libraries built
// with one section per function (cmake/p25.cmake), so the binary keeps only code reachable from
// main. This test lists every global function the XML writers define (the *_writer objects of
// the parser archives, parsers::WriteScene/WriteSceneToString, part25::EncodeScene, which writes
// the scene description) and checks that p25play holds none of them, while it does hold the MP4
// path (part25::DecodeScene) and the scene-description reader (parsers::ReadSceneFromMemory).
// So no call path from p25play's main reaches an XML writer (docs/player.md).
#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>

#include "tests/testing/external_tools.h"

namespace {

// p25's own global function symbols ("T": strong, so code of that object rather than a shared
// inline/template instance) defined in `path`, demangled; with `writer_members_only`, only those
// of archive members whose name contains "_writer".
std::set<std::string> DefinedFunctions(const std::string& path, bool writer_members_only) {
  auto r = p25::testing::RunCommand("nm -C --defined-only '" + path + "' 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::set<std::string> out;
  std::istringstream in(r.out);
  std::string line;
  bool member_ok = !writer_members_only;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == ':') {  // "x3d_writer.cc.o:"
      member_ok = !writer_members_only || line.find("_writer") != std::string::npos;
      continue;
    }
    // "0000000000000000 T p25::parsers::WriteX3d(...)"
    if (line.size() < 20 || !member_ok) continue;
    const char type = line[17];
    if (type != 'T') continue;
    std::string name = line.substr(19);
    if (name.rfind("p25::", 0) != 0) continue;
    if (name.find(" [clone") != std::string::npos) name = name.substr(0, name.find(" [clone"));
    out.insert(name);
  }
  return out;
}

TEST(PlayerNoXmlWriter, P25playReachesNoXmlWriter) {
  P25_REQUIRE_TOOL(p25::testing::HaveCommand("nm"), "nm (binutils)");
  std::set<std::string> forbidden;
  for (const char* lib :
       {P25_PARSERS_X3D_LIB, P25_PARSERS_COLLADA_LIB, P25_PARSERS_XMT_LIB, P25_PARSERS_GLTF_LIB}) {
    const std::set<std::string> w = DefinedFunctions(lib, true);
    EXPECT_FALSE(w.empty()) << lib << " defines no writer functions: the check would be vacuous";
    forbidden.insert(w.begin(), w.end());
  }
  for (const std::string& s : DefinedFunctions(P25_PARSERS_LIB, false)) {
    if (s.rfind("p25::parsers::Write", 0) == 0) forbidden.insert(s);
  }
  for (const std::string& s : DefinedFunctions(P25_PART25_LIB, false)) {
    if (s.rfind("p25::part25::EncodeScene(", 0) == 0) forbidden.insert(s);
  }
  ASSERT_GE(forbidden.size(), 10u);
  const std::set<std::string> play = DefinedFunctions(P25PLAY_BINARY, false);
  bool has_decode = false, has_description_reader = false;
  for (const std::string& s : play) {
    has_decode |= s.rfind("p25::part25::DecodeScene(", 0) == 0;
    has_description_reader |= s.rfind("p25::parsers::ReadSceneFromMemory(", 0) == 0;
  }
  EXPECT_TRUE(has_decode) << "p25play should hold the MP4 decode path";
  EXPECT_TRUE(has_description_reader) << "p25play should hold the scene-description reader";
  size_t reached = 0;
  for (const std::string& s : forbidden) {
    if (play.count(s)) {
      ++reached;
      ADD_FAILURE() << "p25play reaches an XML writer: " << s;
    }
  }
  std::cout << forbidden.size() << " XML writer functions checked, " << reached
            << " reachable from p25play\n";
}

}  // namespace
