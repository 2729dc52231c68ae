#include "tests/testing/mesh_fixtures.h"

#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

namespace p25::testing {

bool ReadMaybeGzip(const std::string& path, std::string* out) {
  out->clear();
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) return false;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof(buf))) > 0) out->append(buf, n);
  const bool ok = n == 0;
  gzclose(f);
  return ok;
}

bool ParseObj(const std::string& text, ObjFile* out) {
  *out = ObjFile();
  const char* p = text.c_str();
  const char* end = p + text.size();
  std::vector<ObjCorner> face;
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', end - p));
    if (!eol) eol = end;
    std::string line(p, eol);
    p = eol + 1;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && line[1] == ' ') {
      // strtod then float, as atof-based loaders (o3dgc's) do.
      double x, y, z;
      if (std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z) != 3) return false;
      out->v.insert(out->v.end(), {float(x), float(y), float(z)});
    } else if (line[0] == 'v' && line[1] == 'n') {
      double x, y, z;
      if (std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z) != 3) return false;
      out->vn.insert(out->vn.end(), {float(x), float(y), float(z)});
    } else if (line[0] == 'v' && line[1] == 't') {
      double x, y;
      if (std::sscanf(line.c_str() + 2, "%lf %lf", &x, &y) != 2) return false;
      out->vt.insert(out->vt.end(), {float(x), float(y)});
    } else if (line[0] == 'f' && line[1] == ' ') {
      face.clear();
      std::istringstream ss(line.substr(2));
      std::string tok;
      while (ss >> tok) {
        ObjCorner c;
        int a = 0, b = 0, d = 0;
        if (std::sscanf(tok.c_str(), "%d/%d/%d", &a, &b, &d) == 3) {
          c.v = a - 1; c.vt = b - 1; c.vn = d - 1;
        } else if (std::sscanf(tok.c_str(), "%d//%d", &a, &d) == 2) {
          c.v = a - 1; c.vn = d - 1;
        } else if (std::sscanf(tok.c_str(), "%d/%d", &a, &b) == 2) {
          c.v = a - 1; c.vt = b - 1;
        } else if (std::sscanf(tok.c_str(), "%d", &a) == 1) {
          c.v = a - 1;
        } else {
          return false;
        }
        face.push_back(c);
      }
      for (size_t k = 2; k < face.size(); ++k) {
        out->corners.push_back(face[0]);
        out->corners.push_back(face[k - 1]);
        out->corners.push_back(face[k]);
      }
    }
  }
  return true;
}

bool LoadObj(const std::string& path, ObjFile* out) {
  std::string text;
  if (!ReadMaybeGzip(path, &text)) return false;
  return ParseObj(text, out);
}

SplitMesh SplitObjCorners(const ObjFile& obj) {
  SplitMesh m;
  const bool has_n = !obj.vn.empty(), has_t = !obj.vt.empty();
  std::map<std::tuple<int32_t, int32_t, int32_t>, int32_t> ids;
  std::vector<ObjCorner> uniq;
  for (const ObjCorner& c : obj.corners) {
    auto key = std::make_tuple(c.v, has_n ? c.vn : -1, has_t ? c.vt : -1);
    auto it = ids.find(key);
    int32_t id;
    if (it == ids.end()) {
      id = static_cast<int32_t>(uniq.size());
      ids.emplace(key, id);
      uniq.push_back(c);
    } else {
      id = it->second;
    }
    m.triangles.push_back(id);
  }
  for (const ObjCorner& c : uniq) {
    m.positions.insert(m.positions.end(), obj.v.begin() + 3 * c.v, obj.v.begin() + 3 * c.v + 3);
    if (has_n) {
      m.normals.insert(m.normals.end(), obj.vn.begin() + 3 * c.vn, obj.vn.begin() + 3 * c.vn + 3);
    }
    if (has_t) {
      m.texcoords.insert(m.texcoords.end(), obj.vt.begin() + 2 * c.vt,
                         obj.vt.begin() + 2 * c.vt + 2);
    }
  }
  return m;
}

bool LoadPly(const std::string& path, std::vector<float>* positions,
             std::vector<int32_t>* triangles) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string line;
  size_t nv = 0, nf = 0;
  while (std::getline(in, line)) {
    if (line.rfind("element vertex", 0) == 0) nv = std::strtoul(line.c_str() + 15, nullptr, 10);
    if (line.rfind("element face", 0) == 0) nf = std::strtoul(line.c_str() + 13, nullptr, 10);
    if (line == "end_header" || line == "end_header\r") break;
  }
  positions->resize(nv * 3);
  if (!in.read(reinterpret_cast<char*>(positions->data()), nv * 12)) return false;
  triangles->clear();
  triangles->reserve(nf * 3);
  for (size_t f = 0; f < nf; ++f) {
    unsigned char n;
    if (!in.read(reinterpret_cast<char*>(&n), 1)) return false;
    std::vector<int32_t> idx(n);
    if (!in.read(reinterpret_cast<char*>(idx.data()), 4 * n)) return false;
    for (size_t k = 2; k < n; ++k) triangles->insert(triangles->end(), {idx[0], idx[k - 1], idx[k]});
  }
  return true;
}

}  // namespace p25::testing
