// The range property test of the exported GLSL (the core's:
// tests/core/test_ranges.cpp): every parameter-table row at the boundaries of
// its range (range_walk.h), for every model, in the exact and the scene-lit
// mode, baked and as uniforms, compiles on Mesa (surfaceless EGL, llvmpipe)
// and shades 4096 points (every 16th with a broken, negative thickness) under
// lights near, behind, inside the cloud of points and 1e18 to 3e37 units
// away with finite, non-negative pixels. Pairs of rows (both at an end of
// their ranges) run as uniforms. gles300 highp; gles100 and mediump share the
// library code and are checked for finiteness by the parity tests. And every
// row reaches the shaders of the models that read it, and no other.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>

#include "../core/range_walk.h"
#include "egl_context.h"
#include "oss/glsl.h"
#include "oss/models.h"
#include "parity_harness.h"

namespace oss {
namespace {

using parity::kHeight;
using parity::kWidth;

// The exact mode's key lights: in front, behind, inside the cloud, far.
const float kKeyLights[][3] = {
    {0.5f, 1.5f, 2.0f}, {0.0f, -1.0f, -2.0f}, {0.2f, 0.1f, 0.3f}, {1e18f, 1e18f, 1e18f}, {3e37f, 0.0f, 0.0f}};

// The scene-lit mode's lights: a point, a spot, a sun, a point inside the
// cloud of points and one 1e18 units away (power 1e36 W: E = 1e-2 here).
parity::Scene scene_lights() {
  parity::Scene s;
  Light point;
  point.position = {0.5, 1.5, 2.0};
  point.power = 300.0;
  Light spot;
  spot.type = LightType::spot;
  spot.position = {-0.4, 2.6, 1.2};
  spot.direction = {0.4, -2.6, -1.2};
  spot.power = 800.0;
  spot.spot_size = 1.0;
  spot.spot_blend = 0.3;
  Light sun;
  sun.type = LightType::sun;
  sun.direction = {0.3, -0.5, -0.8};
  sun.power = 3.0;
  Light inside = point;
  inside.position = {0.3, -0.2, -0.4};
  inside.power = 40.0;
  Light far = point;
  far.position = {1e18, -1e18, 1e18};
  far.power = 1e36;
  s.lights = {point, spot, sun, inside, far};
  s.shadow = {1.0, 0.6, 0.35, 1.0, 1.0};
  s.count = 5;
  return s;
}

struct Tally {
  long materials = 0, pixels = 0, bad = 0;
  std::string first_bad;
};

class GlesRanges : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    context_ = std::make_unique<gles::EglContext>();
    if (context_->ok()) {
      points_ = std::make_unique<parity::Points>(parity::random_points(31, 2.0f));
      buffers_ = std::make_unique<parity::PointBuffers>(*points_);
      target_ = std::make_unique<gles::FloatTarget>(kWidth, kHeight);
    }
  }
  static void TearDownTestSuite() {
    target_.reset();
    buffers_.reset();
    points_.reset();
    context_.reset();
  }
  void SetUp() override {
    if (!context_->ok()) GTEST_SKIP() << "no headless OpenGL ES context: " << context_->error();
  }

  // Draws the points with `program` (its material inputs already set) under
  // every light set of the mode, and counts non-finite or negative pixels.
  static void shade(GLuint program, bool scene, const std::string& what, Tally& t,
                    std::vector<float>* all_pixels = nullptr) {
    glUseProgram(program);
    glUniform2f(glGetUniformLocation(program, "u_viewport"), kWidth, kHeight);
    glUniform3f(glGetUniformLocation(program, "oss_camera_position"), 0.3f, 0.5f, 4.0f);
    auto draw_and_count = [&](const char* light) {
      glClearColor(-1.0f, -1.0f, -1.0f, -1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      glDrawArrays(GL_POINTS, 0, kWidth * kHeight);
      const std::vector<float> px = target_->read();
      if (all_pixels) all_pixels->insert(all_pixels->end(), px.begin(), px.end());
      for (int i = 0; i < kWidth * kHeight; ++i)
        for (int c = 0; c < 3; ++c) {
          ++t.pixels;
          const float v = px[4 * i + c];
          if (std::isfinite(v) && v >= 0.0f) continue;
          if (++t.bad == 1) {
            char buf[300];
            std::snprintf(buf, sizeof buf, "%s, %s: pixel %d channel %d = %g", what.c_str(), light, i, c, v);
            t.first_bad = buf;
          }
        }
    };
    if (scene) {
      set_light_uniforms(program, scene_lights());
      draw_and_count("scene lights");
      return;
    }
    glUniform3f(glGetUniformLocation(program, "oss_light_color"), 1.0f, 0.9f, 0.8f);
    glUniform1f(glGetUniformLocation(program, "oss_light_L"), 2.0f);
    for (const auto& lp : kKeyLights) {
      glUniform3fv(glGetUniformLocation(program, "oss_light_position"), 1, lp);
      char light[80];
      std::snprintf(light, sizeof light, "key light at (%g, %g, %g)", lp[0], lp[1], lp[2]);
      draw_and_count(light);
    }
  }

  static glsl::Options options(Model m, bool scene, bool uniforms, const Material& material) {
    glsl::Options o;
    o.model = m;
    o.target = glsl::Target::gles300;
    o.uniforms = uniforms;
    o.lights = scene ? 5 : 0;
    o.material = material;
    return o;
  }

  static GLuint program_of(const glsl::Options& o) {
    return gles::link_program(parity::point_vertex_shader(o.target), glsl::generate(o).fragment,
                              parity::point_attributes());
  }

  // Every walked material that the models accept, for every model and mode:
  // baked (one shader each) or as uniforms of one shader per model and mode.
  static Tally walk(const std::vector<test::WalkedMaterial>& materials, bool baked) {
    Tally t;
    for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
      for (bool scene : {false, true}) {
        GLuint shared = baked ? 0 : program_of(options(m, scene, true, make_material()));
        std::set<std::string> compiled;  // baked: a shader already run (e.g. 1e-300 and 0 bake alike)
        for (const auto& w : materials) {
          // Rows the model does not read cannot change its shader.
          bool read = true;
          for (const auto& [name, value] : w.overrides) read &= (param_info(name).models & model_bit(m)) != 0;
          if (!read) continue;
          // Baked: a colour at a boundary in every channel only (the literals
          // are the same, one per channel).
          if (baked && w.what.find("(R only)") != std::string::npos) continue;
          const Material material = make_material({}, w.overrides);
          const glsl::Options o = options(m, scene, !baked, material);
          try {
            (void)glsl::shader_inputs(m, material, false, scene ? glsl::Lighting::scene : glsl::Lighting::exact);
          } catch (const std::invalid_argument&) {
            continue;  // sigma_a + sigma_s below kMinExtinction: the core's test checks the message
          }
          const std::string what = std::string(model_name(m)) + (scene ? " scene-lit" : " exact") +
                                   (baked ? " baked, " : " uniforms, ") + w.what;
          GLuint program = shared;
          if (baked) {
            try {
              const std::string fragment = glsl::generate(o).fragment;
              if (!compiled.insert(fragment).second) continue;
              program = gles::link_program(parity::point_vertex_shader(o.target), fragment, parity::point_attributes());
            } catch (const std::exception& e) {
              ADD_FAILURE() << what << ": the generated shader does not build: " << e.what();
              continue;
            }
          } else {
            glUseProgram(program);
            parity::set_material_uniforms(program, o);
          }
          ++t.materials;
          shade(program, scene, what, t);
          if (baked) glDeleteProgram(program);
        }
        if (!baked) glDeleteProgram(shared);
      }
    return t;
  }

  static std::unique_ptr<gles::EglContext> context_;
  static std::unique_ptr<parity::Points> points_;
  static std::unique_ptr<parity::PointBuffers> buffers_;
  static std::unique_ptr<gles::FloatTarget> target_;
};
std::unique_ptr<gles::EglContext> GlesRanges::context_;
std::unique_ptr<parity::Points> GlesRanges::points_;
std::unique_ptr<parity::PointBuffers> GlesRanges::buffers_;
std::unique_ptr<gles::FloatTarget> GlesRanges::target_;

void report(const char* walk, const Tally& t, long at_least = 500) {
  std::printf("%s: %ld material-model-mode runs, %ld pixel channels, %ld non-finite or negative\n", walk, t.materials,
              t.pixels, t.bad);
  EXPECT_EQ(t.bad, 0) << t.first_bad;
  EXPECT_GT(t.materials, at_least);
}

TEST_F(GlesRanges, EveryRowReachesTheShadersOfTheModelsThatReadIt) {
  // As tests/core/test_table_rows.cpp for the core: a perturbed row changes
  // the pixels of every baked shader whose model reads it in that mode
  // (param_read, or a row it follows), and leaves the shader of every other
  // model byte for byte the same.
  int changed = 0, same = 0;
  for (const ParamInfo& p : param_table())
    for (Model m : {Model::brdf, Model::bssrdf, Model::oss})
      for (bool scene : {false, true}) {
        const unsigned mode = scene ? kModeScene : kModeExact;
        bool reads = param_read(p, m, mode);
        for (const ParamInfo& q : param_table())
          if (q.follows == p.name) reads |= param_read(q, m, mode);
        const std::string what =
            std::string(p.name) + " in " + std::string(model_name(m)) + (scene ? " scene-lit" : " exact");
        const glsl::Options base = options(m, scene, false, make_material());
        const glsl::Options perturbed =
            options(m, scene, false, make_material({}, {{std::string(p.name), test::perturbed(p)}}));
        const std::string a = glsl::generate(base).fragment, b = glsl::generate(perturbed).fragment;
        if (!reads) {
          EXPECT_EQ(a, b) << what << ": not read, yet the shader changes";
          ++same;
          continue;
        }
        std::vector<float> pixels[2];
        for (int i = 0; i < 2; ++i) {
          const GLuint program = gles::link_program(parity::point_vertex_shader(glsl::Target::gles300), i ? b : a,
                                                    parity::point_attributes());
          Tally t;
          shade(program, scene, what, t, &pixels[i]);
          glDeleteProgram(program);
          EXPECT_EQ(t.bad, 0) << t.first_bad;
        }
        EXPECT_NE(pixels[0], pixels[1]) << what << ": read, yet the pixels do not change";
        ++changed;
      }
  std::printf("%d (row, model, mode) shaders change with their row, %d stay the same\n", changed, same);
}

TEST_F(GlesRanges, EveryRowAtItsBoundariesBakedIsFiniteAndNonNegative) {
  report("single-row walk, baked (distinct shaders)", walk(test::single_walk(), true), 150);
}

TEST_F(GlesRanges, EveryRowAtItsBoundariesAsUniformsIsFiniteAndNonNegative) {
  report("single-row walk, uniforms", walk(test::single_walk(), false));
}

TEST_F(GlesRanges, EveryPairOfRowsAtTheEndsOfTheirRangesIsFiniteAndNonNegative) {
  // The pair walk of the core's test, with each row at the two ends of its
  // range only (min or the double above it, max; every choice of an Enum).
  std::vector<test::WalkedMaterial> pairs;
  for (auto& w : test::pair_walk()) {
    bool ends = true;
    for (const auto& [name, value] : w.overrides) {
      const ParamInfo& p = param_info(name);
      const double lo = p.min_exclusive ? std::nextafter(p.min, p.max) : p.min;
      const double x = std::holds_alternative<Vec3>(value)     ? std::get<Vec3>(value).x
                       : std::holds_alternative<double>(value) ? std::get<double>(value)
                                                               : lo;
      const bool all = !std::holds_alternative<Vec3>(value) || std::get<Vec3>(value) == Vec3(x);
      ends &= all && (p.type == ParamType::Enum || p.type == ParamType::Bool || x == lo || x == p.max);
    }
    if (ends) pairs.push_back(std::move(w));
  }
  report("pair walk at the ends, uniforms", walk(pairs, false));
}

}  // namespace
}  // namespace oss
