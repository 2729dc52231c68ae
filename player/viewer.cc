#include "player/viewer.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "player/gl.h"
#include "player/image_io.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace p25::player {
namespace {

constexpr double kPi = 3.14159265358979323846;
using V3 = std::array<double, 3>;

V3 Sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 Add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 Mul(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double Len(const V3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
V3 Cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 Norm(const V3& a) {
  double n = Len(a);
  return n > 0 ? Mul(a, 1 / n) : V3{0, 0, 1};
}

struct State {
  const ViewerInput* in = nullptr;
  Camera cam;
  bool playing = false;
  double time = 0;
  double last_x = 0, last_y = 0;
  int drag = -1;  // mouse button held
  bool frame_request = false, shot_request = false;
  int shots = 0;
  Box box;  // scene bounds for the depth range, updated by F
};

// Rotates the eye around the target: yaw about the up axis, pitch about the camera's right axis.
void Orbit(Camera* c, double yaw, double pitch) {
  V3 off = Sub(c->eye, c->target);
  const V3 up = Norm(c->up);
  auto rotate = [](const V3& v, const V3& axis, double a) {
    const double co = std::cos(a), si = std::sin(a);
    const double d = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
    const V3 cr = Cross(axis, v);
    return V3{v[0] * co + cr[0] * si + axis[0] * d * (1 - co),
              v[1] * co + cr[1] * si + axis[1] * d * (1 - co),
              v[2] * co + cr[2] * si + axis[2] * d * (1 - co)};
  };
  off = rotate(off, up, yaw);
  const V3 right = Norm(Cross(up, off));
  const V3 next = rotate(off, right, pitch);
  // Keep away from the poles so the view never flips.
  const double cosang = (next[0] * up[0] + next[1] * up[1] + next[2] * up[2]) / Len(next);
  if (std::fabs(cosang) < 0.995) off = next;
  c->eye = Add(c->target, off);
}

void Pan(Camera* c, double dx, double dy, double height) {
  const V3 f = Sub(c->target, c->eye);
  const double dist = Len(f);
  const V3 right = Norm(Cross(f, c->up));
  const V3 up = Norm(Cross(right, f));
  const double scale = 2 * dist * std::tan(c->fov_y_degrees * kPi / 360) / std::max(height, 1.0);
  const V3 move = Add(Mul(right, -dx * scale), Mul(up, dy * scale));
  c->eye = Add(c->eye, move);
  c->target = Add(c->target, move);
}

void Zoom(Camera* c, double steps) {
  const V3 off = Sub(c->eye, c->target);
  c->eye = Add(c->target, Mul(off, std::pow(0.9, steps)));
}

double Step(const State& s, double t, int frames) {
  const double fps = s.in->fps > 0 ? s.in->fps : 30;
  double n = std::round((t - s.in->range.start) * fps) + frames;
  const double last = std::floor((s.in->range.end - s.in->range.start) * fps + 1e-6);
  if (n < 0) n = last;
  if (n > last) n = 0;
  return s.in->range.start + n / fps;
}

State* Get(GLFWwindow* w) { return static_cast<State*>(glfwGetWindowUserPointer(w)); }

void OnKey(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  State* s = Get(w);
  switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q:
      glfwSetWindowShouldClose(w, GLFW_TRUE);
      break;
    case GLFW_KEY_R:
      s->cam = s->in->home;
      break;
    case GLFW_KEY_F:
      s->frame_request = true;
      break;
    case GLFW_KEY_SPACE:
      s->playing = !s->playing;
      break;
    case GLFW_KEY_RIGHT:
      s->playing = false, s->time = Step(*s, s->time, 1);
      break;
    case GLFW_KEY_LEFT:
      s->playing = false, s->time = Step(*s, s->time, -1);
      break;
    case GLFW_KEY_S:
      s->shot_request = true;
      break;
    default:
      break;
  }
}

void OnButton(GLFWwindow* w, int button, int action, int) {
  State* s = Get(w);
  if (action == GLFW_PRESS) {
    s->drag = button;
    glfwGetCursorPos(w, &s->last_x, &s->last_y);
  } else if (button == s->drag) {
    s->drag = -1;
  }
}

void OnCursor(GLFWwindow* w, double x, double y) {
  State* s = Get(w);
  const double dx = x - s->last_x, dy = y - s->last_y;
  s->last_x = x;
  s->last_y = y;
  if (s->drag == GLFW_MOUSE_BUTTON_LEFT) {
    Orbit(&s->cam, -dx * 0.01, -dy * 0.01);
  } else if (s->drag == GLFW_MOUSE_BUTTON_RIGHT || s->drag == GLFW_MOUSE_BUTTON_MIDDLE) {
    int h = 1;
    glfwGetWindowSize(w, nullptr, &h);
    Pan(&s->cam, dx, dy, h);
  }
}

void OnScroll(GLFWwindow* w, double, double dy) { Zoom(&Get(w)->cam, dy); }

}  // namespace

Status RunViewer(WindowContext* window, const ViewerInput& in, std::ostream& out) {
  GLFWwindow* w = static_cast<GLFWwindow*>(window->native());
  State s;
  s.in = &in;
  s.cam = in.home;
  s.time = in.start_time;
  s.playing = in.range.end > in.range.start;
  {
    P25_ASSIGN_OR_RETURN(Pose first, EvaluatePose(*in.scene, s.time, in.pose));
    s.box = SceneBounds(*in.scene, *in.render_scene, first);
  }
  glfwSetWindowUserPointer(w, &s);
  glfwSetKeyCallback(w, OnKey);
  glfwSetMouseButtonCallback(w, OnButton);
  glfwSetCursorPosCallback(w, OnCursor);
  glfwSetScrollCallback(w, OnScroll);
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now(), stats_at = last;
  int frames = 0, total = 0;
  while (!glfwWindowShouldClose(w)) {
    glfwPollEvents();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(w, &fw, &fh);
    if (fw > 0 && fh > 0) P25_RETURN_IF_ERROR(window->Resize(fw, fh));
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (s.playing && in.range.end > in.range.start) {
      s.time += dt;
      if (s.time > in.range.end) s.time = in.range.start;  // loop
    }
    P25_ASSIGN_OR_RETURN(Pose pose, EvaluatePose(*in.scene, s.time, in.pose));
    if (s.frame_request) {
      s.box = SceneBounds(*in.scene, *in.render_scene, pose);
      Camera framed = FrameBox(s.box, double(window->width()) / window->height());
      const V3 dir = Norm(Sub(s.cam.eye, s.cam.target));
      const double dist = Len(Sub(framed.eye, framed.target));
      s.cam.target = framed.target;
      s.cam.eye = Add(framed.target, Mul(dir, dist));
      s.frame_request = false;
    }
    Camera cam = s.cam;
    FitDepthRange(s.box, &cam);  // everything between the planes however far the user zoomed
    window->BeginFrame();
    in.renderer->Draw(*in.scene, *in.render_scene, pose, cam, window->width(), window->height(),
                      RenderOptions());
    if (s.shot_request) {
      char name[64];
      std::snprintf(name, sizeof name, "p25play_shot_%04d.png", s.shots++);
      Status st = WritePng(window->ReadPixels(), name);
      out << (st.ok() ? std::string("screenshot ") + name : st.ToString()) << "\n";
      s.shot_request = false;
    }
    window->Present();
    ++frames;
    ++total;
    const double since = std::chrono::duration<double>(now - stats_at).count();
    if (since >= 1.0) {
      char line[256];
      std::snprintf(line, sizeof line, "fps %.1f | %zu triangles | t %.3f s | %s", frames / since,
                    in.render_scene->triangle_count, s.time, in.decode_stats.c_str());
      out << line << std::endl;
      frames = 0;
      stats_at = now;
    }
    if (in.exit_after_frames > 0 && total >= in.exit_after_frames) break;
  }
  glfwSetWindowUserPointer(w, nullptr);
  return Status::Ok();
}

}  // namespace p25::player
