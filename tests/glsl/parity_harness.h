// The shared pieces of the execution parity tests: the test fixture that
// holds the headless OpenGL ES context, the harness's vertex shader (point i
// goes to pixel i and carries its shading inputs as the generated fragment
// shader's varyings), random shading points, their vertex buffers, the
// material and light uniforms, the draw, the core's radiance to compare
// the pixels with, and the comparison's tally.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "egl_context.h"
#include "oss/glsl.h"
#include "oss/models.h"

namespace oss::parity {

constexpr int kWidth = 64, kHeight = 64;  // 4096 shading points per draw

// A fixture whose test suite shares one headless OpenGL ES context, current
// from the suite's start to its end (its renderer printed); each test is
// skipped where there is no context (the reason printed). A suite derives its
// own fixture class from it.
class GlesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  void SetUp() override;

 private:
  static std::unique_ptr<gles::EglContext> context_;
};

// Attributes a_position, a_normal, a_tangent, a_pixel, a_thickness at 0-4;
// varyings v_position, v_normal, v_tangent, v_uv, v_thickness.
std::string point_vertex_shader(glsl::Target t);
const std::vector<std::pair<GLuint, const char*>>& point_attributes();

// The generator's options of a test case `c`, from the fields the cases of
// both modes have: model, target, uniforms, isotropic, thickness, precision,
// and the material of preset and params.
template <class Case>
glsl::Options case_options(const Case& c) {
  glsl::Options o;
  o.model = c.model;
  o.target = c.target;
  o.uniforms = c.uniforms;
  o.isotropic = c.isotropic;
  o.thickness = c.thickness;
  o.precision = c.precision;
  o.material = make_material(c.preset, c.params);
  return o;
}

// Links the generated `fragment` shader of `o` with the point vertex shader,
// makes it current, and sets u_viewport and, with o.uniforms, the material
// uniforms. The caller deletes the program.
GLuint use_point_program(const glsl::Options& o, const std::string& fragment);

struct Points {
  std::vector<float> P, N, T;    // xyz per point
  std::vector<float> thickness;  // scene units
  std::vector<float> pixel;      // xy per point
  Vec3 at(const std::vector<float>& a, int i) const { return {a[3 * i], a[3 * i + 1], a[3 * i + 2]}; }
  ShadingPoint point(int i, const Vec3& camera) const;
};

// kWidth * kHeight points: P uniform in [-1, 1]^3, unit N, a random tangent
// hint; thickness uniform in [0, thickness_max], with every 16th point given
// -0.1 thickness_max (a broken bake: the shader and the core treat it as 0).
Points random_points(unsigned seed, float thickness_max = 0.0f);

// The points' vertex buffers, bound to attributes 0-4 while alive.
class PointBuffers {
 public:
  explicit PointBuffers(const Points& p);
  ~PointBuffers();
  PointBuffers(const PointBuffers&) = delete;
  PointBuffers& operator=(const PointBuffers&) = delete;

 private:
  GLuint buffers_[5] = {};
};

// The scene-lit mode's lights as an engine fills its arrays.
struct Scene {
  std::vector<Light> lights;   // the arrays the engine fills (may hold more than `count`)
  std::vector<double> shadow;  // oss_light_shadow, one per light
  int count = 0;               // oss_light_count
};

// The exact mode's key light (Options::light): `light` is a point light's
// position or a directional light's direction; the shader places the latter
// `distance` from each shading point. set_key_light sets the uniforms that
// differ from draw to draw, key_light is the light the core sees at P.
void set_key_light(GLuint program, glsl::LightType type, const float light[3], float distance);
PointLight key_light(glsl::LightType type, const float light[3], const Vec3& color, double L, float distance,
                     const Vec3& P);

// Sets oss_light_count and the oss_light_* arrays (Options::lights).
void set_light_uniforms(GLuint program, const Scene& scene);

// Sets the material inputs as uniforms (for Options::uniforms).
void set_material_uniforms(GLuint program, const glsl::Options& o);

// Clears `target` to -1 (a pixel no point reached reads negative), draws the
// kWidth * kHeight points with the current program and reads the pixels.
std::vector<float> draw_points(const gles::FloatTarget& target);

// The core's radiance of `model` with `material`: the exact mode's one key
// light (radiance) and the scene-lit mode's lights (radiance_lit).
using CoreRadiance = std::function<Vec3(const ShadingPoint&, const PointLight&)>;
using CoreRadianceLit = std::function<Vec3(const ShadingPoint&, const SceneLights&)>;
CoreRadiance core_radiance(Model model, const Material& material);
CoreRadianceLit core_radiance_lit(Model model, const Material& material);

// How a pixel channel is compared with the core: it fails past
// rel |want| + abs; its error, relative to max(|want|, 1e-3), is what max_rel
// reports, or the absolute error where `absolute` (then the tolerance is abs).
struct Tolerance {
  double rel = 0.0, abs = 0.0;
  bool absolute = false;
};

// The tally of a draw's pixels against the core.
struct Result {
  double max_rel = 0.0;  // over well-conditioned points
  std::string worst;     // where max_rel is reached
  long compared = 0, finite_only = 0, failures = 0, non_finite = 0;
  std::string first_failure;

  // Pixel i's three channels `px` against `want`: a non-finite or negative
  // channel fails; the others are compared (`tol`) where the point is
  // `conditioned`, and counted finite only elsewhere. `where()`, called when
  // max_rel grows, gives what `worst` says after the values.
  void check(int i, const float* px, const Vec3& want, bool conditioned, const Tolerance& tol,
             const std::function<std::string()>& where);
};

// The mediump runs of both modes: llvmpipe's mediump outputs are
// fp16-quantised, so `r`'s error is printed after `what` (padded to `width`)
// with where it is largest; non-finite or negative pixels fail, and so does a
// max_rel of 0.1 or more.
void expect_mediump_reported(const Result& r, const std::string& what, int width);

}  // namespace oss::parity
