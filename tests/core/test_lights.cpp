// The scene-lit mode (oss/lights.h, the radiance_lit of oss/models.h):
//   1. Blender's falloff of point, spot and sun lights (sample_light);
//   2. light validation (light_problem, validate_light);
//   3. radiance_lit of every model: linearity in the lights, visibility,
//      skipped lights, finiteness and non-negativity over 10^6 random
//      configurations;
//   4. closed forms of the scene-lit models built from the core's helpers
//      (DipoleConstants, R_d, R_d_total, Fdr, f_d), not from the model kernels;
//   5. the exact mode's light distance dL in metres and thickness attenuation;
//   6. the parameter table's mm_per_unit row and modes column.
//
// Tolerances: 1e-12 relative wherever the test and the core evaluate the same
// closed form through a handful of floating-point operations in a different
// order (a few ulps, 1e-16 each, with a wide margin); exact equality where
// both sides perform the same operations on the same values.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "oss/lights.h"
#include "oss/models.h"
#include "oss/presets.h"
#include "sampling.h"

namespace oss {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRel = 1e-12;  // see the top of this file

void expect_rel(const Vec3& got, const Vec3& want, double rel, const std::string& what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], want[c], rel * std::abs(want[c]) + 1e-300) << what << ", channel " << c;
}

void expect_finite_non_negative(const Vec3& v, const std::string& what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_TRUE(std::isfinite(v[c]) && v[c] >= 0.0) << what << ", channel " << c << " = " << v[c];
}

// Lights in Light's field order (type, position, direction, colour, power,
// spot size and blend), the fields a type does not read left at Light's defaults.
Light point_light(const Vec3& position, const Vec3& color, double power) {
  return {LightType::point, position, Light{}.direction, color, power};
}

Light spot_light(const Vec3& position, const Vec3& direction, double size, double blend, const Vec3& color = Vec3(1.0),
                 double power = 1000.0) {
  return {LightType::spot, position, direction, color, power, size, blend};
}

Light sun_light(const Vec3& direction, const Vec3& color, double strength) {
  return {LightType::sun, Light{}.position, direction, color, strength};
}

// Blender's point falloff, transcribed from lights.h's measured formula.
Vec3 point_E(const Vec3& color, double power, double d) { return color * power / (4.0 * kPi * d * d); }

// Cycles 3.4's spot_light_attenuation, transcribed independently of
// oss::spot_attenuation: with c = cos(angle to the axis), c0 = cos(size/2),
// s = (1 - c0) blend, the mask is 0 for c <= c0, else c * smoothstep(0, s, c - c0)
// (GLSL's smoothstep: 0 below edge0, 1 above edge1, a cubic between).
double smoothstep(double edge0, double edge1, double x) {
  if (x <= edge0) return 0.0;
  if (x >= edge1) return 1.0;
  const double t = (x - edge0) / (edge1 - edge0);
  return t * t * (3.0 - 2.0 * t);
}
// Cycles 4.0's (spot_cosine false): smoothstep((c - c0) / s), without the c.
double cycles_spot_mask(double c, double size, double blend, bool cosine = true) {
  const double c0 = std::cos(size / 2.0);
  if (c <= c0) return 0.0;
  return (cosine ? c : 1.0) * smoothstep(0.0, (1.0 - c0) * blend, c - c0);
}

// ---------------------------------------------------------------------------
// 1. Falloff

TEST(Lights, PointFalloffIsInverseSquare) {
  const Vec3 pos(1.0, 2.0, 3.0), color(1.0, 0.5, 0.25);
  const Vec3 u = glm::normalize(Vec3(0.3, -0.4, 0.5));
  for (double d : {1e-3, 0.5, 2.5, 1e3}) {
    const Vec3 P = pos - d * u;
    const LightSample s = sample_light(point_light(pos, color, 500.0), P, Vec3(0, 0, 1));
    // The geometry as stored: P's rounding (1e-16 |pos|) is 3e-13 of d = 1e-3.
    const Vec3 to_light = pos - P;
    const double dist = std::sqrt(glm::dot(to_light, to_light));
    expect_rel(s.E, point_E(color, 500.0, dist), kRel, "E at d = " + std::to_string(d));
    EXPECT_NEAR(s.dist, dist, kRel * dist);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.L[c], to_light[c] / dist, 1e-15) << "L, d = " << d;
    // Inverse square: twice as far, a quarter of the light.
    const LightSample twice = sample_light(point_light(pos, color, 500.0), pos - 2.0 * to_light, Vec3(0, 0, 1));
    expect_rel(twice.E, 0.25 * s.E, kRel, "E at 2 d");
  }
}

TEST(Lights, SunIsConstantAlongItsDirection) {
  const Vec3 dir(1.0, 2.0, -3.0);  // not normalised on purpose
  const Light sun = sun_light(dir, Vec3(0.9, 0.8, 0.7), 3.5);
  for (const Vec3& P : {Vec3(0.0), Vec3(1e6, -3.0, 2.0)}) {
    const LightSample s = sample_light(sun, P, Vec3(0, 0, 1));
    expect_rel(s.E, Vec3(0.9, 0.8, 0.7) * 3.5, kRel, "sun E");
    const Vec3 want_L = -dir / std::sqrt(14.0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.L[c], want_L[c], 1e-15) << "sun L";
    EXPECT_EQ(s.dist, 0.0);  // a sun has no position
  }
}

TEST(Lights, SpotOnItsAxisEqualsThePointLight) {
  const Vec3 pos(0.5, -1.0, 4.0), axis = glm::normalize(Vec3(0.1, 0.2, -1.0));
  for (double blend : {0.0, 0.15, 1.0}) {
    const Light spot = spot_light(pos, 7.0 * axis, kPi / 3.0, blend, Vec3(1.0, 0.6, 0.2), 800.0);
    const LightSample s = sample_light(spot, pos + 3.0 * axis, Vec3(0, 0, 1));
    expect_rel(s.E, point_E(Vec3(1.0, 0.6, 0.2), 800.0, 3.0), kRel, "spot on axis, blend " + std::to_string(blend));
  }
}

TEST(Lights, SpotOutsideItsConeIsBlack) {
  const Vec3 pos(0.0, 0.0, 2.0), axis(0.0, 0.0, -1.0);
  const double size = kPi / 4.0;  // half angle 22.5 deg
  const Light spot = spot_light(pos, axis, size, 0.5);
  for (double angle_deg : {22.6, 45.0, 90.0, 135.0, 180.0}) {
    const double a = angle_deg * kPi / 180.0;
    const Vec3 P = pos + 1.5 * Vec3(std::sin(a), 0.0, -std::cos(a));
    EXPECT_EQ(sample_light(spot, P, Vec3(0, 0, 1)).E, Vec3(0.0)) << angle_deg << " deg off the axis";
  }
}

TEST(Lights, SpotBlendBandIsCyclesSmoothstepOf34And40) {
  const Vec3 pos(0.3, 0.2, 2.0), axis = glm::normalize(Vec3(0.2, -0.1, -1.0));
  const TangentFrame tb = make_tangent_frame(axis, Vec3(1, 0, 0));
  const double d = 1.7;
  for (bool cosine : {true, false})
    for (double size : {kPi / 4.0, kPi / 2.0, kPi}) {
      for (double blend : {0.15, 0.5, 1.0}) {
        Light spot = spot_light(pos, axis, size, blend, Vec3(1.0, 0.5, 0.25), 600.0);
        spot.spot_cosine = cosine;
        for (int k = 0; k <= 200; ++k) {
          const double a = 0.5 * size * k / 200.0;  // axis to edge, the band included
          const Vec3 dir = std::cos(a) * axis + std::sin(a) * (0.6 * tb.T + 0.8 * tb.B);
          const Vec3 P = pos + d * dir;
          const LightSample s = sample_light(spot, P, Vec3(0, 0, 1));
          // c from this test's own geometry: the angle between -L and the axis.
          const double c = glm::dot(-glm::normalize(pos - P), axis);
          const Vec3 point = point_E(Vec3(1.0, 0.5, 0.25), 600.0, d);
          // Absolute in the mask (<= 1): the cubic's slope is at most 1.5 / s,
          // s >= 0.011 here, so a 1e-16 error in c moves the mask by < 1e-13.
          for (int ch = 0; ch < 3; ++ch)
            ASSERT_NEAR(s.E[ch], point[ch] * cycles_spot_mask(c, size, blend, cosine), 1e-12 * point[ch])
                << "size " << size << " blend " << blend << " angle " << a << " cosine " << cosine;
        }
      }
    }
}

TEST(Lights, SpotBlendZeroIsAHardEdge) {
  const Vec3 pos(0.0, 0.0, 1.0), axis(0.0, 0.0, -1.0);
  const double size = kPi / 3.0, half = size / 2.0, d = 2.0;
  const Light spot = spot_light(pos, axis, size, 0.0, Vec3(1.0), 100.0);
  const double inside = half - 1e-6, outside = half + 1e-6;
  const LightSample in = sample_light(spot, pos + d * Vec3(std::sin(inside), 0, -std::cos(inside)), Vec3(0, 0, 1));
  const LightSample out = sample_light(spot, pos + d * Vec3(std::sin(outside), 0, -std::cos(outside)), Vec3(0, 0, 1));
  // Just inside: the whole mask c = cos(angle), no smooth ramp to 0.
  expect_rel(in.E, point_E(Vec3(1.0), 100.0, d) * std::cos(inside), 1e-9, "just inside");
  EXPECT_EQ(out.E, Vec3(0.0));
}

TEST(Lights, FarAndCoincidentLightsAreFinite) {
  const Vec3 N = glm::normalize(Vec3(0.2, 0.3, 1.0));
  const Vec3 P(1.0, -2.0, 0.5);
  const Light far_lights[] = {point_light(Vec3(1e200, -1e200, 1e200), Vec3(1.0), 1000.0),
                              spot_light(Vec3(1e200), Vec3(-1.0), kPi, 0.5)};
  for (const Light& l : far_lights) {
    const LightSample s = sample_light(l, P, N);
    expect_finite_non_negative(s.E, "E of a light 1e200 away");
    EXPECT_TRUE(std::isfinite(s.dist) && s.dist > 1e200);
    EXPECT_NEAR(glm::length(s.L), 1.0, 1e-15);
  }
  // A point at the light: no direction, so L is the fallback N; the distance
  // is clamped (lights.h: 1e-4 scene units) and E finite.
  const Light at[] = {point_light(P, Vec3(1.0, 0.5, 0.0), 1000.0),
                      spot_light(P, -N, kPi / 2.0, 0.2, Vec3(1.0, 0.5, 0.0), 1000.0)};
  for (const Light& l : at) {
    const LightSample s = sample_light(l, P, N);
    EXPECT_EQ(s.dist, 0.0);
    EXPECT_EQ(s.L, N);
    expect_finite_non_negative(s.E, "E at the light");
    // The spot shines along -N, so L = N lies on its axis: mask 1.
    expect_rel(s.E, point_E(Vec3(1.0, 0.5, 0.0), 1000.0, 1e-4), kRel, "E at the light, clamped at 1e-4");
  }
}

// ---------------------------------------------------------------------------
// 2. Validation

struct BadLight {
  Light light;
  std::vector<std::string> fragments;  // besides the light's name
};

TEST(Lights, ProblemNamesTheLightAndTheField) {
  const Light good_point = point_light(Vec3(0, 0, 1), Vec3(1.0), 100.0);
  const Light good_spot = spot_light(Vec3(0, 0, 1), Vec3(0, 0, -1), kPi / 4.0, 0.15);
  const Light good_sun = sun_light(Vec3(0, 0, -1), Vec3(1.0), 3.0);
  auto with = [](Light l, auto&& f) {
    f(l);
    return l;
  };
  const std::vector<BadLight> bad = {
      {with(good_point, [](Light& l) { l.power = kNaN; }), {"power", "nan"}},
      {with(good_point, [](Light& l) { l.power = -1.0; }), {"power", "-1", ">= 0"}},
      {with(good_point, [](Light& l) { l.power = kInf; }), {"power", "finite"}},
      {with(good_sun, [](Light& l) { l.power = -2.0; }), {"power"}},
      {with(good_point, [](Light& l) { l.color = Vec3(1.0, kNaN, 1.0); }), {"colour", "nan"}},
      {with(good_point, [](Light& l) { l.color = Vec3(1.0, 1.0, -0.5); }), {"colour", "-0.5", ">= 0"}},
      {with(good_spot, [](Light& l) { l.color = Vec3(kInf, 1.0, 1.0); }), {"colour", "finite"}},
      {with(good_spot, [](Light& l) { l.direction = Vec3(0.0); }), {"direction"}},
      {with(good_sun, [](Light& l) { l.direction = Vec3(0.0); }), {"direction"}},
      {with(good_point, [](Light& l) { l.position = Vec3(0.0, kNaN, 0.0); }), {"position"}},
      {with(good_spot, [](Light& l) { l.spot_size = 0.0; }), {"spot_size", "pi"}},
      {with(good_spot, [](Light& l) { l.spot_size = -0.5; }), {"spot_size", "-0.5"}},
      {with(good_spot, [](Light& l) { l.spot_size = 3.2; }), {"spot_size", "3.2"}},
      {with(good_spot, [](Light& l) { l.spot_size = kNaN; }), {"spot_size", "nan"}},
      {with(good_spot, [](Light& l) { l.spot_blend = -0.1; }), {"spot_blend", "0 <= spot_blend <= 1"}},
      {with(good_spot, [](Light& l) { l.spot_blend = 1.5; }), {"spot_blend", "1.5"}},
      {with(good_spot, [](Light& l) { l.spot_blend = kNaN; }), {"spot_blend", "nan"}},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const std::string p = light_problem(bad[i].light, "Key");
    EXPECT_NE(p.find("light 'Key'"), std::string::npos) << i << ": " << p;
    for (const auto& f : bad[i].fragments) EXPECT_NE(p.find(f), std::string::npos) << i << ": '" << f << "' in " << p;
    try {
      validate_light(bad[i].light, "Key");
      ADD_FAILURE() << i << ": validate_light did not throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), p) << i;
    }
  }
}

TEST(Lights, GoodLightsHaveNoProblem) {
  std::vector<Light> good = {
      point_light(Vec3(0, 0, 1), Vec3(1.0), 100.0), point_light(Vec3(0.0), Vec3(0.0), 0.0),  // black and off: usable
      spot_light(Vec3(0, 0, 1), Vec3(0, 0, -1), kPi, 0.0), spot_light(Vec3(0, 0, 1), Vec3(0, 1, -1), 1e-6, 1.0),
      sun_light(Vec3(0, 0, -1), Vec3(0.5, 1.0, 2.0), 1e30)};
  Light point_zero_dir = point_light(Vec3(0, 0, 1), Vec3(1.0), 1.0);
  point_zero_dir.direction = Vec3(0.0);  // a point light has no direction to read
  point_zero_dir.spot_size = kNaN;       // nor a cone
  good.push_back(point_zero_dir);
  Light sun_odd_cone = sun_light(Vec3(0, 0, -1), Vec3(1.0), 1.0);
  sun_odd_cone.spot_blend = 7.0;
  good.push_back(sun_odd_cone);
  for (std::size_t i = 0; i < good.size(); ++i) {
    EXPECT_EQ(light_problem(good[i], "Key"), "") << i;
    EXPECT_NO_THROW(validate_light(good[i], "Key")) << i;
    EXPECT_TRUE(light_usable(good[i])) << i;
  }
}

TEST(Lights, UsableAgreesWithProblemOnColourAndPower) {
  for (double v : {kNaN, -1.0, -1e-300, kInf, -kInf}) {
    Light l = point_light(Vec3(0, 0, 1), Vec3(1.0), 1.0);
    l.power = v;
    EXPECT_FALSE(light_usable(l)) << "power " << v;
    EXPECT_NE(light_problem(l, "x"), "");
    l = point_light(Vec3(0, 0, 1), Vec3(1.0, 1.0, v), 1.0);
    EXPECT_FALSE(light_usable(l)) << "colour " << v;
    EXPECT_NE(light_problem(l, "x"), "");
  }
}

// ---------------------------------------------------------------------------
// 3. radiance_lit of every model

using LitFn = std::function<Vec3(const ShadingPoint&, const SceneLights&)>;

struct NamedModel {
  std::string name;
  LitFn lit;
};

template <class ModelT>
NamedModel named(const std::string& name, const Material& m) {
  const ModelT model(m);
  return {name, [model](const ShadingPoint& s, const SceneLights& l) { return model.radiance_lit(s, l); }};
}

std::vector<NamedModel> all_models() {
  std::vector<NamedModel> out;
  for (const char* preset : {"skin1", "marble"}) {
    const Material m = make_material(preset);
    out.push_back(named<BrdfModel>(std::string("brdf/") + preset, m));
    out.push_back(named<BssrdfModel>(std::string("bssrdf/") + preset, m));
    out.push_back(named<OssModel>(std::string("oss/") + preset, m));
  }
  return out;
}

Vec3 lit(const NamedModel& model, const ShadingPoint& s, const std::vector<Light>& lights,
         const std::vector<double>* visibility = nullptr) {
  return model.lit(s, SceneLights{lights.data(), lights.size(), visibility ? visibility->data() : nullptr});
}

// A shading point lit from the front by a point light and a spot and from
// behind by a sun (the far side of the thin body), at a thickness of 0.2 mm.
ShadingPoint test_point() {
  ShadingPoint s;
  s.P = Vec3(0.1, -0.2, 0.3);
  s.N = glm::normalize(Vec3(0.2, 0.1, 1.0));
  s.T = Vec3(1.0, 0.0, 0.0);
  s.V = glm::normalize(Vec3(-0.3, 0.2, 1.0));
  s.thickness = 2e-4;  // scene units (m): 0.2 mm
  return s;
}

std::vector<Light> three_lights(const ShadingPoint& s) {
  return {point_light(s.P + Vec3(0.5, 0.3, 1.2), Vec3(1.0, 0.9, 0.8), 300.0),
          spot_light(s.P + Vec3(-0.4, 0.2, 0.9), -Vec3(-0.4, 0.2, 0.9), kPi / 3.0, 0.3, Vec3(0.7, 1.0, 0.9), 500.0),
          sun_light(Vec3(0.1, 0.2, 1.0), Vec3(1.0, 0.95, 0.9), 4.0)};
}

TEST(LightsLit, EveryTestLightContributes) {
  // The next tests would pass vacuously on black: each light of three_lights()
  // gives every model some radiance, the sun from behind through the body,
  // except to the BRDF model, which has no light from behind.
  const ShadingPoint s = test_point();
  const auto lights = three_lights(s);
  for (const auto& model : all_models())
    for (std::size_t j = 0; j < lights.size(); ++j) {
      const Vec3 r = lit(model, s, {lights[j]});
      if (j == 2 && model.name.rfind("brdf", 0) == 0)
        EXPECT_EQ(r, Vec3(0.0)) << model.name << " lit from behind";
      else
        EXPECT_GT(r.x + r.y + r.z, 0.0) << model.name << " light " << j;
    }
}

TEST(LightsLit, IsLinearInTheLights) {
  test::Rng rng(21);
  for (const auto& model : all_models()) {
    for (int k = 0; k < 200; ++k) {
      ShadingPoint s = test_point();
      s.N = rng.sphere();
      s.V = rng.sphere();
      s.T = rng.sphere();
      s.thickness = 1e-3 * rng.uniform();
      const auto lights = three_lights(s);
      Vec3 sum(0.0);
      for (const Light& l : lights) sum += lit(model, s, {l});
      // 1e-12 relative: the same three terms, summed in the same order.
      expect_rel(lit(model, s, lights), sum, kRel, model.name + " sample " + std::to_string(k));
    }
  }
}

TEST(LightsLit, VisibilityScalesEachLight) {
  const ShadingPoint s = test_point();
  const auto lights = three_lights(s);
  for (const auto& model : all_models()) {
    const Vec3 one[] = {lit(model, s, {lights[0]}), lit(model, s, {lights[1]}), lit(model, s, {lights[2]})};
    const std::vector<double> none_hidden{1.0, 1.0, 1.0}, middle_hidden{1.0, 0.0, 1.0}, half{0.5, 1.0, 1.0};
    EXPECT_EQ(lit(model, s, lights, &none_hidden), lit(model, s, lights)) << model.name;
    expect_rel(lit(model, s, lights, &middle_hidden), one[0] + one[2], kRel, model.name + ", light 1 hidden");
    expect_rel(lit(model, s, lights, &half), 0.5 * one[0] + one[1] + one[2], kRel, model.name + ", light 0 at half");
    const std::vector<double> all_hidden{0.0, 0.0, 0.0};
    EXPECT_EQ(lit(model, s, lights, &all_hidden), Vec3(0.0)) << model.name;
  }
}

TEST(LightsLit, VisibilityOutsideZeroOneIsClamped) {
  // Shadows only remove light: > 1 counts as 1, < 0 and NaN as 0. Exact: the
  // clamped values are the very numbers of the comparison call.
  const ShadingPoint s = test_point();
  const auto lights = three_lights(s);
  for (const auto& model : all_models()) {
    const std::vector<double> wild{2.0, -1.0, kNaN}, tame{1.0, 0.0, 0.0};
    EXPECT_EQ(lit(model, s, lights, &wild), lit(model, s, lights, &tame)) << model.name;
    const std::vector<double> wilder{kInf, -kInf, 1e300}, tamer{1.0, 0.0, 1.0};
    EXPECT_EQ(lit(model, s, lights, &wilder), lit(model, s, lights, &tamer)) << model.name;
  }
}

TEST(LightsLit, UnusableLightsAreSkipped) {
  const ShadingPoint s = test_point();
  const auto good = three_lights(s);
  std::vector<Light> bad;
  for (double v : {kNaN, -1.0, kInf}) {
    Light l = good[0];
    l.power = v;
    bad.push_back(l);
    l = good[1];
    l.color = Vec3(1.0, v, 1.0);
    bad.push_back(l);
    l = good[2];
    l.color = Vec3(v);
    bad.push_back(l);
  }
  for (const auto& model : all_models()) {
    const Vec3 want = lit(model, s, {good[0], good[2]});
    const std::vector<double> vis{1.0, 1.0, 1.0};
    for (std::size_t k = 0; k < bad.size(); ++k) {
      // Exact: the same usable lights are summed in the same order.
      EXPECT_EQ(lit(model, s, {good[0], bad[k], good[2]}), want) << model.name << " bad light " << k;
      EXPECT_EQ(lit(model, s, {good[0], bad[k], good[2]}, &vis), want) << model.name << " bad light " << k;
    }
  }
}

// models.h, SceneLights: "Lights that light_problem() rejects are skipped."
// light_problem also rejects a zero direction (spot, sun) and a spot_size or
// spot_blend out of range; such a spot behind the shaded point's light cone
// must not add light either (a NaN or too wide cone gives negative masks).
TEST(LightsLit, LightsThatLightProblemRejectsAreSkipped) {
  const ShadingPoint s = test_point();
  const auto good = three_lights(s);
  // A spot above the point, pointing away from it (or, for the too wide
  // cone of 4 rad, 100 deg from the way to the point: there Cycles' c is
  // cos(100 deg) < 0, inside the cone since c0 = cos(2) < c).
  const Vec3 behind = s.P + Vec3(0.0, 0.0, 1.0);
  const double a = 100.0 * kPi / 180.0;
  std::vector<Light> rejected = {spot_light(behind, Vec3(0, 0, 1), kNaN, 0.15),
                                 spot_light(behind, Vec3(std::sin(a), 0.0, -std::cos(a)), 4.0, 0.15),
                                 spot_light(behind, Vec3(0, 0, 1), 2.0 * kPi, 0.0),
                                 spot_light(behind, Vec3(0, 0, 1), 4.0, 0.15),
                                 spot_light(behind, Vec3(0.0), kPi / 4.0, 0.15),
                                 spot_light(behind, Vec3(0, 0, -1), kPi / 4.0, 1.5),
                                 spot_light(behind, Vec3(0, 0, -1), kPi / 4.0, kNaN),
                                 sun_light(Vec3(0.0), Vec3(1.0), 3.0)};
  for (const auto& model : all_models()) {
    const Vec3 want = lit(model, s, {good[0], good[2]});
    for (std::size_t k = 0; k < rejected.size(); ++k) {
      ASSERT_NE(light_problem(rejected[k], "x"), "") << k;
      // Alone, a skipped light gives black (a negative spot mask shows here).
      const Vec3 alone = lit(model, s, {rejected[k]});
      expect_finite_non_negative(alone, model.name + " rejected light " + std::to_string(k) + " alone");
      EXPECT_EQ(alone, Vec3(0.0)) << model.name << " rejected light " << k << " alone";
      const Vec3 got = lit(model, s, {good[0], rejected[k], good[2]});
      EXPECT_EQ(got, want) << model.name << " rejected light " << k << " (" << light_problem(rejected[k], "x")
                           << ") was not skipped";
    }
  }
}

// Random lights of every type, usable but hostile: power 0 and 1e30, blend 0
// and 1, a cone of pi, points at the light, lights far away; with back-facing
// N, T parallel to N or zero, and thicknesses 0, 1e-300, 1e6 and NaN.
Light random_light(test::Rng& rng, int i, const ShadingPoint& s) {
  Light l;
  const int type = static_cast<int>(rng.uniform() * 3.0);
  l.type = type == 0 ? LightType::point : (type == 1 ? LightType::spot : LightType::sun);
  const double u = rng.uniform();
  const double dist = u < 0.1 ? 0.0 : (u < 0.15 ? 1e-9 : (u < 0.2 ? 1e200 : 10.0 * rng.uniform()));
  l.position = s.P + dist * rng.sphere();
  l.direction = rng.uniform() < 0.3 ? s.P - l.position + 1e-3 * rng.sphere() : rng.sphere();
  const double c = rng.uniform();
  l.color = c < 0.1 ? Vec3(0.0) : Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0;
  const int p = (i / 3) % 4;
  l.power = p == 0 ? 0.0 : (p == 1 ? 1e30 : 2000.0 * rng.uniform());
  const double z = rng.uniform();
  l.spot_size = z < 0.1 ? kPi : (1.0 - rng.uniform()) * kPi;  // (0, pi]
  const double b = rng.uniform();
  l.spot_blend = b < 0.2 ? 0.0 : (b < 0.4 ? 1.0 : rng.uniform());
  return l;
}

TEST(LightsLit, FiniteAndNonNegativeOverRandomConfigurations) {
  const auto models = all_models();
  test::Rng rng(22);
  const double thickness[] = {0.0, 1e-300, 1e6, kNaN, 1e-3, 0.05};
  // 10^6 configurations per model: half with skin1, half with marble.
  const int n = 1000000 / 2;
  std::vector<Light> lights;
  std::vector<double> vis;
  for (std::size_t k = 0; k < models.size(); ++k) {
    for (int i = 0; i < n; ++i) {
      ShadingPoint s;
      s.P = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0;
      s.N = rng.sphere();
      s.V = i % 11 == 0 ? -s.N : rng.sphere();  // back-facing N, exactly or by chance
      s.T = i % 13 == 0 ? s.N : (i % 17 == 0 ? Vec3(0.0) : rng.sphere());
      s.thickness = thickness[i % 6];
      lights.clear();
      const int count = 1 + i % 4;
      for (int j = 0; j < count; ++j) lights.push_back(random_light(rng, i + j, s));
      vis.clear();
      for (int j = 0; j < count; ++j) vis.push_back(1.5 * rng.uniform() - 0.25);
      const Vec3 r = lit(models[k], s, lights, i % 2 ? &vis : nullptr);
      for (int c = 0; c < 3; ++c)
        ASSERT_TRUE(std::isfinite(r[c]) && r[c] >= 0.0)
            << models[k].name << " sample " << i << " channel " << c << " = " << r[c];
    }
  }
}

// light_usable() accepts every finite colour and power >= 0 and every finite
// position, and the loop clamps an overflowing sum at DBL_MAX (core/src/models/kernels.h:
// "a renderer would rather show white than Inf"). An irradiance that
// overflows to Inf must then not meet a shading value of 0 (Inf * 0 = NaN):
// a light of power DBL_MAX just behind a BRDF surface, or a sun of colour
// 1e200 and strength 1e200 behind it, gives black, not NaN.
TEST(LightsLit, OverflowingIrradianceTimesZeroIsNotNaN) {
  const double big = std::numeric_limits<double>::max();
  const ShadingPoint s = test_point();
  const std::vector<std::pair<std::string, Light>> cases = {
      {"point of power DBL_MAX at the point", point_light(s.P, Vec3(1.0), big)},
      {"point of power DBL_MAX 1 mm behind", point_light(s.P - s.N * 1e-3, Vec3(1.0), big)},
      {"sun of colour 1e200 and strength 1e200 behind", sun_light(s.N, Vec3(1e200), 1e200)},
      {"sun of colour 1e200 and strength 1e200 in front", sun_light(-s.N, Vec3(1e200), 1e200)},
  };
  for (const auto& model : all_models())
    for (const auto& [what, light] : cases) {
      ASSERT_TRUE(light_usable(light)) << what;
      expect_finite_non_negative(lit(model, s, {light}), model.name + ": " + what);
    }
}

// lights.h scales the light vector so that its length does not overflow
// (1e200 works, see FarAndCoincidentLightsAreFinite); the difference of two
// finite positions may itself overflow: a light at x = 1e308 seen from
// x = -1e308 is usable and must give a finite result (it is 2e308 away: black).
TEST(LightsLit, LightsAtOppositeEndsOfDoubleAreFinite) {
  ShadingPoint s = test_point();
  s.P = Vec3(-1e308, 0.0, 0.0);
  s.N = Vec3(1.0, 0.0, 0.0);
  const Light light = point_light(Vec3(1e308, 0.0, 0.0), Vec3(1.0), 1000.0);
  ASSERT_TRUE(light_usable(light));
  for (const auto& model : all_models())
    expect_finite_non_negative(lit(model, s, {light}), model.name + ": light 2e308 away");
}

// Thicknesses beyond any body (a broken bake: NaN counts as 0, see oss.h) make
// the far side dark, not NaN: 1e300 and Inf scene units, for every model, and
// for a material with sigma_a = 0 (Spectralon: sigma_tr = 0, 0 * Inf).
TEST(LightsLit, HugeThicknessDarkensTheFarSide) {
  auto models = all_models();
  const Material spectralon = make_material("spectralon");
  models.push_back(named<BssrdfModel>("bssrdf/spectralon", spectralon));
  models.push_back(named<OssModel>("oss/spectralon", spectralon));
  ShadingPoint s = test_point();
  const Light behind = sun_light(s.N, Vec3(1.0), 3.0);
  for (const auto& model : models) {
    for (double t : {1e300, kInf}) {
      s.thickness = t;
      expect_finite_non_negative(lit(model, s, {behind}), model.name + ", thickness " + (t == kInf ? "inf" : "1e300"));
    }
  }
}

TEST(LightsLit, BatchEqualsScalarWithPointMajorVisibility) {
  const Material m = make_material("marble");
  const BrdfModel brdf(m);
  const BssrdfModel bssrdf(m);
  const OssModel ossm(m);
  test::Rng rng(23);
  const std::size_t n = 500;
  std::vector<ShadingPoint> pts(n);
  std::vector<double> P(3 * n), N(3 * n), T(3 * n), V(3 * n), thick(n), out(3 * n);
  const auto lights = three_lights(test_point());
  std::vector<double> vis(n * lights.size());
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = test_point();
    pts[i].N = rng.sphere();
    pts[i].V = rng.sphere();
    pts[i].thickness = 1e-3 * rng.uniform();
    for (int c = 0; c < 3; ++c) {
      P[3 * i + c] = pts[i].P[c];
      N[3 * i + c] = pts[i].N[c];
      T[3 * i + c] = pts[i].T[c];
      V[3 * i + c] = pts[i].V[c];
    }
    thick[i] = pts[i].thickness;
    for (std::size_t j = 0; j < lights.size(); ++j) vis[i * lights.size() + j] = rng.uniform();
  }
  const ShadingBatch batch{n, {P.data()}, {N.data()}, {T.data()}, {V.data()}, thick.data()};
  const SceneLights scene{lights.data(), lights.size(), vis.data()};
  auto check = [&](const auto& model, const char* name) {
    model.radiance_lit(batch, scene, Vec3OutView{out.data()});
    for (std::size_t i = 0; i < n; ++i) {
      const SceneLights row{lights.data(), lights.size(), vis.data() + i * lights.size()};
      const Vec3 want = model.radiance_lit(pts[i], row);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(out[3 * i + c], want[c]) << name << " point " << i;
    }
    // thickness nullptr means 0 everywhere.
    ShadingBatch no_thickness = batch;
    no_thickness.thickness = nullptr;
    model.radiance_lit(no_thickness, scene, Vec3OutView{out.data()});
    ShadingPoint p0 = pts[7];
    p0.thickness = 0.0;
    const SceneLights row7{lights.data(), lights.size(), vis.data() + 7 * lights.size()};
    const Vec3 want = model.radiance_lit(p0, row7);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(out[3 * 7 + c], want[c]) << name << " without thickness";
  };
  check(brdf, "brdf");
  check(bssrdf, "bssrdf");
  check(ossm, "oss");
}

// ---------------------------------------------------------------------------
// 4. Closed forms of the scene-lit models

// A shading point and a point light at distance d along +N or -N.
struct Frontal {
  ShadingPoint s;
  Light light;
  Vec3 E;
};

Frontal frontal(double side, double thickness) {
  Frontal f;
  f.s.P = Vec3(0.3, -0.1, 0.2);
  f.s.N = glm::normalize(Vec3(0.1, -0.2, 1.0));
  f.s.T = Vec3(1.0, 0.0, 0.0);
  f.s.V = glm::normalize(Vec3(0.3, 0.1, 1.0));
  f.s.thickness = thickness;
  const double d = 0.8;
  f.light = point_light(f.s.P + side * d * f.s.N, Vec3(1.0, 0.8, 0.5), 250.0);
  f.E = point_E(f.light.color, f.light.power, d);
  return f;
}

TEST(LightsClosedForm, OssFrontIsLambertOfFd) {
  const Material m = make_material("skin1", {{"rho_s", 0.0}, {"rho_d", 0.7}, {"d", 0.3}});
  const OssModel model(m);
  const Vec3 fd = f_d(oss_layer(m));
  for (double t : {0.0, 1e-3}) {  // the lit side is not attenuated by the body
    const Frontal f = frontal(+1.0, t);
    const Vec3 got = model.radiance_lit(f.s, SceneLights{&f.light, 1, nullptr});
    expect_rel(got, fd * 0.7 / kPi * f.E, kRel, "oss front, thickness " + std::to_string(t));
  }
}

TEST(LightsClosedForm, OssBackIsTranslucencyThroughTheThickness) {
  for (double mm_per_unit : {1000.0, 10.0}) {
    const Material m = make_material("skin1", {{"rho_s", 0.0}, {"rho_ts", 0.05}, {"mm_per_unit", mm_per_unit}});
    const OssModel model(m);
    const Vec3 fd = f_d(oss_layer(m));
    // sigma_tr = sqrt(3 sigma_a (sigma_a + sigma_s')), Jensen 2001 eq. 4's exponent.
    const Vec3 sigma_tr = glm::sqrt(3.0 * m.sigma_a * (m.sigma_a + m.sigma_s));
    expect_rel(model.sigma_tr(), sigma_tr, kRel, "sigma_tr");
    for (double thickness : {0.0, 2e-4, 0.05}) {
      const Frontal f = frontal(-1.0, thickness);
      const double t_mm = thickness * mm_per_unit;
      const Vec3 want = fd * (20.0 * 0.05 / kPi) * glm::exp(-sigma_tr * t_mm) * f.E;
      const Vec3 got = model.radiance_lit(f.s, SceneLights{&f.light, 1, nullptr});
      expect_rel(got, want, kRel,
                 "oss back, mm_per_unit " + std::to_string(mm_per_unit) + ", thickness " + std::to_string(thickness));
    }
    // Thickness 0: no attenuation at all.
    const Frontal f0 = frontal(-1.0, 0.0);
    expect_rel(model.radiance_lit(f0.s, SceneLights{&f0.light, 1, nullptr}), fd * (20.0 * 0.05 / kPi) * f0.E, kRel,
               "oss back, thickness 0");
  }
}

TEST(LightsClosedForm, BrdfSceneLitEqualsTheExactModeWithEForLightTimesL) {
  const Material m = make_material("skin1", {{"texture_color", Vec3(0.9, 0.7, 0.5)}});
  const BrdfModel model(m);
  test::Rng rng(24);
  for (int k = 0; k < 1000; ++k) {
    ShadingPoint s;
    s.P = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
    s.N = Vec3(0, 0, 1);
    s.T = rng.sphere();
    s.V = rng.hemisphere();
    const Vec3 to_light = (0.2 + 3.0 * rng.uniform()) * rng.hemisphere();
    const Light light = point_light(s.P + to_light, Vec3(1.0, 0.6, 0.3), 400.0);
    const Vec3 E = point_E(light.color, light.power, glm::length(to_light));
    // The exact mode with light_color = E, L = 1.
    const PointLight exact{light.position, E, 1.0};
    expect_rel(model.radiance_lit(s, SceneLights{&light, 1, nullptr}), model.radiance(s, exact), kRel,
               "brdf sample " + std::to_string(k));
  }
}

TEST(LightsClosedForm, BssrdfSceneLitFrontAndBack) {
  for (const char* fresnel : {"exact", "schlick"}) {
    const Material m = make_material("skin1", {{"fresnel", std::string(fresnel)}, {"mm_per_unit", 10.0}});
    const BssrdfModel model(m);
    const DipoleConstants c = DipoleConstants::from(dipole_params(m));
    const FresnelMode mode = std::string(fresnel) == "exact" ? FresnelMode::exact : FresnelMode::schlick;
    const Vec3 N = glm::normalize(Vec3(0.1, -0.2, 1.0));
    const Vec3 V = glm::normalize(Vec3(0.3, 0.1, 1.0));
    const double NoV = glm::dot(N, V);
    const TangentFrame tb = make_tangent_frame(N, Vec3(1, 0, 0));
    const double theta = kPi / 6.0;  // light 30 deg off the normal
    const Vec3 front_dir = std::cos(theta) * N + std::sin(theta) * tb.T;
    const double d = 0.9;
    const Vec3 base = (1.0 - Fdr(m.eta)) * fresnel_transmittance(NoV, m.eta, mode) * R_d_total(c) / kPi;
    for (double thickness : {0.0, 0.01, 0.2}) {
      ShadingPoint s{Vec3(0.2, 0.1, -0.3), N, Vec3(1, 0, 0), V, thickness};
      const Light front = point_light(s.P + d * front_dir, Vec3(1.0, 0.9, 0.8), 150.0);
      const Light back = point_light(s.P - d * front_dir, Vec3(1.0, 0.9, 0.8), 150.0);
      const Vec3 E = point_E(front.color, front.power, d);
      const std::string what = std::string(fresnel) + ", thickness " + std::to_string(thickness);
      expect_rel(model.radiance_lit(s, SceneLights{&front, 1, nullptr}), base * E * std::cos(theta), kRel,
                 "bssrdf front, " + what);
      const double t_mm = thickness * 10.0;
      expect_rel(model.radiance_lit(s, SceneLights{&back, 1, nullptr}),
                 base * E * std::cos(theta) * R_d(c, t_mm) / R_d(c, 0.0), kRel, "bssrdf back, " + what);
    }
  }
}

// ---------------------------------------------------------------------------
// 5. The exact mode: dL in metres and the thickness

// eq. (6) through the core's oss_radiance, with the geometry computed here.
Vec3 exact_oss(const OssModel& model, const ShadingPoint& s, const PointLight& light, double dL, const Vec3& transmit) {
  const Vec3 to_light = light.position - s.P;
  const Vec3 L = glm::normalize(to_light);
  const double NoL = glm::dot(s.N, L);
  const double fw = NoL > 0.0 ? f_ward(model.ward(), s.N, make_tangent_frame(s.N, s.T), L, s.V) : 0.0;
  return oss_radiance(model.f_d(), model.shading(), NoL, dL, fw, light.color, light.L, transmit);
}

std::vector<std::pair<ShadingPoint, PointLight>> exact_configurations(unsigned seed) {
  test::Rng rng(seed);
  std::vector<std::pair<ShadingPoint, PointLight>> out;
  for (int k = 0; k < 500; ++k) {
    ShadingPoint s;
    s.P = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5;
    s.N = rng.sphere();
    s.T = rng.sphere();
    s.V = glm::normalize(s.N + rng.sphere());
    // Distances on both sides of dL_min = 0.5 m, lights in front and behind.
    const double dist = 0.05 + 4.0 * rng.uniform();
    out.push_back({s, PointLight{s.P + dist * rng.sphere(), Vec3(1.0, 0.8, 0.6), 1.0 + rng.uniform()}});
  }
  return out;
}

TEST(LightsExact, MetreSceneIsThePapersForm) {
  const Material m = make_material("skin1", {{"mm_per_unit", 1000.0}});
  const OssModel model(m);
  for (const auto& [s, light] : exact_configurations(25)) {
    const double dist = glm::length(light.position - s.P);
    expect_rel(model.radiance(s, light), exact_oss(model, s, light, dist, Vec3(1.0)), kRel, "metre scene");
  }
}

TEST(LightsExact, CentimetreSceneScaledBy100LooksLikeTheMetreScene) {
  const OssModel metres(make_material("skin1", {{"mm_per_unit", 1000.0}}));
  const OssModel centimetres(make_material("skin1", {{"mm_per_unit", 10.0}}));
  int translucent = 0;
  for (const auto& [s, light] : exact_configurations(26)) {
    ShadingPoint s100 = s;
    s100.P = 100.0 * s.P;
    PointLight light100 = light;
    light100.position = 100.0 * light.position;
    // 1e-12 relative: scaling by 100 rounds the distance, dL^2.5 amplifies it 2.5 x.
    expect_rel(centimetres.radiance(s100, light100), metres.radiance(s, light), kRel, "cm scene");
    if (glm::dot(s.N, light.position - s.P) < 0.0) ++translucent;
  }
  EXPECT_GT(translucent, 100);  // the dL term was exercised alone, behind
  // Without the conversion the centimetre scene would be 100^2.5 darker behind:
  // check that mm_per_unit is what makes the two agree.
  const OssModel wrong(make_material("skin1", {{"mm_per_unit", 1000.0}}));
  const ShadingPoint s{Vec3(0.0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 1), 0.0};
  const PointLight back{Vec3(0, 0, -200.0), Vec3(1.0), 1.0};  // 2 m in centimetres
  const Vec3 want = exact_oss(centimetres, s, back, 2.0, Vec3(1.0));
  expect_rel(centimetres.radiance(s, back), want, kRel, "cm scene, light 2 m behind");
  EXPECT_LT(wrong.radiance(s, back).x, 1e-4 * want.x);
}

TEST(LightsExact, ThicknessAttenuatesOnlyTheTranslucencyTerm) {
  for (double mm_per_unit : {1000.0, 10.0}) {
    const Material m = make_material("skin1", {{"mm_per_unit", mm_per_unit}});
    const OssModel model(m);
    const Vec3 sigma_tr = glm::sqrt(3.0 * m.sigma_a * (m.sigma_a + m.sigma_s));
    for (const auto& [s0, light] : exact_configurations(27)) {
      const double dL = glm::length(light.position - s0.P) * mm_per_unit / 1000.0;
      const Vec3 translucency = light.color * model.f_d() * oss_translucency(m.rho_ts, dL, m.dL_min);
      const Vec3 plain = model.radiance(s0, light);
      for (double thickness : {1e-4, 3e-3}) {
        ShadingPoint s = s0;
        s.thickness = thickness;
        const Vec3 T = glm::exp(-sigma_tr * (thickness * mm_per_unit));
        // radiance(t) = radiance(0) - (1 - T) * translucency: the diffuse and
        // specular terms do not change. Relative to radiance(0), which bounds both.
        const Vec3 want = plain - (1.0 - T) * translucency;
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(model.radiance(s, light)[c], want[c], kRel * plain[c]) << "thickness " << thickness;
        expect_rel(model.radiance(s, light), exact_oss(model, s, light, dL, T), kRel, "exact with thickness");
      }
      // NaN and negative thickness count as 0 (oss.h).
      for (double bad : {kNaN, -1.0}) {
        ShadingPoint s = s0;
        s.thickness = bad;
        EXPECT_EQ(model.radiance(s, light), plain) << "thickness " << bad;
      }
    }
  }
}

// The exact mode's finiteness at the far ends (models.h: evaluation never
// returns NaN or Inf): a key light 1e160 or 1e200 scene units away, where the
// squared distance overflows, and (below) an infinite thickness.
TEST(LightsExact, FarKeyLightIsFinite) {
  const Material m = make_material("skin1");
  const BrdfModel brdf(m);
  const BssrdfModel bssrdf(m);
  const OssModel ossm(m);
  const ShadingPoint s{Vec3(0.0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 1), 0.0};
  for (double d : {1e160, 1e200}) {
    const PointLight light{Vec3(0.0, 0.0, d), Vec3(1.0), 1.0};
    const std::string what = ", light " + std::string(d == 1e160 ? "1e160" : "1e200") + " away";
    expect_finite_non_negative(brdf.radiance(s, light), "brdf" + what);
    expect_finite_non_negative(bssrdf.radiance(s, light), "bssrdf" + what);
    expect_finite_non_negative(ossm.radiance(s, light), "oss" + what);
  }
}

TEST(LightsExact, InfiniteThicknessIsFinite) {
  // sigma_a = 0 (Spectralon) gives sigma_tr = 0: exp(-0 * Inf) must not be NaN.
  for (const char* preset : {"skin1", "spectralon"}) {
    const OssModel model(make_material(preset));
    const ShadingPoint s{Vec3(0.0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 1), kInf};
    const PointLight back{Vec3(0.0, 0.0, -1.0), Vec3(1.0), 1.0};
    expect_finite_non_negative(model.radiance(s, back), std::string("oss/") + preset + ", thickness inf");
  }
}

// ---------------------------------------------------------------------------
// 6. The table

TEST(LightsTable, MmPerUnitRow) {
  const ParamInfo& p = param_info("mm_per_unit");
  EXPECT_EQ(p.type, ParamType::Float);
  EXPECT_EQ(p.default_value.x, 1000.0);
  EXPECT_EQ(p.unit, "mm/unit");
  EXPECT_EQ(p.models, model_bit(Model::oss) | model_bit(Model::bssrdf));
  EXPECT_EQ(p.modes, static_cast<unsigned>(kModeAll));
  // The scaled BSSRDF reads it for the thickness, which its exact mode has not.
  EXPECT_EQ(p.read_exact, model_bit(Model::oss));
  EXPECT_EQ(p.read_scene, model_bit(Model::oss) | model_bit(Model::bssrdf));
  EXPECT_TRUE(p.min_exclusive);
  EXPECT_EQ(p.min, 0.0);
  EXPECT_EQ(make_material().mm_per_unit, 1000.0);
  Material m = make_material();
  try {
    set_param(m, "mm_per_unit", 0.0);
    ADD_FAILURE() << "mm_per_unit = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'mm_per_unit'"), std::string::npos) << e.what();
  }
}

TEST(LightsTable, ModesColumn) {
  int exact_only = 0;
  for (const ParamInfo& p : param_table()) {
    const bool exact = p.name == "dL_min" || p.name == "L_all" || p.name == "k";
    EXPECT_EQ(p.modes, exact ? static_cast<unsigned>(kModeExact) : static_cast<unsigned>(kModeAll)) << p.name;
    exact_only += exact;
  }
  EXPECT_EQ(exact_only, 3);
}

}  // namespace
}  // namespace oss
