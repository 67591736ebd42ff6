// The free parameters of a fit (fit_free_set.h) and the public lists of
// names: default_free() and fittable() (oss/fit.h).
#include "fit_free_set.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "oss/format.h"
#include "oss/model_info.h"

namespace oss {
namespace fit_detail {
namespace {

const ParamInfo* find_row(std::string_view name) noexcept {
  for (const auto& p : param_table())
    if (p.name == name) return &p;
  return nullptr;
}

double lower_bound_of(const ParamInfo& p) noexcept {
  return p.min_exclusive ? std::nextafter(p.min, std::numeric_limits<double>::infinity()) : p.min;
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

std::string name_problem(std::string_view name, Model model, FitMode mode) {
  const std::string in = "not read by the " + std::string(model_name(model)) + " model in " + mode_text(mode);
  if (name == "alpha") return param_read(param_info("alpha_x"), model, mode_bit(mode)) ? "" : in;
  if (name == "texture_scale") return param_read(param_info("texture_color"), model, mode_bit(mode)) ? "" : in;
  if (name == "gain")
    return model == Model::bssrdf ? ""
                                  : "fit-only for the bssrdf model (the " + std::string(model_name(model)) +
                                        " model's radiance is linear in its own coefficients)";
  const ParamInfo* p = find_row(name);
  if (!p) return "unknown";
  if (p->type == ParamType::Enum) return "a choice, not a number";
  if (p->type == ParamType::Bool) return "a flag, not a number";
  return param_read(*p, model, mode_bit(mode)) ? "" : in;
}

FreeSet make_free_set(Model model, FitMode mode, const Material& start, double gain,
                      const std::vector<std::string>& requested) {
  FreeSet fs;
  fs.names = requested.empty() ? default_free(model, mode) : requested;
  // Every bad name, in one message.
  std::vector<std::string> bad;
  auto given = [&](std::string_view n) { return std::find(fs.names.begin(), fs.names.end(), n) != fs.names.end(); };
  for (std::size_t i = 0; i < fs.names.size(); ++i) {
    const std::string& n = fs.names[i];
    std::string problem = name_problem(n, model, mode);
    if (problem.empty() && std::find(fs.names.begin(), fs.names.begin() + static_cast<std::ptrdiff_t>(i), n) !=
                               fs.names.begin() + static_cast<std::ptrdiff_t>(i))
      problem = "given twice";
    if (problem.empty() && n == "alpha" && (given("alpha_x") || given("alpha_y")))
      problem = "ties alpha_x and alpha_y, which are free themselves";
    if (problem.empty() && n == "texture_scale" && given("texture_color"))
      problem = "scales texture_color, which is free itself";
    if (!problem.empty()) bad.push_back("'" + n + "' (" + problem + ")");
  }
  if (!bad.empty())
    fail(std::string(bad.size() == 1 ? "free parameter " : "free parameters ") + quoted_list(bad) + "; the " +
         std::string(model_name(model)) + " model fits in " + mode_text(mode) + ": " +
         quoted_list(fittable(model, mode)));

  for (const std::string& n : fs.names) {
    if (n == "alpha") {
      const ParamInfo& p = param_info("alpha_x");
      Unknown u;
      u.kind = Unknown::Kind::alpha;
      u.lo = lower_bound_of(p);
      u.hi = p.max;
      u.start = 0.5 * (start.alpha_x + start.alpha_y);
      fs.unknowns.push_back(u);
    } else if (n == "texture_scale") {
      const double mx = std::max({start.texture_color.x, start.texture_color.y, start.texture_color.z});
      if (!(mx > 0.0))
        fail("free parameter 'texture_scale': the starting texture_color is " + fmt(start.texture_color) +
             ", which no scale changes; start from a non-zero texture_color");
      fs.texture_start = start.texture_color;
      Unknown u;
      u.kind = Unknown::Kind::texture_scale;
      u.lo = 0.0;
      u.hi = 1.0 / mx;  // the table's texture_color <= 1 in every channel
      u.start = 1.0;
      fs.unknowns.push_back(u);
    } else if (n == "gain") {
      Unknown u;
      u.kind = Unknown::Kind::gain;
      u.lo = 0.0;
      u.hi = std::numeric_limits<double>::infinity();
      u.start = gain;
      fs.unknowns.push_back(u);
    } else {
      const ParamInfo& p = param_info(n);
      if (p.type == ParamType::Float) {
        Unknown u;
        u.kind = Unknown::Kind::scalar;
        u.scalar = std::get<double Material::*>(p.field);
        u.lo = lower_bound_of(p);
        u.hi = p.max;
        u.start = start.*u.scalar;
        fs.unknowns.push_back(u);
        continue;
      }
      const auto field = std::get<Vec3 Material::*>(p.field);
      const Vec3 v = start.*field;
      // The rho_s * f_s gauge (oss/fit.h): f_s's largest starting channel is held.
      int held = -1;
      if (n == "f_s" && given("rho_s")) {
        held = 0;
        for (int c = 1; c < 3; ++c)
          if (v[c] > v[held]) held = c;
        if (!(v[held] > 0.0))
          fail(
              "free parameters 'rho_s' and 'f_s': the data see only their product, so f_s's largest channel is "
              "held, but the starting f_s is " +
              fmt(v) + "; start from a non-zero f_s");
      }
      for (int c = 0; c < 3; ++c) {
        if (c == held) continue;
        Unknown u;
        u.kind = Unknown::Kind::channel;
        u.color = field;
        u.channel = c;
        u.lo = lower_bound_of(p);
        u.hi = p.max;
        u.start = v[c];
        fs.unknowns.push_back(u);
      }
    }
  }
  return fs;
}

ParamValue value_of(const std::string& name, const Material& m, double gain, double texture_scale) {
  if (name == "alpha") return m.alpha_x;
  if (name == "texture_scale") return texture_scale;
  if (name == "gain") return gain;
  return get_param(m, name);
}

}  // namespace fit_detail

using fit_detail::name_problem;

std::vector<std::string> default_free(Model model, FitMode mode) {
  const auto& names = model_info(model).default_free(mode);
  return {names.begin(), names.end()};
}

std::vector<std::string> fittable(Model model, FitMode mode) {
  std::vector<std::string> out;
  for (const auto& p : param_table())
    if ((p.type == ParamType::Float || p.type == ParamType::Color) && param_read(p, model, mode_bit(mode)))
      out.emplace_back(p.name);
  for (const char* n : {"alpha", "texture_scale", "gain"})
    if (name_problem(n, model, mode).empty()) out.emplace_back(n);
  return out;
}

}  // namespace oss
