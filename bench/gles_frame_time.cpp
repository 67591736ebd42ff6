// Frame time of each model's generated gles300 forward pass (its own vertex
// and fragment shaders) drawing a 102,400-triangle sphere that fills a
// 1920x1080 frame, on a surfaceless EGL context (llvmpipe here). Prints the
// median of the timed frames per model and the ratio to the BRDF model.
// Rounds interleave the models so that machine noise hits them alike.
//   oss_gles_frame_time [frames_per_round] [rounds]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <vector>

#include "egl_context.h"
#include "oss/glsl.h"
#include "oss/models.h"

namespace {

using namespace oss;

struct Mesh {
  std::vector<float> position, normal, tangent, uv;
  std::vector<unsigned> index;
};

// A UV sphere of radius 1: rings x segments quads, two triangles each.
Mesh uv_sphere(int rings, int segments) {
  Mesh m;
  for (int i = 0; i <= rings; ++i) {
    const double theta = kPi * i / rings;
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      const double x = std::sin(theta) * std::cos(phi), y = std::sin(theta) * std::sin(phi), z = std::cos(theta);
      for (double v : {x, y, z}) {
        m.position.push_back(static_cast<float>(v));
        m.normal.push_back(static_cast<float>(v));
      }
      for (double v : {-std::sin(phi), std::cos(phi), 0.0, 1.0}) m.tangent.push_back(static_cast<float>(v));
      m.uv.push_back(static_cast<float>(j) / static_cast<float>(segments));
      m.uv.push_back(static_cast<float>(i) / static_cast<float>(rings));
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const unsigned a = static_cast<unsigned>(i * (segments + 1) + j), b = a + static_cast<unsigned>(segments + 1);
      for (unsigned v : {a, b, a + 1, a + 1, b, b + 1}) m.index.push_back(v);
    }
  return m;
}

// Column-major perspective * look-at from (0, -2.2, 0) toward the origin, z up.
std::vector<float> view_projection(double aspect) {
  const double f = 1.0 / std::tan(0.5 * 0.72), n = 0.1, far = 10.0;
  // View: camera at (0,-3,0) looking along +y, up +z: x_v = x, y_v = z, z_v = -(y + 2.2).
  const double view[16] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, -2.2, 1};
  const double proj[16] = {
      f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + n) / (n - far), -1, 0, 0, 2 * far * n / (n - far), 0};
  std::vector<float> out(16);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += proj[k * 4 + r] * view[c * 4 + k];
      out[static_cast<std::size_t>(c * 4 + r)] = static_cast<float>(s);
    }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 2;
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 5;
  if (frames < 1 || rounds < 1) {
    std::fprintf(stderr, "usage: oss_gles_frame_time [frames_per_round >= 1] [rounds >= 1]\n");
    return 2;
  }
  gles::EglContext context;
  if (!context.ok()) {
    std::fprintf(stderr, "oss_gles_frame_time: %s\n", context.error().c_str());
    return 1;
  }
  const int width = 1920, height = 1080;
  const Mesh mesh = uv_sphere(160, 320);
  std::printf("GL: %s\nmesh: %zu triangles, %dx%d, gles300 baked, skin1\n", context.renderer().c_str(),
              mesh.index.size() / 3, width, height);

  GLuint fbo, color, depth;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenRenderbuffers(1, &color);
  glBindRenderbuffer(GL_RENDERBUFFER, color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glGenRenderbuffers(1, &depth);
  glBindRenderbuffer(GL_RENDERBUFFER, depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);

  GLuint buffers[5];
  glGenBuffers(5, buffers);
  const std::vector<float>* attribs[] = {&mesh.position, &mesh.normal, &mesh.tangent, &mesh.uv};
  const int sizes[] = {3, 3, 4, 2};
  for (GLuint a = 0; a < 4; ++a) gles::attribute_buffer(buffers[a], a, sizes[a], *attribs[a]);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[4]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.index.size() * sizeof(unsigned)),
               mesh.index.data(), GL_STATIC_DRAW);

  const auto& models = kModels;  // every model of the registry (oss/models.h)
  constexpr int kCount = static_cast<int>(std::size(kModels));
  GLuint programs[kCount];
  const std::vector<float> vp = view_projection(static_cast<double>(width) / height);
  const float identity4[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const float identity3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int m = 0; m < kCount; ++m) {
    glsl::Options o;
    o.model = models[m];
    o.target = glsl::Target::gles300;
    o.material = make_material("skin1");
    const glsl::Shader s = glsl::generate(o);
    programs[m] =
        gles::link_program(s.vertex, s.fragment, {{0, "a_position"}, {1, "a_normal"}, {2, "a_tangent"}, {3, "a_uv"}});
    glUseProgram(programs[m]);
    glUniformMatrix4fv(glGetUniformLocation(programs[m], "oss_model"), 1, GL_FALSE, identity4);
    glUniformMatrix4fv(glGetUniformLocation(programs[m], "oss_view_projection"), 1, GL_FALSE, vp.data());
    glUniformMatrix3fv(glGetUniformLocation(programs[m], "oss_normal_matrix"), 1, GL_FALSE, identity3);
    glUniform3f(glGetUniformLocation(programs[m], "oss_camera_position"), 0.0f, -2.2f, 0.0f);
    glUniform3f(glGetUniformLocation(programs[m], "oss_light_position"), 1.5f, -2.0f, 1.5f);
    glUniform3f(glGetUniformLocation(programs[m], "oss_light_color"), 1.0f, 1.0f, 1.0f);
    glUniform1f(glGetUniformLocation(programs[m], "oss_light_L"), 1.0f);
  }

  auto draw = [&](int m) {
    glUseProgram(programs[m]);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.index.size()), GL_UNSIGNED_INT, nullptr);
    glFinish();
  };
  for (int m = 0; m < kCount; ++m) draw(m);  // warm-up: shader compile and first-use costs

  // Coverage check: the sphere fills most of the frame.
  std::vector<unsigned char> px(static_cast<std::size_t>(width) * height * 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  long covered = 0;
  for (std::size_t i = 3; i < px.size(); i += 4) covered += px[i] == 255;
  glClearColor(0, 0, 0, 0);

  std::vector<double> times[kCount];
  for (int r = 0; r < rounds; ++r)
    for (int m = 0; m < kCount; ++m)
      for (int f = 0; f < frames; ++f) {
        const auto t0 = std::chrono::steady_clock::now();
        draw(m);
        times[m].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
  std::printf("pixels covered: %.0f%%; %d timed frames per model (%d rounds x %d)\n",
              100.0 * static_cast<double>(covered) / (static_cast<double>(width) * height), rounds * frames, rounds,
              frames);
  double median[kCount];
  for (int m = 0; m < kCount; ++m) {
    std::sort(times[m].begin(), times[m].end());
    median[m] = times[m][times[m].size() / 2];
  }
  std::printf("%-8s %10s %10s %10s %12s\n", "model", "median ms", "min ms", "max ms", "ratio/brdf");
  for (int m = 0; m < kCount; ++m)
    std::printf("%-8s %10.1f %10.1f %10.1f %11.2fx\n", std::string(model_name(models[m])).c_str(), median[m],
                times[m].front(), times[m].back(), median[m] / median[0]);
  return 0;
}
