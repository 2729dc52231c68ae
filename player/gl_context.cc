#include "player/gl_context.h"

#include <cstdio>
#include <cstring>

#include "player/gl.h"
// GL first, then EGL and GLFW (render_capture.md §1: GLFW before GL_GLEXT_PROTOTYPES breaks).
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace p25::player {
namespace {

constexpr int kMaxSize = 16384;

std::string Hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04x", v);
  return b;
}

Status CheckSize(int w, int h) {
  if (w < 1 || h < 1) {
    return InvalidArgumentError("player: framebuffer size " + std::to_string(w) + "x" +
                                std::to_string(h) + " must be at least 1x1");
  }
  if (w > kMaxSize || h > kMaxSize) {
    return ResourceLimitError("player: framebuffer size " + std::to_string(w) + "x" +
                              std::to_string(h) + " exceeds " + std::to_string(kMaxSize));
  }
  return Status::Ok();
}

class EglContext : public GlContext {
 public:
  ~EglContext() override {
    if (display_ != EGL_NO_DISPLAY) {
      if (context_ != EGL_NO_CONTEXT) {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
        DestroyFramebuffer();
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display_, context_);
      }
      // The display is not terminated: eglGetPlatformDisplay hands every context the same one,
      // re-initialising it costs tens of milliseconds, and eglTerminate makes Mesa unload its
      // driver, after which LeakSanitizer cannot name (or suppress) the driver's own leaks.
    }
  }
  const char* kind() const override { return "EGL surfaceless"; }

  Status Init(int w, int h) {
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!get_platform_display || !client || !std::strstr(client, "EGL_MESA_platform_surfaceless")) {
      return UnsupportedError(
          "EGL: the Mesa surfaceless platform (EGL_MESA_platform_surfaceless) is not available; "
          "install libegl-mesa0 and libgl1-mesa-dri");
    }
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) {
      return UnsupportedError("EGL: no display on the surfaceless platform (" + Hex(eglGetError()) +
                              ")");
    }
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) {  // a no-op when it is initialised already
      EGLint e = eglGetError();
      display_ = EGL_NO_DISPLAY;
      return UnsupportedError("EGL: eglInitialize failed (" + Hex(e) +
                              ") on the surfaceless platform");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      return UnsupportedError("EGL: desktop OpenGL is not supported (" + Hex(eglGetError()) + ")");
    }
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                     EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    if (!eglChooseConfig(display_, config_attribs, &config, 1, &n) || n < 1) {
      config = nullptr;  // EGL_KHR_no_config_context (Mesa has it)
    }
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                  3,
                                  EGL_CONTEXT_MINOR_VERSION,
                                  3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, ctx_attribs);
    if (context_ == EGL_NO_CONTEXT) {
      return UnsupportedError("EGL: no OpenGL 3.3 core context (" + Hex(eglGetError()) + ")");
    }
    MakeCurrent();
    return CreateFramebuffer(w, h);
  }

 private:
  void MakeCurrent() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
  }
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

bool g_glfw_initialized = false;
std::string g_glfw_error;
void OnGlfwError(int code, const char* text) {
  g_glfw_error = Hex(static_cast<unsigned>(code)) + " " + (text ? text : "");
}

}  // namespace

GlContext::~GlContext() = default;

std::string GlContext::RendererString() const {
  const GLubyte* r = glGetString(GL_RENDERER);
  const GLubyte* v = glGetString(GL_VERSION);
  return std::string(r ? reinterpret_cast<const char*>(r) : "?") + " / " +
         (v ? reinterpret_cast<const char*>(v) : "?");
}

Status GlContext::CreateFramebuffer(int w, int h) {
  P25_RETURN_IF_ERROR(CheckSize(w, h));
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &color_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_rb_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb_);
  glGenRenderbuffers(1, &depth_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (st != GL_FRAMEBUFFER_COMPLETE) {
    DestroyFramebuffer();
    return UnsupportedError("GL: framebuffer " + std::to_string(w) + "x" + std::to_string(h) +
                            " incomplete (" + Hex(st) + ")");
  }
  width_ = w;
  height_ = h;
  return Status::Ok();
}

void GlContext::DestroyFramebuffer() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (color_rb_) glDeleteRenderbuffers(1, &color_rb_);
  if (depth_rb_) glDeleteRenderbuffers(1, &depth_rb_);
  fbo_ = color_rb_ = depth_rb_ = 0;
}

Status GlContext::Resize(int w, int h) {
  P25_RETURN_IF_ERROR(CheckSize(w, h));
  if (w == width_ && h == height_) return Status::Ok();
  MakeCurrent();
  DestroyFramebuffer();
  return CreateFramebuffer(w, h);
}

void GlContext::BeginFrame() {
  MakeCurrent();
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

void GlContext::Clear(float r, float g, float b, float a) {
  glClearColor(r, g, b, a);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

Image GlContext::ReadPixels() const {
  Image img;
  img.width = width_;
  img.height = height_;
  const size_t row = static_cast<size_t>(width_) * 4;
  std::vector<uint8_t> gl_rows(row * static_cast<size_t>(height_));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, gl_rows.data());
  img.rgba.resize(gl_rows.size());
  for (int y = 0; y < height_; ++y) {  // GL's first row is the bottom one
    std::memcpy(img.rgba.data() + static_cast<size_t>(y) * row,
                gl_rows.data() + static_cast<size_t>(height_ - 1 - y) * row, row);
  }
  return img;
}

StatusOr<std::unique_ptr<GlContext>> CreateHeadlessContext(int width, int height) {
  P25_RETURN_IF_ERROR(CheckSize(width, height));
  std::unique_ptr<EglContext> c(new EglContext());
  P25_RETURN_IF_ERROR(c->Init(width, height));
  return std::unique_ptr<GlContext>(std::move(c));
}

WindowContext::~WindowContext() {
  if (window_) {
    MakeCurrent();
    DestroyFramebuffer();
    glfwDestroyWindow(static_cast<GLFWwindow*>(window_));
    // GLFW stays initialised for the process (see CreateWindowContext).
  }
}

void WindowContext::MakeCurrent() { glfwMakeContextCurrent(static_cast<GLFWwindow*>(window_)); }

void WindowContext::Present() {
  GLFWwindow* w = static_cast<GLFWwindow*>(window_);
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(w, &fw, &fh);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glViewport(0, 0, fw, fh);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, fw, fh, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glfwSwapBuffers(w);
}

StatusOr<std::unique_ptr<WindowContext>> CreateWindowContext(int width, int height,
                                                             const std::string& title,
                                                             bool visible) {
  P25_RETURN_IF_ERROR(CheckSize(width, height));
  glfwSetErrorCallback(OnGlfwError);
  // Initialised once and never terminated: glfwTerminate closes the X display, which unloads
  // the GLX driver, after which LeakSanitizer can no longer attribute (or suppress) what the
  // driver keeps; the process exit releases it all.
  if (!g_glfw_initialized) {
    g_glfw_error.clear();
    if (!glfwInit()) {
      return UnsupportedError("GLFW: cannot initialise (" + g_glfw_error +
                              "); use --output FRAME.png for headless rendering");
    }
    g_glfw_initialized = true;
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* w = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w) {
    return UnsupportedError("GLFW: cannot open a window with an OpenGL 3.3 core context (" +
                            g_glfw_error + ")");
  }
  std::unique_ptr<WindowContext> c(new WindowContext());
  c->window_ = w;
  glfwMakeContextCurrent(w);
  glfwSwapInterval(1);
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(w, &fw, &fh);
  P25_RETURN_IF_ERROR(c->CreateFramebuffer(fw > 0 ? fw : width, fh > 0 ? fh : height));
  return c;
}

}  // namespace p25::player
