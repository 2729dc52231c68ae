#include "player/camera.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace p25::player {
namespace {

constexpr double kPi = 3.14159265358979323846;

void BoxSphere(const Box& box, std::array<double, 3>* c, double* r) {
  if (box.empty) {
    *c = {0, 0, 0};
    *r = std::sqrt(3.0) / 2;
    return;
  }
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    (*c)[i] = 0.5 * (box.min[i] + box.max[i]);
    d2 += (box.max[i] - box.min[i]) * (box.max[i] - box.min[i]);
  }
  *r = 0.5 * std::sqrt(d2);
  if (!(*r > 0)) *r = 0.5;
}

}  // namespace

void FitDepthRange(const Box& box, Camera* cam) {
  std::array<double, 3> c;
  double r;
  BoxSphere(box, &c, &r);
  double d2 = 0;
  for (int i = 0; i < 3; ++i) d2 += (cam->eye[i] - c[i]) * (cam->eye[i] - c[i]);
  const double d = std::sqrt(d2);
  cam->znear = std::max(d - 1.5 * r, std::max(d, r) / 1000);
  cam->zfar = d + 1.5 * r;
}

Camera FrameBox(const Box& box, double aspect) {
  Camera cam;
  std::array<double, 3> c;
  double r;
  BoxSphere(box, &c, &r);
  double half = cam.fov_y_degrees * kPi / 360;
  if (aspect > 0 && aspect < 1) half = std::atan(std::tan(half) * aspect);  // horizontal limits
  const double d = r / std::sin(half);
  cam.target = c;
  cam.eye = {c[0], c[1], c[2] + d};
  cam.up = {0, 1, 0};
  FitDepthRange(box, &cam);
  return cam;
}

StatusOr<Camera> ParseCamera(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x)) {
      return InvalidArgumentError("--camera: '" + item + "' is not a number");
    }
    v.push_back(x);
  }
  if (v.size() != 6 && v.size() != 9) {
    return InvalidArgumentError(
        "--camera: expected 6 or 9 comma-separated numbers "
        "(eye, target[, up]), got " +
        std::to_string(v.size()));
  }
  Camera cam;
  cam.eye = {v[0], v[1], v[2]};
  cam.target = {v[3], v[4], v[5]};
  if (v.size() == 9) cam.up = {v[6], v[7], v[8]};
  double dist = 0, up = 0;
  for (int i = 0; i < 3; ++i) {
    dist += (cam.eye[i] - cam.target[i]) * (cam.eye[i] - cam.target[i]);
    up += cam.up[i] * cam.up[i];
  }
  if (!(dist > 0)) return InvalidArgumentError("--camera: eye and target are the same point");
  if (!(up > 0)) return InvalidArgumentError("--camera: the up vector is zero");
  return cam;
}

Mat4 ViewMatrix(const Camera& cam) {
  using V = std::array<double, 3>;
  auto sub = [](const V& a, const V& b) { return V{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto cross = [](const V& a, const V& b) {
    return V{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto dot = [](const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto norm = [&](const V& a) {
    double n = std::sqrt(dot(a, a));
    return n > 0 ? V{a[0] / n, a[1] / n, a[2] / n} : V{0, 0, 0};
  };
  const V f = norm(sub(cam.target, cam.eye));
  V s = norm(cross(f, cam.up));
  if (dot(s, s) == 0) s = norm(cross(f, V{0, 0, 1}));  // up parallel to the view direction
  if (dot(s, s) == 0) s = {1, 0, 0};
  const V u = cross(s, f);
  Mat4 m = scene::IdentityMat4();
  m[0] = s[0], m[4] = s[1], m[8] = s[2];
  m[1] = u[0], m[5] = u[1], m[9] = u[2];
  m[2] = -f[0], m[6] = -f[1], m[10] = -f[2];
  m[12] = -dot(s, cam.eye);
  m[13] = -dot(u, cam.eye);
  m[14] = dot(f, cam.eye);
  return m;
}

Mat4 ProjectionMatrix(const Camera& cam, double aspect) {
  const double f = 1.0 / std::tan(cam.fov_y_degrees * kPi / 360);
  const double n = cam.znear, fa = cam.zfar;
  Mat4 m{};
  m[0] = f / (aspect > 0 ? aspect : 1);
  m[5] = f;
  m[10] = (fa + n) / (n - fa);
  m[11] = -1;
  m[14] = 2 * fa * n / (n - fa);
  return m;
}

}  // namespace p25::player
