// The free formulas of the core, with keyword arguments named as in MODELS.md
// and defaults and range checks taken from the parameter table.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.h"
#include "convert.h"
#include "oss/dipole.h"
#include "oss/fresnel.h"
#include "oss/oss.h"
#include "oss/phase.h"
#include "oss/ward.h"

namespace oss::py_bind {
namespace {

// A material made of the table's defaults and these parameters, each checked
// against its table row by the core (ValueError naming it).
Material material_of(std::initializer_list<std::pair<const char*, py::handle>> values) {
  ParamList list;
  for (const auto& [name, obj] : values) list.emplace_back(name, to_param_value(name, obj));
  return make_material({}, list);
}

// A table default as a Python keyword default.
py::object default_of(std::string_view name) {
  const ParamInfo& info = param_info(name);
  if (info.type == ParamType::Color) return to_tuple(info.default_value);
  if (info.type == ParamType::Enum)
    return py::str(std::string(param_choices(info)[static_cast<std::size_t>(info.default_value.x)]));
  return py::float_(info.default_value.x);
}

// The dipole's constants, with the models' own extinction check.
DipoleConstants dipole_from(const py::handle& sigma_a, const py::handle& sigma_s, const py::handle& eta) {
  const Material m = material_of({{"sigma_a", sigma_a}, {"sigma_s", sigma_s}, {"eta", eta}});
  validate_extinction(m);
  return DipoleConstants::from(dipole_params(m));
}

OssLayer layer_from(const py::handle& sigma_a, const py::handle& sigma_s, const py::handle& g, const py::handle& d,
                    const py::handle& eta_t, const py::handle& eta_b) {
  return oss_layer(material_of(
      {{"sigma_a", sigma_a}, {"sigma_s", sigma_s}, {"g", g}, {"d", d}, {"eta_t", eta_t}, {"eta_b", eta_b}}));
}

// A formula of the OSS layer, eq. (5): `name`(sigma_a, sigma_s, g, d, eta_t,
// eta_b), each defaulting to the parameter table's default.
void def_layer_formula(py::module_& m, const char* name, Vec3 (*formula)(const OssLayer&), const char* doc) {
  using namespace pybind11::literals;
  def(
      m, name,
      [formula](const Colour& sigma_a, const Colour& sigma_s, const Number& g, const Number& d, const Number& eta_t,
                const Number& eta_b) { return to_tuple(formula(layer_from(sigma_a, sigma_s, g, d, eta_t, eta_b))); },
      "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"), "g"_a = default_of("g"),
      "d"_a = default_of("d"), "eta_t"_a = default_of("eta_t"), "eta_b"_a = default_of("eta_b"), doc);
}

// R_d(r) of each radius, r >= 0 mm (Inf allowed: R_d = 0 there).
py::object R_d_of(const DipoleConstants& c, const py::handle& r) {
  if (!py::isinstance<py::array>(r) && (PyUnicode_Check(r.ptr()) || !PySequence_Check(r.ptr())))
    return to_tuple(R_d(c, to_distance("r", r, "mm")));
  const DoubleArray a = to_real_array("r", r, "a number or an (n,) array of real numbers");
  if (a.ndim() > 1) throw py::value_error("r: expected a number or an array of shape (n,), got shape " + shape_of(a));
  const auto n = static_cast<py::ssize_t>(a.size());
  const double* rd = a.data();
  for (py::ssize_t i = 0; i < n; ++i)
    if (!(rd[i] >= 0.0))  // NaN fails
      throw py::value_error("r[" + std::to_string(i) + "] = " + fmt_real(rd[i]) + ": expected a distance r >= 0 (mm)");
  py::array_t<double> out({n, static_cast<py::ssize_t>(3)});
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Vec3 v = R_d(c, rd[i]);
    o(i, 0) = v.x, o(i, 1) = v.y, o(i, 2) = v.z;
  }
  return py::object(std::move(out));
}

}  // namespace

void bind_formulas(py::module_& m) {
  using namespace pybind11::literals;

  def(
      m, "P", [](const Number& g) { return P_hg(param_real("g", g)); }, "g"_a = default_of("g"),
      "Back-hemisphere integral of the Henyey-Greenstein phase function, paper eq. (5).");
  def(
      m, "Fdr", [](const Number& eta) { return Fdr(param_real("eta", eta)); }, "eta"_a = default_of("eta"),
      "Diffuse Fresnel reflectance fit, paper eq. (4) (and its eta < 1 branch).");
  def(
      m, "fresnel_dielectric",
      [](const Number& cos_i, const Number& eta) {
        return fresnel_dielectric(to_cosine("cos_i", cos_i), param_real("eta", eta));
      },
      "cos_i"_a, "eta"_a = default_of("eta"),
      "Exact unpolarised Fresnel reflectance of a dielectric boundary, -1 <= cos_i <= 1.");
  def(
      m, "fresnel_transmittance",
      [](const Number& cos_i, const Number& eta, const Text& fresnel) {
        const double c = to_cosine("cos_i", cos_i);
        const Material mat = material_of({{"eta", eta}, {"fresnel", fresnel}});
        return fresnel_transmittance(c, mat.eta, mat.fresnel);
      },
      "cos_i"_a, "eta"_a = default_of("eta"), "fresnel"_a = default_of("fresnel"), "Ft = 1 - Fr (exact or Schlick).");

  def(
      m, "f_ward",
      [](const Vector& N, const Vector& T, const Vector& L, const Vector& V, const Number& alpha_x,
         const Number& alpha_y, const Number& rho_s, const Text& ward_variant) {
        // N, L, V: directions, normalised here as the models do; T: a finite
        // tangent hint (zero or parallel to N: make_tangent_frame's fallback).
        const Vec3 n = glm::normalize(to_direction("N", N)), t = to_finite_vec3("T", T);
        const Vec3 l = glm::normalize(to_direction("L", L)), v = glm::normalize(to_direction("V", V));
        const WardParams p = ward_params(material_of(
            {{"alpha_x", alpha_x}, {"alpha_y", alpha_y}, {"rho_s", rho_s}, {"ward_variant", ward_variant}}));
        return f_ward(p, n, make_tangent_frame(n, t), l, v);
      },
      "N"_a, "T"_a, "L"_a, "V"_a, "alpha_x"_a = default_of("alpha_x"), "alpha_y"_a = default_of("alpha_y"),
      "rho_s"_a = default_of("rho_s"), "ward_variant"_a = default_of("ward_variant"),
      "Ward anisotropic BRDF value (sr^-1, no cosine), paper eq. (1). N, L, V: non-zero directions "
      "(normalised here); T: a tangent hint (zero or parallel to N: a frame around N, oss/ward.h).");

  def(
      m, "R_d",
      [](const NumberOrArray& r, const Colour& sigma_a, const Colour& sigma_s, const Number& eta) {
        return R_d_of(dipole_from(sigma_a, sigma_s, eta), r);
      },
      "r"_a, "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"), "eta"_a = default_of("eta"),
      "Dipole diffuse reflectance R_d(r) in mm^-2, paper eq. (3), of a radius r >= 0 mm: an (r, g, b) "
      "tuple; of an array of radii: shape (n, 3).");
  def(
      m, "R_d_total",
      [](const Colour& sigma_a, const Colour& sigma_s, const Number& eta) {
        return to_tuple(R_d_total(dipole_from(sigma_a, sigma_s, eta)));
      },
      "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"), "eta"_a = default_of("eta"),
      "Total diffuse reflectance of the dipole (Jensen 2001, eq. 6).");
  def(
      m, "S_d",
      [](const Number& r, const Number& cos_i, const Number& cos_o, const Colour& sigma_a, const Colour& sigma_s,
         const Number& eta, const Text& fresnel) {
        const double radius = to_distance("r", r, "mm");
        const double ci = to_cosine("cos_i", cos_i), co = to_cosine("cos_o", cos_o);
        const DipoleConstants c = dipole_from(sigma_a, sigma_s, eta);
        return to_tuple(S_d(c, radius, ci, co, material_of({{"fresnel", fresnel}}).fresnel));
      },
      "r"_a, "cos_i"_a, "cos_o"_a, "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
      "eta"_a = default_of("eta"), "fresnel"_a = default_of("fresnel"),
      "Dipole diffusion term S_d, paper eq. (2); r >= 0 mm, cosines in [-1, 1].");
  def(
      m, "dipole_constants",
      [](const Colour& sigma_a, const Colour& sigma_s, const Number& eta) {
        const DipoleConstants c = dipole_from(sigma_a, sigma_s, eta);
        py::dict d;
        d["sigma_t"] = to_tuple(c.sigma_t);
        d["alpha"] = to_tuple(c.alpha);
        d["sigma_tr"] = to_tuple(c.sigma_tr);
        d["z_r"] = to_tuple(c.z_r);
        d["z_v"] = to_tuple(c.z_v);
        d["Fdr"] = c.Fdr;
        d["A"] = c.A;
        return d;
      },
      "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"), "eta"_a = default_of("eta"),
      "The per-material dipole constants (paper eq. (4)).");

  def(
      m, "mean_free_path",
      [](const Colour& sigma_a, const Colour& sigma_s) {
        return to_tuple(mean_free_path(dipole_from(sigma_a, sigma_s, default_of("eta"))));
      },
      "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
      "The diffuse mean free path l_d = 1/sigma_tr per channel, mm (Jensen et al. 2001; inf where "
      "sigma_a = 0): Principled's Subsurface Radius.");
  def(
      m, "mean_free_path_coefficients",
      [](const py::handle& mean_free_path, const py::handle& albedo) {
        const Vec3 l = to_vec3("mean_free_path", mean_free_path), a = to_vec3("albedo", albedo);
        static const char* kChannel[] = {"R", "G", "B"};
        for (int i = 0; i < 3; ++i) {
          if (!(l[i] > 0.0) || !std::isfinite(l[i]))
            throw py::value_error(std::string("mean_free_path = ") + fmt_real(l[i]) + " in channel " + kChannel[i] +
                                  ": expected a finite mean free path > 0 (mm)");
          if (!(a[i] >= 0.0 && a[i] < 1.0))
            throw py::value_error(std::string("albedo = ") + fmt_real(a[i]) + " in channel " + kChannel[i] +
                                  ": expected a reduced albedo 0 <= alpha' < 1 (1 has no mean free path)");
        }
        const DipoleParams p = coefficients_from_mean_free_path(l, a, 0.0);
        py::dict d;
        d["sigma_a"] = to_tuple(p.sigma_a);
        d["sigma_s"] = to_tuple(p.sigma_s);
        return d;
      },
      "mean_free_path"_a, "albedo"_a,
      "sigma_a and sigma_s' (mm^-1) of a mean free path l_d (mm, > 0) and a reduced albedo alpha' "
      "(dipole_constants' alpha, 0 <= alpha' < 1), per channel: the inverse of mean_free_path.");

  def_layer_formula(m, "f_d", f_d, "OSS subsurface colour, paper eq. (5), reading A.");
  def_layer_formula(m, "f_d_exact", f_d_exact, "Reading E of eq. (5), the exact-exponential oracle.");
  def(
      m, "translucency",
      [](const Number& dL, const Number& rho_ts, const Number& dL_min) {
        const double distance = to_distance("dL", dL, "m");
        const Material mat = material_of({{"rho_ts", rho_ts}, {"dL_min", dL_min}});
        return oss_translucency(mat.rho_ts, distance, mat.dL_min);
      },
      "dL"_a, "rho_ts"_a = default_of("rho_ts"), "dL_min"_a = default_of("dL_min"),
      "The translucency factor 20 rho_ts / dL^2.5 of eq. (6), dL >= 0 m.");
}

}  // namespace oss::py_bind
