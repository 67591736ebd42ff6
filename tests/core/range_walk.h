// Walks of the parameter table for the property tests of the core
// (tests/core/test_ranges.cpp, test_table_rows.cpp) and of the exported GLSL
// (tests/glsl/test_gles_ranges.cpp): for each row, the values at and next to
// the ends of its range and the float limits inside it; and a perturbed value.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "oss/params.h"

namespace oss::test {

// One material of the walk and what it is (for failure messages).
struct WalkedMaterial {
  std::string what;
  ParamList overrides;
};

// The boundary values of a Float or Color row: min (or the first double above
// it when the minimum is exclusive), its neighbour inside the range, max, its
// neighbour, and the float32 and double limits that lie inside the range
// (the smallest subnormal and normal, 1 - epsilon, FLT_MAX).
inline std::vector<double> boundary_values(const ParamInfo& p) {
  const double lo = p.min_exclusive ? std::nextafter(p.min, p.max) : p.min;
  std::vector<double> v = {lo, std::nextafter(lo, p.max), p.max, std::nextafter(p.max, p.min)};
  for (double limit :
       {static_cast<double>(FLT_TRUE_MIN), static_cast<double>(FLT_MIN), static_cast<double>(FLT_MIN) * 2.0,
        DBL_TRUE_MIN, DBL_MIN, 1.0 - static_cast<double>(FLT_EPSILON), static_cast<double>(FLT_MAX)}) {
    const bool inside = (p.min_exclusive ? limit > p.min : limit >= p.min) && limit <= p.max;
    if (inside) v.push_back(limit);
  }
  return v;
}

inline std::string digits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Every value a row can take at its boundaries, as overrides: the boundary
// values above (a colour: in every channel, and in its first channel only),
// each choice of an Enum, both values of a Bool.
inline std::vector<WalkedMaterial> row_walk(const ParamInfo& p) {
  std::vector<WalkedMaterial> out;
  const std::string name(p.name);
  auto add = [&](std::string what, ParamValue value) {
    out.push_back({name + " = " + what, {{name, std::move(value)}}});
  };
  switch (p.type) {
    case ParamType::Enum:
      for (auto c : param_choices(p)) add(std::string(c), std::string(c));
      break;
    case ParamType::Bool:
      add("0", 0.0);
      add("1", 1.0);
      break;
    case ParamType::Float:
      for (double x : boundary_values(p)) add(digits(x), x);
      break;
    case ParamType::Color:
      for (double x : boundary_values(p)) {
        add(digits(x) + " (all channels)", Vec3(x));
        add(digits(x) + " (R only)", Vec3(x, p.default_value.y, p.default_value.z));
      }
      break;
  }
  return out;
}

// The single-row walk of every row.
inline std::vector<WalkedMaterial> single_walk() {
  std::vector<WalkedMaterial> out;
  for (const ParamInfo& p : param_table())
    for (auto& w : row_walk(p)) out.push_back(std::move(w));
  return out;
}

// Every pair of rows at their boundaries (both values set at once): the
// rows interact (sigma_a with sigma_s in the dipole, alpha_x with alpha_y in
// Ward), and a walk of single rows would miss their corners.
inline std::vector<WalkedMaterial> pair_walk() {
  std::vector<WalkedMaterial> out;
  const auto& table = param_table();
  for (std::size_t i = 0; i < table.size(); ++i)
    for (std::size_t j = i + 1; j < table.size(); ++j)
      for (const auto& a : row_walk(table[i]))
        for (const auto& b : row_walk(table[j])) {
          WalkedMaterial w{a.what + ", " + b.what, a.overrides};
          w.overrides.push_back(b.overrides[0]);
          out.push_back(std::move(w));
        }
  return out;
}

// A value of row `p` different from the default material's: a Float or
// Color 25% larger (or, at the top of the range, 20% of the way down to the
// minimum; at a minimum of 0, 0.1), the next choice of an Enum, the other
// value of a Bool.
inline double perturbed_value(const ParamInfo& p, double x) {
  if (x > 0.0 && x * 1.25 <= p.max) return x * 1.25;
  if (x > p.min) return x - 0.2 * (x - p.min);
  return p.min + 0.1 * std::min(1.0, p.max - p.min);
}

inline ParamValue perturbed(const ParamInfo& p) {
  const Vec3& x = p.default_value;
  switch (p.type) {
    case ParamType::Enum: {
      const auto choices = param_choices(p);
      return std::string(choices[(static_cast<std::size_t>(x.x) + 1) % choices.size()]);
    }
    case ParamType::Bool:
      return x.x != 0.0 ? 0.0 : 1.0;
    case ParamType::Color:
      return Vec3(perturbed_value(p, x.x), perturbed_value(p, x.y), perturbed_value(p, x.z));
    case ParamType::Float:
      break;
  }
  return perturbed_value(p, x.x);
}

}  // namespace oss::test
