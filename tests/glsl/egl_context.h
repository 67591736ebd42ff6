// A headless OpenGL ES 3 context on Mesa through surfaceless EGL
// (EGL_MESA_platform_surfaceless: no X server, no window), and small GL
// helpers shared by the execution tests and the frame-time benchmark.
#pragma once

#include <EGL/egl.h>
#include <GLES3/gl3.h>

#include <string>
#include <vector>

namespace oss::gles {

class EglContext {
 public:
  // Creates and makes current an ES 3 context; on failure, ok() is false and
  // error() says why.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  std::string renderer() const;  // GL_RENDERER and GL_VERSION

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  bool ok_ = false;
  std::string error_;
};

// Compiles and links a program; throws std::runtime_error with the info log.
GLuint link_program(const std::string& vertex, const std::string& fragment,
                    const std::vector<std::pair<GLuint, const char*>>& attributes);

// Fills `buffer` with `data` (GL_STATIC_DRAW) and enables vertex attribute
// `index` reading it, `size` floats a vertex.
void attribute_buffer(GLuint buffer, GLuint index, GLint size, const std::vector<float>& data);

// An RGBA32F render target of width x height, bound as the draw framebuffer.
class FloatTarget {
 public:
  FloatTarget(int width, int height);
  ~FloatTarget();
  FloatTarget(const FloatTarget&) = delete;
  FloatTarget& operator=(const FloatTarget&) = delete;
  std::vector<float> read() const;  // width * height * 4 floats, row 0 at the bottom
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  GLuint fbo_ = 0, texture_ = 0, depth_ = 0;
};

}  // namespace oss::gles
