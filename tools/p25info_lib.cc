#include "tools/p25info_lib.h"

#include <cstdio>

#include "base/file_io.h"
#include "base/json_writer.h"
#include "bba/bba_decoder.h"
#include "codec/bitio/byte_reader.h"
#include "codec/sc3dmc_header.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "scene/describe.h"
#include "scene/stream_split.h"
#include "tools/cli_args.h"
#include "tools/cli_common.h"

namespace p25::tools {
namespace {

const char* kUsage = "usage: p25info [-h] [--version] [--json] [--dump] [-v] [-q] SCENE|FILE.mp4\n";

const char* kHelp =
    "p25info: print a scene's node tree and its split into elementary streams.\n"
    "\n"
    "usage: p25info [options] SCENE | FILE.mp4\n"
    "  SCENE            .dae .zae .x3d .xmt .gltf .glb .obj .ply .off: tree and stream split\n"
    "  FILE.mp4         a Part 25 file: tracks, descriptors, per-stream parameters and sizes,\n"
    "                   then the scene rebuilt from the streams\n"
    "  --dump           (MP4) print the box tree instead\n"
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

std::string Hex(const std::vector<uint8_t>& v, size_t max = 16) {
  static const char* k = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < v.size() && i < max; ++i) {
    s += k[v[i] >> 4];
    s += k[v[i] & 15];
  }
  if (v.size() > max) s += "...";
  return s;
}

std::string Kind(const mp4::ElementaryStream& es) {
  if (es.object_type_indication == mp4::kOtiAfx && !es.decoder_specific_info.empty()) {
    const char* n = mp4::AfxCodeName(es.decoder_specific_info[0]);
    return std::string("AFX ") + (n ? n : "unknown");
  }
  if (es.object_type_indication == mp4::kOtiPng) return "PNG texture";
  if (es.object_type_indication == mp4::kOtiJpeg) return "JPEG texture";
  if (es.object_type_indication == mp4::kOtiP25SceneXml) return "p25 XML scene description";
  return "other";
}

// Per-stream SC3DMC parameters from the stream header (mode, counts, quantization bits).
std::string Sc3dmcParameters(const std::vector<uint8_t>& sample, const DecodeLimits& limits) {
  codec::ByteReader r(sample.data(), sample.size());
  codec::Sc3dmcHeader h;
  Status st = codec::ReadSc3dmcHeader(r, limits, &h);
  if (!st.ok()) return "header: " + st.message();
  std::string s = std::string(h.encoding_mode == 2 ? "TFAN" : h.encoding_mode == 1 ? "SVA" : "QBCR") +
                  ", " + std::to_string(h.num_coord) + " vertices, " +
                  std::to_string(h.num_triangles) + " triangles, positions " +
                  std::to_string(h.coord_quant_bits) + " bits";
  if (h.num_normal) s += ", normals " + std::to_string(h.normal_quant_bits) + " bits";
  for (const auto& f : h.float_attributes) {
    s += ", float attr dim " + std::to_string(f.dim) + " type " + std::to_string(f.type) + " " +
         std::to_string(f.quant_bits) + " bits";
  }
  for (const auto& i : h.int_attributes) {
    s += ", int attr dim " + std::to_string(i.dim) + " type " + std::to_string(i.type);
  }
  s += ", SC3DMC " + std::to_string(h.stream_size) + " bytes";
  if (sample.size() > h.stream_size) s += " + p25 side info " + std::to_string(sample.size() - h.stream_size);
  return s;
}

// Per-stream BBA parameters from the stream header in the first sample.
std::string BbaParameters(const std::vector<uint8_t>& sample, const DecodeLimits& limits) {
  auto info = bba::ReadBbaInfo(sample.data(), sample.size(), limits);
  if (!info.ok()) return "header: " + info.status().message();
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "BBA version %u%s%s, %u joints, %u channels, %u frames at %.6g fps, intra every %u "
                "frames, finest rotation step %.3g deg, translation step %.3g",
                info->version, info->priors ? ", model priors" : "",
                info->intra_lengths ? ", intra lengths" : "", info->joints, info->channels,
                info->frames, 1.0 / info->frame_time, info->intra_period, info->rotation_step,
                info->translation_step);
  return buf;
}

// The parameters of an AFX stream p25 can read (SC3DMC, BBA), else "".
std::string StreamParameters(const mp4::ElementaryStream& es, const DecodeLimits& limits) {
  if (es.object_type_indication != mp4::kOtiAfx || es.decoder_specific_info.empty() ||
      es.samples.empty()) {
    return "";
  }
  if (es.decoder_specific_info[0] == mp4::kAfxSc3dmc)
    return Sc3dmcParameters(es.samples[0].data, limits);
  if (es.decoder_specific_info[0] == mp4::kAfxBba) return BbaParameters(es.samples[0].data, limits);
  return "";
}

int Mp4Info(const std::string& input, const parsers::ReadOptions& options, bool json, bool dump,
            bool quiet, std::ostream& out, std::ostream& err) {
  std::vector<uint8_t> bytes;
  Status rs = ReadFileBytes(input, options.limits.max_input_bytes, &bytes);
  if (!rs.ok()) {
    err << "p25info: " << rs.ToString() << "\n";
    return kExitError;
  }
  if (dump) {
    auto d = mp4::DumpPart25File(bytes.data(), bytes.size(), options.limits);
    if (!d.ok()) {
      err << "p25info: " << input << ": " << d.status().ToString() << "\n";
      return kExitError;
    }
    if (!quiet) out << (json ? mp4::DumpJson(*d) + "\n" : mp4::DumpText(*d));
    return kExitOk;
  }
  auto file = mp4::ReadPart25File(bytes.data(), bytes.size(), options.limits);
  if (!file.ok()) {
    err << "p25info: " << input << ": " << file.status().ToString() << "\n";
    return kExitError;
  }
  part25::SceneDecodeReport dr;
  auto decoded = part25::DecodeScene(*file, options.limits, &dr);
  if (!decoded.ok()) {
    err << "p25info: " << input << ": " << decoded.status().ToString() << "\n";
    return kExitError;
  }
  decoded->source_path = input;
  if (quiet) return kExitOk;
  std::vector<const mp4::ElementaryStream*> all = {&file->scene};
  for (const auto& es : file->streams) all.push_back(&es);
  if (json) {
    JsonWriter w;
    w.BeginObject().Field("file", input).Field("bytes", static_cast<uint64_t>(bytes.size()));
    w.Key("tracks").BeginArray();
    for (const mp4::ElementaryStream* es : all) {
      uint64_t size = 0;
      for (const auto& smp : es->samples) size += smp.data.size();
      w.BeginObject().Field("track_id", static_cast<uint64_t>(es->track_id));
      w.Field("od_id", static_cast<uint64_t>(es->od_id));
      w.Field("object_type_indication", static_cast<uint64_t>(es->object_type_indication));
      w.Field("stream_type", static_cast<uint64_t>(es->stream_type));
      w.Field("decoder_specific_info", Hex(es->decoder_specific_info, 64)).Field("kind", Kind(*es));
      w.Field("samples", static_cast<uint64_t>(es->samples.size())).Field("bytes", size);
      const std::string params = StreamParameters(*es, options.limits);
      if (!params.empty()) w.Field("parameters", params);
      w.EndObject();
    }
    w.EndArray();
    scene::WriteSceneJson(*decoded, &w);
    w.EndObject();
    out << w.str() << "\n";
    return kExitOk;
  }
  char line[512];
  std::snprintf(line, sizeof line, "%s: MPEG-4 Part 25 file, %zu bytes, %zu tracks (IOD %u, OD track %u)\n",
                input.c_str(), bytes.size(), all.size() + 1, file->iod_id, file->od_track_id);
  out << line;
  out << "  track  od   OTI  type  DSI              samples      bytes  kind / parameters\n";
  for (const mp4::ElementaryStream* es : all) {
    uint64_t size = 0;
    for (const auto& smp : es->samples) size += smp.data.size();
    std::snprintf(line, sizeof line, "  %5u %4u  0x%02x  0x%02x  %-16s %7zu %10llu  %s", es->track_id,
                  es->od_id, es->object_type_indication, es->stream_type,
                  Hex(es->decoder_specific_info, 8).c_str(), es->samples.size(),
                  static_cast<unsigned long long>(size), Kind(*es).c_str());
    out << line;
    const std::string params = StreamParameters(*es, options.limits);
    if (!params.empty()) out << ": " << params;
    out << "\n";
  }
  std::snprintf(line, sizeof line, "scene description: %llu bytes of XML; rebuilt in %.1f ms "
                "(description %.1f ms, streams %.1f ms)\n\n",
                static_cast<unsigned long long>(dr.description_xml_bytes), dr.description_ms + dr.streams_ms,
                dr.description_ms, dr.streams_ms);
  out << line;
  out << scene::DescribeSceneTree(*decoded);
  return kExitOk;
}

}  // namespace

int P25InfoMain(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  bool json = false, verbose = false, quiet = false, dump = false;
  std::string input;
  parsers::ReadOptions options;
  ArgReader a("p25info", args);
  while (a.Next()) {
    if (a.HelpOrVersion(out, kHelp)) {
      return kExitOk;
    } else if (a.Is("--json")) {
      json = true;
    } else if (a.Is("-v")) {
      verbose = true;
    } else if (a.Is("--dump")) {
      dump = true;
    } else if (a.Is("-q")) {
      quiet = true;
    } else if (a.Is("--max-input-bytes")) {
      a.Meaning("bytes").Int(&options.limits.max_input_bytes);
    } else {
      a.Positional(&input);
    }
  }
  if (a.failed()) return a.Usage(err, kUsage);
  if (input.empty()) {
    err << kUsage;
    return kExitUsage;
  }
  if (json && quiet) {
    err << "p25info: --json and -q conflict (choose one)\n";
    return kExitUsage;
  }

  if (FileExtension(input) == "mp4") return Mp4Info(input, options, json, dump, quiet, out, err);
  if (dump) {
    err << "p25info: --dump applies to MP4 files only\n";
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
