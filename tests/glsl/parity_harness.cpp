#include "parity_harness.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace oss::parity {

std::unique_ptr<gles::EglContext> GlesTest::context_;

void GlesTest::SetUpTestSuite() {
  context_ = std::make_unique<gles::EglContext>();
  if (context_->ok()) std::printf("GL: %s\n", context_->renderer().c_str());
}

void GlesTest::TearDownTestSuite() { context_.reset(); }

void GlesTest::SetUp() {
  if (!context_->ok()) GTEST_SKIP() << "no headless OpenGL ES context: " << context_->error();
}

std::string point_vertex_shader(glsl::Target t) {
  const bool es1 = t == glsl::Target::gles100;
  const std::string in = es1 ? "attribute" : "in", out = es1 ? "varying" : "out";
  return std::string(es1 ? "#version 100\n" : "#version 300 es\n") + "precision highp float;\n" + in +
         " vec3 a_position;\n" + in + " vec3 a_normal;\n" + in + " vec3 a_tangent;\n" + in + " vec2 a_pixel;\n" + in +
         " float a_thickness;\n" + out + " vec3 v_position;\n" + out + " vec3 v_normal;\n" + out +
         " vec3 v_tangent;\n" + out + " vec2 v_uv;\n" + out + " float v_thickness;\n" +
         "uniform vec2 u_viewport;\n"
         "void main() {\n"
         "  v_position = a_position; v_normal = a_normal; v_tangent = a_tangent; v_uv = vec2(0.0);\n"
         "  v_thickness = a_thickness;\n"
         "  gl_Position = vec4((a_pixel + 0.5) / u_viewport * 2.0 - 1.0, 0.0, 1.0);\n"
         "  gl_PointSize = 1.0;\n"
         "}\n";
}

const std::vector<std::pair<GLuint, const char*>>& point_attributes() {
  static const std::vector<std::pair<GLuint, const char*>> kAttributes = {
      {0, "a_position"}, {1, "a_normal"}, {2, "a_tangent"}, {3, "a_pixel"}, {4, "a_thickness"}};
  return kAttributes;
}

GLuint use_point_program(const glsl::Options& o, const std::string& fragment) {
  const GLuint program = gles::link_program(point_vertex_shader(o.target), fragment, point_attributes());
  glUseProgram(program);
  glUniform2f(glGetUniformLocation(program, "u_viewport"), kWidth, kHeight);
  if (o.uniforms) set_material_uniforms(program, o);
  return program;
}

ShadingPoint Points::point(int i, const Vec3& camera) const {
  ShadingPoint s{at(P, i), at(N, i), at(T, i), Vec3(0.0), static_cast<double>(thickness[i])};
  s.V = camera - s.P;
  return s;
}

Points random_points(unsigned seed, float thickness_max) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  Points p;
  for (int i = 0; i < kWidth * kHeight; ++i) {
    float n[3] = {normal(gen), normal(gen), normal(gen)};
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; ++c) {
      p.P.push_back(uni(gen));
      p.N.push_back(n[c] / len);
      p.T.push_back(normal(gen));
    }
    p.pixel.push_back(static_cast<float>(i % kWidth));
    p.pixel.push_back(static_cast<float>(i / kWidth));
  }
  // Drawn after the geometry, so that the points do not depend on thickness_max.
  std::uniform_real_distribution<float> t01(0.0f, 1.0f);
  for (int i = 0; i < kWidth * kHeight; ++i)
    p.thickness.push_back(i % 16 == 15 ? -0.1f * thickness_max : thickness_max * t01(gen));
  return p;
}

PointBuffers::PointBuffers(const Points& p) {
  glGenBuffers(5, buffers_);
  const std::vector<float>* arrays[] = {&p.P, &p.N, &p.T, &p.pixel, &p.thickness};
  const GLint sizes[] = {3, 3, 3, 2, 1};
  for (GLuint a = 0; a < 5; ++a) gles::attribute_buffer(buffers_[a], a, sizes[a], *arrays[a]);
}

PointBuffers::~PointBuffers() {
  for (GLuint a = 0; a < 5; ++a) glDisableVertexAttribArray(a);
  glDeleteBuffers(5, buffers_);
}

void set_material_uniforms(GLuint program, const glsl::Options& o) {
  const glsl::Lighting lighting = o.lights > 0 ? glsl::Lighting::scene : glsl::Lighting::exact;
  for (const auto& in : glsl::shader_inputs(o.model, o.material, o.uniforms && o.isotropic, lighting)) {
    const GLint loc = glGetUniformLocation(program, glsl::input_identifier("", in.name).c_str());
    if (in.components == 1)
      glUniform1f(loc, static_cast<float>(in.value.x));
    else
      glUniform3f(loc, static_cast<float>(in.value.x), static_cast<float>(in.value.y), static_cast<float>(in.value.z));
  }
}

void set_key_light(GLuint program, glsl::LightType type, const float light[3], float distance) {
  if (type == glsl::LightType::point) {
    glUniform3fv(glGetUniformLocation(program, "oss_light_position"), 1, light);
  } else {
    glUniform3fv(glGetUniformLocation(program, "oss_light_direction"), 1, light);
    glUniform1f(glGetUniformLocation(program, "oss_light_distance"), distance);
  }
}

PointLight key_light(glsl::LightType type, const float light[3], const Vec3& color, double L, float distance,
                     const Vec3& P) {
  const Vec3 v(light[0], light[1], light[2]);
  if (type == glsl::LightType::point) return {v, color, L};
  return {P + static_cast<double>(distance) * glm::normalize(v), color, L};
}

void set_light_uniforms(GLuint program, const Scene& scene) {
  const auto n = static_cast<GLsizei>(scene.lights.size());
  std::vector<GLint> type;
  std::vector<float> position, direction, color, power, spot, shadow;
  for (std::size_t j = 0; j < scene.lights.size(); ++j) {
    const Light& l = scene.lights[j];
    type.push_back(l.type == LightType::point ? 0 : l.type == LightType::spot ? 1 : 2);
    for (int c = 0; c < 3; ++c) {
      position.push_back(static_cast<float>(l.position[c]));
      direction.push_back(static_cast<float>(l.direction[c]));
      color.push_back(static_cast<float>(l.color[c]));
    }
    power.push_back(static_cast<float>(l.power));
    // oss_light_spot: cos(size/2) on the CPU, and the blend.
    spot.push_back(static_cast<float>(std::cos(0.5 * l.spot_size)));
    spot.push_back(static_cast<float>(l.spot_blend));
    shadow.push_back(static_cast<float>(scene.shadow[j]));
  }
  auto loc = [&](const char* name) { return glGetUniformLocation(program, name); };
  glUniform1i(loc("oss_light_count"), scene.count);
  glUniform1iv(loc("oss_light_type"), n, type.data());
  glUniform3fv(loc("oss_light_position"), n, position.data());
  glUniform3fv(loc("oss_light_direction"), n, direction.data());
  glUniform3fv(loc("oss_light_color"), n, color.data());
  glUniform1fv(loc("oss_light_power"), n, power.data());
  glUniform2fv(loc("oss_light_spot"), n, spot.data());
  glUniform1fv(loc("oss_light_shadow"), n, shadow.data());
}

std::vector<float> draw_points(const gles::FloatTarget& target) {
  glClearColor(-1.0f, -1.0f, -1.0f, -1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDrawArrays(GL_POINTS, 0, kWidth * kHeight);
  return target.read();
}

CoreRadiance core_radiance(Model model, const Material& material) {
  return visit_model(model, material, [](auto m) -> CoreRadiance {
    return [m](const ShadingPoint& s, const PointLight& l) { return m.radiance(s, l); };
  });
}

CoreRadianceLit core_radiance_lit(Model model, const Material& material) {
  return visit_model(model, material, [](auto m) -> CoreRadianceLit {
    return [m](const ShadingPoint& s, const SceneLights& l) { return m.radiance_lit(s, l); };
  });
}

void Result::check(int i, const float* px, const Vec3& want, bool conditioned, const Tolerance& tol,
                   const std::function<std::string()>& where) {
  for (int ch = 0; ch < 3; ++ch) {
    const double got = px[ch];
    if (!std::isfinite(got) || got < 0.0) {
      ++non_finite;
      if (++failures == 1) first_failure = "non-finite or negative pixel " + std::to_string(i);
      continue;
    }
    if (!conditioned) continue;
    const double err = std::abs(got - want[ch]);
    const double rel = tol.absolute ? err : err / std::max(std::abs(want[ch]), 1e-3);
    char buf[200];
    if (rel > max_rel) {
      max_rel = rel;
      std::snprintf(buf, sizeof buf, "point %d channel %d: shader %.7g, core %.7g", i, ch, got, want[ch]);
      worst = buf + where();
    }
    const double limit = tol.absolute ? tol.abs : tol.rel * std::abs(want[ch]) + tol.abs;
    if (err > limit && ++failures == 1) {
      std::snprintf(buf, sizeof buf, "point %d channel %d: shader %.9g, core %.9g", i, ch, got, want[ch]);
      first_failure = buf;
    }
  }
  conditioned ? ++compared : ++finite_only;
}

void expect_mediump_reported(const Result& r, const std::string& what, int width) {
  std::printf("%-*s max rel error %.2e (mediump, reported; %s)\n", width, what.c_str(), r.max_rel, r.worst.c_str());
  EXPECT_EQ(r.non_finite, 0) << what << ": " << r.first_failure;
  EXPECT_LT(r.max_rel, 0.1) << what << ": " << r.worst;
}

}  // namespace oss::parity
