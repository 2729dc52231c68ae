#include "scene/scene.h"

#include <cmath>

namespace p25::scene {

Mat4 IdentityMat4() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

const char* SourceFormatName(SourceFormat f) {
  switch (f) {
    case SourceFormat::kUnknown: return "unknown";
    case SourceFormat::kCollada: return "COLLADA";
    case SourceFormat::kX3d: return "X3D";
    case SourceFormat::kXmt: return "XMT-A";
    case SourceFormat::kGltf: return "glTF";
    case SourceFormat::kGlb: return "glb";
    case SourceFormat::kObj: return "OBJ";
    case SourceFormat::kPly: return "PLY";
    case SourceFormat::kOff: return "OFF";
    case SourceFormat::kMp4: return "MP4";
  }
  return "unknown";
}

const char* AttributeSemanticName(AttributeSemantic s) {
  switch (s) {
    case AttributeSemantic::kPosition: return "position";
    case AttributeSemantic::kNormal: return "normal";
    case AttributeSemantic::kTexCoord: return "texcoord";
    case AttributeSemantic::kColor: return "color";
    case AttributeSemantic::kTangent: return "tangent";
    case AttributeSemantic::kJointIndices: return "joints";
    case AttributeSemantic::kJointWeights: return "weights";
    case AttributeSemantic::kGeneric: return "generic";
  }
  return "generic";
}

const char* InterpolationName(Interpolation i) {
  switch (i) {
    case Interpolation::kLinear: return "LINEAR";
    case Interpolation::kStep: return "STEP";
    case Interpolation::kCubicSpline: return "CUBICSPLINE";
    case Interpolation::kBezier: return "BEZIER";
    case Interpolation::kHermite: return "HERMITE";
  }
  return "LINEAR";
}

Mat4 MulMat4(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c) {
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  }
  return r;
}

bool InvertAffine(const Mat4& m, Mat4* out) {
  // The 3x3 inverse by cofactors, then the translation.
  const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6],
               i = m[10];
  const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const double det = a * A + b * B + c * C;
  Mat4 r = IdentityMat4();
  if (!(det != 0) || !std::isfinite(det)) {
    *out = r;
    return false;
  }
  const double inv[9] = {A, -(b * i - c * h), b * f - c * e, B, a * i - c * g, -(a * f - c * d),
                         C, -(a * h - b * g), a * e - b * d};  // row-major, times det
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) r[col * 4 + row] = inv[row * 3 + col] / det;
  }
  for (int row = 0; row < 3; ++row) {
    r[12 + row] = -(r[row] * m[12] + r[4 + row] * m[13] + r[8 + row] * m[14]);
  }
  *out = r;
  return true;
}

Mat4 UpAxisToYUp(const std::string& up_axis) {
  if (up_axis == "Z_UP") return {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1};
  if (up_axis == "X_UP") return {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  return IdentityMat4();
}

const Scene& AsYUp(const Scene& scene, Scene* storage) {
  if (scene.asset.up_axis != "Z_UP" && scene.asset.up_axis != "X_UP") return scene;
  *storage = scene;
  Node up;
  TransformOp op;
  op.kind = TransformKind::kMatrix;
  const Mat4 m = UpAxisToYUp(scene.asset.up_axis);
  op.values.assign(m.begin(), m.end());
  up.transforms.push_back(std::move(op));
  for (int r : scene.roots) up.children.push_back(ChildRef{r, false});
  storage->nodes.push_back(std::move(up));
  storage->roots = {static_cast<int>(storage->nodes.size()) - 1};
  storage->asset.up_axis = "Y_UP";
  return *storage;
}

NodePaths FirstPaths(const Scene& scene) {
  const size_t n = scene.nodes.size();
  NodePaths out;
  out.parent.assign(n, -1);
  out.reached.assign(n, false);
  out.world.assign(n, IdentityMat4());
  out.links.assign(n, 0);
  for (int r : scene.roots) {
    if (r >= 0 && static_cast<size_t>(r) < n) ++out.links[static_cast<size_t>(r)];
  }
  for (const Node& node : scene.nodes) {
    for (const ChildRef& c : node.children) {
      if (c.node >= 0 && static_cast<size_t>(c.node) < n) ++out.links[static_cast<size_t>(c.node)];
    }
  }
  std::vector<bool> seen(n, false);
  std::vector<std::pair<size_t, int>> stack;  // (node, parent)
  auto walk = [&](size_t root, bool from_roots) {
    stack.push_back({root, -1});
    while (!stack.empty()) {
      auto [i, parent] = stack.back();
      stack.pop_back();
      if (seen[i]) continue;
      seen[i] = true;
      out.parent[i] = parent;
      out.reached[i] = from_roots;
      const Mat4& pw = parent < 0 ? IdentityMat4() : out.world[static_cast<size_t>(parent)];
      out.world[i] = MulMat4(pw, ComposeTransform(scene.nodes[i].transforms));
      const auto& kids = scene.nodes[i].children;
      for (auto c = kids.rbegin(); c != kids.rend(); ++c) {
        if (c->node >= 0 && static_cast<size_t>(c->node) < n && !seen[c->node]) {
          stack.push_back({static_cast<size_t>(c->node), static_cast<int>(i)});
        }
      }
    }
  };
  for (int r : scene.roots) {
    if (r >= 0 && static_cast<size_t>(r) < n) walk(static_cast<size_t>(r), true);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!seen[i]) walk(i, false);
  }
  return out;
}

std::vector<Mat4> RestWorldMatrices(const Scene& scene) { return FirstPaths(scene).world; }

namespace {

Mat4 Translation(double x, double y, double z) {
  Mat4 m = IdentityMat4();
  m[12] = x;
  m[13] = y;
  m[14] = z;
  return m;
}

Mat4 Scaling(double x, double y, double z) {
  Mat4 m = IdentityMat4();
  m[0] = x;
  m[5] = y;
  m[10] = z;
  return m;
}

// Rotation by `angle` radians about axis (x, y, z) (normalised here; a zero axis is identity).
Mat4 AxisAngle(double x, double y, double z, double angle) {
  double len = std::sqrt(x * x + y * y + z * z);
  if (len == 0) return IdentityMat4();
  x /= len;
  y /= len;
  z /= len;
  double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  Mat4 m = IdentityMat4();
  m[0] = t * x * x + c;
  m[1] = t * x * y + s * z;
  m[2] = t * x * z - s * y;
  m[4] = t * x * y - s * z;
  m[5] = t * y * y + c;
  m[6] = t * y * z + s * x;
  m[8] = t * x * z + s * y;
  m[9] = t * y * z - s * x;
  m[10] = t * z * z + c;
  return m;
}

Mat4 Quaternion(double x, double y, double z, double w) {
  Mat4 m = IdentityMat4();
  m[0] = 1 - 2 * (y * y + z * z);
  m[1] = 2 * (x * y + z * w);
  m[2] = 2 * (x * z - y * w);
  m[4] = 2 * (x * y - z * w);
  m[5] = 1 - 2 * (x * x + z * z);
  m[6] = 2 * (y * z + x * w);
  m[8] = 2 * (x * z + y * w);
  m[9] = 2 * (y * z - x * w);
  m[10] = 1 - 2 * (x * x + y * y);
  return m;
}

Mat4 LookAt(const double* v) {
  // COLLADA <lookat>: the node is placed at eye, looking at interest, with up.
  double f[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]};
  double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  if (fl == 0) return Translation(v[0], v[1], v[2]);
  for (double& e : f) e /= fl;
  double u[3] = {v[6], v[7], v[8]};
  double s[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
  double sl = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  if (sl == 0) return Translation(v[0], v[1], v[2]);
  for (double& e : s) e /= sl;
  double up[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
  Mat4 m = IdentityMat4();
  for (int i = 0; i < 3; ++i) {
    m[0 + i] = s[i];
    m[4 + i] = up[i];
    m[8 + i] = -f[i];
    m[12 + i] = v[i];
  }
  return m;
}

Mat4 Skew(const double* v) {
  // RenderMan skew, as COLLADA defines it: angle, rotation axis a, translation axis b.
  double angle = v[0] * M_PI / 180.0;
  double a[3] = {v[1], v[2], v[3]}, b[3] = {v[4], v[5], v[6]};
  double bl = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  if (bl == 0) return IdentityMat4();
  for (double& e : b) e /= bl;
  double t = std::tan(angle);
  Mat4 m = IdentityMat4();
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c * 4 + r] += t * b[r] * a[c];
  return m;
}

double At(const std::vector<double>& v, size_t i, double dflt = 0) {
  return i < v.size() ? v[i] : dflt;
}

}  // namespace

Mat4 ComposeTransform(const std::vector<TransformOp>& ops) {
  Mat4 m = IdentityMat4();
  for (const TransformOp& op : ops) {
    const std::vector<double>& v = op.values;
    Mat4 t = IdentityMat4();
    switch (op.kind) {
      case TransformKind::kMatrix:
        if (v.size() >= 16)
          for (int i = 0; i < 16; ++i) t[i] = v[i];
        break;
      case TransformKind::kTranslate: t = Translation(At(v, 0), At(v, 1), At(v, 2)); break;
      case TransformKind::kRotate:
        t = AxisAngle(At(v, 0), At(v, 1), At(v, 2), At(v, 3) * M_PI / 180.0);
        break;
      case TransformKind::kScale: t = Scaling(At(v, 0, 1), At(v, 1, 1), At(v, 2, 1)); break;
      case TransformKind::kLookAt:
        if (v.size() >= 9) t = LookAt(v.data());
        break;
      case TransformKind::kSkew:
        if (v.size() >= 7) t = Skew(v.data());
        break;
      case TransformKind::kQuaternion: t = Quaternion(At(v, 0), At(v, 1), At(v, 2), At(v, 3, 1)); break;
      case TransformKind::kX3dTransform: {
        // X3D 19775-1 §10.4.50: T * C * R * SR * S * -SR * -C
        if (v.size() < 17) break;
        Mat4 c = Translation(v[14], v[15], v[16]);
        Mat4 ci = Translation(-v[14], -v[15], -v[16]);
        Mat4 sr = AxisAngle(v[10], v[11], v[12], v[13]);
        Mat4 sri = AxisAngle(v[10], v[11], v[12], -v[13]);
        t = MulMat4(Translation(v[0], v[1], v[2]), c);
        t = MulMat4(t, AxisAngle(v[3], v[4], v[5], v[6]));
        t = MulMat4(t, sr);
        t = MulMat4(t, Scaling(v[7], v[8], v[9]));
        t = MulMat4(t, sri);
        t = MulMat4(t, ci);
        break;
      }
    }
    m = MulMat4(m, t);
  }
  return m;
}

int Mesh::FindAttribute(AttributeSemantic semantic, int set) const {
  for (size_t i = 0; i < attributes.size(); ++i) {
    if (attributes[i].semantic == semantic && attributes[i].set == set) return static_cast<int>(i);
  }
  return -1;
}

size_t Mesh::vertex_count() const {
  int p = position_attribute();
  return p < 0 ? 0 : attributes[static_cast<size_t>(p)].count();
}

size_t Mesh::TriangleCount() const {
  if (kind != PrimitiveKind::kPolygons) return 0;
  size_t n = 0;
  for (uint32_t s : face_sizes) n += s >= 3 ? s - 2 : 0;
  return n;
}

size_t Scene::MeshCount() const {
  size_t n = 0;
  for (const Geometry& g : geometries) n += g.primitives.size();
  return n;
}

}  // namespace p25::scene
