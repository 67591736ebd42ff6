// The shared pieces of the execution parity tests: the harness's vertex
// shader (point i goes to pixel i and carries its shading inputs as the
// generated fragment shader's varyings), random shading points, their vertex
// buffers, and the material uniforms.
#pragma once

#include <string>
#include <vector>

#include "egl_context.h"
#include "oss/glsl.h"
#include "oss/models.h"

namespace oss::parity {

constexpr int kWidth = 64, kHeight = 64;  // 4096 shading points per draw

// Attributes a_position, a_normal, a_tangent, a_pixel, a_thickness at 0-4;
// varyings v_position, v_normal, v_tangent, v_uv, v_thickness.
std::string point_vertex_shader(glsl::Target t);
const std::vector<std::pair<GLuint, const char*>>& point_attributes();

struct Points {
  std::vector<float> P, N, T;     // xyz per point
  std::vector<float> thickness;   // scene units
  std::vector<float> pixel;       // xy per point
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

}  // namespace oss::parity
