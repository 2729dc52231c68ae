#include "tools/p25dec_lib.h"

#include "base/file_io.h"
#include "parsers/scene_io.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage = "usage: p25dec [-h] [--version] [-q] [-v] -i IN -o OUT [-o OUT2 ...]\n";
const char* kHelp =
    "p25dec: rebuild a scene and write it in any supported format.\n"
    "\n"
    "usage: p25dec [options] -i IN -o OUT...\n"
    "  -i IN            input scene (.dae .x3d .xmt .gltf .glb .obj .ply .off)\n"
    "  -o OUT           output; the extension picks the writer: .x3d .dae .xmt .gltf .glb .obj\n"
    "                   .ply .off (repeat -o for several outputs)\n"
    "  --embed-textures put texture bytes inside the output where the format allows it\n"
    "  -q               print nothing but errors\n"
    "  -v               list every element the reader skipped or kept opaque\n"
    "  -h, --help       this help\n"
    "  --version        print the version\n"
    "\n"
    "exit status: 0 ok, 1 usage error, 2 input or processing error\n";

}  // namespace

int P25DecMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string input;
  std::vector<std::string> outputs;
  bool quiet = false, verbose = false;
  parsers::ReadOptions read_options;
  parsers::WriteOptions write_options;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string* dst) {
      if (i + 1 >= args.size()) return false;
      *dst = args[++i];
      return true;
    };
    if (a == "-h" || a == "--help") {
      out << kHelp;
      return kExitOk;
    } else if (a == "--version") {
      out << kVersion << "\n";
      return kExitOk;
    } else if (a == "-i") {
      if (!input.empty()) {
        err << "p25dec: -i given twice\n";
        return kExitUsage;
      }
      if (!value(&input)) {
        err << "p25dec: -i needs a file\n" << kUsage;
        return kExitUsage;
      }
    } else if (a == "-o") {
      std::string o;
      if (!value(&o)) {
        err << "p25dec: -o needs a file\n" << kUsage;
        return kExitUsage;
      }
      outputs.push_back(o);
    } else if (a == "--embed-textures") {
      write_options.embed_textures = true;
    } else if (a == "-q") {
      quiet = true;
    } else if (a == "-v") {
      verbose = true;
    } else {
      err << "p25dec: unknown argument '" << a << "'\n" << kUsage;
      return kExitUsage;
    }
  }
  if (input.empty() || outputs.empty()) {
    err << kUsage;
    return kExitUsage;
  }
  if (quiet && verbose) {
    err << "p25dec: -q and -v conflict (choose one)\n";
    return kExitUsage;
  }
  for (const std::string& o : outputs) {
    if (parsers::DetectFormat(o, nullptr, 0) == scene::SourceFormat::kUnknown ||
        parsers::DetectFormat(o, nullptr, 0) == scene::SourceFormat::kMp4) {
      err << "p25dec: -o " << o << ": unknown output extension (use .x3d .dae .xmt .gltf .glb "
          << ".obj .ply .off)\n";
      return kExitUsage;
    }
  }

  scene::ReadReport report;
  auto loaded = parsers::ReadScene(input, read_options, &report);
  if (!loaded.ok()) {
    err << "p25dec: " << loaded.status().ToString() << "\n";
    return kExitError;
  }
  if (verbose) {
    for (const std::string& m : report.skipped) err << "p25dec: skipped: " << m << "\n";
    for (const std::string& m : report.kept) err << "p25dec: kept: " << m << "\n";
    for (const std::string& m : report.warnings) err << "p25dec: repaired: " << m << "\n";
  }
  for (const std::string& o : outputs) {
    Status st = parsers::WriteScene(*loaded, o, write_options);
    if (!st.ok()) {
      err << "p25dec: " << o << ": " << st.ToString() << "\n";
      return kExitError;
    }
    if (!quiet) out << "p25dec: wrote " << o << "\n";
  }
  return kExitOk;
}

}  // namespace p25::tools
