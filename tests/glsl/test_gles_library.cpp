// Execution parity of a shader library (generate_library, oss-glsl
// --library): the twelve mixed materials of library12.txt in ONE generated
// fragment shader, run on Mesa (surfaceless EGL, llvmpipe) material by
// material (the oss_material uniform), each compared with the core on 4096
// known shading points: the exact mode with a point light (4 light
// positions) and a directional light, and the scene-lit mode (4 lights), for
// gles300 and gles100. Tolerance: the single-material tests' 1e-4 relative
// plus 1e-7 absolute; points with a cosine below 0.02 are checked for
// finiteness only (as there).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "egl_context.h"
#include "library.h"
#include "library_file.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "parity_harness.h"

namespace oss {
namespace {

using parity::kHeight;
using parity::kWidth;

constexpr double kRelTol = 1e-4, kAbsTol = 1e-7, kMinCos = 0.02;

std::vector<glsl::Options> twelve(const glsl::Options& shared) {
  return glsl::read_library_file(OSS_LIBRARY12, shared);
}

void set_uniforms(GLuint program, const glsl::Options& o, const std::string& id) {
  const glsl::Lighting lighting = o.lights > 0 ? glsl::Lighting::scene : glsl::Lighting::exact;
  for (const auto& in : glsl::shader_inputs(o.model, o.material, o.uniforms && o.isotropic, lighting)) {
    const GLint loc = glGetUniformLocation(program, glsl::input_identifier(id, in.name).c_str());
    if (loc < 0) continue;  // an input the mode does not read (the lit dipole's alpha'): optimised out
    if (in.components == 1)
      glUniform1f(loc, static_cast<float>(in.value.x));
    else
      glUniform3f(loc, static_cast<float>(in.value.x), static_cast<float>(in.value.y), static_cast<float>(in.value.z));
  }
}

struct Tally {
  double max_rel = 0.0;
  long compared = 0, failures = 0;
  std::string first_failure;
  void add(const std::vector<float>& px, int i, const Vec3& want, bool conditioned) {
    for (int ch = 0; ch < 3; ++ch) {
      const double got = px[4 * i + ch];
      if (!std::isfinite(got) || got < 0.0) {
        if (++failures == 1) first_failure = "non-finite or negative pixel " + std::to_string(i);
        continue;
      }
      if (!conditioned) continue;
      const double err = std::abs(got - want[ch]);
      max_rel = std::max(max_rel, err / std::max(std::abs(want[ch]), 1e-3));
      if (err > kRelTol * std::abs(want[ch]) + kAbsTol && ++failures == 1) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "point %d channel %d: shader %.9g, core %.9g", i, ch, got, want[ch]);
        first_failure = buf;
      }
    }
    if (conditioned) ++compared;
  }
};

class GlesLibrary : public parity::GlesTest {};

// Links the library, sets its uniform materials' inputs, and calls
// shade(material index, program) per material.
void run_library(const glsl::Options& shared,
                 const std::function<Tally(std::size_t, GLuint, const glsl::Options&)>& shade) {
  const std::vector<glsl::Options> mats = twelve(shared);
  ASSERT_EQ(mats.size(), 12u);
  const glsl::Library lib = glsl::generate_library(mats);
  const GLuint program =
      gles::link_program(parity::point_vertex_shader(shared.target), lib.fragment, parity::point_attributes());
  glUseProgram(program);
  glUniform2f(glGetUniformLocation(program, "u_viewport"), kWidth, kHeight);
  for (std::size_t i = 0; i < mats.size(); ++i)
    if (mats[i].uniforms) set_uniforms(program, mats[i], lib.materials[i].identifier);
  for (std::size_t i = 0; i < mats.size(); ++i) {
    glUniform1i(glGetUniformLocation(program, "oss_material"), static_cast<GLint>(i));
    const Tally t = shade(i, program, mats[i]);
    std::printf("%-8s %-12s %-40s max rel error %.2e over %ld points\n",
                std::string(glsl::target_name(shared.target)).c_str(),
                shared.lights > 0 ? "scene-lit" : std::string(glsl::light_name(shared.light)).c_str(),
                lib.materials[i].node_function.c_str(), t.max_rel, t.compared);
    EXPECT_EQ(t.failures, 0) << lib.materials[i].node_function << ": " << t.first_failure;
    EXPECT_GT(t.compared, 2000) << lib.materials[i].node_function;
  }
  glDeleteProgram(program);
}

TEST_F(GlesLibrary, TwelveMaterialsInOneShaderMatchTheCoreExactMode) {
  const float lights[][3] = {{0.5f, 1.5f, 2.0f}, {0.0f, -1.0f, -2.0f}, {0.2f, 0.1f, 0.3f}, {6.0f, 5.0f, 8.0f}};
  const float distance = 1.7f, L = 2.0f, color[3] = {1.0f, 0.9f, 0.8f};
  const Vec3 camera(0.3, 0.5, 4.0);
  const parity::Points pts = parity::random_points(11, 0.5f);
  const parity::PointBuffers buffers(pts);
  gles::FloatTarget target(kWidth, kHeight);
  for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100})
    for (glsl::LightType type : {glsl::LightType::point, glsl::LightType::directional}) {
      glsl::Options shared;
      shared.target = t;
      shared.light = type;
      run_library(shared, [&](std::size_t, GLuint program, const glsl::Options& o) {
        glUniform3f(glGetUniformLocation(program, "oss_camera_position"), 0.3f, 0.5f, 4.0f);
        glUniform3fv(glGetUniformLocation(program, "oss_light_color"), 1, color);
        glUniform1f(glGetUniformLocation(program, "oss_light_L"), L);
        const parity::CoreRadiance core = parity::core_radiance(o.model, o.material);
        Tally tally;
        for (const auto& lp : lights) {
          if (type == glsl::LightType::point) {
            glUniform3fv(glGetUniformLocation(program, "oss_light_position"), 1, lp);
          } else {
            glUniform3fv(glGetUniformLocation(program, "oss_light_direction"), 1, lp);
            glUniform1f(glGetUniformLocation(program, "oss_light_distance"), distance);
          }
          const std::vector<float> px = parity::draw_points(target);
          const Vec3 light_vec(lp[0], lp[1], lp[2]);
          for (int i = 0; i < kWidth * kHeight; ++i) {
            const ShadingPoint s = pts.point(i, camera);
            PointLight light{light_vec, Vec3(color[0], color[1], color[2]), L};
            if (type == glsl::LightType::directional)
              light.position = s.P + static_cast<double>(distance) * glm::normalize(light_vec);
            const Vec3 N = glm::normalize(s.N), V = glm::normalize(s.V);
            const Vec3 Ld = glm::normalize(light.position - s.P);
            tally.add(px, i, core(s, light), std::abs(glm::dot(N, V)) > kMinCos && std::abs(glm::dot(N, Ld)) > kMinCos);
          }
        }
        return tally;
      });
    }
}

TEST_F(GlesLibrary, TwelveMaterialsInOneShaderMatchTheCoreSceneLit) {
  parity::Scene scene;
  Light a;
  a.type = LightType::point;
  a.position = {0.5, 1.5, 2.0};
  a.color = {1.0, 0.9, 0.8};
  a.power = 300.0;
  Light sun;
  sun.type = LightType::sun;
  sun.direction = {0.3, -0.5, -0.8};
  sun.color = {1.0, 0.95, 0.9};
  sun.power = 3.0;
  Light b = a;
  b.position = {0.3, -0.2, -0.4};
  b.color = {1.0, 0.5, 0.3};
  b.power = 40.0;
  scene.lights = {a, sun, b};
  scene.shadow = {1.0, 0.6, 0.35};
  scene.count = 3;
  const SceneLights lights{scene.lights.data(), scene.lights.size(), scene.shadow.data()};
  const Vec3 camera(0.3, 0.5, 4.0);
  const parity::Points pts = parity::random_points(23, 0.02f);
  const parity::PointBuffers buffers(pts);
  gles::FloatTarget target(kWidth, kHeight);
  for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100}) {
    glsl::Options shared;
    shared.target = t;
    shared.lights = 4;
    run_library(shared, [&](std::size_t, GLuint program, const glsl::Options& o) {
      glUniform3f(glGetUniformLocation(program, "oss_camera_position"), 0.3f, 0.5f, 4.0f);
      parity::set_light_uniforms(program, scene);
      const parity::CoreRadianceLit core = parity::core_radiance_lit(o.model, o.material);
      const std::vector<float> px = parity::draw_points(target);
      Tally tally;
      for (int i = 0; i < kWidth * kHeight; ++i) {
        const ShadingPoint s = pts.point(i, camera);
        const Vec3 N = glm::normalize(s.N), V = glm::normalize(s.V);
        bool good = std::abs(glm::dot(N, V)) > kMinCos;
        for (const Light& l : scene.lights) good = good && std::abs(glm::dot(N, sample_light(l, s.P, N).L)) > kMinCos;
        tally.add(px, i, core(s, lights), good);
      }
      return tally;
    });
  }
}

TEST(GlslLibrary, LookAlikeNamesAreNumberedOrRefused) {
  glsl::Options shared;
  const std::vector<glsl::Options> mats = twelve(shared);
  const glsl::Library lib = glsl::generate_library(mats);
  std::vector<std::string> ids;
  for (const auto& m : lib.materials) ids.push_back(m.identifier);
  EXPECT_EQ(ids, (std::vector<std::string>{"skin_1", "skin_1_2", "skin_1_3", "ketchup", "coated", "brushed", "apple",
                                           "skin2_schlick", "apple_2", "cream", "Paper_Skin", "lit_skin"}));
  EXPECT_EQ(lib.materials[1].node_function, "node_oss_oss_thickness_skin_1_2");
  // No global variant macro: the switches are resolved per material.
  for (const char* macro :
       {"#define OSS_WARD_VARIANT", "#define OSS_L_ALL", "#define OSS_FRESNEL", "#define OSS_WARD_ISOTROPIC"})
    EXPECT_EQ(lib.fragment.find(macro), std::string::npos) << macro;
  try {
    glsl::generate_library(mats, glsl::OnClash::refuse);
    FAIL() << "the clash of skin-1 and skin_1 was not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("material 1 ('skin-1') and material 2 ('skin_1')"), std::string::npos)
        << e.what();
  }
  // Names whose GLSL names run into another material's, though their
  // identifiers differ: "x" has node_oss_oss_terms_x (node_oss_oss_terms +
  // "_x"), and so would "terms_x" (node_oss_oss + "_terms_x"). The check is on
  // every emitted name, so the second is numbered, or refused.
  glsl::Options x = shared, terms_x = shared;
  x.name = "x";
  terms_x.name = "terms_x";
  x.material = terms_x.material = make_material("skin1");
  const glsl::Library two = glsl::generate_library({x, terms_x});
  EXPECT_EQ(two.materials[1].identifier, "terms_x_2");
  try {
    glsl::generate_library({x, terms_x}, glsl::OnClash::refuse);
    FAIL() << "the clash of x and terms_x was not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'node_oss_oss_terms_x'"), std::string::npos) << e.what();
  }
  glsl::Options mixed = shared;
  mixed.target = glsl::Target::gles100;
  try {
    glsl::generate_library({x, mixed});
    FAIL() << "a library of two targets was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target differs between material 1 ('x') and material 2"), std::string::npos)
        << e.what();
  }
}

TEST(GlslLibrary, SwitchesAreResolvedPerMaterial) {
  glsl::SwitchValues v;
  v.values = {{"OSS_WARD_VARIANT", 1}};
  v.choices = {{"OSS_WARD_VARIANT_ORIGINAL", 0}, {"OSS_WARD_VARIANT_DUER", 1}, {"OSS_WARD_VARIANT_BALANCED", 2}};
  v.names = {"OSS_WARD_VARIANT", "OSS_L_ALL"};
  const std::string src =
      "#ifndef OSS_X_GLSL\n#define OSS_X_GLSL\n"
      "#ifdef OSS_MEDIUMP\n"
      "#if OSS_WARD_VARIANT == OSS_WARD_VARIANT_DUER\nduer_m\n#elif OSS_WARD_VARIANT == OSS_WARD_VARIANT_BALANCED\n"
      "balanced_m\n#else\noriginal_m\n#endif\n"
      "#else\n#if OSS_WARD_VARIANT != 1\nnot_duer\n#else\nduer\n#endif\n#endif\n"
      "#ifdef OSS_L_ALL\nl_all\n#endif\n#if OSS_L_ALL == 1\nl_all_1\n#endif\n#endif\n";
  // The guard and every switch decided; OSS_MEDIUMP (not a switch) kept; an
  // undefined switch reads 0, as the GLSL preprocessor reads it.
  EXPECT_EQ(glsl::resolve_switches(src, v, "x.glsl"), "#ifdef OSS_MEDIUMP\nduer_m\n#else\nduer\n#endif\n");
  EXPECT_THROW(glsl::resolve_switches("#if OSS_WARD_VARIANT > 1\n#endif\n", v, "x.glsl"), std::logic_error);
  EXPECT_THROW(glsl::resolve_switches("#define OSS_L_ALL 1\n", v, "x.glsl"), std::logic_error);
  EXPECT_THROW(glsl::resolve_switches("#ifdef OSS_L_ALL\n", v, "x.glsl"), std::logic_error);
}

}  // namespace
}  // namespace oss
