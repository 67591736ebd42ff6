// Half precision that holds on a phone (issue 11 item 4). SwiftShader and
// desktop GPUs compute mediump in fp32, so fp16 errors do not show there
// (Mesa 22.3's llvmpipe does lower mediump to fp16, but not op for op as a
// phone GPU may). So mediump is measured by emulation (mediump_emulation.h):
//
// 1. Parity, which keeps the emulation and the shaders in step: the generated
//    mediump gles300/gles100 fragment shaders, compiled at highp (their
//    default precision statement replaced, nothing else), run on EGL on 4096
//    known shading points x 4 lights and match the emulation evaluated in
//    fp32 (M = float) within 2e-5 relative + 1e-7: every clamp, cap, range
//    reduction and rescaling of the mediump paths is in both, or this fails.
// 2. The sweep: the emulation in fp16 (M = Half) against the core (double,
//    which the highp shaders match to 1e-4) after Blender's Standard view
//    (the sRGB OETF of [0, 1]-clamped linear radiance), in 8-bit display
//    steps, for every model x preset, over 168 view directions x 200 light
//    directions (the whole sphere: translucency lights the far side) x 9
//    light distances from 0.1 to 10 m: at least 99.9% of the samples (per
//    channel) within one step, and no fp16 intermediate above 65504. It prints
//    the table (README "Half precision").
// 3. Export: a baked constant past fp16's range is a one-line error.
// 4. The ambient entry node_oss_<model>_ambient (not called by the generated
//    main(); the three.js target's RE_IndirectDiffuse): its mediump shader at
//    highp against the emulation (2e-5), its highp shader against the core's
//    radiance_ambient (1e-4).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "egl_context.h"
#include "mediump_emulation.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "oss/presets.h"
#include "parity_harness.h"

namespace oss {
namespace {

using mediump::Half;
using mediump::V3;
using parity::kHeight;
using parity::kWidth;

// Blender's Standard view: the sRGB OETF of linear radiance clamped to [0, 1].
double standard_view(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

V3<float> f3(const Vec3& v) { return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)}; }

// The mediump shader with its default precision raised to highp: the same
// structure (every #ifdef OSS_MEDIUMP branch), computed in fp32.
std::string at_highp(std::string fragment) {
  const std::string from = "precision mediump float;", to = "precision highp float;";
  const std::size_t at = fragment.find(from);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos) fragment.replace(at, from.size(), to);
  return fragment;
}

// The core's ambient entry of a model (radiance_ambient).
Vec3 make_model_ambient(Model model, const Material& m, const ShadingPoint& s, const Vec3& E_front,
                        const Vec3& E_back) {
  switch (model) {
    case Model::brdf:
      return BrdfModel(m).radiance_ambient(s, E_front, E_back);
    case Model::bssrdf:
      return BssrdfModel(m).radiance_ambient(s, E_front, E_back);
    case Model::oss:
      break;
  }
  return OssModel(m).radiance_ambient(s, E_front, E_back);
}

// The exact mode's four key light positions of the tests on the harness points.
const float kKeyLights[][3] = {{0.5f, 1.5f, 2.0f}, {0.0f, -1.0f, -2.0f}, {0.2f, 0.1f, 0.3f}, {6.0f, 5.0f, 8.0f}};

// Makes `program` current with the harness viewport and the camera.
void use_program(GLuint program, const V3<float>& camera) {
  glUseProgram(program);
  glUniform2f(glGetUniformLocation(program, "u_viewport"), kWidth, kHeight);
  glUniform3f(glGetUniformLocation(program, "oss_camera_position"), camera.x, camera.y, camera.z);
}

// The exact mode's key light colour and L.
void set_key_light(GLuint program, const V3<float>& color, float L) {
  glUniform3f(glGetUniformLocation(program, "oss_light_color"), color.x, color.y, color.z);
  glUniform1f(glGetUniformLocation(program, "oss_light_L"), L);
}

// Draws the points lit by the key light at `position` (the current program's).
std::vector<float> draw_lit_by(const gles::FloatTarget& target, GLuint program, const float position[3]) {
  glUniform3fv(glGetUniformLocation(program, "oss_light_position"), 1, position);
  return parity::draw_points(target);
}

class Mediump : public parity::GlesTest {};

struct ParityCase {
  Model model;
  const char* preset;
  ParamList params;
  glsl::Target target = glsl::Target::gles300;
  // fp32 against fp32: 2e-5 relative. A lobe of alpha 0.01 (OSS_WARD_MIN_ALPHA)
  // has exponents up to 17 whose fp32 rounding (about 1e-6 of h.T / 0.01) is
  // amplified 17-fold and more: 1e-3 there; without the clamp in one of the two
  // the lobes differ by a factor of 2 or more.
  double rel_tol = 2e-5;
};

TEST_F(Mediump, EmulationInFp32MatchesTheMediumpShaderAtHighp) {
  constexpr double kAbsTol = 1e-7, kMinCos = 0.02;
  const std::vector<ParityCase> cases = {
      {Model::brdf, "skin1", {}},
      {Model::brdf, "marble", {{"ward_variant", std::string("duer")}, {"alpha_x", 0.1}, {"alpha_y", 0.4}}},
      {Model::brdf, "white_coated", {{"ward_variant", std::string("balanced")}}, glsl::Target::gles100},
      {Model::bssrdf, "skin1", {}},
      {Model::bssrdf, "spectralon", {{"k", 0.3}}},
      {Model::bssrdf, "ketchup", {{"fresnel", std::string("schlick")}, {"k", 3.0}}, glsl::Target::gles100},
      {Model::oss, "skin1", {}},
      {Model::oss, "paper_skin", {{"L_all", 1.0}, {"dL_min", 0.01}, {"ward_variant", std::string("balanced")}}},
      {Model::oss,
       "marble",
       {{"alpha_x", 0.005}, {"alpha_y", 0.2}, {"mm_per_unit", 10.0}},
       glsl::Target::gles100,
       1e-3},
      {Model::oss, "spectralon", {{"d", 2.0}, {"ward_variant", std::string("duer")}}},
      // dL = distance / 100 m below OSS_DL_LOW; dL past OSS_DL_HIGH and
      // thickness * mm_per_unit past 65504 (the highp t_mm).
      {Model::oss, "skin1", {{"mm_per_unit", 10.0}, {"dL_min", 0.001}}},
      {Model::oss, "skin2", {{"mm_per_unit", 60000.0}, {"ward_variant", std::string("balanced")}}},
      // z_r = 1/501 mm: 1/d capped at OSS_INV_D_MAX near r = 0; r capped at OSS_R_D_MAX_R.
      {Model::bssrdf, "skin1", {{"sigma_s", Vec3(500.0)}, {"sigma_a", Vec3(1.0)}, {"k", 0.001}}},
      {Model::bssrdf, "marble", {{"k", 1000.0}}},
  };
  const parity::Points pts = parity::random_points(31, 3.0f);
  const parity::PointBuffers buffers(pts);
  gles::FloatTarget target(kWidth, kHeight);
  const V3<float> camera{0.3f, 0.5f, 4.0f}, color{1.0f, 0.9f, 0.8f};
  const float L = 2.0f;
  for (const ParityCase& c : cases) {
    glsl::Options o;
    o.model = c.model;
    o.target = c.target;
    o.precision = glsl::Precision::mediump;
    o.material = make_material(c.preset, c.params);
    const glsl::Shader shader = glsl::generate(o);
    const GLuint program = gles::link_program(parity::point_vertex_shader(c.target), at_highp(shader.fragment),
                                              parity::point_attributes());
    use_program(program, camera);
    set_key_light(program, color, L);
    const mediump::Inputs<float> in(c.model, o.material);
    double max_rel = 0.0;
    long compared = 0, failures = 0;
    std::string first;
    for (const auto& lp : kKeyLights) {
      const std::vector<float> px = draw_lit_by(target, program, lp);
      const V3<float> light{lp[0], lp[1], lp[2]};
      for (int i = 0; i < kWidth * kHeight; ++i) {
        const V3<float> P = f3(pts.at(pts.P, i)), Nr = f3(pts.at(pts.N, i)), T = f3(pts.at(pts.T, i));
        const V3<float> V = camera - P;
        const Vec3 want =
            mediump::to_double(mediump::node_radiance(in, P, Nr, T, V, light, color, L, pts.thickness[i]));
        const Vec3 N = glm::normalize(pts.at(pts.N, i)), Vd = glm::normalize(mediump::to_double(V));
        const Vec3 Ld = glm::normalize(mediump::to_double(light - P));
        // Near-grazing points (a cosine in [0.004, 0.02)) to 1e-3: there the
        // fp32 rounding of a cosine (1e-7) is 2.5e-5 of it, and Ward's 1/NoV
        // amplifies it; a different cut (OSS_WARD_MIN_COS) would differ by 100%.
        // Points within 2e-4 of the cut itself, where rounding picks the
        // side, and below 0.004 are not compared.
        const double cos_min = std::min(std::abs(glm::dot(N, Vd)), std::abs(glm::dot(N, Ld)));
        const double near_cut = std::min(std::abs(glm::dot(N, Vd) - mediump::kWardMinCos),
                                         std::abs(glm::dot(N, Ld) - mediump::kWardMinCos));
        if (cos_min < 0.004 || near_cut < 2e-4) continue;
        const double rel_tol = cos_min < kMinCos ? std::max(c.rel_tol, 1e-3) : c.rel_tol;
        ++compared;
        for (int ch = 0; ch < 3; ++ch) {
          const double got = px[4 * i + ch], err = std::abs(got - want[ch]);
          if (cos_min >= kMinCos) max_rel = std::max(max_rel, err / std::max(std::abs(want[ch]), 1e-3));
          if (!(err <= rel_tol * std::abs(want[ch]) + kAbsTol) && ++failures == 1) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "point %d channel %d light %d: shader %.9g, emulation %.9g", i, ch,
                          static_cast<int>(&lp - kKeyLights), got, want[ch]);
            first = buf;
          }
        }
      }
    }
    glDeleteProgram(program);
    std::printf("%-7s %-12s %s: max rel difference %.2e over %ld points\n", std::string(model_name(c.model)).c_str(),
                c.preset, std::string(glsl::target_name(c.target)).c_str(), max_rel, compared);
    EXPECT_EQ(failures, 0) << model_name(c.model) << " " << c.preset << ": " << first;
    EXPECT_GT(compared, 10000);
  }
}

TEST_F(Mediump, SceneLitEmulationInFp32MatchesTheMediumpShaderAtHighp) {
  // The scene-lit mode (--lights 4) with three point lights (one fully in
  // front, one behind for the translucency, one close: E = 1e2 to 1e4) and a
  // random thickness of 0-2 units; as above, 2e-5 relative + 1e-7.
  constexpr double kRelTol = 2e-5, kAbsTol = 1e-7, kMinCos = 0.02;
  const std::vector<ParityCase> cases = {
      {Model::brdf, "skin1", {}},
      {Model::brdf, "marble", {{"ward_variant", std::string("balanced")}, {"alpha_x", 0.1}, {"alpha_y", 0.4}}},
      {Model::bssrdf, "skin1", {}},
      {Model::bssrdf, "ketchup", {{"fresnel", std::string("schlick")}, {"mm_per_unit", 60000.0}}},
      {Model::oss, "skin1", {}},
      {Model::oss, "spectralon", {{"d", 2.0}, {"rho_d", 10.0}, {"ward_variant", std::string("duer")}}},
  };
  parity::Scene scene;
  const std::vector<mediump::ScenePoint> points = {{{0.5f, 1.5f, 2.0f}, {1.0f, 0.9f, 0.8f}, 300.0f, 1.0f},
                                                   {{0.0f, -1.0f, -2.0f}, {0.6f, 0.8f, 1.0f}, 800.0f, 0.7f},
                                                   {{0.2f, 0.1f, 0.3f}, {1.0f, 0.5f, 0.3f}, 40.0f, 1.0f}};
  for (const auto& p : points) {
    Light l;
    l.type = LightType::point;
    l.position = mediump::to_double(p.position);
    l.color = mediump::to_double(p.color);
    l.power = p.power;
    scene.lights.push_back(l);
    scene.shadow.push_back(p.shadow);
  }
  scene.lights.push_back(scene.lights[0]);  // arrays of 4, 3 used
  scene.shadow.push_back(1.0);
  scene.count = 3;
  const parity::Points pts = parity::random_points(37, 2.0f);
  const parity::PointBuffers buffers(pts);
  gles::FloatTarget target(kWidth, kHeight);
  const V3<float> camera{0.3f, 0.5f, 4.0f};
  for (const ParityCase& c : cases) {
    glsl::Options o;
    o.model = c.model;
    o.lights = 4;
    o.precision = glsl::Precision::mediump;
    o.material = make_material(c.preset, c.params);
    const GLuint program = gles::link_program(parity::point_vertex_shader(o.target),
                                              at_highp(glsl::generate(o).fragment), parity::point_attributes());
    use_program(program, camera);
    parity::set_light_uniforms(program, scene);
    const std::vector<float> px = parity::draw_points(target);
    glDeleteProgram(program);
    const mediump::Inputs<float> in(c.model, o.material, true);
    double max_rel = 0.0;
    long compared = 0, failures = 0;
    std::string first;
    for (int i = 0; i < kWidth * kHeight; ++i) {
      const V3<float> P = f3(pts.at(pts.P, i)), Nr = f3(pts.at(pts.N, i)), T = f3(pts.at(pts.T, i));
      const Vec3 want =
          mediump::to_double(mediump::node_radiance_lit(in, P, Nr, T, camera - P, points, pts.thickness[i]));
      const Vec3 N = glm::normalize(pts.at(pts.N, i)), Vd = glm::normalize(mediump::to_double(camera - P));
      bool good = std::abs(glm::dot(N, Vd)) > kMinCos;
      for (const auto& l : points)
        good = good && std::abs(glm::dot(N, glm::normalize(mediump::to_double(l.position - P)))) > kMinCos;
      if (!good) continue;
      ++compared;
      for (int ch = 0; ch < 3; ++ch) {
        const double got = px[4 * i + ch], err = std::abs(got - want[ch]);
        max_rel = std::max(max_rel, err / std::max(std::abs(want[ch]), 1e-3));
        if (!(err <= kRelTol * std::abs(want[ch]) + kAbsTol) && ++failures == 1) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "point %d channel %d: shader %.9g, emulation %.9g", i, ch, got, want[ch]);
          first = buf;
        }
      }
    }
    std::printf("%-7s %-12s scene-lit: max rel difference %.2e over %ld points\n",
                std::string(model_name(c.model)).c_str(), c.preset, max_rel, compared);
    EXPECT_EQ(failures, 0) << model_name(c.model) << " " << c.preset << ": " << first;
    EXPECT_GT(compared, 2000);
  }
}

// The generated scene-lit fragment shader with main() calling the ambient
// entry instead of the light loop: node_oss_<model>_lit_point, then
// node_oss_<model>_ambient(point, oss_test_E_front, oss_test_E_back, radiance).
std::string ambient_shader(std::string fragment, Model model) {
  // main()'s call node_oss_<model>_lit(<point's arguments>, radiance); (the
  // BRDF's thickness argument is 0.0: it reads none).
  const std::string m(model_name(model));
  const std::string call = "  node_oss_" + m + "_lit(", tail = ", radiance);\n";
  const std::size_t at = fragment.find(call);
  const std::size_t end = at == std::string::npos ? at : fragment.find(tail, at);
  EXPECT_NE(end, std::string::npos) << m;
  if (end == std::string::npos) return fragment;
  const std::string args = fragment.substr(at + call.size(), end - at - call.size());
  fragment.replace(at, end + tail.size() - at,
                   "  OssLitPoint oss_p;\n  node_oss_" + m + "_lit_point(" + args +
                       ", oss_p);\n  radiance = vec3(0.0);\n" + "  node_oss_" + m +
                       "_ambient(oss_p, oss_test_E_front, oss_test_E_back, radiance);\n");
  fragment.insert(fragment.find("void main()"), "uniform vec3 oss_test_E_front;\nuniform vec3 oss_test_E_back;\n");
  return fragment;
}

TEST_F(Mediump, AmbientEntryMatchesTheEmulationAndTheCore) {
  // The ambient entry node_oss_<model>_ambient (the three.js target's
  // RE_IndirectDiffuse): (1) the mediump shader at highp against the
  // emulation in fp32, 2e-5 relative + 1e-7 as the light loop above; (2) the
  // highp shader against the core's radiance_ambient, 1e-4 relative + 1e-7 as
  // the GLES parity tests (the thickness 0-2 units, every 16th point a broken
  // bake: 0 on both sides).
  const std::vector<ParityCase> cases = {
      {Model::brdf, "skin1", {}},
      {Model::bssrdf, "skin1", {}},
      {Model::bssrdf, "ketchup", {{"fresnel", std::string("schlick")}, {"mm_per_unit", 60000.0}}},
      {Model::oss, "skin1", {{"rho_ts", 0.05}}},
      {Model::oss, "spectralon", {{"d", 2.0}, {"rho_d", 10.0}}},
  };
  const parity::Points pts = parity::random_points(41, 2.0f);
  const parity::PointBuffers buffers(pts);
  gles::FloatTarget target(kWidth, kHeight);
  const V3<float> camera{0.3f, 0.5f, 4.0f};
  const V3<float> E_front{0.9f, 1.4f, 0.6f}, E_back{0.5f, 0.2f, 1.1f};
  for (const ParityCase& c : cases) {
    for (glsl::Precision precision : {glsl::Precision::mediump, glsl::Precision::highp}) {
      const bool mediump = precision == glsl::Precision::mediump;
      glsl::Options o;
      o.model = c.model;
      o.lights = 4;
      o.precision = precision;
      o.material = make_material(c.preset, c.params);
      const std::string fragment = ambient_shader(glsl::generate(o).fragment, c.model);
      const GLuint program = gles::link_program(parity::point_vertex_shader(o.target),
                                                mediump ? at_highp(fragment) : fragment, parity::point_attributes());
      use_program(program, camera);
      glUniform3f(glGetUniformLocation(program, "oss_test_E_front"), E_front.x, E_front.y, E_front.z);
      glUniform3f(glGetUniformLocation(program, "oss_test_E_back"), E_back.x, E_back.y, E_back.z);
      const std::vector<float> px = parity::draw_points(target);
      glDeleteProgram(program);
      const mediump::Inputs<float> in(c.model, o.material, true);
      const double rel_tol = mediump ? 2e-5 : 1e-4, abs_tol = 1e-7;
      double max_rel = 0.0, mean = 0.0;
      long failures = 0;
      std::string first;
      for (int i = 0; i < kWidth * kHeight; ++i) {
        Vec3 want;
        if (mediump) {
          const V3<float> P = f3(pts.at(pts.P, i)), N = f3(pts.at(pts.N, i)), T = f3(pts.at(pts.T, i));
          const mediump::LitPoint<float> p = mediump::node_lit_point(in, N, T, camera - P, pts.thickness[i]);
          V3<float> r{0.0f, 0.0f, 0.0f};
          mediump::node_ambient(in, p, E_front, E_back, r);
          want = mediump::to_double(r);
        } else {
          const ShadingPoint s = pts.point(i, mediump::to_double(camera));
          want = make_model_ambient(c.model, o.material, s, mediump::to_double(E_front), mediump::to_double(E_back));
        }
        for (int ch = 0; ch < 3; ++ch) {
          const double got = px[4 * i + ch], err = std::abs(got - want[ch]);
          mean += want[ch];
          max_rel = std::max(max_rel, err / std::max(std::abs(want[ch]), 1e-3));
          if (!(err <= rel_tol * std::abs(want[ch]) + abs_tol) && ++failures == 1) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "point %d channel %d: shader %.9g, %s %.9g", i, ch, got,
                          mediump ? "emulation" : "core", want[ch]);
            first = buf;
          }
        }
      }
      std::printf("%-7s %-12s ambient, %s shader against the %s: max rel difference %.2e, mean %.4f\n",
                  std::string(model_name(c.model)).c_str(), c.preset, mediump ? "mediump (at highp)" : "highp",
                  mediump ? "emulation" : "core", max_rel, mean / (3.0 * kWidth * kHeight));
      EXPECT_EQ(failures, 0) << model_name(c.model) << " " << c.preset << ": " << first;
      EXPECT_GT(mean, 0.0);
    }
  }
}

TEST_F(Mediump, Llvmpipe16BitMediumpAgainstTheEmulationIsReported) {
  // Mesa 22.3's llvmpipe lowers mediump to 16-bit floats (its outputs are
  // fp16 values), though not necessarily op for op as the emulation does;
  // reported: the mediump shader on llvmpipe against the emulation in fp16
  // and against the core, in Standard-view display steps, on the harness
  // points (skin1, 4 lights). Asserted: finite, and within 1 step of the
  // emulation on 99% of the samples (a loose check that both are fp16 runs
  // of the same structure).
  const parity::Points pts = parity::random_points(31, 0.0f);
  const parity::PointBuffers buffers(pts);
  gles::FloatTarget target(kWidth, kHeight);
  const V3<float> camera{0.3f, 0.5f, 4.0f}, color{1.0f, 0.9f, 0.8f};
  const float L = 1.0f;
  for (Model model : {Model::brdf, Model::bssrdf, Model::oss}) {
    glsl::Options o;
    o.model = model;
    o.precision = glsl::Precision::mediump;
    o.material = make_material("skin1");
    const GLuint program = gles::link_program(parity::point_vertex_shader(o.target), glsl::generate(o).fragment,
                                              parity::point_attributes());
    use_program(program, camera);
    set_key_light(program, color, L);
    const mediump::Inputs<Half> in(model, o.material);
    const parity::CoreRadiance core = parity::core_radiance(model, o.material);
    long samples = 0, near_emulation = 0, near_core = 0, bad = 0;
    double worst_emulation = 0.0, worst_core = 0.0;
    for (const auto& lp : kKeyLights) {
      const std::vector<float> px = draw_lit_by(target, program, lp);
      const V3<float> light{lp[0], lp[1], lp[2]};
      for (int i = 0; i < kWidth * kHeight; ++i) {
        const V3<float> P = f3(pts.at(pts.P, i)), N = f3(pts.at(pts.N, i)), T = f3(pts.at(pts.T, i));
        const Vec3 emu = mediump::to_double(mediump::node_radiance(in, P, N, T, camera - P, light, color, L));
        const ShadingPoint s = pts.point(i, mediump::to_double(camera));
        const Vec3 want = core(s, PointLight{mediump::to_double(light), mediump::to_double(color), L});
        for (int ch = 0; ch < 3; ++ch) {
          const double got = px[4 * i + ch];
          if (!std::isfinite(got) || got < 0.0) ++bad;
          const double e = std::abs(standard_view(got) - standard_view(emu[ch])) * 255.0;
          const double c = std::abs(standard_view(got) - standard_view(want[ch])) * 255.0;
          ++samples;
          near_emulation += e <= 1.0;
          near_core += c <= 1.0;
          worst_emulation = std::max(worst_emulation, e);
          worst_core = std::max(worst_core, c);
        }
      }
    }
    glDeleteProgram(program);
    std::printf(
        "llvmpipe mediump %-7s: within 1 step of the fp16 emulation %.3f%% (worst %.2f), of the core "
        "%.3f%% (worst %.2f)\n",
        std::string(model_name(model)).c_str(), 100.0 * near_emulation / samples, worst_emulation,
        100.0 * near_core / samples, worst_core);
    EXPECT_EQ(bad, 0) << model_name(model);
    EXPECT_GE(static_cast<double>(near_emulation) / samples, 0.99) << model_name(model);
  }
}

struct SweepResult {
  long samples = 0, within = 0;
  double worst = 0.0;  // display steps
  std::string worst_case;
  float max_intermediate = 0.0f;
  long overflows = 0;
};

V3<float> direction(double theta_deg, double phi_deg) {
  const double t = theta_deg * kPi / 180.0, p = phi_deg * kPi / 180.0;
  return f3(Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)));
}

// The sweep of one model and material. Exact mode: a white key light of
// L = 1 at each distance. Scene-lit (`lit`): a white point light of 4 pi W
// (E = 1/d^2 W m^-2: 100 at 0.1 m, 1 at 1 m, 0.01 at 10 m) and a thickness
// of 5 mm (0.005 units), at 5 of the 9 distances.
SweepResult sweep(Model model, const Material& material, bool lit = false) {
  const mediump::Inputs<Half> in(model, material, lit);
  SweepResult r;
  mediump::stats = {};
  // The shading point at the origin, N = +z, T = +x; the camera 2 units away.
  const V3<float> P{0.0f, 0.0f, 0.0f}, N{0.0f, 0.0f, 1.0f}, T{1.0f, 0.0f, 0.0f}, white{1.0f, 1.0f, 1.0f};
  const float L = 1.0f;
  const double distances[] = {0.1, 0.178, 0.316, 0.562, 1.0, 1.78, 3.16, 5.62, 10.0};
  const parity::CoreRadiance core = parity::core_radiance(model, material);
  const parity::CoreRadianceLit core_lit = parity::core_radiance_lit(model, material);
  const float power = static_cast<float>(4.0 * kPi), thickness = 0.005f;
  // View: theta 0..85 deg in steps of 5 and the silhouette's 87, 88.5 and
  // 89.5 (where Ward's 1/sqrt(NoV) and the grazing cut matter), phi 0..315.
  const double view_thetas[] = {0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85, 87, 88.5, 89.5};
  for (double tv : view_thetas)
    for (int jv = 0; jv < 8; ++jv)
      for (int il = 0; il < 25; ++il)  // light: theta 0..180 deg, both hemispheres
        for (int jl = 0; jl < 8; ++jl) {
          const double pv = 45.0 * jv, tl = 7.5 * il, pl = 45.0 * jl + 22.5;
          const V3<float> V = direction(tv, pv) * 2.0f, Ldir = direction(tl, pl);
          for (double d : distances) {
            if (lit && !(d == 0.1 || d == 0.316 || d == 1.0 || d == 3.16 || d == 10.0)) continue;
            const V3<float> light = Ldir * static_cast<float>(d);
            Vec3 got, want;
            if (lit) {
              got = mediump::to_double(mediump::node_radiance_lit(
                  in, P, N, T, V, {mediump::ScenePoint{light, white, power, 1.0f}}, thickness));
              Light l;
              l.type = LightType::point;
              l.position = mediump::to_double(light);
              l.color = Vec3(1.0);
              l.power = power;
              const double shadow = 1.0;
              const ShadingPoint s{Vec3(0.0), Vec3(0.0, 0.0, 1.0), Vec3(1.0, 0.0, 0.0), mediump::to_double(V),
                                   thickness};
              want = core_lit(s, SceneLights{&l, 1, &shadow});
            } else {
              got = mediump::to_double(mediump::node_radiance(in, P, N, T, V, light, white, L));
              const ShadingPoint s{Vec3(0.0), Vec3(0.0, 0.0, 1.0), Vec3(1.0, 0.0, 0.0), mediump::to_double(V), 0.0};
              want = core(s, PointLight{mediump::to_double(light), Vec3(1.0), L});
            }
            for (int ch = 0; ch < 3; ++ch) {
              const double steps = std::abs(standard_view(got[ch]) - standard_view(want[ch])) * 255.0;
              ++r.samples;
              if (steps <= 1.0) ++r.within;
              if (!(steps <= r.worst)) {
                r.worst = std::isfinite(steps) ? steps : 1e9;
                char buf[240];
                std::snprintf(buf, sizeof buf,
                              "view (%.1f, %.0f) light (%.1f, %.1f) %.3g m ch %d: fp16 %.5g, highp %.5g", tv, pv, tl,
                              pl, d, ch, got[ch], want[ch]);
                r.worst_case = buf;
              }
            }
          }
        }
  r.max_intermediate = mediump::stats.max_abs;
  r.overflows = mediump::stats.overflows;
  return r;
}

void sweep_table(bool lit) {
  std::printf(
      "%s mode:\n| model | preset | within 1 step | worst (steps) | worst case (view, light: theta, phi deg) | "
      "largest fp16 intermediate |\n|---|---|---|---|---|---|\n",
      lit ? "Scene-lit" : "Exact");
  for (Model model : {Model::brdf, Model::bssrdf, Model::oss})
    for (const Preset& p : presets()) {
      // A paper twin differs from its calibrated preset in OSS's d and rho_d
      // alone: the BRDF and the BSSRDF render the two the same.
      if (model != Model::oss && p.paper.empty()) continue;
      const Material material = make_material(p.name);
      const SweepResult r = sweep(model, material, lit);
      const double fraction = static_cast<double>(r.within) / static_cast<double>(r.samples);
      std::printf("| %s | %s | %.4f%% | %.2f | %s | %.0f |\n", std::string(model_name(model)).c_str(),
                  std::string(p.name).c_str(), 100.0 * fraction, r.worst, r.worst_case.c_str(),
                  static_cast<double>(r.max_intermediate));
      EXPECT_GE(fraction, 0.999) << model_name(model) << " " << p.name << ": worst " << r.worst_case;
      EXPECT_EQ(r.overflows, 0) << model_name(model) << " " << p.name;
      EXPECT_LE(r.max_intermediate, mediump::kHalfMax) << model_name(model) << " " << p.name;
    }
}

TEST(MediumpSweep, EveryModelAndPresetWithinOneDisplayStep) { sweep_table(false); }

TEST(MediumpSweep, SceneLitEveryModelAndPresetWithinOneDisplayStep) { sweep_table(true); }

TEST(MediumpExport, BakedConstantsPastFp16AreRefused) {
  glsl::Options o;
  o.model = Model::oss;
  o.precision = glsl::Precision::mediump;
  o.material = make_material("", {{"sigma_s", Vec3(1e4)}, {"sigma_a", Vec3(0.0)}, {"d", 100.0}});
  try {
    glsl::generate(o);
    FAIL() << "a baked f_d past 65504 was exported in mediump";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("oss_f_d"), std::string::npos) << what;
    EXPECT_NE(what.find("65504"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  o.precision = glsl::Precision::highp;
  EXPECT_NO_THROW(glsl::generate(o));  // fp32 holds it
  o.precision = glsl::Precision::mediump;
  o.uniforms = true;  // uniforms are the engine's to keep in range
  EXPECT_NO_THROW(glsl::generate(o));
}

}  // namespace
}  // namespace oss
