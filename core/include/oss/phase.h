// Henyey-Greenstein phase function helpers.
#pragma once

#include <cmath>

namespace oss {

// P(g): the integral of the Henyey-Greenstein phase function over the
// backward hemisphere (paper eq. (5), MODELS.md "Model 3"):
//   P(g) = (1 - g)/(2 g) * ((1 + g)/sqrt(1 + g^2) - 1),  P(0) = 1/2,
// and P(-g) = 1 - P(g).
inline double P_hg(double g) noexcept {
  // Near g = 0 the closed form is 0/0; use its Taylor series
  // (1 - g)(1/2 - g/4 - g^2/4), whose error is below 2e-13 for |g| < 1e-4.
  if (std::abs(g) < 1e-4) return (1.0 - g) * (0.5 - 0.25 * g - 0.25 * g * g);
  return (1.0 - g) / (2.0 * g) * ((1.0 + g) / std::sqrt(1.0 + g * g) - 1.0);
}

}  // namespace oss
