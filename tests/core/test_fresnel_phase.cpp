// Fresnel terms and P(g): MODELS.md reference values and analytic properties.
#include <gtest/gtest.h>

#include "oss/fresnel.h"
#include "oss/phase.h"

namespace oss {
namespace {

// The exact internal diffuse reflectance: light inside a medium of index eta,
// diffuse (cosine-weighted) on the boundary: 2 integral_0^1 Fr(mu, 1/eta) mu dmu.
// Midpoint rule on 2e6 intervals; the kink at the critical angle costs O(h).
double exact_internal_Fdr(double eta) {
  const int n = 2000000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double mu = (i + 0.5) / n;
    sum += fresnel_dielectric(mu, 1.0 / eta) * mu;
  }
  return 2.0 * sum / n;
}

TEST(Phase, ReferenceValues) {
  // MODELS.md, "Reference values": P(g) to 6 digits.
  EXPECT_NEAR(P_hg(0.3), 0.286037, 5e-7);
  EXPECT_NEAR(P_hg(0.5), 0.170820, 5e-7);
  EXPECT_NEAR(P_hg(0.8), 0.050695, 5e-7);
  EXPECT_NEAR(P_hg(0.9), 0.022903, 5e-7);
  EXPECT_DOUBLE_EQ(P_hg(0.0), 0.5);
}

TEST(Phase, SymmetryAndSeriesBranch) {
  for (double g : {1e-6, 5e-5, 0.01, 0.3, 0.77, 0.999, 1.0}) EXPECT_NEAR(P_hg(-g), 1.0 - P_hg(g), 1e-12) << "g = " << g;
  // The series used for |g| < 1e-4 meets the closed form at the threshold.
  const double below = P_hg(0.99999e-4), above = P_hg(1.00001e-4);
  EXPECT_NEAR(below, above, 1e-8);
  EXPECT_DOUBLE_EQ(P_hg(1.0), 0.0);
  EXPECT_DOUBLE_EQ(P_hg(-1.0), 1.0);
}

TEST(Fresnel, FdrReferenceValues) {
  EXPECT_NEAR(Fdr(1.3), 0.444763, 5e-7);
  EXPECT_NEAR(Fdr(1.4), 0.529489, 5e-7);
  EXPECT_NEAR(Fdr(1.0936), 0.182732, 5e-7);
  const double A = (1.0 + Fdr(1.3)) / (1.0 - Fdr(1.3));
  EXPECT_NEAR(A, 2.60206, 5e-6);
}

TEST(Fresnel, ExactInternalDiffuseReflectance) {
  // MODELS.md: the exact internal diffuse reflectance at eta = 1.3 is 0.444457,
  // which the polynomial fit (0.444763) approximates.
  const double exact = exact_internal_Fdr(1.3);
  EXPECT_NEAR(exact, 0.444457, 5e-6);
  EXPECT_NEAR(Fdr(1.3), exact, 5e-4);
}

TEST(Fresnel, FdrBranchesStayInsideUnitInterval) {
  // The two fits meet near eta = 1 (both about 0.0016) and stay in (0, 1)
  // over the table's range [0.4, 3.5].
  EXPECT_NEAR(Fdr(1.0), Fdr(1.0 - 1e-12), 2e-4);
  for (double eta = 0.4; eta <= 3.5; eta += 0.001) {
    EXPECT_GT(Fdr(eta), 0.0) << "eta = " << eta;
    EXPECT_LT(Fdr(eta), 0.99) << "eta = " << eta;
  }
}

TEST(Fresnel, DielectricLimits) {
  for (double eta : {0.5, 1.0936, 1.3, 1.5, 3.5}) {
    const double f0 = ((eta - 1) / (eta + 1)) * ((eta - 1) / (eta + 1));
    EXPECT_NEAR(fresnel_dielectric(1.0, eta), f0, 1e-12);
    EXPECT_NEAR(fresnel_dielectric(0.0, eta), 1.0, 1e-12);
    EXPECT_NEAR(fresnel_schlick(1.0, eta), f0, 1e-12);
    for (double c = -0.5; c <= 1.5; c += 0.01) {
      const double f = fresnel_dielectric(c, eta);
      EXPECT_TRUE(f >= 0.0 && f <= 1.0) << "cos = " << c;
      EXPECT_NEAR(fresnel_transmittance(c, eta) + f, 1.0, 1e-15);
    }
  }
  // Total internal reflection past the critical angle for eta < 1.
  EXPECT_DOUBLE_EQ(fresnel_dielectric(0.5, 1.0 / 1.3), 1.0);
  // Schlick stays within 0.08 of the exact value for eta = 1.3 (its largest
  // error, 0.068, is at cos = 0.11).
  for (double c = 0.0; c <= 1.0; c += 0.01)
    EXPECT_NEAR(fresnel_schlick(c, 1.3), fresnel_dielectric(c, 1.3), 0.08) << "cos = " << c;
}

}  // namespace
}  // namespace oss
