// The shared pieces of the execution parity tests: the test fixture that
// holds the headless OpenGL ES context, the harness's vertex shader (point i
// goes to pixel i and carries its shading inputs as the generated fragment
// shader's varyings), random shading points, their vertex buffers, the
// material and light uniforms, the draw, and the core's radiance to compare
// the pixels with.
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
// from the suite's start to its end; each test is skipped where there is no
// context (the reason printed). A suite derives its own fixture class from it.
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

}  // namespace oss::parity
