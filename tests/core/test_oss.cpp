// The OSS model (model 3): eq. (5) reference values, limits and safeguards,
// and the eq. (6) composition.
#include <gtest/gtest.h>

#include "oss/oss.h"
#include "sampling.h"

namespace oss {
namespace {

OssLayer skin1(double d) { return {{0.032, 0.17, 0.48}, {0.74, 0.88, 1.01}, 0.0, d, 1.3, 1.3}; }

TEST(OssFd, ReferenceValues) {
  // MODELS.md: reading A, Skin1, g = 0, eta_t = eta_b = 1.3, 4 decimals.
  const Vec3 a = f_d(skin1(0.1)), b = f_d(skin1(1.0));
  const Vec3 want_a{0.2480, 0.2418, 0.2274}, want_b{0.2872, 0.2427, 0.1674};
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a[c], want_a[c], 5e-5) << "d = 0.1, channel " << c;
    EXPECT_NEAR(b[c], want_b[c], 5e-5) << "d = 1.0, channel " << c;
  }
}

TEST(OssFd, ThinLayerLimit) {
  // d -> 0 gives (1 - Fdr_t) Fdr_b.
  const double limit = (1.0 - Fdr(1.3)) * Fdr(1.3);
  const Vec3 zero = f_d(skin1(0.0));
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(zero[c], limit);
  const Vec3 tiny = f_d(skin1(1e-9));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(tiny[c], limit, 1e-8);
}

TEST(OssFd, AgreesWithReadingEToFirstOrder) {
  // A and E share value and slope at d = 0, so |A - E| = O(d^2): shrinking d
  // by 10 shrinks the gap by about 100 (we allow 60).
  for (double eta : {1.0936, 1.3, 1.4}) {
    OssLayer l = skin1(0.0);
    l.eta_t = l.eta_b = eta;
    for (double d : {1e-1, 1e-2}) {
      l.d = d;
      const Vec3 gap = glm::abs(f_d(l) - f_d_exact(l));
      l.d = d / 10;
      const Vec3 gap_small = glm::abs(f_d(l) - f_d_exact(l));
      for (int c = 0; c < 3; ++c) EXPECT_LT(gap_small[c], gap[c] / 60.0) << "d " << d << " c " << c;
    }
    // Slopes at d = 0 agree: (f(h) - f(0))/h for the two readings.
    const double h = 1e-6;
    l.d = 0.0;
    const Vec3 a0 = f_d(l), e0 = f_d_exact(l);
    l.d = h;
    const Vec3 sa = (f_d(l) - a0) / h, se = (f_d_exact(l) - e0) / h;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sa[c], se[c], 1e-5) << "slope, channel " << c;
  }
}

TEST(OssFd, SafeguardsKeepThickLayersFiniteAndNonNegative) {
  test::Rng rng(3);
  const double coeffs[] = {0.0, 1e-3, 0.5, 10.0, 1e4};
  long samples = 0;
  for (double sa : coeffs)
    for (double ss : coeffs)
      for (double d : {0.0, 0.01, 1.0, 10.0, 100.0})
        for (int i = 0; i < 200; ++i) {
          const double g = 2.0 * rng.uniform() - 1.0;
          const OssLayer l{
              Vec3(sa), Vec3(ss), i == 0 ? 1.0 : g, d, 0.4 + 3.1 * rng.uniform(), 0.4 + 3.1 * rng.uniform()};
          for (const Vec3& f : {f_d(l), f_d_exact(l)}) {
            ASSERT_TRUE(std::isfinite(f.x) && f.x >= 0.0) << sa << " " << ss << " " << d;
            ++samples;
          }
        }
  EXPECT_GE(samples, 50000);
  // Past d = 1/sigma_a the cubic stays at its maximum 1/(3 sigma_a).
  EXPECT_DOUBLE_EQ(f_d_channel(1.0, 1.0, 0.5, 5.0, 0.0, 0.0), 0.5 / 3.0);
}

TEST(OssEq6, TranslucencyFactor) {
  // MODELS.md: 20 * 0.01 / dL^2.5 = 0.2 at dL = 1; clamped below dL_min.
  EXPECT_DOUBLE_EQ(oss_translucency(0.01, 1.0, 0.5), 0.2);
  EXPECT_DOUBLE_EQ(oss_translucency(0.01, 0.0, 0.5), oss_translucency(0.01, 0.5, 0.5));
  EXPECT_NEAR(oss_translucency(0.01, 4.0, 0.5), 0.2 / 32.0, 1e-15);
}

TEST(OssEq6, Composition) {
  const Vec3 fd{0.3, 0.2, 0.1};
  const OssShading s{1.0, 0.01, Vec3(0.5), 0.5, false};
  const Vec3 color{1.0, 0.5, 2.0};
  // Front-lit: diffuse + translucency + specular (L on the specular only).
  const Vec3 r = oss_radiance(fd, s, 0.5, 1.0, 2.0, color, 3.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r[c], color[c] * (fd[c] * (0.5 + 0.2) + 0.5 * 3.0 * 0.5 * 2.0), 1e-15);
  // Back-lit: only the translucency term remains (NoL clamped at 0).
  const Vec3 back = oss_radiance(fd, s, -0.7, 1.0, 0.0, color, 3.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(back[c], color[c] * fd[c] * 0.2, 1e-15);
  // L_all puts L on every term.
  OssShading all = s;
  all.L_all = true;
  const Vec3 r_all = oss_radiance(fd, all, 0.5, 1.0, 2.0, color, 3.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r_all[c], color[c] * 3.0 * (fd[c] * 0.7 + 0.5 * 0.5 * 2.0), 1e-14);
}

}  // namespace
}  // namespace oss
