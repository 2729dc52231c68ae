#include "tools/p25info_lib.h"

#include "base/json_writer.h"
#include "parsers/scene_io.h"
#include "scene/describe.h"
#include "scene/stream_split.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage = "usage: p25info [-h] [--version] [--json] [-v] [-q] SCENE\n";

const char* kHelp =
    "p25info: print a scene's node tree and its split into elementary streams.\n"
    "\n"
    "usage: p25info [options] SCENE\n"
    "  SCENE            .dae .x3d .xmt .gltf .glb .obj .ply .off\n"
    "\n"
    "output:\n"
    "  --json           the same information as one JSON object on stdout\n"
    "  -v               also list every element the reader skipped or kept opaque\n"
    "  -q               print nothing but errors (exit status tells the result)\n"
    "\n"
    "limits (untrusted input):\n"
    "  --max-input-bytes N   refuse files larger than N bytes (default 2147483648)\n"
    "\n"
    "  -h, --help       this help\n"
    "  --version        print the version\n"
    "\n"
    "exit status: 0 ok, 1 usage error, 2 input or processing error\n";

}  // namespace

int P25InfoMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  bool json = false, verbose = false, quiet = false;
  std::string input;
  parsers::ReadOptions options;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      out << kHelp;
      return kExitOk;
    } else if (a == "--version") {
      out << kVersion << "\n";
      return kExitOk;
    } else if (a == "--json") {
      json = true;
    } else if (a == "-v") {
      verbose = true;
    } else if (a == "-q") {
      quiet = true;
    } else if (a == "--max-input-bytes") {
      if (i + 1 >= args.size()) {
        err << "p25info: --max-input-bytes needs a value\n" << kUsage;
        return kExitUsage;
      }
      try {
        options.limits.max_input_bytes = std::stoull(args[++i]);
      } catch (...) {
        err << "p25info: --max-input-bytes: '" << args[i] << "' is not a number\n";
        return kExitUsage;
      }
    } else if (!a.empty() && a[0] == '-') {
      err << "p25info: unknown option '" << a << "'\n" << kUsage;
      return kExitUsage;
    } else if (input.empty()) {
      input = a;
    } else {
      err << "p25info: more than one input ('" << input << "' and '" << a << "')\n" << kUsage;
      return kExitUsage;
    }
  }
  if (input.empty()) {
    err << kUsage;
    return kExitUsage;
  }
  if (json && quiet) {
    err << "p25info: --json and -q conflict (choose one)\n";
    return kExitUsage;
  }

  scene::ReadReport report;
  auto loaded = parsers::ReadScene(input, options, &report);
  if (!loaded.ok()) {
    err << "p25info: " << loaded.status().ToString() << "\n";
    return kExitError;
  }
  scene::Scene s = std::move(loaded).value();
  std::string tree = scene::DescribeSceneTree(s);
  scene::StreamPayloads payloads = scene::SplitStreams(&s);
  std::vector<scene::PayloadSummary> summary = scene::SummarizePayloads(s, payloads);
  if (quiet) return kExitOk;
  if (json) {
    // The tree is described from the merged scene; re-merge so the JSON shows counts.
    Status st = scene::MergeStreams(&s, std::move(payloads));
    if (!st.ok()) {
      err << "p25info: internal: " << st.ToString() << "\n";
      return kExitError;
    }
    JsonWriter w;
    w.BeginObject();
    scene::WriteSceneJson(s, &w);
    scene::WriteStreamSplitJson(summary, &w);
    w.Key("report").BeginObject();
    w.Key("skipped").BeginArray();
    for (const std::string& m : report.skipped) w.String(m);
    w.EndArray().Key("kept").BeginArray();
    for (const std::string& m : report.kept) w.String(m);
    w.EndArray().Key("warnings").BeginArray();
    for (const std::string& m : report.warnings) w.String(m);
    w.EndArray().EndObject();
    w.EndObject();
    out << w.str() << "\n";
    return kExitOk;
  }
  out << tree << "\n" << scene::DescribeStreamSplit(summary);
  out << "reader: " << report.skipped.size() << " elements skipped, " << report.kept.size()
      << " kept opaque, " << report.warnings.size() << " repaired";
  out << (verbose ? "\n" : " (-v lists them)\n");
  if (verbose) {
    for (const std::string& m : report.skipped) out << "  skipped: " << m << "\n";
    for (const std::string& m : report.kept) out << "  kept: " << m << "\n";
    for (const std::string& m : report.warnings) out << "  repaired: " << m << "\n";
  }
  return kExitOk;
}

}  // namespace p25::tools
