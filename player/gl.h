// The one place player/ sources get OpenGL declarations from: core 3.3 entry points resolved at
// link time through glvnd (GL_GLEXT_PROTOTYPES), no loader. Include before any GLFW header.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
