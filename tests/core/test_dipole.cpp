// The Jensen 2001 dipole (model 2): reference values, the total diffuse
// reflectance as the integral of R_d(r), reciprocity and finiteness of S_d.
#include <gtest/gtest.h>

#include "oss/dipole.h"
#include "oss/params.h"
#include "oss/presets.h"
#include "sampling.h"

namespace oss {
namespace {

DipoleConstants constants_of(const char* preset) {
  const Material m = make_material(preset);
  return DipoleConstants::from({m.sigma_a, m.sigma_s, m.eta});
}

void expect_rel(const Vec3& got, const Vec3& want, double rel, const char* what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], rel * std::abs(want[c])) << what << " channel " << c;
}

TEST(Dipole, Skin1ReferenceValues) {
  // MODELS.md: Skin1 R_d(r) in mm^-2 at eta = 1.3, 6 significant digits.
  const DipoleConstants c = constants_of("skin1");
  expect_rel(R_d(c, 0.0), {0.0444311, 0.0628239, 0.0892566}, 1e-5, "R_d(0)");
  expect_rel(R_d(c, 1.0), {0.0220190, 0.0182336, 0.0100962}, 1e-5, "R_d(1 mm)");
}

TEST(Dipole, TotalDiffuseReflectanceReferenceValues) {
  // MODELS.md, 4 decimals.
  const struct {
    const char* preset;
    Vec3 want;
  } cases[] = {
      {"skin1", {0.4360, 0.2273, 0.1310}},
      {"marble", {0.8665, 0.8338, 0.8010}},
      {"ketchup", {0.1638, 0.0063, 0.0018}},
  };
  for (const auto& [preset, want] : cases) {
    const Vec3 got = R_d_total(constants_of(preset));
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], want[ch], 5e-5) << preset << " " << ch;
  }
}

// integral_0^inf 2 pi r R_d(r) dr by composite Simpson after r = c u/(1 - u),
// which maps [0, inf) to [0, 1) and keeps the integrand finite at u -> 1 even
// for sigma_a = 0 (where R_d falls off only as r^-3).
Vec3 integrate_R_d(const DipoleConstants& c) {
  const int n = 400000;      // even
  const double scale = 1.0;  // mm
  auto g = [&](double u) -> Vec3 {
    if (u >= 1.0) return Vec3(0.0);
    const double r = scale * u / (1.0 - u);
    const double dr = scale / ((1.0 - u) * (1.0 - u));
    return 2.0 * kPi * r * R_d(c, r) * dr;
  };
  Vec3 sum = g(0.0) + g(1.0);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * g(static_cast<double>(i) / n);
  return sum / (3.0 * n);
}

TEST(Dipole, IntegralOfRdEqualsTotal) {
  for (const Preset& p : presets()) {
    const DipoleConstants c = constants_of(std::string(p.name).c_str());
    const Vec3 total = R_d_total(c), integral = integrate_R_d(c);
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(integral[ch], total[ch], 1e-4 * total[ch]) << p.name << " channel " << ch;
  }
}

TEST(Dipole, ReciprocityNonNegativityFiniteness) {
  test::Rng rng(2);
  const double coeffs[] = {0.0, 1e-4, 0.01, 1.0, 100.0, 1e4};
  const double radii[] = {0.0, 1e-9, 1e-3, 1.0, 1e3, 1e7};
  long samples = 0;
  for (double sa : coeffs) {
    for (double ss : coeffs) {
      if (sa + ss <= 0.0) continue;  // rejected by the models
      for (double eta : {0.4, 1.0, 1.3, 3.5}) {
        const DipoleConstants c = DipoleConstants::from({Vec3(sa), Vec3(ss), eta});
        for (int i = 0; i < 1200; ++i) {
          const double r = i < 6 ? radii[i] : 10.0 * rng.uniform();
          const double ci = 2.0 * rng.uniform() - 1.0, co = 2.0 * rng.uniform() - 1.0;
          for (FresnelMode m : {FresnelMode::exact, FresnelMode::schlick}) {
            const Vec3 a = S_d(c, r, ci, co, m), b = S_d(c, r, co, ci, m);
            ASSERT_TRUE(std::isfinite(a.x) && a.x >= 0.0) << sa << " " << ss << " " << r;
            ASSERT_EQ(a, b);
            ++samples;
          }
        }
      }
    }
  }
  EXPECT_GE(samples, 300000);
}

TEST(Dipole, ConstantsMatchDefinitions) {
  const DipoleConstants c = constants_of("skin1");
  EXPECT_NEAR(c.A, 2.60206, 5e-6);
  EXPECT_NEAR(c.z_r.x, 1.0 / (0.032 + 0.74), 1e-15);
  EXPECT_NEAR(c.z_v.x, c.z_r.x * (1.0 + 4.0 * c.A / 3.0), 1e-14);
  EXPECT_NEAR(c.sigma_tr.x, std::sqrt(3.0 * 0.032 * 0.772), 1e-15);
  // Ft = 0 at grazing: the diffusion term vanishes there.
  EXPECT_EQ(S_d(c, 0.5, 0.0, 1.0).x, 0.0);
}

}  // namespace
}  // namespace oss
