// Execution parity of the scene-lit mode (oss-glsl --lights): the generated
// gles300 and gles100 light loops run on Mesa (surfaceless EGL, llvmpipe) on
// 4096 random shading points with random thickness, lit by a point, a spot, a
// sun and a second point light of different colours, powers and shadow
// factors (one fully shadowed), and their float pixels are compared with the
// core's radiance_lit of the same lights: 1e-4 relative plus a 1e-7 absolute
// floor. A second run puts 10 lights in arrays of 12: among them a NaN-power,
// an infinite-power and a negative-colour light, a spot wider than pi, a spot
// with blend 2 and a sun without a direction (skipped, as models.h says the
// core skips every light that light_problem rejects: the core is given the
// other lights), shadow factors out of [0, 1] (clamped), and a bright light
// past oss_light_count (ignored).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "egl_context.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "parity_harness.h"

namespace oss {
namespace {

using parity::kHeight;
using parity::kWidth;
using parity::Result;
using parity::Scene;
using parity::set_light_uniforms;

constexpr double kRelTol = 1e-4, kAbsTol = 1e-7;
// Compared for finiteness only where a cosine is this close to 0 (as in the
// exact-mode test: float rounding of a dot product is no longer small relative
// to it, and Ward's 1/sqrt(NoL NoV) amplifies it) ...
constexpr double kMinCos = 0.02;
// ... or where a spot's c - cos(size/2) is below this: the smoothstep's
// x^2 (3 - 2x) there turns the ~1e-7 rounding of c into 2e-7 / (c - c0) relative.
constexpr double kMinSpotEdge = 5e-3;

Light point_light(Vec3 position, Vec3 color, double power) {
  return {LightType::point, position, Light{}.direction, color, power};
}

// A point, a spot, a sun and a second point (inside the cloud of points, so
// 1/d^2 is large), the second point fully shadowed.
Scene four_lights() {
  Scene s;
  s.lights.push_back(point_light({0.5, 1.5, 2.0}, {1.0, 0.9, 0.8}, 300.0));
  // The spot toward the origin, 800 W, size 1 rad (cos(size/2) = 0.878), blend 0.3.
  s.lights.push_back({LightType::spot, {-0.4, 2.6, 1.2}, {0.4, -2.6, -1.2}, {0.6, 0.8, 1.0}, 800.0, 1.0, 0.3});
  // The sun, strength 3 W m^-2.
  s.lights.push_back({LightType::sun, Light{}.position, {0.3, -0.5, -0.8}, {1.0, 0.95, 0.9}, 3.0});
  s.lights.push_back(point_light({0.3, -0.2, -0.4}, {1.0, 0.5, 0.3}, 40.0));
  s.shadow = {1.0, 0.6, 0.35, 0.0};
  s.count = 4;
  return s;
}

// Ten lights in arrays of twelve: the four above with shadow factors outside
// [0, 1] and six unusable lights between them, and a bright light past the
// count.
Scene ten_of_twelve() {
  const Scene four = four_lights();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Light wide = four.lights[1], blend = four.lights[1], sun = four.lights[2];
  wide.spot_size = 4.0;  // rad, > pi: cos(size/2) < 0
  blend.spot_blend = 2.0;
  sun.direction = Vec3(0.0);
  Scene s;
  s.lights = {four.lights[0],
              four.lights[1],
              point_light({0.0, 0.5, 1.0}, {1.0, 1.0, 1.0}, nan),
              wide,
              four.lights[2],
              point_light({0.5, 0.5, 1.0}, {1.0, -0.5, 1.0}, 100.0),
              blend,
              four.lights[3],
              sun,
              point_light({-0.5, 0.5, 1.0}, {1.0, 1.0, 1.0}, inf),
              point_light({0.1, 0.2, 0.3}, {5.0, 5.0, 5.0}, 1e6),
              point_light({0.2, 0.2, 0.3}, {5.0, 5.0, 5.0}, 1e6)};
  s.shadow = {1.7, -0.3, 1.0, 1.0, 0.8, 1.0, 1.0, 0.5, 1.0, 1.0, 1.0, 1.0};
  s.count = 10;
  return s;
}

// The lights the core evaluates: models.h says lights that light_problem()
// rejects are skipped, so they are left out here (the core's light_loop
// itself skips only those that light_usable() rejects).
Scene usable_part(const Scene& scene) {
  Scene s;
  for (int j = 0; j < scene.count; ++j)
    if (light_problem(scene.lights[j], "").empty()) {
      s.lights.push_back(scene.lights[j]);
      s.shadow.push_back(scene.shadow[j]);
    }
  s.count = static_cast<int>(s.lights.size());
  return s;
}

struct LitCase {
  Model model;
  glsl::Target target;
  bool uniforms;
  bool ten_of_twelve = false;  // the second scene (OSS_MAX_LIGHTS 12), else four lights (4)
  const char* preset = "skin1";
  ParamList params = {};
  float thickness_max = 0.02f;  // scene units: 0-20 mm at the default mm_per_unit = 1000
  glsl::Precision precision = glsl::Precision::highp;
  bool isotropic = false;
  bool thickness = true;  // false: --no-thickness (thickness 0, no a_thickness)
};

std::string describe(const LitCase& c) {
  std::string s = std::string(model_name(c.model)) + " " + std::string(glsl::target_name(c.target)) +
                  (c.uniforms ? (c.isotropic ? " uniforms-isotropic " : " uniforms ") : " baked ") +
                  (c.ten_of_twelve ? "10 of 12 lights " : "4 lights ") +
                  std::string(glsl::precision_name(c.precision)) + " " + c.preset;
  if (!c.thickness) s += " --no-thickness";
  for (const auto& [name, value] : c.params)
    if (auto* v = std::get_if<double>(&value)) s += " " + name + "=" + std::to_string(*v).substr(0, 5);
  return s;
}

// Whether every light that reaches P is away from the ill-conditioned places.
bool conditioned(const ShadingPoint& s, const Scene& scene) {
  const Vec3 N = glm::normalize(s.N), V = glm::normalize(s.V);
  if (std::abs(glm::dot(N, V)) <= kMinCos) return false;
  for (int j = 0; j < scene.count; ++j) {
    const Light& l = scene.lights[j];
    if (!light_usable(l) || !(scene.shadow[j] > 0.0)) continue;
    const LightSample ls = sample_light(l, s.P, N);
    if (std::abs(glm::dot(N, ls.L)) <= kMinCos) return false;
    if (l.type == LightType::spot &&
        std::abs(-glm::dot(ls.L, glm::normalize(l.direction)) - std::cos(0.5 * l.spot_size)) <= kMinSpotEdge)
      return false;
  }
  return true;
}

Result run_case(const LitCase& c) {
  const Scene scene = c.ten_of_twelve ? ten_of_twelve() : four_lights();
  glsl::Options o = parity::case_options(c);
  o.lights = static_cast<int>(scene.lights.size());
  const GLuint program = parity::use_point_program(o, glsl::generate(o).fragment);
  set_light_uniforms(program, scene);
  const Vec3 camera(0.3, 0.5, 4.0);
  glUniform3f(glGetUniformLocation(program, "oss_camera_position"), 0.3f, 0.5f, 4.0f);
  gles::FloatTarget target(kWidth, kHeight);
  const parity::Points pts = parity::random_points(23, c.thickness_max);
  const parity::PointBuffers buffers(pts);
  const std::vector<float> px = parity::draw_points(target);
  glDeleteProgram(program);

  // The core, with the same usable lights (as double) and shadow factors.
  const Scene usable = usable_part(scene);
  const SceneLights lights{usable.lights.data(), static_cast<std::size_t>(usable.count), usable.shadow.data()};
  const parity::CoreRadianceLit core = parity::core_radiance_lit(c.model, o.material);
  Result r;
  for (int i = 0; i < kWidth * kHeight; ++i) {
    const ShadingPoint s = pts.point(i, camera);
    const Vec3 want = core(s, lights);
    r.check(i, &px[4 * i], want, conditioned(s, usable), {kRelTol, kAbsTol}, [&] {
      char buf[40];
      std::snprintf(buf, sizeof buf, ", thickness %.4g", s.thickness);
      return std::string(buf);
    });
  }
  return r;
}

class GlesLitParity : public parity::GlesTest {};

void expect_match(const LitCase& c) {
  const Result r = run_case(c);
  std::printf("%-52s max rel error %.2e over %ld points (%ld finite only)\n", describe(c).c_str(), r.max_rel,
              r.compared, r.finite_only);
  EXPECT_EQ(r.failures, 0) << describe(c) << ": " << r.first_failure;
  EXPECT_GT(r.compared, 3000) << describe(c);
}

TEST_F(GlesLitParity, EveryModelTargetAndModeMatchesRadianceLit) {
  for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
    for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100})
      for (bool uniforms : {false, true})
        for (bool ten : {false, true}) {
          LitCase c{m, t, uniforms};
          c.ten_of_twelve = ten;
          expect_match(c);
        }
}

TEST_F(GlesLitParity, PresetsVariantsAndUnits) {
  const ParamList balanced = {{"ward_variant", std::string("balanced")}, {"alpha_x", 0.1}, {"d", 2.0}};
  const ParamList duer = {{"ward_variant", std::string("duer")}, {"texture_color", Vec3(0.8, 0.5, 0.3)}};
  std::vector<LitCase> cases = {
      {Model::oss, glsl::Target::gles300, false, false, "marble"},
      {Model::oss, glsl::Target::gles100, true, true, "ketchup", balanced},
      // A scene in centimetres: thickness 0-2 units = 0-20 mm.
      {Model::oss, glsl::Target::gles300, true, false, "skin2", {{"mm_per_unit", 10.0}}, 2.0f},
      {Model::bssrdf, glsl::Target::gles300, true, false, "skin2", {{"mm_per_unit", 10.0}}, 2.0f},
      {Model::bssrdf, glsl::Target::gles100, false, true, "apple", {{"fresnel", std::string("schlick")}}},
      {Model::bssrdf, glsl::Target::gles300, false, false, "ketchup"},
      {Model::brdf, glsl::Target::gles100, false, false, "white_coated", duer},
  };
  LitCase iso{Model::oss, glsl::Target::gles300, true, true, "marble"};
  iso.isotropic = true;
  cases.push_back(iso);
  for (Model m : {Model::oss, Model::bssrdf}) {
    LitCase no_thickness{m, glsl::Target::gles100, false, false, "skin1"};
    no_thickness.thickness = false;  // the shader passes 0.0: compared with the core at thickness 0
    no_thickness.thickness_max = 0.0f;
    cases.push_back(no_thickness);
  }
  for (const LitCase& c : cases) expect_match(c);
}

TEST_F(GlesLitParity, MediumPrecisionIsFiniteAndReported) {
  // As in the exact mode: llvmpipe's mediump outputs are fp16-quantised, so
  // this reports the fp16 rounding; non-finite or negative pixels fail.
  for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
    for (glsl::Target t : {glsl::Target::gles300, glsl::Target::gles100}) {
      LitCase c{m, t, false};
      c.precision = glsl::Precision::mediump;
      parity::expect_mediump_reported(run_case(c), describe(c), 52);
    }
}

}  // namespace
}  // namespace oss
