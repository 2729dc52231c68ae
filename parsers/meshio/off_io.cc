#include "parsers/meshio/off_io.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "base/file_io.h"
#include "parsers/meshio/meshio_common.h"

namespace p25::parsers {
namespace {

using meshio::LineReader;
using meshio::Tokens;
using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

// Next non-blank line with its comment removed.
bool NextDataLine(LineReader* lines, const char** b, const char** e) {
  while (lines->Next(b, e)) {
    const char* hash = static_cast<const char*>(std::memchr(*b, '#', static_cast<size_t>(*e - *b)));
    if (hash) *e = hash;
    Tokens t(*b, *e);
    if (!t.AtEnd()) return true;
  }
  return false;
}

struct LineValues {
  std::vector<double> v;
  std::vector<bool> integral;
};

Status ParseLine(const char* b, const char* e, const std::string& where, size_t max_tokens,
                 LineValues* out) {
  out->v.clear();
  out->integral.clear();
  Tokens t(b, e);
  const char *tb, *te;
  while (t.Next(&tb, &te)) {
    if (out->v.size() >= max_tokens) {
      return CorruptDataError(where + ": more than " + std::to_string(max_tokens) +
                              " values on one line");
    }
    double d = 0;
    if (!meshio::ParseDoubleToken(tb, te, &d)) {
      return CorruptDataError(where + ": '" + meshio::TokenText(tb, te) + "' is not a number");
    }
    bool integral = std::memchr(tb, '.', static_cast<size_t>(te - tb)) == nullptr &&
                    std::memchr(tb, 'e', static_cast<size_t>(te - tb)) == nullptr &&
                    std::memchr(tb, 'E', static_cast<size_t>(te - tb)) == nullptr;
    out->v.push_back(d);
    out->integral.push_back(integral);
  }
  return Status::Ok();
}

// Colors as 0..255 integers when every component is an integer and one is above 1.
void NormalizeColor(const LineValues& lv, size_t at, size_t n, float* out) {
  bool ints = true, big = false;
  for (size_t k = 0; k < n; ++k) {
    ints &= lv.integral[at + k];
    big |= lv.v[at + k] > 1.0;
  }
  for (size_t k = 0; k < n; ++k) {
    double x = lv.v[at + k];
    out[k] = static_cast<float>(ints && big ? x / 255.0 : x);
  }
}

class OffReader {
 public:
  OffReader(const std::string& path, const ReadOptions& options, scene::ReadReport* report)
      : path_(path), limits_(options.limits), report_(report) {}

  StatusOr<scene::Scene> Read(const uint8_t* data, size_t size) {
    if (size > limits_.max_input_bytes) {
      return ResourceLimitError(path_ + ": " + std::to_string(size) + " bytes exceed the limit");
    }
    LineReader lines(reinterpret_cast<const char*>(data), size);
    const char *b, *e;
    if (!NextDataLine(&lines, &b, &e)) return CorruptDataError(path_ + ": empty OFF file");
    Tokens head(b, e);
    std::string kw;
    head.Next(&kw);
    bool st = false, c = false, n = false;
    std::string k = kw;
    if (k.rfind("ST", 0) == 0) st = true, k = k.substr(2);
    if (k.rfind("C", 0) == 0) c = true, k = k.substr(1);
    if (k.rfind("N", 0) == 0) n = true, k = k.substr(1);
    if (k == "4OFF" || k == "nOFF") {
      return UnsupportedError(path_ + ":" + std::to_string(lines.line()) + ": '" + kw +
                              "' (non-3D OFF) is not supported");
    }
    if (k != "OFF") {
      return CorruptDataError(path_ + ":" + std::to_string(lines.line()) + ": '" +
                              kw.substr(0, 24) + "' is not an OFF keyword");
    }
    std::string rest;
    const char *tb, *te;
    LineValues counts;
    if (head.Next(&tb, &te)) {
      if (std::string(tb, te) == "BINARY") {
        return UnsupportedError(path_ + ":" + std::to_string(lines.line()) +
                                ": binary OFF is not supported");
      }
      P25_RETURN_IF_ERROR(ParseLine(tb, e, Where(lines), 8, &counts));
    } else {
      if (!NextDataLine(&lines, &b, &e)) return TruncatedError(path_ + ": OFF has no counts line");
      P25_RETURN_IF_ERROR(ParseLine(b, e, Where(lines), 8, &counts));
    }
    if (counts.v.size() < 2 || counts.v.size() > 3) {
      return CorruptDataError(Where(lines) + ": expected 'vertices faces [edges]' counts");
    }
    for (size_t i = 0; i < counts.v.size(); ++i) {
      if (counts.v[i] < 0 || !counts.integral[i] || counts.v[i] > 9.0e18) {
        return CorruptDataError(Where(lines) + ": count '" + std::to_string(counts.v[i]) +
                                "' is not a non-negative integer");
      }
    }
    uint64_t nv = static_cast<uint64_t>(counts.v[0]), nf = static_cast<uint64_t>(counts.v[1]);
    P25_RETURN_IF_ERROR(CheckLimit(nv, limits_.max_vertices, path_ + ": vertex count"));
    P25_RETURN_IF_ERROR(CheckLimit(nf, limits_.max_faces, path_ + ": face count"));
    uint64_t need = 0, need_f = 0;
    if (!CheckedMul(nv, 6, &need) || !CheckedMul(nf, 2, &need_f) ||
        need + need_f > lines.remaining()) {
      return CorruptDataError(Where(lines) + ": counts " + std::to_string(nv) + " vertices, " +
                              std::to_string(nf) + " faces cannot fit in the " +
                              std::to_string(lines.remaining()) + " bytes left");
    }
    size_t base = 3, ncomp = 3 + (n ? 3 : 0);
    Attribute pos, nrm, col, uv, fcol;
    pos.semantic = AttributeSemantic::kPosition;
    pos.floats.reserve(static_cast<size_t>(nv) * 3);
    nrm.semantic = AttributeSemantic::kNormal;
    col.semantic = AttributeSemantic::kColor;
    col.components = 4;
    uv.semantic = AttributeSemantic::kTexCoord;
    uv.components = 2;
    bool any_alpha = false;
    LineValues lv;
    for (uint64_t i = 0; i < nv; ++i) {
      if (!NextDataLine(&lines, &b, &e)) {
        return TruncatedError(path_ + ": file ends after " + std::to_string(i) + " of " +
                              std::to_string(nv) + " vertices");
      }
      P25_RETURN_IF_ERROR(ParseLine(b, e, Where(lines), 16, &lv));
      size_t want = ncomp + (st ? 2 : 0);
      size_t color_n = 0;
      if (c) {
        if (lv.v.size() == want + 3) color_n = 3;
        else if (lv.v.size() == want + 4) color_n = 4;
      }
      if (lv.v.size() != want + color_n || (c && color_n == 0)) {
        return CorruptDataError(Where(lines) + ": vertex has " + std::to_string(lv.v.size()) +
                                " values, expected " + std::to_string(want) +
                                (c ? " plus 3 or 4 color values" : ""));
      }
      for (size_t k = 0; k < base; ++k) pos.floats.push_back(static_cast<float>(lv.v[k]));
      if (n) {
        for (size_t k = 3; k < 6; ++k) nrm.floats.push_back(static_cast<float>(lv.v[k]));
      }
      if (c) {
        float rgba[4] = {1, 1, 1, 1};
        NormalizeColor(lv, ncomp, color_n, rgba);
        any_alpha |= color_n == 4;
        col.floats.insert(col.floats.end(), rgba, rgba + 4);
      }
      if (st) {
        uv.floats.push_back(static_cast<float>(lv.v[ncomp + color_n]));
        uv.floats.push_back(static_cast<float>(lv.v[ncomp + color_n + 1]));
      }
    }
    scene::Mesh m;
    m.source_primitive = "off";
    m.face_sizes.reserve(static_cast<size_t>(nf));
    bool any_fcol = false, any_falpha = false;
    std::vector<float> fc;
    for (uint64_t f = 0; f < nf; ++f) {
      if (!NextDataLine(&lines, &b, &e)) {
        return TruncatedError(path_ + ": file ends after " + std::to_string(f) + " of " +
                              std::to_string(nf) + " faces");
      }
      P25_RETURN_IF_ERROR(ParseLine(b, e, Where(lines), 1u << 20, &lv));
      if (lv.v.empty() || !lv.integral[0] || lv.v[0] < 0) {
        return CorruptDataError(Where(lines) + ": face must start with its vertex count");
      }
      // The count is compared as a double first: converting one beyond the line's value count
      // (up to 2^64 and past it) to an integer is undefined.
      if (lv.v[0] > static_cast<double>(lv.v.size() - 1)) {
        char said[32];
        std::snprintf(said, sizeof said, "%.0f", lv.v[0]);
        return CorruptDataError(Where(lines) + ": face says " + said + " vertices but has " +
                                std::to_string(lv.v.size() - 1));
      }
      uint64_t cnt = static_cast<uint64_t>(lv.v[0]);
      if (lv.v.size() < cnt + 1) {
        return CorruptDataError(Where(lines) + ": face says " + std::to_string(cnt) +
                                " vertices but has " + std::to_string(lv.v.size() - 1));
      }
      if (m.corner_indices.size() + cnt > limits_.max_array_elements) {
        return ResourceLimitError(path_ + ": too many face corners");
      }
      for (uint64_t k = 1; k <= cnt; ++k) {
        double x = lv.v[k];
        if (!lv.integral[k] || x < 0 || x >= static_cast<double>(nv)) {
          return CorruptDataError(Where(lines) + ": face index " + std::to_string(x) +
                                  " is out of range (" + std::to_string(nv) + " vertices)");
        }
        m.corner_indices.push_back(static_cast<int32_t>(x));
      }
      m.face_sizes.push_back(static_cast<uint32_t>(cnt));
      size_t extra = lv.v.size() - cnt - 1;
      float rgba[4] = {1, 1, 1, 1};
      if (extra == 3 || extra == 4) {
        NormalizeColor(lv, cnt + 1, extra, rgba);
        any_fcol = true;
        any_falpha |= extra == 4;
      } else if (extra != 0 && !warned_face_extra_) {
        warned_face_extra_ = true;
        if (report_) {
          report_->warnings.push_back(Where(lines) + ": " + std::to_string(extra) +
                                      " values after a face (not a color) ignored");
        }
      }
      fc.insert(fc.end(), rgba, rgba + 4);
    }
    m.attributes.push_back(std::move(pos));
    if (n) m.attributes.push_back(std::move(nrm));
    if (c) {
      if (!any_alpha) col = Drop4th(col);
      m.attributes.push_back(std::move(col));
    }
    if (st) m.attributes.push_back(std::move(uv));
    if (any_fcol) {
      fcol.semantic = AttributeSemantic::kColor;
      fcol.binding = AttributeBinding::kPerFace;
      fcol.set = c ? 1 : 0;
      fcol.components = 4;
      fcol.floats = std::move(fc);
      if (!any_falpha) fcol = Drop4th(fcol);
      m.attributes.push_back(std::move(fcol));
    }
    if (NextDataLine(&lines, &b, &e) && report_) {
      report_->warnings.push_back(Where(lines) + ": data after the last face ignored");
    }
    scene::Geometry g;
    g.primitives.push_back(std::move(m));
    return meshio::SingleGeometryScene(scene::SourceFormat::kOff, path_, std::move(g));
  }

 private:
  std::string Where(const LineReader& l) const { return path_ + ":" + std::to_string(l.line()); }

  static Attribute Drop4th(const Attribute& a) {
    Attribute r = a;
    r.components = 3;
    r.floats.clear();
    for (size_t i = 0; i + 4 <= a.floats.size(); i += 4) {
      r.floats.insert(r.floats.end(), a.floats.begin() + static_cast<long>(i),
                      a.floats.begin() + static_cast<long>(i) + 3);
    }
    return r;
  }

  const std::string path_;
  const DecodeLimits& limits_;
  scene::ReadReport* report_;
  bool warned_face_extra_ = false;
};

}  // namespace

StatusOr<scene::Scene> ReadOff(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report) {
  OffReader r(path, options, report);
  return r.Read(data, size);
}

StatusOr<std::string> WriteOffString(const scene::Scene& scene) {
  P25_ASSIGN_OR_RETURN(std::vector<meshio::DrawItem> items, meshio::CollectDrawItems(scene, 4096));
  std::vector<scene::Mesh> meshes;
  std::vector<std::vector<Attribute>> faces;
  for (const meshio::DrawItem& it : items) {
    if (it.mesh->kind != scene::PrimitiveKind::kPolygons) continue;
    P25_RETURN_IF_ERROR(meshio::ValidateMesh(*it.mesh, "OFF writer: mesh '" + it.name + "'"));
    std::vector<Attribute> pf;
    meshes.push_back(meshio::ToPerVertex(meshio::BakeWorld(it), &pf));
    faces.push_back(std::move(pf));
  }
  // What every mesh has is written (OFF has one vertex layout for the file).
  auto find = [](const scene::Mesh& m, AttributeSemantic s) -> const Attribute* {
    int i = m.FindAttribute(s, 0);
    return i < 0 ? nullptr : &m.attributes[static_cast<size_t>(i)];
  };
  auto face_color = [](const std::vector<Attribute>& v) -> const Attribute* {
    for (const Attribute& a : v) {
      if (a.semantic == AttributeSemantic::kColor && !a.is_int &&
          (a.components == 3 || a.components == 4)) {
        return &a;
      }
    }
    return nullptr;
  };
  bool has_n = !meshes.empty(), has_uv = !meshes.empty(), has_c = !meshes.empty(),
       has_fc = !meshes.empty();
  int c_comps = -1, fc_comps = -1;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Attribute* nn = find(meshes[i], AttributeSemantic::kNormal);
    const Attribute* t = find(meshes[i], AttributeSemantic::kTexCoord);
    const Attribute* c = find(meshes[i], AttributeSemantic::kColor);
    const Attribute* fc = face_color(faces[i]);
    has_n &= nn && nn->components == 3 && !nn->is_int;
    has_uv &= t && t->components >= 2 && !t->is_int;
    has_c &= c && !c->is_int && (c->components == 3 || c->components == 4) &&
             (c_comps < 0 || c_comps == c->components);
    if (c) c_comps = c->components;
    has_fc &= fc && (fc_comps < 0 || fc_comps == fc->components);
    if (fc) fc_comps = fc->components;
  }
  size_t nv = 0, nf = 0;
  for (const scene::Mesh& m : meshes) {
    nv += m.vertex_count();
    nf += m.face_sizes.size();
  }
  std::string out;
  out.reserve(nv * 30 + nf * 16);
  out += std::string(has_uv ? "ST" : "") + (has_c ? "C" : "") + (has_n ? "N" : "") + "OFF\n";
  out += "# written by p25\n";
  out += std::to_string(nv) + " " + std::to_string(nf) + " 0\n";
  auto put = [&](const Attribute* a, size_t v, int comps) {
    for (int k = 0; k < comps; ++k) {
      out += ' ';
      meshio::AppendFloat(&out, a->floats[v * static_cast<size_t>(a->components) + static_cast<size_t>(k)]);
    }
  };
  for (const scene::Mesh& m : meshes) {
    const Attribute* p = find(m, AttributeSemantic::kPosition);
    size_t cnt = m.vertex_count();
    for (size_t v = 0; v < cnt; ++v) {
      for (int k = 0; k < 3; ++k) {
        if (k) out += ' ';
        size_t idx = v * static_cast<size_t>(p->components) + static_cast<size_t>(k);
        meshio::AppendFloat(&out, k < p->components ? p->floats[idx] : 0.0f);
      }
      if (has_n) put(find(m, AttributeSemantic::kNormal), v, 3);
      if (has_c) put(find(m, AttributeSemantic::kColor), v, c_comps);
      if (has_uv) put(find(m, AttributeSemantic::kTexCoord), v, 2);
      out += '\n';
    }
  }
  size_t base = 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const scene::Mesh& m = meshes[i];
    const Attribute* fc = has_fc ? face_color(faces[i]) : nullptr;
    size_t corner = 0;
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      meshio::AppendInt(&out, m.face_sizes[f]);
      for (uint32_t k = 0; k < m.face_sizes[f]; ++k) {
        out += ' ';
        meshio::AppendInt(&out, static_cast<int64_t>(m.corner_indices[corner++]) +
                                    static_cast<int64_t>(base));
      }
      if (fc) put(fc, f, fc_comps);
      out += '\n';
    }
    base += m.vertex_count();
  }
  return out;
}

Status WriteOff(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  (void)options;
  P25_ASSIGN_OR_RETURN(std::string text, WriteOffString(scene));
  return WriteFileAtomic(path, text);
}

}  // namespace p25::parsers
