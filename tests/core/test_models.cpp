// The three models as objects: closed-form spot checks, finiteness and
// non-negativity over 10^6 random shading configurations per model
// (degenerate geometry included), and batch == scalar.
#include <gtest/gtest.h>

#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "oss/models.h"
#include "oss/presets.h"
#include "sampling.h"

namespace oss {
namespace {

TEST(Models, BrdfModelClosedForm) {
  const Material m = make_material("skin1", {{"texture_color", Vec3(0.5, 1.0, 1.0)}});
  const BrdfModel model(m);
  const Vec3 albedo = R_d_total(DipoleConstants::from(dipole_params(m))) * Vec3(0.5, 1, 1);
  EXPECT_EQ(model.albedo(), albedo);
  // Light 45 deg off the normal, viewer on the normal, 2 units away.
  const ShadingPoint s{Vec3(0.0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 1)};
  const Vec3 Ldir = glm::normalize(Vec3(1, 0, 1));
  const PointLight light{2.0 * Ldir, Vec3(1.0, 0.8, 0.6), 3.0};
  const double fw = f_ward(ward_params(m), s.N, make_tangent_frame(s.N, s.T), Ldir, s.V);
  const Vec3 want = light.color * 3.0 * Ldir.z * (albedo / kPi + fw);
  const Vec3 got = model.radiance(s, light);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-14);
  // Below the horizon: black.
  const PointLight below{Vec3(1, 0, -1), Vec3(1.0), 3.0};
  EXPECT_EQ(model.radiance(s, below), Vec3(0.0));
}

TEST(Models, BssrdfModelUsesScaledDistance) {
  const Material m = make_material("skin1", {{"k", 2.5}});
  const BssrdfModel model(m);
  const ShadingPoint s{Vec3(1, 2, 3), Vec3(0, 0, 1), Vec3(1, 0, 0), glm::normalize(Vec3(0, 1, 1))};
  // Light below the surface: the far side still receives light (|NoL|).
  const PointLight light{Vec3(1, 2, 3) + Vec3(0, 0.6, -0.8) * 4.0, Vec3(1.0), 2.0};
  const Vec3 want = 2.0 * S_d(model.constants(), 2.5 * 4.0, 0.8, s.V.z);
  const Vec3 got = model.radiance(s, light);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-15 + 1e-12 * want[c]);
  EXPECT_GT(got.x, 0.0);
}

TEST(Models, OssModelComposesEq5AndEq6) {
  const Material m = make_material("skin1", {{"d", 0.3}});
  const OssModel model(m);
  EXPECT_EQ(model.f_d(), f_d(oss_layer(m)));
  const ShadingPoint s{Vec3(0.0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 1)};
  const PointLight back{Vec3(0, 0, -2), Vec3(1.0), 5.0};
  // Back-lit: translucency only, 20 rho_ts / 2^2.5.
  const Vec3 got = model.radiance(s, back);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], model.f_d()[c] * 0.2 / std::pow(2.0, 2.5), 1e-15);
}

// Random shading configurations: full-sphere directions (back-facing and
// grazing ones included), lights near, far and at the shaded point, and
// tangent hints that may be parallel to N or zero.
ShadingPoint random_point(test::Rng& rng, int i, PointLight& light) {
  ShadingPoint s;
  s.P = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0;
  s.N = rng.sphere();
  s.V = i % 11 == 0 ? s.N : rng.sphere();
  s.T = i % 13 == 0 ? s.N : (i % 17 == 0 ? Vec3(0.0) : rng.sphere());
  const double dist = i % 7 == 0 ? 0.0 : (i % 5 == 0 ? 1e-9 : 10.0 * rng.uniform());
  light.position = s.P + dist * rng.sphere();
  if (i % 19 == 0) {  // grazing light: exactly in the tangent plane
    const Vec3 t = make_tangent_frame(s.N, rng.sphere()).T;
    light.position = s.P + t;
  }
  return s;
}

template <class ModelT>
void expect_finite_non_negative(const char* name) {
  test::Rng rng(4);
  // Parameter extremes cycle with the samples.
  const std::vector<Material> materials = {
      make_material("skin1"),
      make_material("spectralon"),
      make_material(
          "ketchup",
          {{"alpha_x", kWardMinAlpha}, {"alpha_y", 1.0}, {"rho_s", 1.0}, {"ward_variant", std::string("duer")}}),
      make_material({}, {{"sigma_a", Vec3(1e4)}, {"sigma_s", Vec3(1e-6)}, {"eta", 0.4}, {"k", 1e4}, {"d", 100.0}}),
      make_material({}, {{"sigma_a", Vec3(0.0)},
                         {"sigma_s", Vec3(1e4)},
                         {"eta", 3.5},
                         {"k", 0.0},
                         {"d", 0.0},
                         {"dL_min", 1e-3},
                         {"rho_ts", 10.0},
                         {"ward_variant", std::string("balanced")}}),
  };
  std::vector<ModelT> models(materials.begin(), materials.end());
  const int n = 1000000;
  for (int i = 0; i < n; ++i) {
    PointLight light{Vec3(0.0), Vec3(1.0), 1.0 + (i % 3)};
    const ShadingPoint s = random_point(rng, i, light);
    const Vec3 r = models[static_cast<std::size_t>(i) % models.size()].radiance(s, light);
    for (int c = 0; c < 3; ++c)
      ASSERT_TRUE(std::isfinite(r[c]) && r[c] >= 0.0) << name << " sample " << i << " channel " << c << " = " << r[c];
  }
}

TEST(Models, BrdfFiniteNonNegative) { expect_finite_non_negative<BrdfModel>("brdf"); }
TEST(Models, BssrdfFiniteNonNegative) { expect_finite_non_negative<BssrdfModel>("bssrdf"); }
TEST(Models, OssFiniteNonNegative) { expect_finite_non_negative<OssModel>("oss"); }

template <class ModelT>
void expect_batch_equals_scalar() {
  const ModelT model(make_material("marble"));
  test::Rng rng(5);
  const std::size_t n = 1000;
  // Structure of arrays: x, y, z blocks of n.
  std::vector<double> P(3 * n), N(3 * n), T(3 * n), V(3 * n), out(3 * n);
  std::vector<ShadingPoint> points(n);
  const PointLight light{Vec3(0.5, 1.0, 2.0), Vec3(1.0, 0.9, 0.8), 2.0};
  for (std::size_t i = 0; i < n; ++i) {
    PointLight unused;
    points[i] = random_point(rng, static_cast<int>(i), unused);
    for (int c = 0; c < 3; ++c) {
      P[c * n + i] = points[i].P[c];
      N[c * n + i] = points[i].N[c];
      T[c * n + i] = points[i].T[c];
      V[c * n + i] = points[i].V[c];
    }
  }
  const auto soa = [n](const std::vector<double>& a) { return Vec3View{a.data(), 1, static_cast<std::ptrdiff_t>(n)}; };
  model.radiance(ShadingBatch{n, soa(P), soa(N), soa(T), soa(V)}, light,
                 Vec3OutView{out.data(), 1, static_cast<std::ptrdiff_t>(n)});
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 want = model.radiance(points[i], light);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(out[c * n + i], want[c]) << i;
  }
}

// The batch blocks (core/src/models/: structure of arrays, the
// exponentials through libmvec, within 3 ulp of std::exp) against the
// scalar formulas of oss/dipole.h, oss/ward.h and oss/oss.h with std::exp:
// 1e-13 relative (a few ulp of each exponential, through a few products).
TEST(Models, BlocksAgreeWithTheScalarFormulas) {
  test::Rng rng(11);
  for (const char* preset : {"skin1", "marble", "ketchup"})
    for (FresnelMode mode : {FresnelMode::exact, FresnelMode::schlick}) {
      Material m = make_material(preset, {{"k", 3.0}});
      m.fresnel = mode;
      const BssrdfModel bssrdf(m);
      const OssModel oss(m);
      const BrdfModel brdf(m);
      const DipoleConstants c = DipoleConstants::from(dipole_params(m));
      for (int i = 0; i < 2000; ++i) {
        ShadingPoint s;
        s.P = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
        s.N = rng.sphere();
        s.V = rng.sphere();
        s.T = rng.sphere();
        s.thickness = i % 2 ? 0.0 : 0.01 * rng.uniform();
        const PointLight light{Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 3.0, Vec3(1.0, 0.9, 0.8), 2.0};
        // The models' own geometry (normalised again: near grazing, Fresnel
        // turns an ulp of NoV into 1e-13).
        const Vec3 to_light = light.position - s.P;
        const double dist = std::sqrt(glm::dot(to_light, to_light));
        s.N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
        s.V = safe_normalize(s.V, s.N);
        const Vec3 L = safe_normalize(to_light, s.N);
        const double NoL = glm::dot(s.N, L), NoV = glm::dot(s.N, s.V);
        const Vec3 want_bssrdf = light.color * light.L * S_d(c, m.k * dist, std::abs(NoL), NoV, mode);
        const double fw = NoL > 0.0 ? f_ward(ward_params(m), s.N, make_tangent_frame(s.N, s.T), L, s.V) : 0.0;
        const Vec3 want_oss =
            oss_radiance(oss.f_d(), oss_shading(m), NoL, dist * m.mm_per_unit * 1e-3, fw, light.color, light.L,
                         thickness_transmittance(sigma_tr_of(m.sigma_a, m.sigma_s), s.thickness * m.mm_per_unit));
        const Vec3 want_brdf = NoL > 0.0 ? light.color * (light.L * NoL) * (brdf.albedo() * kInvPi + fw) : Vec3(0.0);
        const Vec3 got[3] = {bssrdf.radiance(s, light), oss.radiance(s, light), brdf.radiance(s, light)};
        const Vec3 want[3] = {want_bssrdf, want_oss, want_brdf};
        for (int k = 0; k < 3; ++k)
          for (int ch = 0; ch < 3; ++ch)
            ASSERT_NEAR(got[k][ch], want[k][ch], 1e-13 * std::abs(want[k][ch]))
                << preset << " model " << k << " point " << i << " channel " << ch;
      }
    }
}

TEST(Models, BatchEqualsScalar) {
  expect_batch_equals_scalar<BrdfModel>();
  expect_batch_equals_scalar<BssrdfModel>();
  expect_batch_equals_scalar<OssModel>();
}

// The exact mode's light check (oss/lights.h): a key light with a NaN or
// infinite position, or a NaN, infinite or negative colour or intensity,
// gives 0 in all three models, scalar and batch (the light loop skips such a
// Light the same way); point_light_problem() names the value and agrees with
// point_light_usable().
std::vector<std::pair<PointLight, std::string>> unusable_point_lights() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Vec3 pos(0.3, 0.2, 1.5);
  return {
      {{Vec3(nan, 0.0, 1.0), Vec3(1.0), 1.0}, "light_position"},
      {{Vec3(0.0, inf, 1.0), Vec3(1.0), 1.0}, "light_position"},
      {{Vec3(0.0, 0.0, -inf), Vec3(1.0), 1.0}, "light_position"},
      {{pos, Vec3(1.0, nan, 1.0), 1.0}, "light_color"},
      {{pos, Vec3(1.0, 1.0, -0.5), 1.0}, "light_color"},
      {{pos, Vec3(inf, 1.0, 1.0), 1.0}, "light_color"},
      {{pos, Vec3(1.0), nan}, "L (light intensity)"},
      {{pos, Vec3(1.0), -1.0}, "L (light intensity)"},
      {{pos, Vec3(1.0), inf}, "L (light intensity)"},
  };
}

TEST(Models, PointLightProblemNamesTheValue) {
  EXPECT_EQ(point_light_problem(PointLight{}), "");
  EXPECT_TRUE(point_light_usable(PointLight{}));
  EXPECT_EQ(point_light_problem({Vec3(-1e300), Vec3(0.0), 0.0}), "");  // black and far: usable
  EXPECT_EQ(point_light_problem({Vec3(0.0), Vec3(1.7e308), 1.7e308}), "");
  for (const auto& [light, field] : unusable_point_lights()) {
    const std::string problem = point_light_problem(light);
    EXPECT_EQ(problem.rfind(field + " = ", 0), 0u) << problem;
    EXPECT_EQ(problem.find('\n'), std::string::npos) << problem;
    EXPECT_FALSE(point_light_usable(light)) << problem;
  }
  // The value shows enough digits to be seen out of range.
  EXPECT_NE(point_light_problem({Vec3(0.0), Vec3(1.0), -1e-7}).find("-1e-07"), std::string::npos);
}

template <class ModelT>
void expect_unusable_lights_give_zero(const char* name) {
  const ModelT model(make_material("skin1"));
  test::Rng rng(6);
  const std::size_t n = 64;
  std::vector<ShadingPoint> points(n);
  std::vector<double> P(3 * n), N(3 * n), T(3 * n), V(3 * n), thickness(n, 1e-3);
  for (std::size_t i = 0; i < n; ++i) {
    PointLight unused;
    points[i] = random_point(rng, static_cast<int>(i), unused);
    points[i].thickness = 1e-3;
    for (int c = 0; c < 3; ++c) {
      P[3 * i + c] = points[i].P[c];
      N[3 * i + c] = points[i].N[c];
      T[3 * i + c] = points[i].T[c];
      V[3 * i + c] = points[i].V[c];
    }
  }
  const ShadingBatch batch{n, {P.data()}, {N.data()}, {T.data()}, {V.data()}, thickness.data()};
  for (const auto& [light, field] : unusable_point_lights()) {
    std::vector<double> out(3 * n, -1.0);
    model.radiance(batch, light, Vec3OutView{out.data()});
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(model.radiance(points[i], light), Vec3(0.0)) << name << " " << point_light_problem(light);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(out[3 * i + c], 0.0) << name << " " << point_light_problem(light);
    }
  }
}

TEST(Models, UnusablePointLightGivesZero) {
  expect_unusable_lights_give_zero<BrdfModel>("brdf");
  expect_unusable_lights_give_zero<BssrdfModel>("bssrdf");
  expect_unusable_lights_give_zero<OssModel>("oss");
}

// Usable lights at the top of double's range: finite, non-negative radiance
// (white where a product overflows), never Inf, nor NaN from Inf times a zero
// colour channel, in both modes.
template <class ModelT>
void expect_huge_lights_finite(const char* name) {
  const double big = std::numeric_limits<double>::max();
  const ModelT model(make_material("skin1", {{"texture_color", Vec3(0.0, 1.0, 1.0)}}));
  test::Rng rng(7);
  const Light scene[] = {
      {LightType::point, Vec3(0.0, 0.0, 1e-5), Vec3(0.0), Vec3(0.0, 1.0, big), big},
      {LightType::spot, Vec3(0.0, 0.0, 1e-5), Vec3(0.0, 0.0, 1.0), Vec3(big, 0.0, 1.0), big},
      {LightType::sun, Vec3(0.0), Vec3(0.0, 0.0, -1.0), Vec3(big, 0.0, 2.0), big},
  };
  for (int i = 0; i < 2000; ++i) {
    PointLight light;
    ShadingPoint s = random_point(rng, i, light);
    light.color = i % 2 ? Vec3(0.0, big, 1.0) : Vec3(big);
    light.L = i % 3 ? big : 1e300;
    s.thickness = i % 5 ? 0.0 : 1e-3;
    const Vec3 exact = model.radiance(s, light);
    const Vec3 lit = model.radiance_lit(s, SceneLights{scene, 3, nullptr});
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(exact[c]) && exact[c] >= 0.0)
          << name << " exact, sample " << i << " channel " << c << " = " << exact[c];
      ASSERT_TRUE(std::isfinite(lit[c]) && lit[c] >= 0.0)
          << name << " scene-lit, sample " << i << " channel " << c << " = " << lit[c];
    }
    if (i % 2) {
      ASSERT_EQ(exact.x, 0.0) << name << ": a black channel stays black";
    }
  }
}

TEST(Models, HugeLightsGiveFiniteRadiance) {
  expect_huge_lights_finite<BrdfModel>("brdf");
  expect_huge_lights_finite<BssrdfModel>("bssrdf");
  expect_huge_lights_finite<OssModel>("oss");
}

TEST(Models, ModelListComesFromTheEnum) {
  ASSERT_EQ(std::size(kModels), 3u);
  for (std::size_t i = 0; i < std::size(kModels); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(kModels[i]), i);
    EXPECT_EQ(model_from_name(model_name(kModels[i])), kModels[i]);
  }
}

// visit_model builds the class of ModelTypes whose kModel is the model asked
// for; the classes' Python names differ.
TEST(Models, VisitModelBuildsEachModelsClass) {
  const Material material = make_material("skin1");
  std::set<std::string_view> names;
  for (Model m : kModels) {
    const auto [model, name] = visit_model(m, material, [](const auto& built) {
      using ModelT = std::decay_t<decltype(built)>;
      return std::pair(ModelT::kModel, ModelT::kClassName);
    });
    EXPECT_EQ(model, m);
    EXPECT_FALSE(name.empty());
    names.insert(name);
  }
  EXPECT_EQ(names.size(), std::size(kModels));
}

// Each model's derived shader constants: distinct names, a float (its value
// in .x, .y and .z 0) or a vec3, each documented.
TEST(Models, ShaderConstantsAreDocumentedFloatsOrVec3s) {
  const Material material = make_material("skin1");
  for (Model m : kModels)
    for (Mode mode : {Mode::exact, Mode::scene})
      visit_model(m, material, [&](const auto& built) {
        std::set<std::string_view> names;
        for (const DerivedConstant& c : built.shader_constants(mode)) {
          EXPECT_TRUE(names.insert(c.name).second) << c.name;
          EXPECT_TRUE(c.components == 1 || c.components == 3) << c.name;
          if (c.components == 1) {
            EXPECT_TRUE(c.value.y == 0.0 && c.value.z == 0.0) << c.name;
          }
          EXPECT_FALSE(c.doc.empty()) << c.name;
        }
        EXPECT_FALSE(names.empty()) << model_name(m);
      });
}

}  // namespace
}  // namespace oss
