// The free parameters of a fit (oss/fit.h): the solver's scalar unknowns of
// the names a caller frees, with their bounds from the parameter table, and
// the checks of those names. Private to oss::fit (fit.cpp, fit_free_set.cpp).
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "oss/fit.h"

namespace oss::fit_detail {

[[noreturn]] inline void fail(const std::string& msg) { throw std::invalid_argument(msg); }

inline std::string mode_text(FitMode m) { return m == FitMode::exact ? "the exact mode" : "the scene-lit mode"; }

// One scalar unknown of the solver.
struct Unknown {
  enum class Kind { scalar, channel, alpha, texture_scale, gain };
  Kind kind = Kind::scalar;
  double Material::*scalar = nullptr;  // scalar
  Vec3 Material::*color = nullptr;     // channel
  int channel = 0;
  double lo = 0.0, hi = 0.0, start = 0.0;
};

struct FreeSet {
  std::vector<std::string> names;
  std::vector<Unknown> unknowns;
  Vec3 texture_start{1.0};

  // The material and gain of the unknowns x, each projected onto its bounds
  // first (the numeric differences step past them; see oss/fit.h).
  void apply(const double* x, Material& m, double& gain) const noexcept {
    for (std::size_t k = 0; k < unknowns.size(); ++k) {
      const Unknown& u = unknowns[k];
      double v = x[k];
      v = v >= u.lo ? std::min(v, u.hi) : u.lo;  // NaN goes to lo
      switch (u.kind) {
        case Unknown::Kind::scalar:
          m.*u.scalar = v;
          break;
        case Unknown::Kind::channel:
          (m.*u.color)[u.channel] = v;
          break;
        case Unknown::Kind::alpha:
          m.alpha_x = m.alpha_y = v;
          break;
        case Unknown::Kind::texture_scale:
          // min(.., 1): s = 1/max may round the largest channel a hair above 1.
          m.texture_color = glm::min(texture_start * v, Vec3(1.0));
          break;
        case Unknown::Kind::gain:
          gain = v;
          break;
      }
    }
  }
};

// The unknowns of the names `requested` (the model's default free set where
// empty) from `start` and `gain`; throws std::invalid_argument naming every
// bad name, and the names the model fits in the mode.
FreeSet make_free_set(Model model, FitMode mode, const Material& start, double gain,
                      const std::vector<std::string>& requested);

// A free name's value in a material (a number or a colour).
ParamValue value_of(const std::string& name, const Material& m, double gain, double texture_scale);

// Why `name` cannot be fitted for the model in the mode, or "".
std::string name_problem(std::string_view name, Model model, FitMode mode);

}  // namespace oss::fit_detail
