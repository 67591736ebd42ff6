// The ambient entry radiance_ambient(s, E_front, E_back) of every model
// (oss/models.h): the scene-lit form's diffuse terms under hemisphere
// irradiance, front * E_front + back * E_back.
//   1. It equals radiance_lit's diffuse part for a sun light along N
//      (E_front) and along -N (E_back), thicknesses 0 to 5 cm, and it has no
//      Ward lobe;
//   2. closed forms with MODELS.md's reference values: a uniform ambient
//      radiance of 1 (E = pi) gives OSS f_d rho_d, the BRDF its albedo, the
//      BSSRDF (1 - Fdr) Ft(NoV) R_d on the lit side;
//   3. the thickness (0: no attenuation; huge: the far side black), the
//      per-channel clamps of E (negative, NaN: 0; Inf: finite), linearity in
//      E, and the batch against the scalar.
//
// Tolerances: 1e-12 relative where both sides evaluate the same products in
// a different order or with NoL a rounding off 1 (a few ulps); 6e-5 absolute
// against MODELS.md's 4-digit reference values (their last digit's half
// unit, 5e-5, plus the rounding of the factor that multiplies them).
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "oss/fresnel.h"
#include "oss/models.h"
#include "oss/presets.h"
#include "sampling.h"

namespace oss {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRel = 1e-12;

void expect_rel(const Vec3& got, const Vec3& want, double rel, const std::string& what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], want[c], rel * std::abs(want[c]) + 1e-300) << what << ", channel " << c;
}

void expect_abs(const Vec3& got, const Vec3& want, double tol, const std::string& what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tol) << what << ", channel " << c;
}

Light sun_toward(const Vec3& L, const Vec3& color, double strength) {
  Light l;
  l.type = LightType::sun;
  l.direction = -L;  // the way it shines: the light is toward L
  l.color = color;
  l.power = strength;
  return l;
}

std::vector<ShadingPoint> points(unsigned seed, int n) {
  test::Rng rng(seed);
  std::vector<ShadingPoint> out;
  for (int k = 0; k < n; ++k) {
    ShadingPoint s;
    s.P = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5;
    s.N = rng.sphere();
    s.T = rng.sphere();
    s.V = glm::normalize(s.N + 0.9 * rng.sphere());
    const double t[] = {0.0, 2e-4, 3e-3, 0.05};
    s.thickness = t[k % 4];
    out.push_back(s);
  }
  return out;
}

// Each model for a material (rho_s = 0: radiance_lit's Ward term is 0).
template <class F>
void for_each_model(const Material& m, F&& f) {
  f(BrdfModel(m), "brdf");
  f(BssrdfModel(m), "bssrdf");
  f(OssModel(m), "oss");
}

// ---------------------------------------------------------------------------
// 1. The per-light form's diffuse terms

TEST(Ambient, EqualsTheLitFormForALightAlongNAndAlongMinusN) {
  for (double mm_per_unit : {1000.0, 10.0}) {
    const Material m = make_material(
        "skin1", {{"rho_s", 0.0}, {"rho_ts", 0.05}, {"rho_d", 0.8}, {"mm_per_unit", mm_per_unit}, {"d", 0.4}});
    for_each_model(m, [&](const auto& model, const char* name) {
      int k = 0;
      for (const ShadingPoint& s : points(23, 400)) {
        const Vec3 N = glm::normalize(s.N);
        const Vec3 E(0.7, 1.3, 2.1);  // a sun's E = colour x strength
        const Light front = sun_toward(N, E, 1.0), back = sun_toward(-N, E, 1.0);
        const std::string what = std::string(name) + " point " + std::to_string(k++) + ", mm_per_unit " +
                                 std::to_string(mm_per_unit) + ", thickness " + std::to_string(s.thickness);
        expect_rel(model.radiance_ambient(s, E, Vec3(0.0)), model.radiance_lit(s, SceneLights{&front, 1, nullptr}),
                   kRel, what + ", E_front");
        expect_rel(model.radiance_ambient(s, Vec3(0.0), E), model.radiance_lit(s, SceneLights{&back, 1, nullptr}), kRel,
                   what + ", E_back");
      }
    });
  }
}

TEST(Ambient, HasNoWardLobe) {
  const Material lobe = make_material("skin1", {{"rho_s", 0.6}, {"alpha_x", 0.1}, {"alpha_y", 0.1}});
  const Material none = make_material("skin1", {{"rho_s", 0.0}, {"alpha_x", 0.1}, {"alpha_y", 0.1}});
  const Vec3 Ef(1.0, 0.5, 0.25), Eb(0.3, 0.2, 0.1);
  for (const ShadingPoint& s : points(5, 100)) {
    EXPECT_EQ(BrdfModel(lobe).radiance_ambient(s, Ef, Eb), BrdfModel(none).radiance_ambient(s, Ef, Eb));
    EXPECT_EQ(OssModel(lobe).radiance_ambient(s, Ef, Eb), OssModel(none).radiance_ambient(s, Ef, Eb));
  }
}

// ---------------------------------------------------------------------------
// 2. Closed forms, MODELS.md's reference values

// A uniform ambient radiance of 1: E_front = E_back = pi.
constexpr double kUniform = kPi;

TEST(Ambient, UniformRadianceGivesOssFdTimesRhoD) {
  // MODELS.md: skin1, g = 0, eta_t = eta_b = 1.3, d = 1.0 mm: f_d = (0.2872, 0.2427, 0.1674).
  const Material m =
      make_material("skin1", {{"d", 1.0}, {"rho_d", 1.0}, {"rho_ts", 0.0}, {"eta_t", 1.3}, {"eta_b", 1.3}, {"g", 0.0}});
  const OssModel model(m);
  ShadingPoint s;
  expect_abs(model.radiance_ambient(s, Vec3(kUniform), Vec3(kUniform)), Vec3(0.2872, 0.2427, 0.1674), 6e-5,
             "oss, uniform radiance 1");
  // rho_d 0.5 halves it; rho_ts adds the far side's 20 rho_ts f_d (thickness 0: not attenuated).
  const OssModel half(make_material(
      "skin1", {{"d", 1.0}, {"rho_d", 0.5}, {"rho_ts", 0.01}, {"eta_t", 1.3}, {"eta_b", 1.3}, {"g", 0.0}}));
  expect_abs(half.radiance_ambient(s, Vec3(kUniform), Vec3(kUniform)),
             Vec3(0.2872, 0.2427, 0.1674) * (0.5 + 20.0 * 0.01), 6e-5, "oss, rho_d 0.5, rho_ts 0.01");
}

TEST(Ambient, UniformRadianceGivesTheBrdfsAlbedo) {
  // MODELS.md: total diffuse reflectance R_d of skin1 (eta 1.3) = (0.4360, 0.2273, 0.1310);
  // the BRDF's albedo is R_d x texture_color. A white Lambert furnace: the albedo itself.
  const BrdfModel skin(make_material("skin1", {{"eta", 1.3}}));
  ShadingPoint s;
  expect_abs(skin.radiance_ambient(s, Vec3(kUniform), Vec3(kUniform)), Vec3(0.4360, 0.2273, 0.1310), 6e-5,
             "brdf skin1");
  expect_rel(skin.radiance_ambient(s, Vec3(kUniform), Vec3(kUniform)), skin.albedo(), kRel, "brdf = albedo");
  // No far side: E_back is not read.
  EXPECT_EQ(skin.radiance_ambient(s, Vec3(0.0), Vec3(1e3)), Vec3(0.0));
}

TEST(Ambient, UniformRadianceGivesTheBssrdfsFrontAndBack) {
  // (1 - Fdr(1.3)) Ft(NoV = 1) R_d: Fdr(1.3) = 0.444763 (MODELS.md), Ft(1) = 1 - ((eta - 1)/(eta + 1))^2.
  const BssrdfModel model(
      make_material("skin1", {{"eta", 1.3}, {"fresnel", std::string("exact")}, {"mm_per_unit", 1000.0}}));
  const double ft = 1.0 - (0.3 / 2.3) * (0.3 / 2.3);
  const Vec3 front = (1.0 - 0.444763) * ft * Vec3(0.4360, 0.2273, 0.1310);
  ShadingPoint s;  // N = V = +z
  expect_abs(model.radiance_ambient(s, Vec3(kUniform), Vec3(0.0)), front, 6e-5, "bssrdf front");
  // Thickness 0: R_d(0)/R_d(0) = 1, the far side as bright as the lit side.
  expect_rel(model.radiance_ambient(s, Vec3(0.0), Vec3(kUniform)), model.radiance_ambient(s, Vec3(kUniform), Vec3(0.0)),
             kRel, "bssrdf back, thickness 0");
  // 1 mm (1e-3 units at 1000 mm per unit): MODELS.md's skin1 R_d(1 mm)/R_d(0) =
  // (0.0220190, 0.0182336, 0.0100962) / (0.0444311, 0.0628239, 0.0892566).
  s.thickness = 1e-3;
  const Vec3 falloff = Vec3(0.0220190, 0.0182336, 0.0100962) / Vec3(0.0444311, 0.0628239, 0.0892566);
  expect_abs(model.radiance_ambient(s, Vec3(0.0), Vec3(kUniform)), front * falloff, 6e-5, "bssrdf back, 1 mm");
}

// ---------------------------------------------------------------------------
// 3. Thickness, clamps, linearity, batch

TEST(Ambient, OssThicknessAttenuatesOnlyTheFarSide) {
  const Material m = make_material("skin1", {{"rho_ts", 0.05}, {"mm_per_unit", 1000.0}});
  const OssModel model(m);
  const Vec3 fd = model.f_d();
  ShadingPoint s;
  for (double t : {0.0, 1e-3, 1e-2}) {
    s.thickness = t;
    const std::string what = "thickness " + std::to_string(t);
    expect_rel(model.radiance_ambient(s, Vec3(2.0), Vec3(0.0)), fd * (m.rho_d / kPi) * 2.0, kRel, "front, " + what);
    expect_rel(model.radiance_ambient(s, Vec3(0.0), Vec3(2.0)),
               fd * (20.0 * 0.05 / kPi) * glm::exp(-model.sigma_tr() * (t * 1000.0)) * 2.0, kRel, "back, " + what);
  }
  // A huge thickness lets nothing through: the far side is black, the lit side unchanged.
  s.thickness = 1e300;
  EXPECT_EQ(model.radiance_ambient(s, Vec3(0.0), Vec3(5.0)), Vec3(0.0));
  expect_rel(model.radiance_ambient(s, Vec3(2.0), Vec3(5.0)), fd * (m.rho_d / kPi) * 2.0, kRel, "huge thickness");
}

TEST(Ambient, NegativeAndNaNIrradianceCountAsZeroPerChannel) {
  const Material m = make_material("skin1", {{"rho_ts", 0.05}});
  for_each_model(m, [&](const auto& model, const char* name) {
    ShadingPoint s;
    s.thickness = 1e-4;
    const Vec3 good = model.radiance_ambient(s, Vec3(1.0, 0.0, 0.0), Vec3(0.0, 0.0, 2.0));
    const Vec3 got = model.radiance_ambient(s, Vec3(1.0, -3.0, kNaN), Vec3(-1.0, kNaN, 2.0));
    EXPECT_EQ(got, good) << name;
    const Vec3 inf = model.radiance_ambient(s, Vec3(kInf), Vec3(kInf));
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(inf[c]) && inf[c] > 0.0) << name << " channel " << c;
  });
}

TEST(Ambient, IsLinearInTheIrradiance) {
  const Material m = make_material("skin1", {{"rho_ts", 0.03}, {"mm_per_unit", 100.0}});
  for_each_model(m, [&](const auto& model, const char* name) {
    for (const ShadingPoint& s : points(9, 200)) {
      const Vec3 Ef(0.4, 0.9, 1.7), Eb(1.1, 0.2, 0.6);
      const Vec3 sum = model.radiance_ambient(s, Ef, Vec3(0.0)) + model.radiance_ambient(s, Vec3(0.0), Eb);
      expect_rel(model.radiance_ambient(s, Ef, Eb), sum, kRel, std::string(name) + " additive");
      expect_rel(model.radiance_ambient(s, 3.0 * Ef, 3.0 * Eb), 3.0 * sum, kRel, std::string(name) + " scaled");
    }
  });
}

TEST(Ambient, BatchEqualsScalar) {
  const Material m = make_material("skin1", {{"rho_ts", 0.03}, {"mm_per_unit", 100.0}});
  const std::vector<ShadingPoint> pts = points(31, 70);
  const std::size_t n = pts.size();
  std::vector<double> P, N, T, V, thick, Ef, Eb, out(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      P.push_back(pts[i].P[c]), N.push_back(pts[i].N[c]), T.push_back(pts[i].T[c]), V.push_back(pts[i].V[c]);
      Ef.push_back(0.1 * static_cast<double>(i) + c), Eb.push_back(0.05 * static_cast<double>(i * c));
    }
    thick.push_back(pts[i].thickness);
  }
  const ShadingBatch batch{n, {P.data()}, {N.data()}, {T.data()}, {V.data()}, thick.data()};
  const double same[3] = {0.3, 0.6, 0.9};
  for_each_model(m, [&](const auto& model, const char* name) {
    model.radiance_ambient(batch, Vec3View{Ef.data()}, Vec3View{Eb.data()}, Vec3OutView{out.data()});
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 want = model.radiance_ambient(pts[i], Vec3View{Ef.data()}[i], Vec3View{Eb.data()}[i]);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(out[3 * i + c], want[c]) << name << " point " << i;
    }
    // Point stride 0: the same irradiance at every point.
    model.radiance_ambient(batch, Vec3View{same, 0, 1}, Vec3View{same, 0, 1}, Vec3OutView{out.data()});
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 want = model.radiance_ambient(pts[i], Vec3(0.3, 0.6, 0.9), Vec3(0.3, 0.6, 0.9));
      for (int c = 0; c < 3; ++c) ASSERT_EQ(out[3 * i + c], want[c]) << name << " broadcast point " << i;
    }
  });
}

}  // namespace
}  // namespace oss
