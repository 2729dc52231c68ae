// p25 player: where frames are drawn. An OpenGL 3.3 core context with an offscreen framebuffer
// (RGBA8 colour + 24-bit depth renderbuffers) that every frame is rendered into and read back
// from with glReadPixels, so a PNG is byte-identical whichever context made it
// (../shared/specs/render_capture.md §1: llvmpipe FBO renders match across EGL and GLX).
//
// Two implementations:
//  * headless: EGL on the Mesa surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA), no surface,
//    no X server; for tests, p25play --output and machines without a display;
//  * window: a GLFW 3.3 window (X11/GLX), hidden or visible; the FBO is blitted to the window
//    after each frame.
// Contexts are not thread-safe: create, use and destroy one on a single thread. Creating one
// never aborts: a missing driver, display or extension is a kUnsupported Status whose message
// says what failed ("EGL: eglInitialize failed (0x3001) on the surfaceless platform").
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/status.h"

namespace p25::player {

// An RGBA8 image, rows top to bottom (PNG order).
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4
};

class GlContext {
 public:
  virtual ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Size of the offscreen framebuffer in pixels.
  int width() const { return width_; }
  int height() const { return height_; }
  // "EGL surfaceless" or "GLFW window".
  virtual const char* kind() const = 0;
  // GL_RENDERER and GL_VERSION of the current context ("llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string RendererString() const;

  // Makes the context current and binds the offscreen framebuffer with the viewport set to it.
  virtual void BeginFrame();
  // Clears colour (to r, g, b, a) and depth of the offscreen framebuffer (after BeginFrame).
  void Clear(float r, float g, float b, float a);
  // Reads the framebuffer back (flipped to top-first rows).
  Image ReadPixels() const;
  // Re-creates the framebuffer at a new size (both >= 1). kResourceLimit past 16384.
  Status Resize(int width, int height);

 protected:
  GlContext() = default;
  // Creates the framebuffer; the context must be current. kUnsupported if it is incomplete.
  Status CreateFramebuffer(int width, int height);
  void DestroyFramebuffer();
  virtual void MakeCurrent() = 0;

  int width_ = 0, height_ = 0;
  unsigned fbo_ = 0, color_rb_ = 0, depth_rb_ = 0;
};

// Headless context (EGL surfaceless + FBO) of `width` x `height` pixels (1..16384).
StatusOr<std::unique_ptr<GlContext>> CreateHeadlessContext(int width, int height);

// A GLFW window with its own FBO of the window's framebuffer size.
class WindowContext : public GlContext {
 public:
  ~WindowContext() override;
  const char* kind() const override { return "GLFW window"; }
  // Copies the FBO to the window and swaps buffers.
  void Present();
  // The GLFWwindow* (opaque here so that GLFW stays inside player/*.cc).
  void* native() const { return window_; }

 private:
  friend StatusOr<std::unique_ptr<WindowContext>> CreateWindowContext(int, int, const std::string&,
                                                                      bool);
  WindowContext() = default;
  void MakeCurrent() override;
  void* window_ = nullptr;
};

// Opens a GLFW window (visible or hidden) with a 3.3 core context. Needs an X display: without
// DISPLAY it is a kUnsupported error quoting GLFW's message.
StatusOr<std::unique_ptr<WindowContext>> CreateWindowContext(int width, int height,
                                                             const std::string& title,
                                                             bool visible);

}  // namespace p25::player
