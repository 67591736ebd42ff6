// Deterministic random directions and quadrature helpers for the core tests.
#pragma once

#include <cmath>
#include <random>

#include "oss/common.h"

namespace oss::test {

// A fixed-seed generator: every run draws the same samples.
class Rng {
 public:
  explicit Rng(unsigned seed = 12345) : gen_(seed) {}
  double uniform() { return dist_(gen_); }
  // Uniform on the unit sphere.
  Vec3 sphere() {
    const double z = 2.0 * uniform() - 1.0, phi = 2.0 * kPi * uniform();
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
  }
  // Uniform on the hemisphere around +z.
  Vec3 hemisphere() {
    Vec3 v = sphere();
    v.z = std::abs(v.z);
    return v;
  }

 private:
  std::mt19937_64 gen_;
  std::uniform_real_distribution<double> dist_{0.0, 1.0};
};

// Direction at polar angle theta (from +z) and azimuth phi.
inline Vec3 spherical(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Stratified (jittered) Monte Carlo estimate of the directional albedo
//   a(wi) = integral over the hemisphere of f(wi, wo) cos(theta_o) dwo
// with samples uniform in (mu = cos theta_o, phi): one jittered sample in
// each of nu x nphi cells, so dwo = dmu dphi and the estimator is f mu.
template <class F>
double directional_albedo(F&& f, int nu, int nphi, unsigned seed = 7) {
  Rng rng(seed);
  double sum = 0.0;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nphi; ++j) {
      const double mu = (i + rng.uniform()) / nu;
      const double phi = 2.0 * kPi * (j + rng.uniform()) / nphi;
      const double s = std::sqrt(std::max(0.0, 1.0 - mu * mu));
      sum += f(Vec3(s * std::cos(phi), s * std::sin(phi), mu)) * mu;
    }
  }
  return sum * 2.0 * kPi / (static_cast<double>(nu) * nphi);
}

}  // namespace oss::test
