# player/: scene rebuild from streams, GL renderer, headless (EGL surfaceless) and window (GLFW)
# output. GL, EGL, GLFW, GLM and stb stay inside this folder (STYLE.md §1). Every dependency is
# looked up first; when one is missing the player (and p25play, and its tests) are skipped with a
# message naming it, and the rest of p25 builds as usual.
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL COMPONENTS OpenGL EGL QUIET)
find_package(glfw3 3.3 QUIET)
find_package(glm QUIET)
find_path(P25_STB_INCLUDE_DIR stb/stb_image.h)
find_library(P25_STB_LIBRARY stb)

set(missing "")
if(NOT TARGET OpenGL::OpenGL)
  list(APPEND missing "OpenGL (libopengl-dev)")
endif()
if(NOT TARGET OpenGL::EGL)
  list(APPEND missing "EGL (libegl-dev)")
endif()
if(NOT TARGET glfw)
  list(APPEND missing "GLFW 3.3 (libglfw3-dev)")
endif()
if(NOT glm_FOUND)
  list(APPEND missing "GLM (libglm-dev)")
endif()
if(NOT P25_STB_INCLUDE_DIR OR NOT P25_STB_LIBRARY)
  list(APPEND missing "stb (libstb-dev)")
endif()
if(missing)
  string(REPLACE ";" ", " missing "${missing}")
  message(STATUS "p25: player/ skipped: missing ${missing} (scripts/setup.sh installs them)")
  return()
endif()
message(STATUS "p25: player/ enabled (EGL headless + GLFW ${glfw3_VERSION} window)")

# The GL-free part (pose evaluation, scene flattening, camera) is its own library so that tests
# and tools that only need the maths link no GL at all.
p25_library(p25_player_core
  SOURCES pose.cc render_scene.cc camera.cc
  DEPS p25_scene p25_base)
target_link_libraries(p25_player_core PRIVATE glm::glm)

p25_library(p25_player
  SOURCES gl_context.cc renderer.cc image_io.cc load_scene.cc viewer.cc
  DEPS p25_player_core p25_part25 p25_parsers p25_scene p25_base
  PRIVATE_DEPS OpenGL::OpenGL OpenGL::EGL glfw glm::glm ${P25_STB_LIBRARY})
target_include_directories(p25_player SYSTEM PRIVATE ${P25_STB_INCLUDE_DIR})
