// Execution parity of the exact mode (the scene-lit mode:
// test_gles_lit_parity.cpp): the generated gles300 and gles100 fragment
// shaders run on Mesa (surfaceless EGL, llvmpipe) on exactly known shading
// points, one pixel each, and their float pixels are compared with the core's
// evaluation of the same inputs. highp: 1e-4 relative plus a 1e-7 absolute
// floor; mediump: the measured error is reported (llvmpipe's mediump outputs
// are fp16-quantised).
#include <OpenColorIO/OpenColorIO.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "egl_context.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "parity_harness.h"

namespace oss {
namespace {

using parity::kHeight;
using parity::kWidth;
using parity::Result;

constexpr double kRelTol = 1e-4, kAbsTol = 1e-7;
// Inputs whose cosines are this close to 0 are compared for finiteness only:
// there the float rounding of a dot product (about 1e-7) is no longer small
// relative to the cosine, and 1/sqrt(NoV) amplifies it (MODELS.md conventions).
constexpr double kMinCos = 0.02;

struct Case {
  Model model;
  glsl::Target target;
  bool uniforms;
  glsl::LightType light;
  glsl::Precision precision = glsl::Precision::highp;
  const char* preset = "skin1";
  ParamList params = {};
  bool ocio = false;           // append Blender's Standard view; compare with OCIO's CPU processor
  bool isotropic = false;      // with uniforms: one roughness uniform
  float thickness_max = 0.0f;  // random thickness in [0, thickness_max] scene units
  bool thickness = true;       // false: --no-thickness (the paper's form, no a_thickness)
};

using glsl::kBlenderOcioConfig;
// The display-referred values after a 1D LUT sampled by GPU bilinear
// filtering: compared with OCIO's CPU processor to 2e-3 absolute.
constexpr double kOcioAbsTol = 2e-3;

// OCIO's CPU processor for the same display/view transform.
OCIO_NAMESPACE::ConstCPUProcessorRcPtr ocio_cpu() {
  namespace OCIO = OCIO_NAMESPACE;
  auto config = OCIO::Config::CreateFromFile(kBlenderOcioConfig);
  auto t = OCIO::DisplayViewTransform::Create();
  t->setSrc(OCIO::ROLE_SCENE_LINEAR);
  t->setDisplay(config->getDefaultDisplay());
  t->setView("Standard");
  return config->getProcessor(t)->getDefaultCPUProcessor();
}

// Uploads the OCIO lookup textures and binds them to their samplers.
std::vector<GLuint> upload_textures(GLuint program, const std::vector<glsl::OcioTexture>& textures) {
  std::vector<GLuint> ids(textures.size());
  glGenTextures(static_cast<GLsizei>(ids.size()), ids.data());
  for (std::size_t i = 0; i < textures.size(); ++i) {
    const auto& t = textures[i];
    const GLenum kind = t.depth > 0 ? GL_TEXTURE_3D : GL_TEXTURE_2D;
    glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
    glBindTexture(kind, ids[i]);
    const GLint internal = t.channels == 1 ? GL_R32F : GL_RGB32F;
    const GLenum format = t.channels == 1 ? GL_RED : GL_RGB;
    if (kind == GL_TEXTURE_3D)
      glTexImage3D(kind, 0, internal, static_cast<GLsizei>(t.width), static_cast<GLsizei>(t.height),
                   static_cast<GLsizei>(t.depth), 0, format, GL_FLOAT, t.values.data());
    else
      glTexImage2D(kind, 0, internal, static_cast<GLsizei>(t.width), static_cast<GLsizei>(t.height), 0, format,
                   GL_FLOAT, t.values.data());
    const GLint filter = t.linear ? GL_LINEAR : GL_NEAREST;
    glTexParameteri(kind, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(kind, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(kind, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(kind, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(kind, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    glUniform1i(glGetUniformLocation(program, t.sampler.c_str()), static_cast<GLint>(i));
  }
  return ids;
}

Result run_case(const Case& c) {
  glsl::Options o = parity::case_options(c);
  o.light = c.light;
  if (c.ocio) o.ocio = glsl::OcioOptions{kBlenderOcioConfig, "Standard", ""};
  const glsl::Shader shader = glsl::generate(o);
  const GLuint program = parity::use_point_program(o, shader.fragment);
  // The render target first: creating it binds its texture on unit 0.
  gles::FloatTarget target(kWidth, kHeight);
  const std::vector<GLuint> textures = upload_textures(program, shader.textures);
  const auto cpu = c.ocio ? ocio_cpu() : nullptr;
  // With OCIO the display-referred values are compared absolutely.
  const parity::Tolerance tol = cpu ? parity::Tolerance{0.0, kOcioAbsTol, true} : parity::Tolerance{kRelTol, kAbsTol};

  const parity::Points pts = parity::random_points(11, c.thickness_max);
  const parity::CoreRadiance core = parity::core_radiance(c.model, o.material);
  const parity::PointBuffers buffers(pts);

  const float camera[3] = {0.3f, 0.5f, 4.0f};
  glUniform3fv(glGetUniformLocation(program, "oss_camera_position"), 1, camera);
  const float color[3] = {1.0f, 0.9f, 0.8f};
  glUniform3fv(glGetUniformLocation(program, "oss_light_color"), 1, color);
  const float L = 2.0f;
  glUniform1f(glGetUniformLocation(program, "oss_light_L"), L);

  // Lights: in front, behind (translucency), close (dL < dL_min), far.
  const float lights[][3] = {{0.5f, 1.5f, 2.0f}, {0.0f, -1.0f, -2.0f}, {0.2f, 0.1f, 0.3f}, {6.0f, 5.0f, 8.0f}};
  const float distance = 1.7f;  // directional light: the distance term
  Result r;
  for (const auto& lp : lights) {
    parity::set_key_light(program, c.light, lp, distance);
    const std::vector<float> px = parity::draw_points(target);
    const Vec3 cam(camera[0], camera[1], camera[2]);
    for (int i = 0; i < kWidth * kHeight; ++i) {
      const ShadingPoint s = pts.point(i, cam);
      const PointLight light = parity::key_light(c.light, lp, Vec3(color[0], color[1], color[2]), L, distance, s.P);
      Vec3 want = core(s, light);
      const Vec3 N = glm::normalize(s.N), V = glm::normalize(s.V);
      const Vec3 Ld = glm::normalize(light.position - s.P);
      const bool conditioned = std::abs(glm::dot(N, V)) > kMinCos && std::abs(glm::dot(N, Ld)) > kMinCos;
      if (cpu) {
        float rgb[3] = {static_cast<float>(want.x), static_cast<float>(want.y), static_cast<float>(want.z)};
        cpu->applyRGB(rgb);
        want = Vec3(rgb[0], rgb[1], rgb[2]);
      }
      r.check(i, &px[4 * i], want, conditioned, tol, [&] {
        char buf[80];
        std::snprintf(buf, sizeof buf, "; NoL %.4f NoV %.4f light %d", glm::dot(N, Ld), glm::dot(N, V),
                      static_cast<int>(&lp - lights));
        return std::string(buf);
      });
    }
  }
  glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
  glDeleteProgram(program);
  return r;
}

class GlesParity : public parity::GlesTest {};

std::string describe(const Case& c) {
  return std::string(model_name(c.model)) + " " + std::string(glsl::target_name(c.target)) +
         (c.uniforms ? (c.isotropic ? " uniforms-isotropic " : " uniforms ") : " baked ") +
         std::string(glsl::light_name(c.light)) + " " + std::string(glsl::precision_name(c.precision)) + " " +
         c.preset + (c.thickness_max > 0.0f ? " thickness" : "") + (c.thickness ? "" : " --no-thickness");
}

// Runs `c`, prints its error (after `what`) and expects no failure.
Result expect_match(const Case& c, const char* what = "") {
  const Result r = run_case(c);
  std::printf("%-40s %smax rel error %.2e over %ld points (%ld near-grazing: finite only)\n", describe(c).c_str(), what,
              r.max_rel, r.compared, r.finite_only);
  EXPECT_EQ(r.failures, 0) << describe(c) << ": " << r.first_failure;
  return r;
}

TEST_F(GlesParity, EveryModelTargetModeAndLightMatchesTheCore) {
  for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
    for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100})
      for (bool uniforms : {false, true})
        for (glsl::LightType l : {glsl::LightType::point, glsl::LightType::directional})
          EXPECT_GT(expect_match({m, t, uniforms, l}).compared, 10000);
}

TEST_F(GlesParity, PresetsVariantsAndSwitches) {
  constexpr glsl::Precision highp = glsl::Precision::highp;
  const ParamList balanced = {{"ward_variant", std::string("balanced")}, {"L_all", 1.0}, {"alpha_x", 0.1}, {"d", 2.0}};
  const ParamList duer = {{"ward_variant", std::string("duer")}, {"texture_color", Vec3(0.8, 0.5, 0.3)}};
  const ParamList schlick = {{"fresnel", std::string("schlick")}, {"k", 3.0}};
  std::vector<Case> cases = {
      {Model::oss, glsl::Target::gles300, false, glsl::LightType::point, highp, "marble"},
      {Model::oss, glsl::Target::gles300, true, glsl::LightType::point, highp, "ketchup", balanced},
      {Model::brdf, glsl::Target::gles100, false, glsl::LightType::point, highp, "white_coated", duer},
      {Model::bssrdf, glsl::Target::gles300, false, glsl::LightType::point, highp, "skin2", schlick},
      {Model::bssrdf, glsl::Target::gles100, true, glsl::LightType::directional, highp, "apple", {{"k", 0.5}}},
  };
  Case iso_oss{Model::oss, glsl::Target::gles300, true, glsl::LightType::point};
  iso_oss.isotropic = true;
  Case iso_brdf{Model::brdf, glsl::Target::gles100, true, glsl::LightType::directional};
  iso_brdf.isotropic = true;
  iso_brdf.preset = "marble";
  cases.push_back(iso_oss);
  cases.push_back(iso_brdf);
  Case paper_form{Model::oss, glsl::Target::gles100,  true, glsl::LightType::point, highp,
                  "skin2",    {{"mm_per_unit", 50.0}}};
  paper_form.thickness = false;  // node_oss_oss: thickness 0
  cases.push_back(paper_form);
  for (const Case& c : cases) expect_match(c);
}

TEST_F(GlesParity, ExactModeWithMmPerUnitAndThicknessMatchesTheCore) {
  // A scene built in centimetres (mm_per_unit = 10: eq. (6)'s dL = dist / 100
  // m) with a thickness of 0-2 cm (every 16th point negative, read as 0): the
  // exact OSS reads both; the BRDF model and the exact scaled BSSRDF neither.
  for (Model m : {Model::oss, Model::bssrdf, Model::brdf})
    for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100})
      for (bool uniforms : {false, true}) {
        Case c{m, t, uniforms, glsl::LightType::point};
        c.params = {{"mm_per_unit", 10.0}};
        if (m == Model::oss) c.params.push_back({"dL_min", 0.005});
        c.thickness_max = 2.0f;
        EXPECT_GT(expect_match(c, "mm_per_unit 10: ").compared, 10000);
      }
  Case directional{Model::oss, glsl::Target::gles300, true, glsl::LightType::directional};
  directional.preset = "marble";
  directional.params = {{"mm_per_unit", 25.4}, {"dL_min", 0.01}};
  directional.thickness_max = 1.0f;
  expect_match(directional, "mm_per_unit 25.4: ");
}

TEST_F(GlesParity, OcioStandardViewMatchesOcioCpu) {
  // The display/view transform that OCIO's GPU API wrote, with its lookup
  // texture uploaded as a phone engine would, against OCIO's CPU processor
  // applied to the core's radiance. max_rel is an absolute error here.
  for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100})
    for (Model m : {Model::brdf, Model::oss}) {
      Case c{m, t, false, glsl::LightType::point};
      c.ocio = true;
      const Result r = run_case(c);
      std::printf("%-40s OCIO Standard: max abs error %.2e (%s)\n", describe(c).c_str(), r.max_rel, r.worst.c_str());
      EXPECT_EQ(r.failures, 0) << describe(c) << ": " << r.first_failure;
    }
}

TEST_F(GlesParity, MediumPrecisionIsFiniteAndReported) {
  // llvmpipe evaluates mediump at reduced precision (its outputs are
  // fp16-quantised), so this measures fp16 rounding plus the mediump clamps.
  // Measured on Mesa 22.3 llvmpipe: at most 3.4e-2 relative; 0.1 guards it.
  for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
    for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100}) {
      Case c{m, t, false, glsl::LightType::point, glsl::Precision::mediump};
      // Non-finite or negative pixels are failures; the highp tolerance is not.
      parity::expect_mediump_reported(run_case(c), describe(c), 40);
    }
}

}  // namespace
}  // namespace oss
