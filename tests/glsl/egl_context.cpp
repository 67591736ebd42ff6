#include "egl_context.h"

#include <EGL/eglext.h>

#include <stdexcept>

namespace oss::gles {

EglContext::EglContext() {
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) {
    error_ = "EGL has no eglGetPlatformDisplayEXT";
    return;
  }
  display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, &major, &minor)) {
    error_ = "no surfaceless EGL display (Mesa's EGL_MESA_platform_surfaceless)";
    return;
  }
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                   EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(display_, config_attribs, &config, 1, &count) || count == 0) {
    error_ = "no EGL config with OpenGL ES 3";
    return;
  }
  eglBindAPI(EGL_OPENGL_ES_API);
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_NONE};
  context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attribs);
  if (context_ == EGL_NO_CONTEXT || !eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    error_ = "cannot create an OpenGL ES 3 context";
    return;
  }
  ok_ = true;
}

EglContext::~EglContext() {
  if (display_ != EGL_NO_DISPLAY) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
}

std::string EglContext::renderer() const {
  return std::string(reinterpret_cast<const char*>(glGetString(GL_RENDERER))) + ", " +
         reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

namespace {

// Where `object`'s `status` (a shader's GL_COMPILE_STATUS, a program's
// GL_LINK_STATUS) is false, deletes it and throws std::runtime_error with
// `what` and its info log.
template <class GetStatus, class GetLog, class Delete>
void throw_unless(GLuint object, GLenum status, GetStatus get_status, GetLog get_log, Delete destroy,
                  const std::string& what) {
  GLint ok = 0;
  get_status(object, status, &ok);
  if (ok) return;
  char log[4096];
  get_log(object, sizeof log, nullptr, log);
  destroy(object);
  throw std::runtime_error(what + log);
}

GLuint compile(GLenum stage, const std::string& source) {
  const GLuint s = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  throw_unless(s, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog, glDeleteShader,
               std::string(stage == GL_VERTEX_SHADER ? "vertex" : "fragment") + " shader does not compile: ");
  return s;
}

}  // namespace

GLuint link_program(const std::string& vertex, const std::string& fragment,
                    const std::vector<std::pair<GLuint, const char*>>& attributes) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment);
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  for (const auto& [index, name] : attributes) glBindAttribLocation(p, index, name);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  throw_unless(p, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog, glDeleteProgram, "program does not link: ");
  return p;
}

void attribute_buffer(GLuint buffer, GLuint index, GLint size, const std::vector<float>& data) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(index);
  glVertexAttribPointer(index, size, GL_FLOAT, GL_FALSE, 0, nullptr);
}

FloatTarget::FloatTarget(int width, int height) : width_(width), height_(height) {
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, width, height);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("RGBA32F framebuffer incomplete (EXT_color_buffer_float missing?)");
  glViewport(0, 0, width, height);
}

FloatTarget::~FloatTarget() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &depth_);
  glDeleteTextures(1, &texture_);
}

std::vector<float> FloatTarget::read() const {
  std::vector<float> px(static_cast<std::size_t>(width_) * height_ * 4);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, px.data());
  return px;
}

}  // namespace oss::gles
